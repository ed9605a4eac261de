"""
Computed order tracking of housing vibration against the pinion speed, streaming.

:class:`OrderTracker` is the one implementation: the node feeds it as messages arrive,
:func:`track_orders` feeds it a whole recording. Vibration blocks and speed samples may
arrive in any order within ``reorder_window_s``: both are held in stamp order and taken
into the stream only once the newest stamp of either input is that far ahead, so what is
computed depends on the stamps alone. A revolution block (``revolutions_per_block``
revolutions from the end of the one before) is processed once the speed reference and the
vibration, with the anti-alias filter's reach, cover it (docs/vibration.md section 5).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import bisect
from dataclasses import dataclass
import math
from typing import List

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.common.levels import Level
from hypoid_ros.vibration import order_spectrum as osp
from hypoid_ros.vibration.angle import RevolutionProfile
from hypoid_ros.vibration.records import OrderAmplitudes, VibrationBlock
from hypoid_ros.vibration.revolution_block import block_orders, BlockPlan, plan_block
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.stream import Segment, SpeedReference
import numpy as np

# Conditions of the tracker (TrackerState.condition).
OK = 'ok'
NO_INPUT = 'no vibration input'
GAP = 'gap'
LATE = 'late block dropped'
NO_SPEED = 'no speed reference'
TOO_SLOW = 'speed too low for tracking'
UNOBSERVABLE = 'orders unobservable'

_WAIT, _PROGRESS, _SEGMENT_DONE = range(3)


@dataclass(frozen=True)
class TrackerState:
    """The tracker's diagnostic level, its condition (one of the constants) and one line."""

    level: Level
    condition: str
    message: str


@dataclass
class TrackerCounters:
    """What the tracker took, dropped and produced since it started."""

    blocks: int = 0
    late_blocks: int = 0
    gaps: int = 0
    speed_samples: int = 0
    late_speed_samples: int = 0
    revolution_blocks: int = 0
    discarded_revolution_blocks: int = 0
    unobservable_blocks: int = 0


class OrderTracker:
    """
    Streaming computed order tracking (docs/vibration.md).

    ``add_speed`` and ``add_block`` take the inputs; ``add_block`` and ``flush`` return the
    revolution blocks completed since the last call (``add_speed`` may complete some too:
    they come with the next ``add_block`` or ``flush``). ``state`` and ``counters`` say
    what happened.
    """

    def __init__(self, settings: TrackingSettings = None):
        self.settings = settings if settings is not None else TrackingSettings()
        self.orders = self.settings.orders
        self._bins = osp.order_bins(self.orders, self.settings)
        self.counters = TrackerCounters()
        self._pending_blocks = []
        self._pending_speed = []
        self._speed = SpeedReference()
        self._segment = None
        self._start_s = None        # the next revolution block's start (segment seconds)
        self._plan = None           # the BlockPlan at _start_s once the speed has defined it
        # A plan waiting for more speed: its start, the newest speed stamp before which it
        # cannot be complete yet, and the decided stamp at which its speed turns stale.
        self._waiting = None
        self._ready_ns = self._stale_at_ns = 0
        self._floor_ns = None       # no revolution block starts before this
        self._final_ns = None       # inputs at or before this stamp are decided
        self._vibration_high_ns = None
        self._speed_high_ns = None
        self._accepted_end_ns = None
        self._outbox = []
        self._event = TrackerState(Level.STALE, NO_INPUT, NO_INPUT)
        self._window_ns = int(round(self.settings.reorder_window_s * 1e9))
        self._timeout_ns = int(round(self.settings.speed_timeout_s * 1e9))
        self._jitter_ns = self.settings.max_gap_s * 1e9

    # -- inputs -------------------------------------------------------------------------

    def add_speed(self, t_ns: int, speed_rpm: float, torque_n_m: float = 0.0) -> None:
        """Take one pinion speed [rpm] and torque [N*m] sample stamped ``t_ns``."""
        t_ns = int(t_ns)
        self.counters.speed_samples += 1
        if self._final_ns is not None and t_ns <= self._final_ns:
            self.counters.late_speed_samples += 1
            return
        bisect.insort(self._pending_speed, (t_ns, float(speed_rpm), float(torque_n_m)))
        if self._speed_high_ns is None or t_ns > self._speed_high_ns:
            self._speed_high_ns = t_ns
        self._advance(self._watermark())

    def add_block(self, block: VibrationBlock) -> List[OrderAmplitudes]:
        """Take one vibration block; return the revolution blocks completed since last."""
        rate = float(block.sample_rate_hz)
        if not (math.isfinite(rate) and rate > 0.0):
            raise ConfigError('sample_rate_hz', block.sample_rate_hz, 'a positive number')
        if np.ndim(block.samples) != 1:
            raise ConfigError('samples', np.shape(block.samples), 'a 1-D array')
        if len(block.samples) and not self._is_late(block):
            bisect.insort(self._pending_blocks, block, key=_stamp)
            end = block.end_ns
            if self._vibration_high_ns is None or end > self._vibration_high_ns:
                self._vibration_high_ns = end
            self._advance(self._watermark())
        return self._take()

    def flush(self) -> List[OrderAmplitudes]:
        """Take every input held back for reordering; return the blocks completed."""
        highs = [h for h in (self._vibration_high_ns, self._speed_high_ns) if h is not None]
        if highs:
            self._advance(max(highs))
        return self._take()

    @property
    def state(self) -> TrackerState:
        """Return the current condition (a level of hypoid_ros.common.levels)."""
        vib, speed = self._vibration_high_ns, self._speed_high_ns
        if vib is None:
            return TrackerState(Level.STALE, NO_INPUT, NO_INPUT)
        if speed is None or vib - speed > self._timeout_ns:
            return TrackerState(Level.STALE, NO_SPEED, NO_SPEED + ' for the latest vibration')
        if speed - vib > self._timeout_ns:
            return TrackerState(Level.STALE, NO_INPUT, '{} for {:.2f} s of speed'.format(
                NO_INPUT, (speed - vib) * 1e-9))
        return self._event

    @property
    def held_samples(self) -> int:
        """Return the vibration samples held (pending and in the stream): bounded."""
        pending = sum(len(block.samples) for block in self._pending_blocks)
        return pending + (self._segment.held if self._segment is not None else 0)

    # -- ordering -----------------------------------------------------------------------

    def _is_late(self, block):
        stamp = block.stamp_ns
        late = (self._final_ns is not None and stamp < self._final_ns) or (
            self._accepted_end_ns is not None and stamp < self._accepted_end_ns - self._jitter_ns)
        if late:
            self.counters.late_blocks += 1
            self._event = TrackerState(Level.WARN, LATE, '{}: stamp {:.6f} s is before the '
                                       'processed stream'.format(LATE, stamp * 1e-9))
        return late

    def _watermark(self):
        vib, speed = self._vibration_high_ns, self._speed_high_ns
        if vib is None and speed is None:
            return None
        if vib is None or speed is None:
            return (speed if vib is None else vib) - self._timeout_ns
        return max(min(vib, speed) - self._window_ns, max(vib, speed) - self._timeout_ns)

    def _advance(self, watermark):
        if watermark is None or (self._final_ns is not None and watermark <= self._final_ns):
            return
        self._final_ns = watermark
        count = bisect.bisect_right(self._pending_speed, (watermark, math.inf, math.inf))
        for sample in self._pending_speed[:count]:
            last = self._speed.last_ns
            if last is not None and sample[0] <= last:
                self.counters.late_speed_samples += 1  # a second sample at one stamp
            else:
                self._speed.append(*sample)
        del self._pending_speed[:count]
        while self._pending_blocks and self._pending_blocks[0].end_ns <= watermark:
            self._accept(self._pending_blocks.pop(0))
            self._process()
        self._process()
        self._trim()

    def _accept(self, block):
        segment = self._segment
        rate = float(block.sample_rate_hz)
        if segment is not None:
            step = block.stamp_ns - segment.stamp_of(segment.end_index)
            if step < -self._jitter_ns:
                self.counters.late_blocks += 1
                self._event = TrackerState(Level.WARN, LATE, '{}: overlaps the stream at '
                                           '{:.6f} s'.format(LATE, block.stamp_ns * 1e-9))
                return
            if step <= self._jitter_ns and rate == segment.rate:
                segment.append(block.samples)
                self._taken(block)
                return
            self.counters.gaps += 1
            self._event = TrackerState(Level.WARN, GAP, '{} of {:.3f} ms before {:.6f} s: '
                                       'revolution block discarded'.format(
                                           GAP, step * 1e-6, block.stamp_ns * 1e-9))
            segment.closed = True
            self._process()
            if self._start_s is not None:
                self.counters.discarded_revolution_blocks += 1
        self._segment = Segment(block.stamp_ns, rate, self._lead_margin(rate))
        self._start_s = self._plan = None
        self._segment.append(block.samples)
        self._taken(block)

    def _taken(self, block):
        self.counters.blocks += 1
        self._accepted_end_ns = block.end_ns

    def _lead_margin(self, rate):
        band = osp.antialias_band(rate, self.settings.min_speed_rpm, self.settings)
        return osp.margin_samples(osp.antialias_filter(rate, band, self.settings),
                                  self.settings)

    def _take(self):
        out, self._outbox = self._outbox, []
        return out

    # -- revolution blocks --------------------------------------------------------------

    def _process(self):
        segment = self._segment
        while segment is not None:
            if self._start_s is None:
                self._start_s = self._find_start(segment)
                if self._start_s is None:
                    return
            outcome = self._try_block(segment, self._start_s)
            if outcome == _SEGMENT_DONE:
                self._segment = None
                return
            if outcome == _WAIT:
                return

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
            if self._final_ns - speed.t_ns[k] > self.settings.max_speed_interval_s * 1e9:
                self._floor_ns = self._final_ns
                self._event = TrackerState(Level.STALE, NO_SPEED, '{}: none since {:.6f} '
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
            self._event = TrackerState(Level.OK, TOO_SLOW, '{} (|speed| < {:g} rpm)'.format(
                TOO_SLOW, minimum))
        return None

    def _trackable(self, k):
        speed = self._speed
        a, b = speed.speed_rpm[k], speed.speed_rpm[k + 1]
        minimum = self.settings.min_speed_rpm
        return (speed.t_ns[k + 1] - speed.t_ns[k] <= self.settings.max_speed_interval_s * 1e9
                and abs(a) >= minimum and abs(b) >= minimum and (a > 0) == (b > 0))

    def _discard(self, segment, condition, level, message, resume_s):
        self.counters.discarded_revolution_blocks += 1
        self._event = TrackerState(level, condition, message)
        self._start_s = self._plan = None
        self._floor_ns = segment.epoch_ns + int(math.ceil(resume_s * 1e9))

    def _try_block(self, segment, start):
        plan = self._plan
        if plan is None or plan.start_s != start:
            if self._waiting == start and self._speed.last_ns < self._ready_ns and (
                    self._final_ns <= self._stale_at_ns):
                # Not worth planning again yet (what is planned depends on the data only,
                # this decides only how often it is tried).
                return _WAIT
            plan = self._plan_from_speed(segment, start)
            if not isinstance(plan, BlockPlan):
                return plan
            self._plan = plan
        if plan.first < segment.first_held:
            # Not reachable while lead_margin bounds every block's filter; kept so that a
            # block can never wait for samples already forgotten.
            self._discard(segment, GAP, Level.WARN, 'samples before the block forgotten',
                          (segment.first_held + segment.lead_margin + 1) / segment.rate)
            return _PROGRESS
        if not segment.holds(plan.first, plan.last):
            if segment.closed:
                self.counters.discarded_revolution_blocks += 1
                self._start_s = self._plan = None
                return _SEGMENT_DONE
            return _WAIT
        result = block_orders(plan, segment.window(plan.first, plan.last), segment.rate,
                              segment.epoch_ns, self.orders, self.settings)
        self._outbox.append(result)
        self.counters.revolution_blocks += 1
        self._start_s = plan.end_s
        if result.observable.all():
            self._event = TrackerState(Level.OK, OK, OK)
        else:
            self.counters.unobservable_blocks += 1
            self._event = TrackerState(Level.OK, UNOBSERVABLE, '{} above {:.0f} Hz'.format(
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
            final = float(segment.seconds(self._final_ns))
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
        return plan_block(profile, torque, 1.0 if speed[0] > 0 else -1.0, segment.rate, s)

    def _trim(self):
        segment = self._segment
        if segment is None:
            if self._final_ns is not None:
                # A new segment starts at a pending block or, later than it, after the
                # decided stretch.
                first = self._pending_blocks[0].stamp_ns if self._pending_blocks else None
                self._speed.trim_before(min(self._final_ns, first or self._final_ns))
            return
        if self._start_s is not None:
            start_ns = segment.epoch_ns + int(math.floor(self._start_s * 1e9))
        else:
            # Nothing starts before the speed reference held or the floor allows.
            start_ns = max(self._floor_ns or segment.epoch_ns,
                           min(self._final_ns, self._speed.last_ns or self._final_ns))
        self._speed.trim_before(start_ns)
        index = int(math.floor(float(segment.seconds(start_ns)) * segment.rate))
        segment.trim_before(index - segment.lead_margin - 1)


def _stamp(block):
    return block.stamp_ns


def track_orders(blocks, speed_t_ns, speed_rpm, torque_n_m,
                 settings: TrackingSettings = None) -> List[OrderAmplitudes]:
    """
    Track a whole recording with :class:`OrderTracker`; return its revolution blocks.

    The two inputs are handed over merged in stamp order, as they arrive live.
    """
    tracker = OrderTracker(settings)
    t_ns = np.asarray(speed_t_ns, dtype=np.int64)
    order = np.argsort(t_ns, kind='stable')
    speed = zip(t_ns[order].tolist(), np.asarray(speed_rpm, dtype=float)[order].tolist(),
                np.asarray(torque_n_m, dtype=float)[order].tolist())
    pending = next(speed, None)
    out = []
    for block in sorted(blocks, key=_stamp):
        while pending is not None and pending[0] <= block.end_ns:
            tracker.add_speed(*pending)
            pending = next(speed, None)
        out.extend(tracker.add_block(block))
    while pending is not None:
        tracker.add_speed(*pending)
        pending = next(speed, None)
    out.extend(tracker.flush())
    return out
