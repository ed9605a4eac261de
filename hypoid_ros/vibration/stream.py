"""
The tracker's two input buffers: vibration segments and the speed reference.

A segment is an unbroken run of vibration samples at one rate; each block's stamp pins its
first sample's time and the times between follow the rate (a piecewise-linear clock through
the block stamps, so that a sensor clock drifting against the stamps never accumulates);
the speed reference holds the accepted speed and torque samples in stamp order. Both are
trimmed from the front as the tracker moves on, so their memory stays bounded.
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

import numpy as np


class Segment:
    """An unbroken run of samples at one rate; ``epoch_ns`` is its first sample's stamp."""

    def __init__(self, epoch_ns, sample_rate_hz, lead_margin):
        self.epoch_ns = int(epoch_ns)
        self.rate = float(sample_rate_hz)
        # Input samples every block may need before its start (the slowest speed's filter).
        self.lead_margin = int(lead_margin)
        self.closed = False
        self._buffer = np.empty(4096)
        self._first = 0      # segment index of _buffer[0]
        self._count = 0      # samples held
        self.end_index = 0   # segment index one past the last sample
        # The clock: (segment index, stamp [ns]) at each block's first sample and one past
        # the last block's end.
        self._knot_index = []
        self._knot_ns = []

    def seconds(self, t_ns):
        """Return seconds since the epoch of stamp(s) ``t_ns``."""
        return (np.asarray(t_ns, dtype=np.int64) - self.epoch_ns) * 1e-9

    @property
    def expected_ns(self):
        """Return the stamp the next block continues the segment at (the last one's end)."""
        return self._knot_ns[-1]

    def index_at(self, t_s):
        """Return the fractional segment sample index at times [s since the epoch]."""
        knots_s = (np.array(self._knot_ns, dtype=np.int64) - self.epoch_ns) * 1e-9
        index = np.array(self._knot_index, dtype=float)
        t = np.asarray(t_s, dtype=float)
        inside = np.interp(t, knots_s, index)
        # Beyond the knots the nominal rate carries on.
        return np.where(t > knots_s[-1], index[-1] + (t - knots_s[-1]) * self.rate,
                        np.where(t < knots_s[0], index[0] + (t - knots_s[0]) * self.rate,
                                 inside))

    def append(self, samples, stamp_ns, end_ns):
        """Append a block's samples after the last one; ``stamp_ns`` / ``end_ns`` pin them."""
        if self._knot_ns:
            self._knot_ns[-1] = int(stamp_ns)
        else:
            self._knot_index.append(0)
            self._knot_ns.append(int(stamp_ns))
        self._knot_index.append(self.end_index + len(samples))
        self._knot_ns.append(int(end_ns))
        n = len(samples)
        if self._count + n > len(self._buffer):
            grown = np.empty(max(2 * len(self._buffer), self._count + n))
            grown[:self._count] = self._buffer[:self._count]
            self._buffer = grown
        self._buffer[self._count:self._count + n] = samples
        self._count += n
        self.end_index += n

    @property
    def first_held(self):
        """Return the segment index of the oldest sample held."""
        return self._first

    @property
    def held(self):
        """Return the number of samples held."""
        return self._count

    def holds(self, first, last):
        """Return whether segment samples first .. last (inclusive) are all held."""
        return first >= self._first and last < self.end_index

    def window(self, first, last):
        """Return segment samples first .. last (inclusive), which must be held."""
        return self._buffer[first - self._first:last + 1 - self._first]

    def trim_before(self, index):
        """Forget samples before segment ``index``."""
        drop = min(index, self.end_index) - self._first
        if drop <= 0:
            return
        keep = self._count - drop
        self._buffer[:keep] = self._buffer[drop:self._count]
        self._first += drop
        self._count = keep
        # Keep the knot at or before the first sample held.
        old = bisect.bisect_right(self._knot_index, self._first) - 1
        if old > 0:
            del self._knot_index[:old]
            del self._knot_ns[:old]


class SpeedReference:
    """Accepted speed [rpm] and torque [N*m] samples, ascending in stamp [ns]."""

    def __init__(self):
        self.t_ns = []
        self.speed_rpm = []
        self.torque_n_m = []

    def __len__(self):
        return len(self.t_ns)

    def append(self, t_ns, speed_rpm, torque_n_m):
        """Append a sample later than every held one."""
        self.t_ns.append(t_ns)
        self.speed_rpm.append(speed_rpm)
        self.torque_n_m.append(torque_n_m)

    @property
    def last_ns(self):
        """Return the newest stamp held (None: none)."""
        return self.t_ns[-1] if self.t_ns else None

    def index_at_or_before(self, t_ns):
        """Return the index of the last sample at or before ``t_ns`` (-1: none)."""
        return bisect.bisect_right(self.t_ns, t_ns) - 1

    def arrays(self, first):
        """Return (t_ns int64, speed, torque) arrays from index ``first`` on."""
        return (np.array(self.t_ns[first:], dtype=np.int64),
                np.array(self.speed_rpm[first:], dtype=float),
                np.array(self.torque_n_m[first:], dtype=float))

    def trim_before(self, t_ns):
        """Forget samples before the last one at or before ``t_ns``."""
        k = self.index_at_or_before(t_ns)
        if k > 0:
            del self.t_ns[:k]
            del self.speed_rpm[:k]
            del self.torque_n_m[:k]
