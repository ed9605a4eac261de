"""
Alerts: hysteresis latches with dwell over the conditions of monitor.conditions.

The criteria are what harms the gear (docs/rating.md section 13): tooth stress (S_H, S_F
below their minima), separation of the teeth, the dynamic force amplitude, and, when turned
on, K_v. A critical speed omega_c is *dangerous* when the surface's figures over its band
breach a WARN criterion (conditions.is_dangerous). Its band is omega_c +/- m * zeta *
omega_c: m = 1 is the half-power band of a mode with damping ratio zeta (docs/theory.md,
steady-state response), where the response is within 1/sqrt(2) of its peak. Raising uses
``band_set_zeta_multiple``, clearing the wider ``band_clear_zeta_multiple``, so a speed
hovering at the band edge does not chatter.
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
from typing import NamedTuple, Optional, Tuple

from hypoid_ros.monitor.conditions import (
    Approach, CriticalIndex, Limits, Predicted, trend_usable)
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.criteria import BY_NAME, CRITERIA
from hypoid_ros.surface.sample import CriticalSpeed


class Latch:
    """
    A boolean alert with separate set/clear conditions and a dwell before each change.

    Between the two conditions (inside the hysteresis) the latch keeps its state; a pending
    change is abandoned as soon as its condition stops holding, so the dwell has to be met
    without interruption.

    ``raised_value``: the value (e.g. K_v) given to the update that raised the latch, kept
    while it stays raised so that a held alert can name what raised it.
    """

    __slots__ = ('active', '_pending_since', 'raised_value')

    def __init__(self):
        self.active = False
        self._pending_since: Optional[float] = None
        self.raised_value: Optional[float] = None

    def update(self, t_s: float, set_cond: bool, clear_cond: bool,
               raise_dwell_s: float, clear_dwell_s: float,
               value: Optional[float] = None) -> bool:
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
            self.raised_value = value if self.active else None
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
        self.raised_value = None


class RecurringLatch:
    """
    An alert on a condition that may come and go from one sample to the next.

    A run starts at the first sample with the condition and goes on while the condition
    recurs before samples without it have lasted the raise dwell. The latch is raised at a
    sample with the condition once its run has lasted ``raise_dwell_s``, and cleared at a
    sample without it once ``clear_dwell_s`` has passed since the last one with it: an
    input flapping between valid and invalid raises once and clears once, and a single
    invalid sample among valid ones raises nothing (with zero dwells every change counts).
    """

    __slots__ = ('active', '_run_since', '_last', '_last_without', '_raise_dwell_s')

    def __init__(self):
        self.reset()

    def update(self, t_s: float, occurs: bool, raise_dwell_s: float,
               clear_dwell_s: float) -> bool:
        """Advance to the sample at ``t_s``; return True when the state changed."""
        self._raise_dwell_s = raise_dwell_s
        if occurs:
            if self._run_since is None or self._run_broken():
                self._run_since = t_s
            self._last = t_s
            if not self.active and t_s - self._run_since >= raise_dwell_s:
                self.active = True
                return True
            return False
        self._last_without = t_s
        if self.active and t_s - self._last >= clear_dwell_s:
            self.active = False
            self._run_since = None
            return True
        return False

    def _run_broken(self) -> bool:
        # Samples without the condition lasted the raise dwell since the last one with it.
        last, without = self._last, self._last_without
        return without is not None and last is not None and (
            without - last >= self._raise_dwell_s)

    def carry(self, last_with_t_s: Optional[float], last_without_t_s: Optional[float]) -> None:
        """Take the newest times of samples with and without the condition not stepped."""
        if last_with_t_s is not None and (self._last is None or last_with_t_s > self._last):
            self._last = last_with_t_s
        if last_without_t_s is not None and (
                self._last_without is None or last_without_t_s > self._last_without):
            self._last_without = last_without_t_s

    @property
    def pending_since(self) -> Optional[float]:
        """Start of the pending change (raise: the run; clear: the last occurrence)."""
        if self.active:
            return self._last
        if self._run_since is None or self._run_broken():
            return None
        return self._run_since

    @property
    def raised_value(self) -> Optional[float]:
        """Return None: the latch is raised by no value."""
        return None

    def reset(self) -> None:
        """Back to inactive, no run."""
        self.active = False
        self._run_since: Optional[float] = None
        self._last: Optional[float] = None
        self._last_without: Optional[float] = None
        self._raise_dwell_s = 0.0


class BandJudgement(NamedTuple):
    """The band criteria of one sample: the band it is in, the band it approaches."""

    # The dangerous critical whose clear band holds the speed (None: none).
    critical: Optional[CriticalSpeed]
    # A dangerous critical's set band holds the speed.
    in_set: bool
    approach: Optional[Approach]

    def conditions(self):
        """Return {criterion: (raise, clear, value)} of the band criteria."""
        return {'band': (self.in_set, self.critical is None, None),
                # Once inside a band the band alert takes over; the early warning has
                # done its job.
                'approach': (self.approach is not None, self.approach is None, None)}


def judge_bands(index: CriticalIndex, config: MonitorConfig, limits: Limits, speed_abs: float,
                rate: Optional[float], flank: Optional[str],
                predicted: Optional[Predicted]) -> BandJudgement:
    """
    Judge one sample by the bands of the dangerous critical speeds of its loaded flank.

    ``predicted``: whether the surface predicts a breach at a critical speed for the
    current torque (None: bands judged by their figures over all torques); ``flank``: the
    loaded flank ('drive', 'coast', 'none'; None: every critical counts).
    """
    cfg = config
    idx = index.for_flank(flank)
    in_set = idx.in_band(speed_abs, limits, cfg.band_set_zeta_multiple, predicted)
    in_clear = in_set or idx.in_band(speed_abs, limits, cfg.band_clear_zeta_multiple,
                                     predicted)
    approach = None
    if trend_usable(rate, cfg.trend_horizon_s, cfg.trend_min_rate_rad_s2):
        approach = idx.approach(speed_abs, rate, limits, cfg.band_set_zeta_multiple,
                                predicted, cfg.trend_horizon_s)
    return BandJudgement(in_clear, in_set is not None, approach)


class AlertStateMachine:
    """
    The alerts, each a latch with hysteresis and dwell.

    One latch per criterion of monitor.criteria.CRITERIA, and ``invalid_input``.

    ``invalid_input``: the latest sample is invalid (ERROR; :meth:`update_input`), so an
    input flapping between valid and invalid raises and clears once, not at every sample.
    """

    NAMES = tuple(c.name for c in CRITERIA) + ('invalid_input',)

    def __init__(self, config: MonitorConfig):
        self.config = config
        self.latches = {c.name: Latch() for c in CRITERIA}
        self.latches['invalid_input'] = RecurringLatch()

    def configure(self, config: MonitorConfig) -> None:
        """Apply new thresholds; latched states carry over and re-evaluate next update."""
        self.config = config

    def reset(self) -> None:
        """Clear all latches."""
        for latch in self.latches.values():
            latch.reset()

    def update(self, t_s: float, conditions) -> bool:
        """
        Evaluate one sample at ``t_s``; return True when any latch changed.

        ``conditions``: {criterion name: (raise, clear, value)} of every criterion.
        """
        cfg = self.config
        latches, clear_dwell_s = self.latches, cfg.clear_dwell_s
        changed = False
        for c in CRITERIA:
            raise_cond, clear_cond, value = conditions[c.name]
            changed |= latches[c.name].update(
                t_s, raise_cond, clear_cond, getattr(cfg, c.raise_dwell), clear_dwell_s,
                None if value is None or math.isnan(value) else float(value))
        return changed

    def raised(self):
        """Return the criteria whose latches are raised, in the order of CRITERIA."""
        latches = self.latches
        return [c for c in CRITERIA if latches[c.name].active]

    def update_input(self, t_s: float, invalid: bool) -> bool:
        """Judge the pairing of a sample at ``t_s`` (invalid or not); True on a change."""
        cfg = self.config
        return self.latches['invalid_input'].update(
            t_s, invalid, cfg.raise_dwell_s, cfg.clear_dwell_s)

    def carry_input(self, last_invalid_t_s: Optional[float],
                    last_valid_t_s: Optional[float]) -> None:
        """Take the newest invalid and valid samples among those not stepped (offline)."""
        self.latches['invalid_input'].carry(last_invalid_t_s, last_valid_t_s)

    def clearing_since(self, name: str) -> Optional[float]:
        """Start [s] of the pending clear of raised latch ``name``, None when none is."""
        latch = self.latches[name]
        return latch.pending_since if latch.active else None

    def _raise_dwell(self, name: str) -> float:
        c = BY_NAME.get(name)
        return getattr(self.config, c.raise_dwell if c else 'raise_dwell_s')

    def active(self, name: str) -> bool:
        """Whether latch ``name`` is raised."""
        return self.latches[name].active

    def raised_value(self, name: str) -> Optional[float]:
        """Return the value that raised latch ``name`` (None when it is not raised)."""
        return self.latches[name].raised_value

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
