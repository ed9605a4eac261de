# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Offline analysis: the monitor core over recorded samples, with the node's results, fast.

``analyze_samples`` gives, sample for sample, what stepping :class:`MonitorCore` the way the
node does (``on_torque`` for each torque, ``on_speed`` then ``step`` for each speed, in
arrival order) gives: levels, states and warnings at the same times, the same K_v and peak
force. It does not reimplement the alert state machine. The per-sample work that is a pure
function of the inputs runs on whole arrays (validation and pairing, the surface query, the
speed trend, the threshold and band conditions); the core itself is then stepped only at
the samples where something can change:

- the conditions the latches and the state depend on differ from the previous sample's,
- the state changed at the previous sample,
- a pending dwell completes (``AlertStateMachine.pending``),
- a warning repeat is due (``warning_period_s`` after the last warning).

Between those samples the core would evaluate the same conditions with nothing pending and
change nothing; its counters are carried over with ``MonitorCore.set_counts``.

Where the shortcut does not apply (a surface without ``query_arrays``, time going back) every
sample is stepped.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, List, Optional, Sequence, Tuple

from hypoid_ros.monitor.alert import band_half_width, CriticalIndex
from hypoid_ros.monitor.config import MonitorConfig, SPEED_UNIT_RPM
from hypoid_ros.monitor.core import Level, MonitorCore, WarningEvent
from hypoid_ros.monitor.input_pairing import RPM_TO_RAD_S
from hypoid_ros.surface.nonlinear_nodes import VALID_NONLINEAR as _VALID_NONLINEAR
import numpy as np

KIND_SPEED = 0
KIND_TORQUE = 1

# Pairing outcome of a step and whether it blocks monitoring (MonitorCore._input_state).
_PAIR_OK, _PAIR_UNPAIRED, _PAIR_NO_INPUT, _PAIR_STALE, _PAIR_INVALID = range(5)
_BLOCK_NONE, _BLOCK_NO_INPUT, _BLOCK_STALE, _BLOCK_INVALID = range(4)
# Surface status codes of hypoid_ros.surface.table (0 ok, 1 out of range, 2 invalid).
_CODE_OK, _CODE_INVALID = 0, 2


@dataclass
class AnalysisResult:
    """One entry per output sample (speed sample, or joint state) in arrival order."""

    t_s: np.ndarray
    speed_rad_s: np.ndarray      # NaN where the core publishes none (not paired)
    torque_nm: np.ndarray
    kv: np.ndarray               # NaN where K_v is not defined
    peak_force_n: np.ndarray     # NaN where undefined
    level: np.ndarray            # Level values (int8)
    state_index: np.ndarray      # index into ``states``
    states: List[Tuple[str, ...]]
    warnings: List[WarningEvent]
    core: MonitorCore            # the core after the last sample (counts, latest values)
    stepped: int                 # samples the core was stepped at
    counts: Dict[str, int] = field(default_factory=dict)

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


class _PresetTrend:
    """Stands in for the core's SpeedTrend: the rate computed for the stepped sample."""

    def __init__(self):
        self.value: Optional[float] = None

    def add(self, t_s: float, speed_abs: float) -> None:
        pass

    def rate(self) -> Optional[float]:
        return self.value

    def reset(self, window_s: Optional[float] = None) -> None:
        pass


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


def _first_at(times, start, base, span, strict=False):
    """Smallest j >= start with ``times[j] - base >= span`` (``>`` when strict), or None."""
    n = times.size
    if start >= n:
        return None
    j = int(np.searchsorted(times, base + span, side='right' if strict else 'left'))
    j = max(j, start)

    def holds(i):
        d = times[i] - base
        return d > span if strict else d >= span
    while j > start and holds(j - 1):
        j -= 1
    while j < n and not holds(j):
        j += 1
    return j if j < n else None


def _window_starts(times, window):
    """First index of the trend window at each sample (SpeedTrend's pops, exactly)."""
    k = np.arange(times.size)
    lo = np.minimum(np.searchsorted(times, times - window, side='left'), k)
    while True:
        back = np.flatnonzero((lo > 0) & (times - times[np.maximum(lo - 1, 0)] <= window))
        if back.size == 0:
            break
        lo[back] -= 1
    while True:
        ahead = np.flatnonzero(times - times[lo] > window)
        if ahead.size == 0:
            break
        lo[ahead] += 1
    return lo


def _run_rates(times, speeds, window):
    """
    SpeedTrend.rate() after each add of one run of samples (no reset in between).

    SpeedTrend keeps running sums: each add adds a term, each pop subtracts one, and now
    and then the sums are rebuilt relative to a new time origin. Laid out in the order the
    class performs them, each stretch between rebuilds is one cumulative sum, and a
    cumulative sum adds in sequence: the same floating-point operations, the same results.
    """
    m = times.size
    k = np.arange(m)
    lo = _window_starts(times, window)
    rebases = []
    t0 = times[0]
    cur = 0
    eight = 8.0 * window
    while True:
        r = _first_at(times, cur, t0, eight, strict=True)
        if r is None:
            break
        rebases.append(r)
        t0 = times[lo[r]]
        cur = r + 1
    reb = np.array(rebases, dtype=np.int64)
    n_seg = reb.size + 1
    seg_t0 = np.concatenate([[times[0]], times[lo[reb]]]) if reb.size else times[:1].copy()
    prev_lo = np.concatenate([[0], lo[:-1]])
    counts = 1 + lo - prev_lo
    n_events = int(counts.sum())
    add_at = np.cumsum(counts) - counts
    is_add = np.zeros(n_events, dtype=bool)
    is_add[add_at] = True
    ev_idx = np.empty(n_events, dtype=np.int64)
    ev_idx[add_at] = k
    ev_idx[~is_add] = np.arange(lo[-1])
    seg_of_step = np.searchsorted(reb, k, side='left')
    ev_seg = np.repeat(seg_of_step, counts)
    block = np.zeros(n_seg, dtype=np.int64)
    if reb.size:
        block[1:] = reb - lo[reb] + 1
    ev_per_seg = np.bincount(ev_seg, minlength=n_seg)
    seg_len = 1 + block + ev_per_seg
    seg_off = np.cumsum(seg_len) - seg_len
    ev_first = np.cumsum(ev_per_seg) - ev_per_seg
    ev_pos = 1 + block[ev_seg] + (np.arange(n_events) - ev_first[ev_seg])
    n_block = int(block.sum())
    blk_seg = np.repeat(np.arange(n_seg), block)
    blk_first = np.cumsum(block) - block
    blk_within = np.arange(n_block) - blk_first[blk_seg]
    blk_idx = (lo[reb][blk_seg - 1] if reb.size else np.zeros(0, np.int64)) + blk_within
    seg_all = np.concatenate([blk_seg, ev_seg])
    flat_at = seg_off[seg_all] + np.concatenate([1 + blk_within, ev_pos])
    idx_all = np.concatenate([blk_idx, ev_idx])
    sign = np.concatenate([np.ones(n_block), np.where(is_add, 1.0, -1.0)])
    x = times[idx_all] - seg_t0[seg_all]
    y = speeds[idx_all]
    sx = sign * x
    terms = np.zeros((4, int(seg_len.sum())))
    terms[0, flat_at] = sx
    terms[1, flat_at] = sign * y
    terms[2, flat_at] = sx * x
    terms[3, flat_at] = sx * y
    # Each stretch starts from 0.0, as SpeedTrend's cleared sums do.
    for s in range(n_seg):
        a = seg_off[s]
        np.cumsum(terms[:, a:a + seg_len[s]], axis=1, out=terms[:, a:a + seg_len[s]])
    end_seg = seg_of_step.copy()
    end_pos = ev_pos[add_at + counts - 1]
    if reb.size:
        end_seg[reb] = np.arange(1, n_seg)
        end_pos[reb] = block[1:]
    flat_end = seg_off[end_seg] + end_pos
    st, sy, stt, sty = (terms[i, flat_end] for i in range(4))
    n = (k - lo + 1).astype(float)
    span = times - times[lo]
    den = n * stt - st * st
    good = (n >= 3) & ~(span < 0.5 * window) & (den > 0.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        rate = (n * sty - st * sy) / den
    return np.where(good, rate, np.nan)


def _trend_rates(times, speeds, run_id, window):
    rates = np.full(times.size, np.nan)
    if times.size == 0:
        return rates
    cuts = np.flatnonzero(np.diff(run_id)) + 1
    bounds = np.concatenate([[0], cuts, [times.size]])
    for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
        rates[a:b] = _run_rates(times[a:b], speeds[a:b], window)
    return rates


class _Predicted:
    """K_v the surface predicts at each dangerous critical speed for the sample's torque."""

    def __init__(self, surface, speeds, torques):
        self.surface = surface
        self.speeds = speeds
        self.torques = torques
        self.cache = {}

    def kv(self, critical, mask):
        """Predictions where ``mask`` (NaN elsewhere), computed once per sample."""
        key = critical.speed_rad_s
        values, done = self.cache.get(key, (None, None))
        if values is None:
            values = np.full(self.speeds.size, np.nan)
            done = np.zeros(self.speeds.size, dtype=bool)
            self.cache[key] = (values, done)
        todo = np.flatnonzero(mask & ~done)
        if todo.size:
            kv = self.surface.query_arrays(
                np.copysign(critical.speed_rad_s, self.speeds[todo]), self.torques[todo]).kv
            # As the core: no solution known there, the band's own peak judges it.
            values[todo] = np.where(np.isfinite(kv), kv, critical.kv_peak)
            done[todo] = True
        return values


def _in_band(index, speed_abs, kv_warn, multiple, judged, predicted):
    """CriticalIndex.in_band on arrays: whether a dangerous band holds each speed."""
    dangerous = index.dangerous(kv_warn)
    highs = np.array([c.speed_rad_s + band_half_width(c, index.zeta, multiple)
                      for c in dangerous])
    lows = [c.speed_rad_s - band_half_width(c, index.zeta, multiple) for c in dangerous]
    hit = np.zeros(speed_abs.size, dtype=bool)
    if not dangerous:
        return hit
    first = np.searchsorted(highs, speed_abs, side='left')
    alive = np.ones(speed_abs.size, dtype=bool)
    for i, c in enumerate(dangerous):
        reached = first <= i
        alive &= ~(reached & (lows[i] > speed_abs))
        cand = reached & alive
        if judged.any():
            check = cand & judged
            if check.any():
                kv = predicted.kv(c, check)
                cand = cand & ~(check & ~(kv >= kv_warn))
        hit |= cand
    return hit


def _approach(index, speed_abs, rate, cfg, judged, predicted):
    """Whether CriticalIndex.approach (as AlertStateMachine calls it) finds a band."""
    found = np.zeros(speed_abs.size, dtype=bool)
    active = np.isfinite(rate) & (rate != 0.0)
    if cfg.trend_horizon_s <= 0.0:
        return found
    active &= np.abs(np.where(np.isfinite(rate), rate, 0.0)) >= cfg.trend_min_rate_rad_s2
    if not active.any():
        return found
    r = np.where(active, rate, 1.0)
    for c in index.criticals:
        if c.kv_peak < cfg.kv_warn:
            continue
        hw = band_half_width(c, index.zeta, cfg.band_set_zeta_multiple)
        edge = np.where(r > 0.0, c.speed_rad_s - hw, c.speed_rad_s + hw)
        distance = edge - speed_abs
        with np.errstate(divide='ignore', invalid='ignore'):
            t = distance / r
        cand = active & ~(distance * r <= 0.0) & (t <= cfg.trend_horizon_s)
        check = cand & judged
        if check.any():
            kv = predicted.kv(c, check)
            cand = cand & ~(check & ~(kv >= cfg.kv_warn))
        found |= cand
    return found


def _stepped_all(surface, config, st, sv, tt, tv, kinds, joint_state, s_missing, t_missing):
    """Step the core at every sample (the reference the fast path is identical to)."""
    core = MonitorCore(surface, config)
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
    for k, out in enumerate(outs):
        for name, value in (('speed', out.speed_rad_s), ('torque', out.torque_nm),
                            ('kv', out.kv), ('peak', out.peak_force_n)):
            if value is not None:
                res[name][k] = value
        level[k] = int(out.level)
        sidx[k] = states.setdefault(out.state, len(states))
        if out.warning is not None:
            warnings.append(out.warning)
    return AnalysisResult(
        np.asarray(st, dtype=float), res['speed'], res['torque'], res['kv'], res['peak'],
        level, sidx, list(states), warnings, core, n)


def step_samples(surface, config: MonitorConfig, speed_times, speeds, torque_times, torques,
                 *, order=None, joint_state=False, speed_missing=None,
                 torque_missing=None) -> AnalysisResult:
    """Step MonitorCore at every sample, as the node does (the slow reference path)."""
    st, sv, tt, tv = (np.asarray(a, dtype=float)
                      for a in (speed_times, speeds, torque_times, torques))
    kinds, _ = _arrival(st, tt, order, joint_state)
    return _stepped_all(surface, config, st, sv, tt, tv, kinds, joint_state,
                        speed_missing, torque_missing)


def analyze_samples(surface, config: MonitorConfig, speed_times, speeds, torque_times,
                    torques, *, order: Optional[Sequence[int]] = None,
                    joint_state: bool = False, speed_missing=None,
                    torque_missing=None) -> AnalysisResult:
    """
    Run the monitor core over recorded samples; the result equals per-sample stepping.

    ``speed_times``/``torque_times``: receipt times [s]; ``speeds`` in the configured unit,
    ``torques`` in N*m. ``order``: the arrival sequence as KIND_SPEED/KIND_TORQUE codes
    (default: by time, a speed before a torque of the same time). ``joint_state``: each
    index is one joint state carrying both (``on_joint_state``); ``*_missing``: masks of
    values absent from the message.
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
                            s_missing, t_missing)
    n = st.size
    # -- inputs: validity and pairing, as InputPairing judges them at each step ---------
    scale = RPM_TO_RAD_S if cfg.speed_unit == SPEED_UNIT_RPM else 1.0
    s_si = sv * scale
    with np.errstate(invalid='ignore'):
        s_ok = np.isfinite(s_si) & ~(np.abs(s_si) > cfg.speed_limit_rad_s)
        t_ok = np.isfinite(tv) & ~(np.abs(tv) > cfg.torque_limit_nm)
    if s_missing is not None:
        s_ok &= ~s_missing
    if t_missing is not None:
        t_ok &= ~t_missing
    if joint_state:
        latest = np.arange(n)
    else:
        latest = np.flatnonzero(kinds == KIND_SPEED) - np.arange(n) - 1
    has_t = latest >= 0
    tq_time = np.where(has_t, tt[np.maximum(latest, 0)] if tt.size else 0.0, np.nan)
    tq_ok = np.where(has_t, t_ok[np.maximum(latest, 0)] if tt.size else False, False)
    torque = np.where(has_t, tv[np.maximum(latest, 0)] if tt.size else np.nan, np.nan)
    age = st - tq_time
    pair = np.full(n, _PAIR_OK, dtype=np.int8)
    with np.errstate(invalid='ignore'):
        unpaired = np.abs(st - tq_time) > cfg.max_pairing_age_s
    pair[unpaired] = _PAIR_UNPAIRED
    pair[~s_ok | ~tq_ok] = _PAIR_INVALID
    with np.errstate(invalid='ignore'):
        pair[age > cfg.input_timeout_s] = _PAIR_STALE
    pair[~has_t] = _PAIR_NO_INPUT
    ok = pair == _PAIR_OK
    ok_idx = np.flatnonzero(ok)
    # Time of the newest paired sample before each step (MonitorCore._last_ok_t).
    last_ok = np.maximum.accumulate(np.where(ok, np.arange(n), -1))
    last_ok_before = np.concatenate([[-1], last_ok[:-1]])
    block = np.full(n, _BLOCK_NONE, dtype=np.int8)
    block[pair == _PAIR_NO_INPUT] = _BLOCK_NO_INPUT
    block[pair == _PAIR_STALE] = _BLOCK_STALE
    block[pair == _PAIR_INVALID] = _BLOCK_INVALID
    timed_out = (pair == _PAIR_UNPAIRED) & (
        (last_ok_before < 0) | (st - st[np.maximum(last_ok_before, 0)] > cfg.input_timeout_s))
    block[timed_out] = _BLOCK_STALE
    # A STALE report resets the trend (and the alerts) after its step.
    resets = np.cumsum((block == _BLOCK_NO_INPUT) | (block == _BLOCK_STALE))
    # -- paired samples: surface, trend, conditions -------------------------------------
    speed_ok = s_si[ok_idx]
    torque_ok = torque[ok_idx]
    speed_abs = np.abs(speed_ok)
    q = surface.query_arrays(speed_ok, torque_ok)
    status = q.status.astype(np.int8)
    forces_finite = np.ones(ok_idx.size, dtype=bool)
    for code, flank in enumerate(('drive', 'coast')):
        direction = surface.tables[flank].pinion_direction
        members = (q.flank == code) | ((q.flank == 2) & (code == 0))
        for d in direction:
            with np.errstate(invalid='ignore', over='ignore'):
                forces_finite &= ~members | np.isfinite(q.peak_force_n * d)
    # K_v is NaN, by contract, where the surface knows no solution (validity undefined).
    finite = (np.isfinite(q.peak_force_n) & np.isfinite(q.min_force_n) &
              np.isfinite(q.static_force_n) & forces_finite)
    status[(status == _CODE_OK) & ~finite] = _CODE_INVALID
    judged = status == _CODE_OK
    light = judged & (q.light_load | (np.abs(torque_ok) < cfg.light_load_torque_nm))
    kv_known = judged & ~light & np.isfinite(q.kv)
    # As the core: at light load only where the nonlinear mesh describes the separation.
    contact = judged & q.contact_loss & (~light | (q.validity == _VALID_NONLINEAR))
    kv = q.kv
    rate = _trend_rates(st[ok_idx], speed_abs, resets[ok_idx], cfg.trend_window_s)
    index = CriticalIndex(surface.critical_speeds, float(surface.zeta))
    predicted = _Predicted(surface, speed_ok, torque_ok)
    in_set = _in_band(index, speed_abs, cfg.kv_warn, cfg.band_set_zeta_multiple, judged,
                      predicted)
    in_clear = in_set | _in_band(index, speed_abs, cfg.kv_warn, cfg.band_clear_zeta_multiple,
                                 judged, predicted)
    approach = _approach(index, speed_abs, rate, cfg, judged, predicted)
    bits = (status.astype(np.int64) << 3 | light.astype(np.int64) << 5 |
            in_set.astype(np.int64) << 6 | in_clear.astype(np.int64) << 7 |
            approach.astype(np.int64) << 8 |
            (kv_known & (kv >= cfg.kv_warn)).astype(np.int64) << 9 |
            (~kv_known | (kv < cfg.kv_warn_clear)).astype(np.int64) << 10 |
            (kv_known & (kv >= cfg.kv_error)).astype(np.int64) << 11 |
            (~kv_known | (kv < cfg.kv_error_clear)).astype(np.int64) << 12 |
            contact.astype(np.int64) << 13 |
            (light & (speed_abs >= cfg.light_load_min_speed_rad_s)).astype(np.int64) << 15)
    key = block.astype(np.int64) | ((pair == _PAIR_UNPAIRED).astype(np.int64) << 2)
    key[ok_idx] |= bits | (1 << 14)
    changes = np.flatnonzero(key[1:] != key[:-1]) + 1
    # -- step the core where something can change ----------------------------------------
    paired_before = np.concatenate([[0], np.cumsum(ok)[:-1]])
    unpaired_before = np.concatenate([[0], np.cumsum(pair == _PAIR_UNPAIRED)[:-1]])
    s_invalid_before = np.concatenate([[0], np.cumsum(~s_ok)[:-1]])
    t_invalid_upto = np.cumsum(~t_ok)
    rate_at = np.full(n, np.nan)
    rate_at[ok_idx] = rate
    core = MonitorCore(surface, cfg)
    trend = _PresetTrend()
    core.trend = trend
    speed_ch, torque_ch = core.pairing.speed, core.pairing.torque
    applied = -1
    level_at: List[int] = []
    state_at: List[int] = []
    stepped: List[int] = []
    states: Dict[Tuple[str, ...], int] = {}
    warnings: List[WarningEvent] = []
    t_list = st.tolist()

    def step(k):
        nonlocal applied
        j = int(latest[k])
        if not joint_state and j >= 0 and j != applied:
            core.on_torque(float(tt[j]), _arg(tv, t_missing, j))
            applied = j
        lk = int(last_ok_before[k])
        core.set_counts(k, int(paired_before[k]), int(unpaired_before[k]),
                        t_list[lk] if lk >= 0 else None)
        speed_ch.count = k
        speed_ch.invalid_count = int(s_invalid_before[k])
        r = rate_at[k]
        trend.value = None if math.isnan(r) else float(r)
        if joint_state:
            torque_ch.count = k
            torque_ch.invalid_count = int(t_invalid_upto[k - 1]) if k else 0
            core.on_joint_state(t_list[k], _arg(sv, s_missing, k), _arg(tv, t_missing, k))
        else:
            if j >= 0:
                torque_ch.count = j + 1
                torque_ch.invalid_count = int(t_invalid_upto[j])
            core.on_speed(t_list[k], _arg(sv, s_missing, k))
        out = core.step(t_list[k])
        stepped.append(k)
        level_at.append(int(out.level))
        state_at.append(states.setdefault(out.state, len(states)))
        if out.warning is not None:
            warnings.append(out.warning)
        return out

    period = cfg.warning_period_s
    last = -1
    ci = 0
    k = 0
    while k is not None:
        if not ok[k]:
            lk = int(last_ok_before[k])
            if lk > last:
                # The state of an unpaired sample, and the text of its warning, come from
                # the newest paired one; bring the core up to it first.
                step(lk)
        out = step(k)
        last = k
        nxt = None
        while ci < changes.size and changes[ci] <= k:
            ci += 1
        if ci < changes.size:
            nxt = int(changes[ci])
        if out.warning is not None and not out.warning.periodic and k + 1 < n:
            nxt = k + 1
        for since, dwell in core.alerts.pending():
            j = _first_at(st, k + 1, since, dwell)
            if j is not None and (nxt is None or j < nxt):
                nxt = j
        if out.level in (Level.WARN, Level.ERROR) and core.last_warning_t is not None:
            j = _first_at(st, k + 1, core.last_warning_t, period)
            if j is not None and (nxt is None or j < nxt):
                nxt = j
        if nxt is None and k < n - 1:
            # The last sample too, so that the core ends with its values (a step that
            # changes nothing, as every skipped one).
            nxt = n - 1
        k = nxt
    stepped_idx = np.array(stepped, dtype=np.int64)
    fill = np.searchsorted(stepped_idx, np.arange(n), side='right') - 1
    level = np.array(level_at, dtype=np.int8)[fill]
    sidx = np.array(state_at, dtype=np.int32)[fill]
    # Counters of the core as after the last sample.
    lk = int(last_ok[-1])
    core.set_counts(n, int(ok.sum()), int((pair == _PAIR_UNPAIRED).sum()),
                    t_list[lk] if lk >= 0 else None)
    speed_ch.count = n
    speed_ch.invalid_count = int((~s_ok).sum())
    # Torques after the last speed sample are received too.
    if not joint_state and tt.size and applied != tt.size - 1:
        core.on_torque(float(tt[-1]), _arg(tv, t_missing, tt.size - 1))
    if tt.size:
        torque_ch.count = tt.size
        torque_ch.invalid_count = int(t_invalid_upto[-1])
    speed_out = np.full(n, np.nan)
    torque_out = np.full(n, np.nan)
    kv_out = np.full(n, np.nan)
    peak_out = np.full(n, np.nan)
    speed_out[ok_idx] = speed_ok
    torque_out[ok_idx] = torque_ok
    kv_out[ok_idx[kv_known]] = kv[kv_known]
    peak_out[ok_idx[judged]] = q.peak_force_n[judged]
    return AnalysisResult(st, speed_out, torque_out, kv_out, peak_out, level, sidx,
                          list(states), warnings, core, len(stepped))
