"""
Judging paired samples, each step written once: what the surface says of each and what follows.

:func:`judge` takes a block of paired samples (their surface lookups as SurfaceArrays,
times, signed speeds and torques) and gives, per sample, the figures the criteria look at
(K_v where defined, the force amplitude, the tooth safety factors with the life factors at
the load cycles run, light load, separation) and each criterion's raise and clear
condition (hypoid_ros.monitor.criteria). The offline pass calls it on every paired sample
of a bag; the state carried from block to block (:class:`JudgeState`: pinion revolutions
and the stress runs) makes one call on n samples equal to n calls on one (the sums are
sequential in both; test/monitor/test_stress_life.py holds them equal bit for bit).

The live core judges its one sample with :func:`judge_sample`, on plain numbers (at
1 kHz a numpy call per step on arrays of one cost most of the sample's time). Each step is
written once, in ``_judge``, over the operations of monitor.judging_ops: on a sample's
numbers or a block's arrays, the same arithmetic in the same order, so that a sample gives
the block of one's numbers bit for bit (test/monitor/test_judge_sample.py); the rules are
the one expression of monitor.conditions and monitor.criteria, which take numbers and
arrays alike. What follows a block's samples in sequence (the revolutions, the stress
runs' starts) is written as the recurrence from sample to sample, through operations along
the samples that a block does at once and a sample as the recurrence's one step.
:func:`judged_at` gives a sample of a block in the form of :func:`judge_sample`'s.

An unknown value (K_v not defined, no safety factor) is NaN. Units are SI.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
from typing import Dict, NamedTuple, Optional, Tuple

from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.criteria import SAMPLE_CRITERIA
from hypoid_ros.monitor.judging_ops import ArrayOps, NumberOps
from hypoid_ros.surface.nonlinear_nodes import VALIDITY_NAMES
from hypoid_ros.surface.table import FLANK_OF_CODE, STATUS_OF_CODE, SurfaceArrays
import numpy as np

_CODE_INVALID = STATUS_OF_CODE.index('invalid')


class JudgeState(NamedTuple):
    """What judging carries from one block to the next (the start: ``JudgeState()``)."""

    # Time [s] of the previous paired sample (NaN: none yet) and the pinion revolutions
    # counted up to it.
    last_t_s: float = math.nan
    revolutions: float = 0.0
    # Revolutions at the start of the current contact and root stress runs (NaN: none).
    run_start: Tuple[float, float] = (math.nan, math.nan)


class Judged(NamedTuple):
    """
    The paired samples of one block as judged; arrays of one entry per sample.

    Of one sample (:func:`judge_sample`, :func:`judged_at`): its plain numbers (float,
    bool, int; ``safety`` and ``cycles`` tuples), the conditions' bools and floats.
    """

    speed: np.ndarray         # signed pinion speed [rad/s]
    torque: np.ndarray        # pinion torque [N*m]
    status: np.ndarray        # surface status codes (STATUS_OF_CODE), invalid if not finite
    judged: np.ndarray        # the numbers are judged (in range, or the bound beyond it)
    light: np.ndarray         # lightly loaded: K_v not defined
    kv: np.ndarray            # K_v, NaN where not defined
    peak: np.ndarray          # peak mesh force [N], NaN where not judged
    solved: np.ndarray        # the surface knows a solution: forces and stresses judged
    amplitude: np.ndarray     # dynamic force amplitude [N], NaN where not solved
    safety: np.ndarray        # [sample, (S_H, S_F1, S_F2)] as judged, NaN where not
    cycles: np.ndarray        # [sample, (contact, root)] load cycles of the stress runs
    contact: np.ndarray       # the teeth separate: the contact-loss criterion
    rattle: np.ndarray        # lightly loaded while turning
    revolutions: np.ndarray   # pinion revolutions counted up to each sample
    # {criterion name: (raise condition, clear condition, value raising it or None)}.
    conditions: Dict[str, Tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]]


def arrays_of(sample) -> SurfaceArrays:
    """
    Return a SurfaceSample as SurfaceArrays of one point (what :func:`judge` takes).

    The array form's input for the lookup the number forms judge (:func:`judge_sample`,
    prediction.BreachPrediction.judge_one): what holds them against each other.
    """
    # One array per type, each row a view: a numpy call per field costs more.
    f = np.array([[sample.kv], [sample.peak_force_n], [sample.min_force_n],
                  [sample.static_force_n], [sample.mesh_frequency_hz],
                  [sample.separation_fraction]])
    codes = np.array([[STATUS_OF_CODE.index(sample.status)], [FLANK_OF_CODE.index(sample.flank)],
                      [VALIDITY_NAMES.index(sample.validity)], [sample.impact]], dtype=np.int8)
    flags = np.array([[sample.light_load], [sample.contact_loss], [sample.two_motions]])
    bounds = [None if x is None else np.array([x])
              for x in (sample.kv_p95, sample.peak_force_p95_n)]
    return SurfaceArrays(
        status=codes[0], kv=f[0], peak_force_n=f[1], min_force_n=f[2], static_force_n=f[3],
        mesh_frequency_hz=f[4], flank=codes[1], light_load=flags[0], contact_loss=flags[1],
        nearest_critical=None, validity=codes[2], separation_fraction=f[5], impact=codes[3],
        kv_p95=bounds[0], peak_force_p95_n=bounds[1], two_motions=flags[2])


def judge(q: SurfaceArrays, pinion_force_n, t_s, speed, torque, config, limits, rating,
          state: JudgeState) -> Tuple[Judged, JudgeState]:
    """
    Judge a block of paired samples; return the judgement and the state after it.

    ``q``: their surface lookups; ``pinion_force_n``: the three pinion force components of
    each (SurfaceSample.pinion_force_n, or the peak force times the flank's direction);
    ``t_s``, ``speed`` [rad/s, signed], ``torque`` [N*m]: arrays; ``config``: the
    MonitorConfig; ``limits``: its conditions.Limits; ``rating``: a ToothSafety or None.
    """
    with np.errstate(invalid='ignore', over='ignore'):
        return _judge(q, pinion_force_n, t_s, speed, torque, config, limits, rating, state,
                      ArrayOps)


def judge_sample(sample, t_s: float, speed: float, torque: float, config, limits, rating,
                 state: JudgeState) -> Tuple[Judged, JudgeState]:
    """
    Judge one paired sample: :func:`judge` of a block of one, on plain numbers.

    ``sample``: its SurfaceSample; ``t_s``, ``speed`` [rad/s, signed], ``torque`` [N*m]:
    floats; the rest as :func:`judge`.
    """
    return _judge(sample, sample.pinion_force_n, t_s, speed, torque, config, limits, rating,
                  state, NumberOps)


def _judge(q, pinion_force_n, t_s, speed, torque, cfg, limits, rating, state, ops):
    """Judge, step by step, a sample's numbers or a block's arrays (``ops``: their operations)."""
    where, negation, isfinite = ops.where, ops.negation, ops.isfinite
    speed_abs = abs(speed)
    finite = (isfinite(q.peak_force_n) & isfinite(q.min_force_n) &
              isfinite(q.static_force_n))
    for component in pinion_force_n:
        finite = finite & isfinite(component)
    status = ops.status_code(q)
    surface_judged = ops.surface_judged(status)
    judged = surface_judged & finite
    # The surface contract says never NaN; a broken cache must still not leak one.
    status = where(surface_judged & negation(finite), _CODE_INVALID, status)
    light = cond.light_load(judged, q.light_load, torque, cfg.light_load_torque_n_m)
    kv_known = isfinite(q.kv)
    kv = where(judged & negation(light) & kv_known, q.kv, math.nan)
    # The forces are judged where the surface knows a solution (docs/theory.md 12.4).
    solved = judged & kv_known
    amplitude = where(solved, cond.force_amplitude(q.peak_force_n, q.min_force_n), math.nan)
    # At light load separation counts only where the nonlinear mesh describes it.
    contact = cond.separation(
        judged, cond.separating(q.contact_loss, light, ops.nonlinear(q)),
        speed_abs, cfg.separation_alert, cfg.separation_min_speed_rad_s)
    revolutions = _revolutions(t_s, speed_abs, cfg.input_timeout_s, state, ops)
    peak = cond.predicted_peak_force(q, limits.band_statistic)
    safety, cycles, run_start = _stress(rating, peak, speed, solved, revolutions, cfg, state,
                                        ops)
    out = Judged(speed, torque, status, judged, light, kv,
                 where(judged, q.peak_force_n, math.nan), solved, amplitude, safety, cycles,
                 contact, light & (speed_abs >= cfg.light_load_min_speed_rad_s), revolutions,
                 {})
    for criterion in SAMPLE_CRITERIA:
        out.conditions[criterion.name] = criterion.conditions(out, cfg, limits, rating)
    return out, JudgeState(ops.last(t_s, state.last_t_s),
                           ops.last(revolutions, state.revolutions), run_start)


def _revolutions(t_s, speed_abs, timeout_s: float, state: JudgeState, ops):
    """
    Pinion revolutions counted up to each sample, on from the state's.

    Each sample adds |speed| times the time since the previous paired one, clipped to
    [0, ``timeout_s``], over 2 pi (the first paired sample adds none); sequential sums, so
    blocks of any size add alike.
    """
    previous = ops.previous(t_s, state.last_t_s)
    step = speed_abs * ops.minimum(ops.maximum(t_s - previous, 0.0), timeout_s) / cond.TWO_PI
    return ops.running_sum(ops.where(cond.is_nan(previous), 0.0, step), state.revolutions)


def _stress(rating, peak, speed, solved, revolutions, cfg, state: JudgeState, ops):
    """
    Tooth safety factors as judged, the cycles of the stress runs, and the runs' starts.

    At the peak force of the configured statistic and the operating speed; each stress
    with the life factors at the cycles of its run (docs/rating.md section 14). A run of
    the contact (of the root) lasts while the safety at the fatigue strength stays below
    the run level (conditions.run_levels); its cycles are the revolutions since it began.
    """
    if rating is None or not ops.any(solved):
        unknown, none = ops.filled(solved, math.nan), ops.filled(solved, 0.0)
        safety, cycles = ops.columns(unknown, unknown, unknown), ops.columns(none, none)
        if rating is None:
            return safety, cycles, state.run_start
        # No stress judged: no run goes on (after a block of none, the runs as they were).
        return safety, cycles, tuple(map(ops.last, (unknown, unknown), state.run_start))
    ratios = ops.ratios(rating, peak, speed, solved)
    running = cond.in_stress_run(ops.with_life(rating, ratios, solved), *cond.run_levels(cfg))
    before_contact, before_root = state.run_start
    contact_start, contact_cycles = _run(running[0], before_contact, revolutions, ops)
    root_start, root_cycles = _run(running[1], before_root, revolutions, ops)
    return (ops.with_life(rating, ratios, solved, contact_cycles, root_cycles),
            ops.columns(contact_cycles, root_cycles),
            (ops.last(contact_start, before_contact), ops.last(root_start, before_root)))


def _run(running, before: float, revolutions, ops):
    """
    Return the start of a stress run at each sample (NaN: none goes on) and its cycles.

    A run starts at the revolutions of its first sample in the run and keeps that start
    while it lasts; its cycles are the revolutions since. ``before``: the start of the run
    going on before the first sample (NaN: none). Of one sample, the recurrence's step: a
    run that did not go on before starts at the sample's revolutions.
    """
    begins = running & ops.negation(ops.previous(running, not math.isnan(before)))
    start = ops.where(running, ops.latest(begins, revolutions, before), math.nan)
    return start, ops.where(running, revolutions - start, 0.0)


def judged_at(judged: Judged, k: int) -> Judged:
    """Return sample ``k`` of a judgement in the form of :func:`judge_sample`'s."""
    return Judged(*(tuple(x[k].tolist()) if x.ndim == 2 else x[k].item()
                    for x in judged[:-1]), {
        name: (bool(up[k]), bool(down[k]), None if value is None else float(value[k]))
        for name, (up, down, value) in judged.conditions.items()})
