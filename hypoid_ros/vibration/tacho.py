"""
The rig's speed reference: a tacho wheel's edges timed by a counter, as a real one is.

The wheel gives ``ppr`` edges per pinion revolution; each edge is timed with white jitter
of RMS ``jitter_s``. Every 1 / rate_hz s the counter reports the edges seen since its last
report and the time between the last edge of that report and its own last edge: the speed
is (edges x 2 pi / ppr) over that time, the mean speed between the two edges, stamped at
their middle (for a linear ramp the mean speed over a window is the speed at its middle).
No edge is lost between reports, so the speeds integrate to the counted angle.

Error: each speed is off by -(e_last - e_first) / window relative to the truth, e the two
edges' jitters, so its RMS is sqrt(2) jitter_s / window (1.4e-4 for 1 us in 10 ms).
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
from typing import NamedTuple

import numpy as np


class TachoSpeed(NamedTuple):
    """Tacho speeds [rpm] with their stamps (window middles) and report times [s]."""

    stamp_s: np.ndarray
    publish_s: np.ndarray
    speed_rpm: np.ndarray
    window_s: np.ndarray


def edge_times(profile, ppr: int, jitter_s: float, rng) -> np.ndarray:
    """Return the timed edges [s] of a run: true crossing times plus jitter, in order."""
    turns = profile.angle_rad(profile.duration_s) / (2.0 * math.pi)
    k = np.arange(int(math.floor(turns * ppr)) + 1)
    true = profile.time_at_angle(2.0 * math.pi * k / ppr)
    return np.sort(true + jitter_s * rng.standard_normal(len(true)))


def tacho_speed(profile, ppr: int, jitter_s: float, rate_hz: float, rng) -> TachoSpeed:
    """
    Return the speeds a tacho counter reports over a run (see the module docstring).

    Reports at (j + 1) / rate_hz s while the run lasts; the first counts from the first
    edge of the run.
    """
    edges = edge_times(profile, ppr, jitter_s, rng)
    publish = np.arange(1, int(math.floor(profile.duration_s * rate_hz + 1e-9)) + 1) / rate_hz
    last = np.searchsorted(edges, publish, side='right') - 1
    first = np.concatenate(([0], last[:-1]))
    keep = last > first
    first, last, publish = first[keep], last[keep], publish[keep]
    window = edges[last] - edges[first]
    speed = (last - first) / ppr / window * 60.0
    stamp = 0.5 * (edges[last] + edges[first])
    return TachoSpeed(stamp_s=stamp, publish_s=publish, speed_rpm=speed, window_s=window)
