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
import math
from typing import List

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.common.levels import Level
from hypoid_ros.vibration import order_spectrum as osp
from hypoid_ros.vibration.records import OrderAmplitudes, VibrationBlock
from hypoid_ros.vibration.scheduler import RevolutionScheduler
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.stream import Segment, SpeedReference
from hypoid_ros.vibration.tracker_state import (GAP, LATE, NO_INPUT, NO_SPEED, OK, Report,
                                                TOO_SLOW, TrackerCounters, TrackerState,
                                                UNOBSERVABLE)
import numpy as np

# The conditions a tracker reports, and its records, as the node and analysis use them.
__all__ = ['GAP', 'LATE', 'NO_INPUT', 'NO_SPEED', 'OK', 'OrderTracker', 'TOO_SLOW',
           'TrackerCounters', 'TrackerState', 'UNOBSERVABLE', 'track_orders']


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
        self._report = Report()
        self._pending_blocks = []
        self._pending_speed = []
        self._speed = SpeedReference()
        self._blocks = RevolutionScheduler(self.settings, self._speed, self._report)
        self._segment = None
        self._final_ns = None       # inputs at or before this stamp are decided
        self._vibration_high_ns = None
        self._speed_high_ns = None
        self._accepted_end_ns = None
        self._window_ns = int(round(self.settings.reorder_window_s * 1e9))
        self._timeout_ns = int(round(self.settings.speed_timeout_s * 1e9))

    # -- inputs -------------------------------------------------------------------------

    def add_speed(self, t_ns: int, speed_rpm: float, torque_n_m: float = 0.0) -> None:
        """Take one pinion speed [rpm] and torque [N*m] sample stamped ``t_ns``."""
        t_ns = int(t_ns)
        self._report.counters.speed_samples += 1
        if self._final_ns is not None and t_ns <= self._final_ns:
            self._report.counters.late_speed_samples += 1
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
        return self._report.event

    @property
    def counters(self) -> TrackerCounters:
        """Return what the tracker took, dropped and produced."""
        return self._report.counters

    @property
    def held_samples(self) -> int:
        """Return the vibration samples held (pending and in the stream): bounded."""
        pending = sum(len(block.samples) for block in self._pending_blocks)
        return pending + (self._segment.held if self._segment is not None else 0)

    # -- ordering -----------------------------------------------------------------------

    def _is_late(self, block):
        stamp = block.stamp_ns
        late = (self._final_ns is not None and stamp < self._final_ns) or (
            self._accepted_end_ns is not None
            and stamp < self._accepted_end_ns - self._tolerance_ns(block.sample_rate_hz))
        if late:
            self._report.counters.late_blocks += 1
            self._report.set(Level.WARN, LATE, '{}: stamp {:.6f} s is before the '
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
        self._final_ns = self._blocks.final_ns = watermark
        count = bisect.bisect_right(self._pending_speed, (watermark, math.inf, math.inf))
        for sample in self._pending_speed[:count]:
            last = self._speed.last_ns
            if last is not None and sample[0] <= last:
                self._report.counters.late_speed_samples += 1  # a second sample at one stamp
            else:
                self._speed.append(*sample)
        del self._pending_speed[:count]
        while self._pending_blocks and self._pending_blocks[0].end_ns <= watermark:
            self._accept(self._pending_blocks.pop(0))
            self._process()
        self._process()
        first = self._pending_blocks[0].stamp_ns if self._pending_blocks else None
        self._blocks.trim(self._segment, first)

    def _accept(self, block):
        segment = self._segment
        rate = float(block.sample_rate_hz)
        if segment is not None:
            step = block.stamp_ns - segment.expected_ns
            tolerance = self._tolerance_ns(rate)
            if step < -tolerance:
                self._report.counters.late_blocks += 1
                self._report.set(Level.WARN, LATE, '{}: overlaps the stream at '
                                 '{:.6f} s'.format(LATE, block.stamp_ns * 1e-9))
                return
            if step <= tolerance and rate == segment.rate:
                segment.append(block.samples, block.stamp_ns, block.end_ns)
                self._taken(block)
                return
            self._report.counters.gaps += 1
            self._report.set(Level.WARN, GAP, '{} of {:.3f} ms before {:.6f} s: revolution '
                             'block discarded'.format(GAP, step * 1e-6, block.stamp_ns * 1e-9))
            segment.closed = True
            self._process()
            if self._blocks.start_s is not None:
                self._report.counters.discarded_revolution_blocks += 1
        self._segment = Segment(block.stamp_ns, rate, self._lead_margin(rate))
        self._blocks.restart()
        self._segment.append(block.samples, block.stamp_ns, block.end_ns)
        self._taken(block)

    def _tolerance_ns(self, rate):
        """Return the stamp deviation [ns] taken as clock jitter at sample ``rate``."""
        return self.settings.max_gap_s * 1e9 or 0.5e9 / float(rate)

    def _taken(self, block):
        self._report.counters.blocks += 1
        self._accepted_end_ns = block.end_ns

    def _lead_margin(self, rate):
        band = osp.antialias_band(rate, self.settings.min_speed_rpm, self.settings)
        return osp.margin_samples(osp.antialias_filter(rate, band, self.settings),
                                  self.settings)

    def _take(self):
        return self._blocks.take()

    def _process(self):
        if self._segment is not None and not self._blocks.process(self._segment):
            self._segment = None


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
