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
Resonance alert logic: hysteresis latches with dwell, speed trend and time to a critical band.

A critical speed omega_c is *dangerous* when the surface predicts a K_v peak in its band of at
least ``kv_warn``. Its band is omega_c +/- m * zeta_c * omega_c: m = 1 is the half-power band
of its mode, whose own damping ratio is zeta_c (docs/theory.md section 5.4), where the
response is within 1/sqrt(2) of its peak. Only the critical speeds of the loaded flank's
modes count. Raising uses ``band_set_zeta_multiple``, clearing the wider
``band_clear_zeta_multiple``, so a speed hovering at the band edge does not chatter.
"""

from bisect import bisect_left
from collections import deque
import itertools
import math
from typing import Callable, Iterable, NamedTuple, Optional, Sequence, Tuple

from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.surface.sample import CriticalSpeed, FLANK_DRIVE, FLANK_NONE


class Latch:
    """
    A boolean alert with separate set/clear conditions and a dwell before each change.

    Between the two conditions (inside the hysteresis) the latch keeps its state; a pending
    change is abandoned as soon as its condition stops holding, so the dwell has to be met
    without interruption.
    """

    __slots__ = ('active', '_pending_since')

    def __init__(self):
        self.active = False
        self._pending_since: Optional[float] = None

    def update(self, t_s: float, set_cond: bool, clear_cond: bool,
               raise_dwell_s: float, clear_dwell_s: float) -> bool:
        """Advance to time ``t_s``; return True when the state changed."""
        want = set_cond if not self.active else clear_cond
        if not want:
            self._pending_since = None
            return False
        if self._pending_since is None:
            self._pending_since = t_s
        dwell = clear_dwell_s if self.active else raise_dwell_s
        if t_s - self._pending_since >= dwell:
            self.active = not self.active
            self._pending_since = None
            return True
        return False

    @property
    def pending_since(self) -> Optional[float]:
        """Start of the pending change, None when none is pending."""
        return self._pending_since

    def reset(self) -> None:
        """Back to inactive with nothing pending."""
        self.active = False
        self._pending_since = None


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
        self._t0 = t0
        self._clear_sums()
        for t, y in self._samples:
            self._add_sums(t - t0, y, 1.0)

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


def band_half_width(critical: CriticalSpeed, zeta: float, multiple: float) -> float:
    """
    Half-width [rad/s] of the band of ``critical``: multiple * zeta_c * omega_c.

    zeta_c is the critical's own modal damping ratio; ``zeta`` stands in when it has none.
    """
    own = critical.damping_ratio
    return multiple * (zeta if own is None else own) * critical.speed_rad_s


class Approach(NamedTuple):
    """A dangerous critical band the speed trend reaches, and when."""

    critical: CriticalSpeed
    time_s: float


class CriticalIndex:
    """The critical speeds of a surface, sorted, with their bands; lookups by |speed|."""

    def __init__(self, criticals: Iterable[CriticalSpeed], zeta: float):
        self.criticals: Tuple[CriticalSpeed, ...] = tuple(
            sorted(criticals, key=lambda c: c.speed_rad_s))
        self.speeds = [c.speed_rad_s for c in self.criticals]
        self.zeta = zeta
        self._band_cache = {}
        self._flank_cache = {}

    def for_flank(self, flank: Optional[str]) -> 'CriticalIndex':
        """
        Return the index of the critical speeds of ``flank``'s modes (or of either flank).

        'none' (zero torque) is evaluated on the drive flank, as the surface does; None
        keeps every critical speed.
        """
        if flank is None:
            return self
        sub = self._flank_cache.get(flank)
        if sub is None:
            loaded = FLANK_DRIVE if flank == FLANK_NONE else flank
            sub = CriticalIndex([c for c in self.criticals if c.flank in (None, loaded)],
                                self.zeta)
            self._flank_cache[flank] = sub
        return sub

    def nearest(self, speed_abs: float) -> Optional[CriticalSpeed]:
        """Critical speed nearest to ``speed_abs`` [rad/s], None when there are none."""
        if not self.criticals:
            return None
        i = bisect_left(self.speeds, speed_abs)
        best = None
        for j in (i - 1, i):
            if 0 <= j < len(self.criticals):
                c = self.criticals[j]
                if best is None or abs(c.speed_rad_s - speed_abs) < abs(
                        best.speed_rad_s - speed_abs):
                    best = c
        return best

    def dangerous(self, kv_warn: float) -> Sequence[CriticalSpeed]:
        """Critical speeds whose predicted K_v peak reaches ``kv_warn``."""
        return [c for c in self.criticals if c.kv_peak >= kv_warn]

    def _bands(self, kv_warn: float, multiple: float):
        key = (kv_warn, multiple)
        bands = self._band_cache.get(key)
        if bands is None:
            dangerous = self.dangerous(kv_warn)
            highs = [c.speed_rad_s + band_half_width(c, self.zeta, multiple) for c in dangerous]
            lows = [c.speed_rad_s - band_half_width(c, self.zeta, multiple) for c in dangerous]
            # Each band has its own zeta, so the edges need not ascend with omega_c. The
            # running maximum of the upper edges does: bands before the first one reaching
            # the speed cannot hold it. omega_c (1 - widest relative half-width) ascends
            # too: once it passes the speed, no later band can hold it.
            reach = list(itertools.accumulate(highs, max))
            widest = max([(c.speed_rad_s - lo) / c.speed_rad_s
                          for c, lo in zip(dangerous, lows) if c.speed_rad_s > 0.0] + [0.0])
            floor = [c.speed_rad_s * (1.0 - widest) for c in dangerous]
            bands = (dangerous, lows, highs, reach, floor)
            if len(self._band_cache) > 16:
                self._band_cache.clear()
            self._band_cache[key] = bands
        return bands

    def in_band(self, speed_abs: float, kv_warn: float, multiple: float,
                predicted: Optional[Callable[[CriticalSpeed], float]] = None,
                ) -> Optional[CriticalSpeed]:
        """
        Return the dangerous critical whose band holds ``speed_abs`` (closest of several).

        A band is dangerous when its K_v peak over all torques reaches ``kv_warn`` and, when
        ``predicted`` is given (K_v the surface predicts at the critical speed for the
        current torque), that prediction reaches it too.
        """
        dangerous, lows, highs, reach, floor = self._bands(kv_warn, multiple)
        hit = None
        # Bands at and after the first one whose upper edge reaches the speed.
        for i in range(bisect_left(reach, speed_abs), len(dangerous)):
            if floor[i] > speed_abs:
                break
            if lows[i] > speed_abs or highs[i] < speed_abs:
                continue
            c = dangerous[i]
            if predicted is not None and predicted(c) < kv_warn:
                continue
            if hit is None or abs(speed_abs - c.speed_rad_s) < abs(speed_abs - hit.speed_rad_s):
                hit = c
        return hit

    def approach(self, speed_abs: float, rate: Optional[float], kv_warn: float,
                 multiple: float,
                 predicted: Optional[Callable[[CriticalSpeed], float]] = None,
                 horizon_s: float = math.inf) -> Optional[Approach]:
        """
        First dangerous band the speed reaches at constant ``rate`` [rad/s^2], or None.

        Dangerous as in :meth:`in_band`; bands reached later than ``horizon_s`` are ignored.
        """
        if rate is None or rate == 0.0:
            return None
        ahead = []
        for c in self.criticals:
            if c.kv_peak < kv_warn:
                continue
            hw = band_half_width(c, self.zeta, multiple)
            edge = c.speed_rad_s - hw if rate > 0.0 else c.speed_rad_s + hw
            distance = edge - speed_abs
            # Only bands ahead in the direction of travel (already inside is "in band").
            if distance * rate <= 0.0:
                continue
            t = distance / rate
            if t <= horizon_s:
                ahead.append((t, c.speed_rad_s, c))
        # The prediction costs a surface query: ask in order of arrival, stop at the first.
        for t, _, c in sorted(ahead, key=lambda item: item[:2]):
            if predicted is None or predicted(c) >= kv_warn:
                return Approach(c, t)
        return None


def time_to_reach(speed_abs: float, rate: Optional[float], target_rad_s: float) -> float:
    """Time [s] to reach ``target_rad_s`` at constant ``rate``; inf when moving away or still."""
    if rate is None or rate == 0.0:
        return math.inf
    t = (target_rad_s - speed_abs) / rate
    return t if t >= 0.0 else math.inf


class AlertInputs(NamedTuple):
    """What one evaluation of the alert logic looks at (all SI)."""

    speed_abs: float
    kv: Optional[float]
    contact_loss: bool
    rate: Optional[float]
    # K_v predicted at a critical speed for the current torque (None: judge bands by their
    # peak over all torques).
    predicted: Optional[Callable[[CriticalSpeed], float]] = None
    # Lightly loaded while turning: the teeth may rattle.
    light_load: bool = False
    # Loaded flank ('drive', 'coast', 'none'): only its modes' critical speeds count
    # (None: all of them).
    flank: Optional[str] = None


class AlertStateMachine:
    """
    The four resonance alerts, each a latch with hysteresis and dwell.

    - ``band``: speed inside the band of a dangerous critical speed (WARN),
    - ``kv_warn``: K_v reaches kv_warn (WARN),
    - ``approach``: the speed trend reaches a dangerous band within the horizon (WARN),
    - ``kv_error``: K_v reaches kv_error (ERROR),
    - ``contact_loss``: the surface predicts loss of contact over the mesh cycle (ERROR),
    - ``light_load``: lightly loaded while turning, for ``light_load_dwell_s`` (WARN, rattle).
    """

    NAMES = ('band', 'kv_warn', 'approach', 'kv_error', 'contact_loss', 'light_load')

    def __init__(self, config: MonitorConfig, index: CriticalIndex):
        self.config = config
        self.index = index
        self.latches = {name: Latch() for name in self.NAMES}
        self.band_critical: Optional[CriticalSpeed] = None
        self.approach: Optional[Approach] = None

    def configure(self, config: MonitorConfig) -> None:
        """Apply new thresholds; latched states carry over and re-evaluate next update."""
        self.config = config

    def reset(self) -> None:
        """Clear all latches."""
        for latch in self.latches.values():
            latch.reset()
        self.band_critical = None
        self.approach = None

    def update(self, t_s: float, x: AlertInputs) -> bool:
        """Evaluate at time ``t_s``; return True when any latch changed."""
        cfg = self.config
        idx = self.index.for_flank(x.flank)
        in_set = idx.in_band(x.speed_abs, cfg.kv_warn, cfg.band_set_zeta_multiple,
                             x.predicted)
        in_clear = in_set or idx.in_band(x.speed_abs, cfg.kv_warn, cfg.band_clear_zeta_multiple,
                                         x.predicted)
        self.band_critical = in_clear
        if cfg.trend_horizon_s > 0.0 and x.rate is not None and \
                abs(x.rate) >= cfg.trend_min_rate_rad_s2:
            approach = idx.approach(x.speed_abs, x.rate, cfg.kv_warn,
                                    cfg.band_set_zeta_multiple, x.predicted,
                                    cfg.trend_horizon_s)
        else:
            approach = None
        self.approach = approach

        kv = x.kv
        kv_known = kv is not None
        rd, cd = cfg.raise_dwell_s, cfg.clear_dwell_s
        changed = False
        changed |= self.latches['band'].update(
            t_s, in_set is not None, in_clear is None, rd, cd)
        changed |= self.latches['kv_warn'].update(
            t_s, kv_known and kv >= cfg.kv_warn, not kv_known or kv < cfg.kv_warn_clear, rd, cd)
        # Once inside a band the band alert takes over; the early warning has done its job.
        changed |= self.latches['approach'].update(
            t_s, approach is not None, approach is None, rd, cd)
        changed |= self.latches['kv_error'].update(
            t_s, kv_known and kv >= cfg.kv_error, not kv_known or kv < cfg.kv_error_clear,
            rd, cd)
        changed |= self.latches['contact_loss'].update(
            t_s, x.contact_loss, not x.contact_loss, rd, cd)
        changed |= self.latches['light_load'].update(
            t_s, x.light_load, not x.light_load, self._raise_dwell('light_load'), cd)
        return changed

    def _raise_dwell(self, name: str) -> float:
        # Torque passes through zero at every change between drive and overrun: only a light
        # load that lasts is a rattle risk.
        cfg = self.config
        return cfg.light_load_dwell_s if name == 'light_load' else cfg.raise_dwell_s

    def active(self, name: str) -> bool:
        """Whether latch ``name`` is raised."""
        return self.latches[name].active

    def pending(self) -> Tuple[Tuple[float, float], ...]:
        """
        (since, dwell) of each latch with a change pending.

        While the conditions stay as they are, nothing changes until ``t - since >= dwell``
        holds for one of these (the test ``Latch.update`` applies).
        """
        cfg = self.config
        out = []
        for name, latch in self.latches.items():
            since = latch.pending_since
            if since is not None:
                out.append((since, cfg.clear_dwell_s if latch.active else
                            self._raise_dwell(name)))
        return tuple(out)
