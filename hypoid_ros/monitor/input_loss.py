"""
Input rate and input loss of one topic, from what arrives (no ROS, no clock).

A sample is *lost* when its publisher sent it and the monitor never took it: dropped by the
transport, or overwritten in a best-effort queue that the node did not empty in time. Loss
is counted from the publisher's sequence numbers where the middleware gives them (DDS
``publication_sequence_number`` in the message info; Fast DDS does), else from gaps in the
sample timestamps against the measured sample period:

- sequence numbers: a number ``n`` after ``m`` of the same publisher means ``n - m - 1``
  samples lost. The message info carries no publisher id, so with several publishers on one
  topic each number is matched to the stream whose last number is the closest below it; a
  number at or below every stream's last starts a new stream (a new or restarted publisher).
  Exact for one publisher; for several, a loss can be booked to the wrong stream but is
  still counted.
- timestamps (header stamp, or the publisher's source timestamp): the sample period is the
  median of the recent periods; a gap of ``k`` periods (rounded) means ``k - 1`` samples
  lost. An estimate: it assumes a steady publisher rate.

Nothing is counted before the first sample of a stream (a subscriber that joins late has
lost nothing). Rate and loss are reported over the last complete window of ``window_s`` of
the caller's clock (the node clock), and as totals since the start.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from collections import deque
from typing import List, NamedTuple, Optional, Tuple

# The middleware's "no sequence number" values (rmw: 0 or UINT64_MAX; rclpy: None).
NO_SEQUENCE = (None, 0, 2 ** 64 - 1)
# Streams of sequence numbers kept per topic (publishers on one input topic).
MAX_STREAMS = 8
# Periods the timestamp estimate takes its median over, and the least it needs.
PERIOD_HISTORY = 32
MIN_PERIODS = 8


class SequenceGaps:
    """Samples lost between publication sequence numbers, per publisher stream."""

    __slots__ = ('_last', '_used')

    def __init__(self):
        # Last sequence number of each stream and when it was last advanced [ns].
        self._last: List[int] = []
        self._used: List[int] = []

    def add(self, t_ns: int, sequence: int) -> int:
        """Take sample ``sequence`` at time ``t_ns`` [ns]; return the samples lost before it."""
        last = self._last
        if len(last) == 1:
            # One publisher: the common case, without the search.
            previous = last[0]
            if sequence > previous:
                last[0] = sequence
                self._used[0] = t_ns
                return sequence - previous - 1
        best = -1
        for i, previous in enumerate(last):
            if previous < sequence and (best < 0 or previous > last[best]):
                best = i
        if best >= 0:
            lost = sequence - last[best] - 1
            last[best] = sequence
            self._used[best] = t_ns
            return lost
        if len(last) >= MAX_STREAMS:
            # The stream advanced longest ago belongs to a publisher that is gone.
            oldest = self._used.index(min(self._used))
            del last[oldest]
            del self._used[oldest]
        last.append(sequence)
        self._used.append(t_ns)
        return 0

    @property
    def streams(self) -> int:
        """Return the number of publisher streams seen (at most MAX_STREAMS)."""
        return len(self._last)


class StampGaps:
    """Samples lost in gaps of the sample timestamps, against the median sample period."""

    __slots__ = ('_last_ns', '_periods', '_period_ns', '_since_update')

    def __init__(self):
        self._last_ns: Optional[int] = None
        self._periods = deque(maxlen=PERIOD_HISTORY)
        self._period_ns: Optional[float] = None
        self._since_update = 0

    def add(self, stamp_ns: int) -> int:
        """Take a sample stamped ``stamp_ns`` [ns]; return the samples estimated lost before it."""
        last, self._last_ns = self._last_ns, stamp_ns
        if last is None:
            return 0
        dt = stamp_ns - last
        if dt <= 0:
            # Reordered or repeated stamp: no period, no gap.
            self._last_ns = max(last, stamp_ns)
            return 0
        period = self._period_ns
        if period is not None:
            periods = round(dt / period)
            if periods >= 2:
                # A gap is not a period: it stays out of the estimate.
                return periods - 1
        self._periods.append(dt)
        self._since_update += 1
        if len(self._periods) >= MIN_PERIODS and (
                period is None or self._since_update >= PERIOD_HISTORY):
            # The median, recomputed once per history length: cheap per sample, and robust
            # to the occasional late or early sample.
            ordered = sorted(self._periods)
            self._period_ns = float(ordered[len(ordered) // 2])
            self._since_update = 0
        return 0

    @property
    def period_s(self) -> Optional[float]:
        """Median sample period [s] the gaps are judged against (None until measured)."""
        return None if self._period_ns is None else self._period_ns * 1e-9


class LossReport(NamedTuple):
    """Rate and loss of one input topic."""

    received: int
    lost: int
    # Over the last complete window (None before the first one ended).
    window_s: Optional[float]
    rate_hz: Optional[float]
    window_received: int
    window_lost: int
    # 'sequence' (publication sequence numbers), 'stamp' (timestamp gaps) or 'none'.
    method: str

    @property
    def loss_percent(self) -> Optional[float]:
        """Lost share of the samples sent in the last window [%] (None without a window)."""
        sent = self.window_received + self.window_lost
        if self.window_s is None:
            return None
        return 100.0 * self.window_lost / sent if sent else 0.0

    @property
    def total_loss_percent(self) -> float:
        """Lost share of all samples sent since the start [%]."""
        sent = self.received + self.lost
        return 100.0 * self.lost / sent if sent else 0.0


class InputLoss:
    """Counts, rate and loss of one input topic; call :meth:`add` once per received sample."""

    __slots__ = ('_window_ns', 'received', 'lost', '_sequences', '_stamps', 'method',
                 '_start_ns', '_w_received', '_w_lost', '_last_window')

    def __init__(self, window_s: float):
        """:param window_s: length [s] of the window of the rate and the windowed loss."""
        self._window_ns = int(round(window_s * 1e9))
        self.received = 0
        self.lost = 0
        self._sequences = SequenceGaps()
        self._stamps = StampGaps()
        self.method = 'none'
        self._start_ns: Optional[int] = None
        self._w_received = 0
        self._w_lost = 0
        # (duration [ns], received, lost) of the last complete window.
        self._last_window = None

    def add(self, t_ns: int, sequence: Optional[int], stamp_ns: Optional[int]) -> int:
        """
        Take one sample received at ``t_ns`` [ns, caller's clock]; return the samples lost.

        :param sequence: the publisher's sequence number (None/0 when the middleware gives
            none); used when present.
        :param stamp_ns: the sample's timestamp [ns] (header stamp or source timestamp;
            None or 0 when unknown); used when there is no sequence number.
        """
        start = self._start_ns
        if start is None:
            self._start_ns = t_ns
        elif t_ns - start >= self._window_ns:
            self._roll(t_ns)
        if sequence not in NO_SEQUENCE:
            lost = self._sequences.add(t_ns, sequence)
            self.method = 'sequence'
        elif stamp_ns:
            lost = self._stamps.add(stamp_ns)
            if self.method == 'none':
                self.method = 'stamp'
        else:
            lost = 0
        self.received += 1
        self._w_received += 1
        if lost:
            self.lost += lost
            self._w_lost += lost
        return lost

    def _roll(self, t_ns: int) -> None:
        self._last_window = (t_ns - self._start_ns, self._w_received, self._w_lost)
        self._start_ns = t_ns
        self._w_received = 0
        self._w_lost = 0

    def report(self, t_ns: int) -> LossReport:
        """Rate and loss at ``t_ns`` [ns]: a window that has ended is closed first."""
        start = self._start_ns
        if start is not None and t_ns - start >= self._window_ns:
            self._roll(t_ns)
        window = self._last_window
        if window is None:
            return LossReport(self.received, self.lost, None, None, 0, 0, self.method)
        duration_ns, received, lost = window
        duration_s = duration_ns * 1e-9
        return LossReport(self.received, self.lost, duration_s, received / duration_s,
                          received, lost, self.method)


def _percent(value: Optional[float]) -> str:
    return 'n/a' if value is None else f'{value:.3g}'


def loss_values(topic: str, report: LossReport) -> Tuple[Tuple[str, str], ...]:
    """/diagnostics key/value pairs of one input topic's rate and loss (units in the keys)."""
    return (
        (f'{topic} rate [Hz]', 'n/a' if report.rate_hz is None else f'{report.rate_hz:.6g}'),
        (f'{topic} received', str(report.received)),
        (f'{topic} lost', str(report.lost)),
        (f'{topic} lost in window [%]', _percent(report.loss_percent)),
        (f'{topic} loss counted from', report.method),
    )


def loss_warning(topic: str, report: LossReport, warn_percent: float) -> Optional[str]:
    """Return the WARN text when the window's loss is above ``warn_percent`` [%], else None."""
    percent = report.loss_percent
    if percent is None or percent <= warn_percent:
        return None
    return (f'{topic}: {percent:.3g} % of the samples lost in the last {report.window_s:.3g} s '
            f'({report.window_lost} of {report.window_lost + report.window_received}; '
            f'above {warn_percent:g} %)')
