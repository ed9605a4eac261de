"""
Least-squares speed trend d|omega|/dt over a sliding time window, in two forms.

:class:`SpeedTrend` adds one sample at a time (the live core); :func:`speed_trend_array`
gives the same rates for a whole series at once (offline analysis), performing the same
floating-point operations in the same order.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from bisect import bisect_left, bisect_right
from collections import deque
from typing import Optional

import numpy as np


class SpeedTrend:
    """
    Least-squares slope d|omega|/dt [rad/s^2] over a sliding time window.

    Running sums keep each update O(1) at kHz input rates; times are taken relative to a
    reference that is moved forward now and then, so the sums never lose precision.
    """

    def __init__(self, window_s: float):
        self.window_s = window_s
        self._samples: deque = deque()
        self._t0 = 0.0
        self._clear_sums()

    def _clear_sums(self) -> None:
        self._n = 0
        self._st = 0.0
        self._sy = 0.0
        self._stt = 0.0
        self._sty = 0.0

    def _rebase(self, t0: float) -> None:
        # The sums of the window's terms from t0 on, each added as _add_sums adds it with
        # sign 1.0 (the same operations: multiplying by 1.0 changes no value); in one loop
        # over the window (hundreds of samples at 1 kHz) rather than a call per sample.
        self._t0 = t0
        n, st, sy, stt, sty = 0, 0.0, 0.0, 0.0, 0.0
        for t, y in self._samples:
            x = t - t0
            n += 1
            st += x
            sy += y
            stt += x * x
            sty += x * y
        self._n, self._st, self._sy, self._stt, self._sty = n, st, sy, stt, sty

    def _add_sums(self, x: float, y: float, sign: float) -> None:
        self._n += int(sign)
        self._st += sign * x
        self._sy += sign * y
        self._stt += sign * x * x
        self._sty += sign * x * y

    def add(self, t_s: float, speed_abs: float) -> None:
        """Add a sample of |speed| [rad/s] at time ``t_s``."""
        if not self._samples:
            self._t0 = t_s
        self._samples.append((t_s, speed_abs))
        self._add_sums(t_s - self._t0, speed_abs, 1.0)
        while self._samples and t_s - self._samples[0][0] > self.window_s:
            t_old, y_old = self._samples.popleft()
            self._add_sums(t_old - self._t0, y_old, -1.0)
        if t_s - self._t0 > 8.0 * self.window_s:
            self._rebase(self._samples[0][0])

    def rate(self) -> Optional[float]:
        """Slope [rad/s^2], None until the window holds enough spread in time."""
        n = self._n
        if n < 3:
            return None
        span = self._samples[-1][0] - self._samples[0][0]
        # A slope over a small part of the window is mostly noise.
        if span < 0.5 * self.window_s:
            return None
        den = n * self._stt - self._st * self._st
        if den <= 0.0:
            return None
        return (n * self._sty - self._st * self._sy) / den

    def reset(self, window_s: Optional[float] = None) -> None:
        """Drop all samples (and optionally change the window)."""
        if window_s is not None:
            self.window_s = window_s
        self._samples.clear()
        self._clear_sums()


def first_at(times, start, base, span, strict=False):
    """
    Return the first j >= start with ``times[j] - base >= span`` (``>``: strict), or None.

    ``times``: ascending (a list or an array). The bisection finds ``base + span``; the
    steps after it settle the comparison of the difference, which can round differently.
    A scalar bisection: a numpy call costs more than its dozen comparisons.
    """
    n = len(times)
    if start >= n:
        return None
    j = (bisect_right if strict else bisect_left)(times, base + span, start)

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
        r = first_at(times, cur, t0, eight, strict=True)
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
    ev_first = np.cumsum(ev_per_seg) - ev_per_seg
    ev_pos = 1 + block[ev_seg] + (np.arange(n_events) - ev_first[ev_seg])
    n_block = int(block.sum())
    blk_seg = np.repeat(np.arange(n_seg), block)
    blk_first = np.cumsum(block) - block
    blk_within = np.arange(n_block) - blk_first[blk_seg]
    blk_idx = (lo[reb][blk_seg - 1] if reb.size else np.zeros(0, np.int64)) + blk_within
    seg_all = np.concatenate([blk_seg, ev_seg])
    pos_all = np.concatenate([1 + blk_within, ev_pos])
    idx_all = np.concatenate([blk_idx, ev_idx])
    sign = np.concatenate([np.ones(n_block), np.where(is_add, 1.0, -1.0)])
    x = times[idx_all] - seg_t0[seg_all]
    y = speeds[idx_all]
    sx = sign * x
    # Each stretch is a cumulative sum from 0.0, as SpeedTrend's cleared sums. Laid out as
    # rows of equal width (zero-padded at the end), one call sums them all; stretches of very
    # unequal length are laid end to end and summed one by one instead.
    width = int(seg_len.max())
    padded = n_seg * width <= 4 * int(seg_len.sum())
    seg_off = np.arange(n_seg) * width if padded else np.cumsum(seg_len) - seg_len
    terms = np.zeros((4, n_seg * width if padded else int(seg_len.sum())))
    flat_at = seg_off[seg_all] + pos_all
    terms[0, flat_at] = sx
    terms[1, flat_at] = sign * y
    terms[2, flat_at] = sx * x
    terms[3, flat_at] = sx * y
    if padded:
        rows = terms.reshape(4, n_seg, width)
        np.cumsum(rows, axis=2, out=rows)
    else:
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


def speed_trend_array(times, speeds, run_id, window):
    """
    Array form of :class:`SpeedTrend`: its ``rate()`` after each ``add`` (NaN for None).

    ``times`` [s], ``speeds``: |speed| [rad/s]; ``run_id``: the trend is reset wherever it
    changes. The results are bit for bit those of adding the samples one by one.
    """
    rates = np.full(times.size, np.nan)
    if times.size == 0:
        return rates
    cuts = np.flatnonzero(np.diff(run_id)) + 1
    bounds = np.concatenate([[0], cuts, [times.size]])
    for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
        rates[a:b] = _run_rates(times[a:b], speeds[a:b], window)
    return rates
