"""
Judging paired samples, once, on arrays: what the surface says of each and what follows.

:func:`judge` takes a block of paired samples (their surface lookups as SurfaceArrays,
times, signed speeds and torques) and gives, per sample, the figures the criteria look at
(K_v where defined, the force amplitude, the tooth safety factors with the life factors at
the load cycles run, light load, separation) and each criterion's raise and clear
condition (hypoid_ros.monitor.criteria). The offline pass calls it on every paired sample
of a bag; the state carried from block to block (:class:`JudgeState`: pinion revolutions
and the stress runs) makes one call on n samples equal to n calls on one (the sums are
sequential in both; test/monitor/test_stress_life.py holds them equal bit for bit).

The live core judges its one sample with :func:`judge_sample`, the same steps on plain
numbers (at 1 kHz a numpy call per step on arrays of one cost most of the sample's time):
the rules are the one expression of monitor.conditions and monitor.criteria, which takes
numbers and arrays alike, and the arithmetic is the same in the same order, so it gives
the block of one's numbers bit for bit (test/monitor/test_judge_sample.py);
:func:`judged_at` gives a sample of a block in that form.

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
from hypoid_ros.surface.nonlinear_nodes import VALID_NONLINEAR, VALIDITY_NAMES
from hypoid_ros.surface.table import FLANK_OF_CODE, STATUS_OF_CODE, SurfaceArrays
import numpy as np

_CODE_INVALID = STATUS_OF_CODE.index('invalid')
_CODE_OF_STATUS = {status: code for code, status in enumerate(STATUS_OF_CODE)}
_NONLINEAR = VALIDITY_NAMES[VALID_NONLINEAR]
_NO_SAFETY = (math.nan, math.nan, math.nan)
_NO_CYCLES = (0.0, 0.0)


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
    flags = np.array([[sample.light_load], [sample.contact_loss]])
    bounds = [None if x is None else np.array([x])
              for x in (sample.kv_p95, sample.peak_force_p95_n)]
    return SurfaceArrays(
        status=codes[0], kv=f[0], peak_force_n=f[1], min_force_n=f[2], static_force_n=f[3],
        mesh_frequency_hz=f[4], flank=codes[1], light_load=flags[0], contact_loss=flags[1],
        nearest_critical=None, validity=codes[2], separation_fraction=f[5], impact=codes[3],
        kv_p95=bounds[0], peak_force_p95_n=bounds[1])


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
        return _judge(q, pinion_force_n, t_s, speed, torque, config, limits, rating, state)


def _judge(q, pinion_force_n, t_s, speed, torque, cfg, limits, rating, state):
    speed_abs = np.abs(speed)
    status = q.status.astype(np.int8)
    finite = (np.isfinite(q.peak_force_n) & np.isfinite(q.min_force_n) &
              np.isfinite(q.static_force_n))
    for component in pinion_force_n:
        finite &= np.isfinite(component)
    # The surface contract says never NaN; a broken cache must still not leak one.
    status[cond.surface_judged_array(status) & ~finite] = _CODE_INVALID
    judged = cond.surface_judged_array(status)
    light = cond.light_load(judged, q.light_load, torque, cfg.light_load_torque_n_m)
    kv = np.where(judged & ~light & np.isfinite(q.kv), q.kv, np.nan)
    # The forces are judged where the surface knows a solution (docs/theory.md 12.4).
    solved = judged & np.isfinite(q.kv)
    amplitude = np.where(solved, cond.force_amplitude(q.peak_force_n, q.min_force_n), np.nan)
    # At light load separation counts only where the nonlinear mesh describes it.
    contact = cond.separation(
        judged, cond.separating(q.contact_loss, light, q.validity == VALID_NONLINEAR),
        speed_abs, cfg.separation_alert, cfg.separation_min_speed_rad_s)
    revolutions = _revolutions(t_s, speed_abs, cfg.input_timeout_s, state)
    peak = cond.predicted_peak_force(q, limits.band_statistic)
    safety, cycles, run_start = _stress(rating, peak, speed, solved, revolutions, cfg, state)
    out = Judged(speed, torque, status, judged, light, kv,
                 np.where(judged, q.peak_force_n, np.nan), solved, amplitude, safety, cycles,
                 contact, light & (speed_abs >= cfg.light_load_min_speed_rad_s), revolutions,
                 {})
    for criterion in SAMPLE_CRITERIA:
        out.conditions[criterion.name] = criterion.conditions(out, cfg, limits, rating)
    last_t = float(t_s[-1]) if len(t_s) else state.last_t_s
    last_rev = float(revolutions[-1]) if len(t_s) else state.revolutions
    return out, JudgeState(last_t, last_rev, run_start)


def _revolutions(t_s, speed_abs, timeout_s: float, state: JudgeState) -> np.ndarray:
    """
    Pinion revolutions counted up to each sample, on from the state's.

    Each sample adds |speed| times the time since the previous paired one, clipped to
    [0, ``timeout_s``], over 2 pi; sequential sums, so blocks of any size add alike.
    """
    previous = np.empty_like(t_s)
    if previous.size:
        previous[0] = state.last_t_s
        previous[1:] = t_s[:-1]
    step = speed_abs * np.minimum(np.maximum(t_s - previous, 0.0), timeout_s) / cond.TWO_PI
    step[np.isnan(previous)] = 0.0
    if step.size:
        # The first sum: the state's revolutions and the first step.
        step[0] += state.revolutions
    return np.cumsum(step)


def _stress(rating, peak, speed, solved, revolutions, cfg, state: JudgeState):
    """
    Tooth safety factors as judged, the cycles of the stress runs, and the runs' starts.

    At the peak force of the configured statistic and the operating speed; each stress
    with the life factors at the cycles of its run (docs/rating.md section 14). A run of
    the contact (of the root) lasts while the safety at the fatigue strength stays below
    the run level (conditions.run_levels); its cycles are the revolutions since it began.
    """
    n = speed.size
    safety = np.full((n, 3), np.nan)
    cycles = np.zeros((n, 2))
    if rating is None or not n:
        return safety, cycles, state.run_start
    if not solved.any():
        # No stress judged: the runs end.
        return safety, cycles, (math.nan, math.nan)
    ratios = np.full((n, 4), np.nan)
    ratios[solved] = rating.ratios_array(peak[solved], speed[solved])
    fatigue = rating.with_life_array(ratios)
    fatigue[~solved] = np.nan
    # [sample, (contact, root)]: in a run, and whether the sample before was.
    running = np.column_stack(cond.in_stress_run(fatigue, *cond.run_levels(cfg)))
    before = np.empty_like(running)
    before[0] = ~np.isnan(state.run_start)
    before[1:] = running[:-1]
    first = np.maximum.accumulate(np.where(running & ~before, np.arange(n)[:, None], -1),
                                  axis=0)
    start = np.where(first >= 0, revolutions[np.maximum(first, 0)], state.run_start)
    cycles = np.where(running, revolutions[:, None] - start, 0.0)
    judged = rating.with_life_array(ratios, cycles[:, 0], cycles[:, 1])
    safety[solved] = judged[solved]
    return safety, cycles, tuple(np.where(running[-1], start[-1], math.nan).tolist())


def judged_at(judged: Judged, k: int) -> Judged:
    """Return sample ``k`` of a judgement in the form of :func:`judge_sample`'s."""
    return Judged(*(tuple(x[k].tolist()) if x.ndim == 2 else x[k].item()
                    for x in judged[:-1]), {
        name: (bool(up[k]), bool(down[k]), None if value is None else float(value[k]))
        for name, (up, down, value) in judged.conditions.items()})


def judge_sample(sample, t_s: float, speed: float, torque: float, config, limits, rating,
                 state: JudgeState) -> Tuple[Judged, JudgeState]:
    """
    Judge one paired sample: :func:`judge` of a block of one, on plain numbers.

    ``sample``: its SurfaceSample; ``t_s``, ``speed`` [rad/s, signed], ``torque`` [N*m]:
    floats; the rest as :func:`judge`. Each step below is the one of ``_judge`` on the
    sample's numbers (the module doc).
    """
    cfg = config
    speed_abs = abs(speed)
    status = _CODE_OF_STATUS[sample.status]
    finite = (math.isfinite(sample.peak_force_n) and math.isfinite(sample.min_force_n) and
              math.isfinite(sample.static_force_n) and
              all(math.isfinite(f) for f in sample.pinion_force_n))
    judged = cond.surface_judged(sample.status)
    if judged and not finite:
        # The surface contract says never NaN; a broken cache must still not leak one.
        status, judged = _CODE_INVALID, False
    light = cond.light_load(judged, sample.light_load, torque, cfg.light_load_torque_n_m)
    kv_known = math.isfinite(sample.kv)
    kv = sample.kv if judged and not light and kv_known else math.nan
    solved = judged and kv_known
    amplitude = (cond.force_amplitude(sample.peak_force_n, sample.min_force_n) if solved
                 else math.nan)
    contact = cond.separation(
        judged, cond.separating(sample.contact_loss, light, sample.validity == _NONLINEAR),
        speed_abs, cfg.separation_alert, cfg.separation_min_speed_rad_s)
    revolutions = state.revolutions
    if not math.isnan(state.last_t_s):
        step = speed_abs * min(max(t_s - state.last_t_s, 0.0), cfg.input_timeout_s) / cond.TWO_PI
        revolutions = step + state.revolutions
    peak = cond.predicted_peak_force(sample, limits.band_statistic)
    safety, cycles, run_start = _stress_sample(rating, peak, speed, solved, revolutions, cfg,
                                               state)
    out = Judged(speed, torque, status, judged, light, kv,
                 sample.peak_force_n if judged else math.nan, solved, amplitude, safety,
                 cycles, contact, light & (speed_abs >= cfg.light_load_min_speed_rad_s),
                 revolutions, {})
    for criterion in SAMPLE_CRITERIA:
        out.conditions[criterion.name] = criterion.conditions(out, cfg, limits, rating)
    return out, JudgeState(t_s, revolutions, run_start)


def _stress_sample(rating, peak, speed, solved, revolutions, cfg, state: JudgeState):
    """:func:`_stress` of one sample: its safety, cycles and the runs' starts after it."""
    if rating is None:
        return _NO_SAFETY, _NO_CYCLES, state.run_start
    if not solved:
        return _NO_SAFETY, _NO_CYCLES, (math.nan, math.nan)
    ratios = rating.ratios(peak, speed)
    running = cond.in_stress_run(rating.with_life(ratios), *cond.run_levels(cfg))
    # A run that was not going on before starts at this sample's revolutions.
    start = tuple((revolutions if math.isnan(before) else before) if run else before
                  for run, before in zip(running, state.run_start))
    cycles = tuple(revolutions - begun if run else 0.0 for run, begun in zip(running, start))
    return (rating.with_life(ratios, *cycles), cycles,
            tuple(begun if run else math.nan for run, begun in zip(running, start)))
