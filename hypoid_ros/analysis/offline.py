"""
Offline analysis: the monitor core over recorded samples, with the node's results, fast.

``analyze_samples`` gives, sample for sample, what stepping :class:`MonitorCore` the way the
node does (``on_torque`` for each torque, ``on_speed`` then ``step`` for each speed, in
arrival order) gives: levels, states and warnings at the same times, the same K_v and peak
force. It holds no monitor logic of its own; it composes the core's public pieces. The
paired samples are judged at once by the functions the core judges each sample with
(hypoid_ros.monitor.judging, the criteria of hypoid_ros.monitor.criteria, the core's
breach predictions), the pairing and the bands by the array forms of
hypoid_ros.monitor.conditions, the speed trend by hypoid_ros.monitor.trend; the core is
then stepped, with each sample as judged here (``MonitorCore.step(t, given)``), only at the
samples where something can change:

- a condition differs from the previous sample's,
- the state changed at the previous sample,
- a pending dwell completes or a warning repeat is due (``MonitorCore.pending``).

Between those samples the core would judge the same conditions with nothing pending and
change nothing; ``MonitorCore.skip_to`` accounts for them.

Where the shortcut does not apply (a surface without ``query_arrays``, time going back) every
sample is stepped.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, field
import math
from typing import Dict, List, NamedTuple, Optional, Sequence, Tuple

from hypoid_ros.common.conventions import CODE_COAST, FLANK_COAST, FLANK_DRIVE, RPM_TO_RAD_S
from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.config import MonitorConfig, SPEED_UNIT_RPM
from hypoid_ros.monitor.core import Given, MonitorCore, Totals, WarningEvent
from hypoid_ros.monitor.judging import judge, judged_at, JudgeState
from hypoid_ros.monitor.prediction import SamplePredictions
from hypoid_ros.monitor.trend import first_at, speed_trend_array
import numpy as np

KIND_SPEED = 0
KIND_TORQUE = 1

_PAIR_OK = cond.PAIR_CODES.index(cond.PAIR_OK)
_PAIR_UNPAIRED = cond.PAIR_CODES.index(cond.PAIR_UNPAIRED)
_PAIR_INVALID = cond.PAIR_CODES.index(cond.PAIR_INVALID)


@dataclass
class AnalysisResult:
    """One entry per output sample (speed sample, or joint state) in arrival order."""

    t_s: np.ndarray
    speed_rad_s: np.ndarray      # NaN where the core publishes none (not paired)
    torque_n_m: np.ndarray
    kv: np.ndarray               # NaN where K_v is not defined
    peak_force_n: np.ndarray     # NaN where undefined
    level: np.ndarray            # Level values (int8)
    state_index: np.ndarray      # index into ``states``
    states: List[Tuple[str, ...]]
    warnings: List[WarningEvent]
    core: MonitorCore            # the core after the last sample (counts, latest values)
    stepped: int                 # samples the core was stepped at
    counts: Dict[str, int] = field(default_factory=dict)
    # [sample, (S_H, S_F1, S_F2)] at the peak mesh force, NaN where not judged (None: no
    # rating given).
    safety: Optional[np.ndarray] = None

    def __len__(self) -> int:
        """Return the number of output samples."""
        return int(self.t_s.size)

    def state(self, k: int) -> Tuple[str, ...]:
        """State codes of sample ``k``."""
        return self.states[int(self.state_index[k])]

    def has_state(self, code: str) -> np.ndarray:
        """Boolean mask of the samples whose state includes ``code``."""
        with_code = np.array([code in s for s in self.states], dtype=bool)
        return with_code[self.state_index] if self.states else np.zeros(0, bool)

    def to_frame(self):
        """
        Return the per-sample table (a pyarrow Table; ``.to_pandas()`` where pandas is).

        What the monitor published and what it judged by, named with units
        (hypoid_ros.analysis.writers.COLUMNS), from the surface the analysis ran on.
        """
        from hypoid_ros.analysis.writers import sample_table
        return sample_table(self, self.core.surface)

    def plot(self, path: str, title: str = '', table=None) -> str:
        """Write the plot over time (writers.write_plot) to ``path``; return ``path``."""
        from hypoid_ros.analysis.writers import write_plot
        write_plot(path, self.to_frame() if table is None else table, self.core.config,
                   title)
        return path

    def save(self, base: str, parquet: bool = True, plot: bool = True,
             title: str = '') -> List[str]:
        """
        Write ``<base>.csv`` (and ``.parquet``, ``.png``, ``_risk_map.png``); return the paths.

        The risk map needs the rating the analysis ran with (none without one).
        """
        from hypoid_ros.analysis.risk_map import write_risk_map
        from hypoid_ros.analysis.writers import write_csv, write_parquet
        table = self.to_frame()
        write_csv(base + '.csv', table)
        written = [base + '.csv']
        if parquet:
            write_parquet(base + '.parquet', table)
            written.append(base + '.parquet')
        if plot:
            written.append(self.plot(base + '.png', title, table))
            safety = self.core.safety
            if safety is not None:
                write_risk_map(base + '_risk_map.png', self.core.surface, safety,
                               self.core.config, (self.speed_rad_s, self.torque_n_m), title)
                written.append(base + '_risk_map.png')
        return written


def _arg(values: np.ndarray, missing: Optional[np.ndarray], i: int):
    """Return what a message callback hands the core (None when absent in the message)."""
    if missing is not None and missing[i]:
        return None
    return float(values[i])


def _arrival(speed_times, torque_times, order, joint_state):
    """Kinds of the input events in arrival order, and the merged times."""
    ns, nt = speed_times.size, torque_times.size
    if joint_state:
        if ns != nt:
            raise ValueError('joint states: speed and torque arrays must have one length')
        return None, speed_times
    if order is None:
        # At one instant a speed sample comes first, as the bundled bags store them.
        times = np.concatenate([speed_times, torque_times])
        kinds = np.concatenate([np.zeros(ns, np.int8), np.ones(nt, np.int8)])
        perm = np.argsort(times, kind='stable')
        kinds = kinds[perm]
    else:
        kinds = np.asarray(order, dtype=np.int8)
        if kinds.size != ns + nt or int((kinds == KIND_SPEED).sum()) != ns:
            raise ValueError('order must list each speed and torque sample once')
    merged = np.empty(kinds.size)
    merged[kinds == KIND_SPEED] = speed_times
    merged[kinds == KIND_TORQUE] = torque_times
    return kinds, merged


def _stepped_all(surface, config, st, sv, tt, tv, kinds, joint_state, s_missing, t_missing,
                 safety_given=None):
    """Step the core at every sample (the reference the fast path is identical to)."""
    core = MonitorCore(surface, config, safety_given)
    outs = []
    warnings = []
    if joint_state:
        for k in range(st.size):
            core.on_joint_state(float(st[k]), _arg(sv, s_missing, k), _arg(tv, t_missing, k))
            outs.append(core.step(float(st[k])))
    else:
        i = j = 0
        for kind in kinds.tolist():
            if kind == KIND_TORQUE:
                core.on_torque(float(tt[j]), _arg(tv, t_missing, j))
                j += 1
            else:
                core.on_speed(float(st[i]), _arg(sv, s_missing, i))
                outs.append(core.step(float(st[i])))
                i += 1
    states: Dict[Tuple[str, ...], int] = {}
    n = len(outs)
    res = {name: np.full(n, np.nan) for name in ('speed', 'torque', 'kv', 'peak')}
    level = np.zeros(n, dtype=np.int8)
    sidx = np.zeros(n, dtype=np.int32)
    safety = np.full((n, 3), np.nan)
    for k, out in enumerate(outs):
        if out.safety is not None:
            safety[k] = out.safety
        for name, value in (('speed', out.speed_rad_s), ('torque', out.torque_n_m),
                            ('kv', out.kv), ('peak', out.peak_force_n)):
            if value is not None:
                res[name][k] = value
        level[k] = int(out.level)
        sidx[k] = states.setdefault(out.state, len(states))
        if out.warning is not None:
            warnings.append(out.warning)
    return AnalysisResult(
        np.asarray(st, dtype=float), res['speed'], res['torque'], res['kv'], res['peak'],
        level, sidx, list(states), warnings, core, n,
        safety=safety if safety_given is not None else None)


def step_samples(surface, config: MonitorConfig, speed_times, speeds, torque_times, torques,
                 *, order=None, joint_state=False, speed_missing=None,
                 torque_missing=None, safety=None) -> AnalysisResult:
    """Step MonitorCore at every sample, as the node does (the slow reference path)."""
    st, sv, tt, tv = (np.asarray(a, dtype=float)
                      for a in (speed_times, speeds, torque_times, torques))
    kinds, _ = _arrival(st, tt, order, joint_state)
    return _stepped_all(surface, config, st, sv, tt, tv, kinds, joint_state,
                        speed_missing, torque_missing, safety)


class _Inputs(NamedTuple):
    """Validity and pairing of every output sample, as InputPairing judges them."""

    speed_si: np.ndarray        # speed [rad/s]
    speed_ok: np.ndarray        # speed sample valid
    torque_ok: np.ndarray       # per torque sample: valid
    latest: np.ndarray          # index of the latest torque at each step, -1 before the first
    torque: np.ndarray          # latest torque [N*m] at each step (NaN before the first)
    pair: np.ndarray            # index into conditions.PAIR_CODES
    block: np.ndarray           # conditions.BLOCK_*
    last_ok: np.ndarray         # newest paired step up to each step, -1 before the first


def _judge_inputs(cfg, st, sv, tt, tv, kinds, joint_state, s_missing, t_missing) -> _Inputs:
    n = st.size
    scale = RPM_TO_RAD_S if cfg.speed_unit == SPEED_UNIT_RPM else 1.0
    speed_si = sv * scale
    speed_ok = cond.value_valid_array(speed_si, cfg.speed_limit_rad_s, s_missing)
    torque_ok = cond.value_valid_array(tv, cfg.torque_limit_n_m, t_missing)
    if joint_state:
        latest = np.arange(n)
    else:
        latest = np.flatnonzero(kinds == KIND_SPEED) - np.arange(n) - 1
    has_t = latest >= 0
    at = np.maximum(latest, 0)
    torque_t = np.where(has_t, tt[at], np.nan) if tt.size else np.full(n, np.nan)
    torque = np.where(has_t, tv[at], np.nan) if tt.size else np.full(n, np.nan)
    latest_ok = has_t & torque_ok[at] if tt.size else np.zeros(n, dtype=bool)
    pair = cond.pair_status_array(st, st, torque_t, speed_ok, latest_ok, cfg.input_timeout_s,
                                  cfg.max_pairing_age_s)
    ok = pair == _PAIR_OK
    last_ok = np.maximum.accumulate(np.where(ok, np.arange(n), -1))
    # MonitorCore judges blocking after the sample's own evaluation.
    last_ok_t = np.where(last_ok >= 0, st[np.maximum(last_ok, 0)], np.nan)
    block = cond.blocking_array(pair, st, last_ok_t, cfg.input_timeout_s)
    return _Inputs(speed_si, speed_ok, torque_ok, latest, torque, pair, block, last_ok)


def _judge_paired(surface, cfg, st, inputs: _Inputs, ok_idx, core: MonitorCore):
    """
    Judge the paired samples on arrays, as the core judges each one.

    Returns the judgement, the speed trend, the predictions queried, and at each sample the
    key of what its state is made of (one bit per condition).
    """
    speed = inputs.speed_si[ok_idx]
    torque = inputs.torque[ok_idx]
    limits = core.limits
    # The P95 bounds are interpolated only when they judge.
    q = surface.query_arrays(speed, torque, nearest=False,
                             bounds=limits.band_statistic == cond.BAND_P95)
    # Pinion force directions by flank code (drive, coast, none: as drive).
    directions = np.array([surface.tables[f].pinion_direction
                           for f in (FLANK_DRIVE, FLANK_COAST, FLANK_DRIVE)], dtype=float)
    with np.errstate(invalid='ignore', over='ignore'):
        pinion = [q.peak_force_n * component.take(q.flank) for component in directions.T]
    judged, _ = judge(q, pinion, st[ok_idx], speed, torque, cfg, limits, core.safety,
                      JudgeState())
    speed_abs = np.abs(speed)
    # A STALE or missing input resets the trend (and the alerts) at its step.
    blind = (inputs.block == cond.BLOCK_STALE) | (inputs.block == cond.BLOCK_NO_INPUT)
    rate = speed_trend_array(st[ok_idx], speed_abs, np.cumsum(blind)[ok_idx],
                             cfg.trend_window_s)
    predictions = SamplePredictions(core.prediction, speed, torque)
    predicted = predictions.breaches
    index = core.index
    # Bands of the loaded flank's modes only (zero torque: drive), as the core judges them.
    coast = q.flank == CODE_COAST
    # The clear band is the wider: its predictions serve the set band too.
    order = cond.SpeedOrder(speed_abs, coast)
    in_clear = index.in_band_array(speed_abs, limits, cfg.band_clear_zeta_multiple,
                                   judged.judged, predicted, coast, order)
    in_set = index.in_band_array(speed_abs, limits, cfg.band_set_zeta_multiple,
                                 judged.judged, predicted, coast, order)
    in_clear |= in_set
    usable = cond.trend_usable_array(rate, cfg.trend_horizon_s, cfg.trend_min_rate_rad_s2)
    approach = index.approach_array(
        speed_abs, np.where(usable, rate, np.nan), limits, cfg.band_set_zeta_multiple,
        judged.judged, predicted, cfg.trend_horizon_s, coast)
    bits = [in_set, in_clear, approach]
    for raise_cond, clear_cond, _ in judged.conditions.values():
        bits += [raise_cond, clear_cond]
    # The surface status takes two bits, each condition one more (packed eight to a byte,
    # the first condition in the lowest bit).
    packed = np.packbits(np.stack(bits).astype(bool, copy=False), axis=0,
                         bitorder='little').astype(np.int64)
    key = judged.status.astype(np.int64)
    for byte, row in enumerate(packed):
        key |= row << (2 + 8 * byte)
    return judged, rate, predictions, key


class _Stepper:
    """Steps a MonitorCore at chosen samples, with the totals of those in between."""

    def __init__(self, st, sv, tt, tv, joint_state, s_missing, t_missing, inputs: _Inputs,
                 core: MonitorCore, judged, rate, predictions):
        self.core = core
        self.st, self.sv, self.tt, self.tv = st, sv, tt, tv
        self.joint_state = joint_state
        self.s_missing, self.t_missing = s_missing, t_missing
        self.inputs = inputs
        # The judgement of the paired samples, by position among them (paired_upto - 1).
        self.judged, self.rate, self.predictions = judged, rate, predictions
        ok = inputs.pair == _PAIR_OK
        self.paired_upto = np.cumsum(ok)
        self.unpaired_upto = np.cumsum(inputs.pair == _PAIR_UNPAIRED)
        self.s_invalid_upto = np.cumsum(~inputs.speed_ok)
        # Newest speed step up to each one whose pairing was invalid, and not (-1: none).
        invalid = inputs.pair == _PAIR_INVALID
        steps = np.arange(invalid.size)
        self.last_invalid = np.maximum.accumulate(np.where(invalid, steps, -1))
        self.last_valid = np.maximum.accumulate(np.where(invalid, -1, steps))
        self.t_invalid_upto = np.cumsum(~inputs.torque_ok)
        self.applied = -1             # latest torque handed to the core
        self.last = -1                # latest stepped sample
        self.stepped: List[int] = []
        self.levels: List[int] = []
        self.state_at: List[int] = []
        self.states: Dict[Tuple[str, ...], int] = {}
        self.warnings: List[WarningEvent] = []

    def _skip_to(self, speeds: int, torques: int) -> None:
        """Account for ``speeds`` speed and ``torques`` torque samples received."""
        k = speeds - 1

        def newer(at: np.ndarray) -> Optional[float]:
            i = int(at[k]) if k >= 0 else -1
            return float(self.st[i]) if i > self.last else None
        self.core.skip_to(Totals(
            samples=speeds, paired=_upto(self.paired_upto, k),
            unpaired=_upto(self.unpaired_upto, k), speed_samples=speeds,
            invalid_speed_samples=_upto(self.s_invalid_upto, k), torque_samples=torques,
            invalid_torque_samples=_upto(self.t_invalid_upto, torques - 1),
            last_paired_t_s=newer(self.inputs.last_ok), last_invalid_t_s=newer(self.last_invalid),
            last_valid_t_s=newer(self.last_valid)))

    def _given(self, k: int) -> Optional[Given]:
        """Return the sample's judgement on the arrays for the core's step (None: unpaired)."""
        if self.inputs.pair[k] != _PAIR_OK:
            return None
        at = int(self.paired_upto[k]) - 1
        predictions = self.predictions
        speed, torque = float(predictions.speeds[at]), float(predictions.torques[at])

        def predicted(critical):
            hit = predictions.known(critical, at)
            return predictions.prediction.predicted(critical, speed, torque) if (
                hit is None) else hit
        r = self.rate[at]
        return Given(None if math.isnan(r) else float(r), judged_at(self.judged, at),
                     predicted)

    def step(self, k: int):
        core = self.core
        t = float(self.st[k])
        j = int(self.inputs.latest[k])
        if self.joint_state:
            self._skip_to(k, k)
            core.on_joint_state(t, _arg(self.sv, self.s_missing, k),
                                _arg(self.tv, self.t_missing, k))
        else:
            new_torque = j >= 0 and j != self.applied
            self._skip_to(k, j if new_torque else j + 1)
            if new_torque:
                core.on_torque(float(self.tt[j]), _arg(self.tv, self.t_missing, j))
                self.applied = j
            core.on_speed(t, _arg(self.sv, self.s_missing, k))
        out = core.step(t, self._given(k))
        self.last = k
        self.stepped.append(k)
        self.levels.append(int(out.level))
        self.state_at.append(self.states.setdefault(out.state, len(self.states)))
        if out.warning is not None:
            self.warnings.append(out.warning)
        return out

    def finish(self) -> None:
        """Account for the samples after the last step, torques included."""
        n, nt = self.st.size, self.tt.size
        if self.joint_state or not nt or self.applied == nt - 1:
            self._skip_to(n, nt if not self.joint_state else n)
            return
        self._skip_to(n, nt - 1)
        self.core.on_torque(float(self.tt[-1]), _arg(self.tv, self.t_missing, nt - 1))


def _upto(cumulative: np.ndarray, k: int) -> int:
    """Cumulative count up to and including index ``k`` (0 for k < 0)."""
    return int(cumulative[k]) if k >= 0 else 0


def _next_step(stepper: _Stepper, out, k: int, changes: np.ndarray, ci: int):
    """Return the next sample where the core can change after step ``k``, and the cursor."""
    st = stepper.st
    n = st.size
    while ci < changes.size and changes[ci] <= k:
        ci += 1
    nxt = int(changes[ci]) if ci < changes.size else None
    candidates = []
    if out.warning is not None and not out.warning.periodic and k + 1 < n:
        candidates.append(k + 1)
    for since, span in stepper.core.pending():
        candidates.append(first_at(st, k + 1, since, span))
    for j in candidates:
        if j is not None and (nxt is None or j < nxt):
            nxt = j
    if nxt is None and k < n - 1:
        # The last sample too, so that the core ends with its values (a step that changes
        # nothing, as every skipped one).
        nxt = n - 1
    return nxt, ci


def _paired_indices(ok: np.ndarray):
    """
    Return the indices of the paired samples: a slice when they are one run.

    They usually are (all samples but those before the first torque), and then the
    gathers and scatters by them are copies of a block, not fancy indexing.
    """
    idx = np.flatnonzero(ok)
    if idx.size and int(idx[-1]) - int(idx[0]) + 1 == idx.size:
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def analyze_samples(surface, config: MonitorConfig, speed_times, speeds, torque_times,
                    torques, *, order: Optional[Sequence[int]] = None,
                    joint_state: bool = False, speed_missing=None,
                    torque_missing=None, safety=None) -> AnalysisResult:
    """
    Run the monitor core over recorded samples; the result equals per-sample stepping.

    ``speed_times``/``torque_times``: receipt times [s]; ``speeds`` in the configured unit,
    ``torques`` in N*m. ``order``: the arrival sequence as KIND_SPEED/KIND_TORQUE codes
    (default: by time, a speed before a torque of the same time). ``joint_state``: each
    index is one joint state carrying both (``on_joint_state``); ``*_missing``: masks of
    values absent from the message; ``safety``: the ToothSafety the core is given
    (MonitorCore).
    """
    cfg = config
    st, sv, tt, tv = (np.asarray(a, dtype=float)
                      for a in (speed_times, speeds, torque_times, torques))
    s_missing = None if speed_missing is None else np.asarray(speed_missing, dtype=bool)
    t_missing = None if torque_missing is None else np.asarray(torque_missing, dtype=bool)
    kinds, merged = _arrival(st, tt, order, joint_state)
    if not hasattr(surface, 'query_arrays') or st.size == 0 or (
            merged.size > 1 and not bool((np.diff(merged) >= 0.0).all())) or not (
            np.isfinite(merged).all()):
        return _stepped_all(surface, cfg, st, sv, tt, tv, kinds, joint_state,
                            s_missing, t_missing, safety)
    n = st.size
    inputs = _judge_inputs(cfg, st, sv, tt, tv, kinds, joint_state, s_missing, t_missing)
    ok = inputs.pair == _PAIR_OK
    ok_idx = _paired_indices(ok)
    core = MonitorCore(surface, cfg, safety)
    judged, rate, predictions, judged_key = _judge_paired(surface, cfg, st, inputs, ok_idx,
                                                          core)
    key = inputs.block.astype(np.int64) | (
        (inputs.pair == _PAIR_UNPAIRED).astype(np.int64) << 2)
    key[ok_idx] |= (judged_key << 4) | (1 << 3)
    changes = np.flatnonzero(key[1:] != key[:-1]) + 1
    stepper = _Stepper(st, sv, tt, tv, joint_state, s_missing, t_missing, inputs, core,
                       judged, rate, predictions)
    ci = 0
    k = 0
    while k is not None:
        if not ok[k]:
            newest = int(inputs.last_ok[k])
            if newest > stepper.last:
                # The state of an unpaired sample, and the text of its warning, come from
                # the newest paired one; bring the core up to it first.
                stepper.step(newest)
        out = stepper.step(k)
        k, ci = _next_step(stepper, out, k, changes, ci)
    stepper.finish()
    stepped = np.array(stepper.stepped, dtype=np.int64)
    fill = np.searchsorted(stepped, np.arange(n), side='right') - 1
    out = {name: np.full(n, np.nan) for name in ('speed', 'torque', 'kv', 'peak')}
    out['speed'][ok_idx] = inputs.speed_si[ok_idx]
    out['torque'][ok_idx] = inputs.torque[ok_idx]
    out['kv'][ok_idx] = judged.kv
    out['peak'][ok_idx] = judged.peak
    safety_out = None
    if safety is not None:
        safety_out = np.full((n, 3), np.nan)
        safety_out[ok_idx] = judged.safety
    return AnalysisResult(
        st, out['speed'], out['torque'], out['kv'], out['peak'],
        np.array(stepper.levels, dtype=np.int8)[fill],
        np.array(stepper.state_at, dtype=np.int32)[fill], list(stepper.states),
        stepper.warnings, stepper.core, len(stepper.stepped), safety=safety_out)
