"""
The order cuts of a run so far: mesh-order amplitude against pinion speed, per flank.

A live run-up or coast-down delivers one revolution block after the other; the cut keeps
their amplitudes in speed bins of a fixed width (the mean amplitude and mean speed of
the blocks in a bin, kept as sums), so that it stays small over hours and a resonance can
be looked for in it at any time. A bin's mean depends on the order its blocks came in
only by the rounding of a sum (a few parts in 1e16).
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
from typing import Dict, List, Tuple

import numpy as np


class RunningCut:
    """Binned order cuts of one order per flank: (flank, bin) -> the blocks' values."""

    def __init__(self, order: float, bin_rpm: float):
        """Keep the cut of pinion ``order`` in speed bins of ``bin_rpm`` [rpm]."""
        self.order = float(order)
        self.bin_rpm = float(bin_rpm)
        # flank -> bin index -> [blocks, sum of |speed| [rpm], sum of amplitudes]
        self._bins: Dict[str, Dict[int, List[float]]] = {}
        self.version = 0

    def add(self, flank: str, speed_rpm: float, amplitude: float) -> None:
        """Take one revolution block's amplitude (a NaN, unobservable, is not taken)."""
        if not math.isfinite(amplitude):
            return
        speed = abs(float(speed_rpm))
        bins = self._bins.setdefault(flank, {})
        sums = bins.setdefault(int(speed // self.bin_rpm), [0, 0.0, 0.0])
        sums[0] += 1
        sums[1] += speed
        sums[2] += float(amplitude)
        self.version += 1

    def flanks(self) -> Tuple[str, ...]:
        """Return the flanks with blocks, sorted."""
        return tuple(sorted(self._bins))

    def cut(self, flank: str) -> Tuple[np.ndarray, np.ndarray]:
        """Return (speed [rpm], amplitude [m/s^2]) of ``flank``, one point per bin, ascending."""
        bins = self._bins.get(flank, {})
        sums = np.array([bins[index] for index in sorted(bins)], dtype=float).reshape(-1, 3)
        return sums[:, 1] / sums[:, 0], sums[:, 2] / sums[:, 0]

    def blocks(self, flank: str) -> int:
        """Return how many blocks the cut of ``flank`` holds."""
        return int(sum(v[0] for v in self._bins.get(flank, {}).values()))
