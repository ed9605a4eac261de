"""
The revolution blocks of one vibration stream: where each starts, when it can be processed.

A block starts where the one before ended (or, after a discard, at the first moment the
speed reference allows), is planned from the speed reference once that covers it, and is
computed once the stream holds its samples with the filter's reach (docs/vibration.md
section 5). A stale or too slow speed reference discards the block and says so.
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

from hypoid_ros.common.levels import Level
from hypoid_ros.vibration.angle import FittedProfile, RevolutionProfile
from hypoid_ros.vibration.revolution_block import block_orders, BlockPlan, plan_block
from hypoid_ros.vibration.tracker_state import (GAP, NO_SPEED, OK, TOO_SLOW,
                                                UNOBSERVABLE)
import numpy as np

_WAIT, _PROGRESS, _SEGMENT_DONE = range(3)


class RevolutionScheduler:
    """
    Cuts a stream into revolution blocks against a SpeedReference; collects their orders.

    ``final_ns`` (set by the tracker): inputs at or before this stamp are decided.
    """

    def __init__(self, settings, speed, report):
        self.settings = settings
        self.orders = settings.orders
        self._speed = speed
        self._report = report
        self.final_ns = None
        self.start_s = None         # the next revolution block's start (segment seconds)
        self._plan = None           # the BlockPlan at start_s once the speed has defined it
        # A plan waiting for more speed: its start, the newest speed stamp before which it
        # cannot be complete yet, and the decided stamp at which its speed turns stale.
        self._waiting = None
        self._ready_ns = self._stale_at_ns = 0
        self._floor_ns = None       # no revolution block starts before this
        self._outbox = []

    def restart(self):
        """Forget the block in progress (a new stream begins)."""
        self.start_s = self._plan = None

    def process(self, segment):
        """Process what ``segment`` allows; return False once it can give no more blocks."""
        while True:
            if self.start_s is None:
                self.start_s = self._find_start(segment)
                if self.start_s is None:
                    return True
            outcome = self._try_block(segment, self.start_s)
            if outcome == _SEGMENT_DONE:
                return False
            if outcome == _WAIT:
                return True

    def _find_start(self, segment):
        """Return the earliest start the speed reference allows (None: not known yet)."""
        lo = (segment.lead_margin + 1) / segment.rate
        if self._floor_ns is not None:
            lo = max(lo, float(segment.seconds(self._floor_ns)))
        speed = self._speed
        t = segment.seconds(speed.t_ns)
        k = int(np.searchsorted(t, lo, side='right')) - 1
        if 0 <= k and k + 1 == len(speed):
            # The sample after the start has not come yet; past the longest interval it
            # never will in time: later starts are after everything decided.
            if self.final_ns - speed.t_ns[k] > self.settings.max_speed_interval_s * 1e9:
                self._floor_ns = self.final_ns
                self._report.set(Level.STALE, NO_SPEED, '{}: none since {:.6f} '
                                 's'.format(NO_SPEED, speed.t_ns[k] * 1e-9))
            return None
        if 0 <= k and self._trackable(k):
            return lo
        minimum = self.settings.min_speed_rpm
        for j in range(k + 1, len(speed)):
            if abs(speed.speed_rpm[j]) >= minimum:
                return float(t[j])
        if len(speed):
            # Everything held is too slow: later starts are after the newest sample.
            self._floor_ns = max(self._floor_ns or speed.last_ns, speed.last_ns)
            self._report.set(Level.OK, TOO_SLOW, '{} (|speed| < {:g} rpm)'.format(
                             TOO_SLOW, minimum))
        return None

    def _trackable(self, k):
        speed = self._speed
        a, b = speed.speed_rpm[k], speed.speed_rpm[k + 1]
        minimum = self.settings.min_speed_rpm
        return (speed.t_ns[k + 1] - speed.t_ns[k] <= self.settings.max_speed_interval_s * 1e9
                and abs(a) >= minimum and abs(b) >= minimum and (a > 0) == (b > 0))

    def _discard(self, segment, condition, level, message, resume_s):
        self._report.counters.discarded_revolution_blocks += 1
        self._report.set(level, condition, message)
        self.start_s = self._plan = None
        self._floor_ns = segment.epoch_ns + int(math.ceil(resume_s * 1e9))

    def _try_block(self, segment, start):
        plan = self._plan
        if plan is None or plan.start_s != start:
            if self._waiting == start and self._speed.last_ns < self._ready_ns and (
                    self.final_ns <= self._stale_at_ns):
                # Not worth planning again yet (what is planned depends on the data only,
                # this decides only how often it is tried).
                return _WAIT
            plan = self._plan_from_speed(segment, start)
            if not isinstance(plan, BlockPlan):
                return plan
            self._plan = plan
        first = int(math.floor(float(segment.index_at(plan.start_s)))) - plan.margin
        last = int(math.ceil(float(segment.index_at(plan.end_s)))) + plan.margin
        if first < segment.first_held:
            # Not reachable while lead_margin bounds every block's filter; kept so that a
            # block can never wait for samples already forgotten.
            self._discard(segment, GAP, Level.WARN, 'samples before the block forgotten',
                          (segment.first_held + segment.lead_margin + 1) / segment.rate)
            return _PROGRESS
        if not segment.holds(first, last):
            if segment.closed:
                self._report.counters.discarded_revolution_blocks += 1
                self.start_s = self._plan = None
                return _SEGMENT_DONE
            return _WAIT
        result = block_orders(plan, segment.window(first, last),
                              segment.index_at(plan.times_s) - first, segment.epoch_ns,
                              self.orders, self.settings)
        self._outbox.append(result)
        self._report.counters.revolution_blocks += 1
        self.start_s = plan.end_s
        if result.observable.all():
            self._report.set(Level.OK, OK, OK)
        else:
            self._report.counters.unobservable_blocks += 1
            self._report.set(Level.OK, UNOBSERVABLE, '{} above {:.0f} Hz'.format(
                             UNOBSERVABLE, plan.band.pass_hz))
        return _PROGRESS

    def _plan_from_speed(self, segment, start):
        """Return the BlockPlan at ``start``, or _WAIT / _PROGRESS (discarded)."""
        s = self.settings
        t_ns, speed, torque = self._speed.arrays(0)
        t = segment.seconds(t_ns)
        k0 = int(np.searchsorted(t, start, side='right')) - 1
        if k0 < 0 or len(t) - k0 < 2:
            return _WAIT
        t, speed, torque = t[k0:], speed[k0:], torque[k0:]
        profile = RevolutionProfile.build(start, t, speed)
        reach = int(np.searchsorted(profile.cumulative, s.revolutions_per_block))
        last = min(reach, len(t) - 1)
        stale = np.flatnonzero(np.diff(t[:last + 1]) > s.max_speed_interval_s)
        slow = np.flatnonzero((np.abs(speed[:last + 1]) < s.min_speed_rpm)
                              | ((speed[:last + 1] > 0) != (speed[0] > 0)))
        if len(slow) and (not len(stale) or slow[0] <= stale[0]):
            self._discard(segment, TOO_SLOW, Level.OK, '{} (|speed| < {:g} rpm)'.format(
                TOO_SLOW, s.min_speed_rpm), t[slow[0]])
            return _PROGRESS
        if len(stale):
            gap = t[stale[0] + 1] - t[stale[0]]
            self._discard(segment, NO_SPEED, Level.STALE, '{}: none for {:.3f} s'.format(
                NO_SPEED, gap), t[stale[0] + 1])
            return _PROGRESS
        if reach >= len(t):
            final = float(segment.seconds(self.final_ns))
            if final - t[-1] > s.max_speed_interval_s:
                self._discard(segment, NO_SPEED, Level.STALE, '{}: none since {:.6f} s'.format(
                    NO_SPEED, t_ns[-1] * 1e-9), final)
                return _PROGRESS
            # Try again once the speed has come half the way the last speed needs.
            remaining = s.revolutions_per_block - profile.cumulative[-1]
            self._waiting = start
            self._ready_ns = int(t_ns[-1]) + int(0.5e9 * remaining / profile.rev_per_s[-1])
            self._stale_at_ns = int(t_ns[-1]) + int(s.max_speed_interval_s * 1e9)
            return _WAIT
        if s.speed_fit_degree and reach + 1 > s.speed_fit_degree + 2:
            # The fit spans the samples from the one at or before the start to the one at
            # or after the end the samples themselves give.
            profile = FittedProfile.fit(profile, t[:reach + 1], speed[:reach + 1],
                                        s.speed_fit_degree)
        return plan_block(profile, t, torque, 1.0 if speed[0] > 0 else -1.0, segment.rate, s)

    def trim(self, segment, first_pending_ns=None):
        """Forget the speed and vibration no revolution block can need any more."""
        if segment is None:
            if self.final_ns is not None:
                # A new segment starts at a pending block or, later than it, after the
                # decided stretch.
                self._speed.trim_before(min(self.final_ns, first_pending_ns or self.final_ns))
            return
        if self.start_s is not None:
            # A microsecond early: the start in float seconds and a speed stamp on it in ns
            # (1000 Hz samples, speed every 2 ms) may round to either side of each other,
            # and the plan needs the speed sample at or before the start.
            start_ns = segment.epoch_ns + int(math.floor(self.start_s * 1e9)) - 1000
        else:
            # Nothing starts before the speed reference held or the floor allows.
            start_ns = max(self._floor_ns or segment.epoch_ns,
                           min(self.final_ns, self._speed.last_ns or self.final_ns))
        self._speed.trim_before(start_ns)
        index = int(math.floor(float(segment.index_at(segment.seconds(start_ns)))))
        segment.trim_before(index - segment.lead_margin - 1)

    def take(self):
        """Return the revolution blocks completed since the last call."""
        out, self._outbox = self._outbox, []
        return out
