"""
Which received accelerometer blocks the order tracking may use, and why the others not.

The input contract (README, Housing vibration): 5-50 kHz in stamped blocks of at most
10 ms, samples inside the sensor's measuring range ``range_max``. A block that breaks it is
counted by its reason and left out: a saturated or non-finite sample would put a wrong
number into every order of its revolution block, and a rate or a block length outside the
contract is a sensor set up otherwise than the tracking was sized for.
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
from typing import Optional

import numpy as np

MIN_RATE_HZ = 5_000.0
MAX_RATE_HZ = 50_000.0
MAX_BLOCK_S = 0.010
# time_increment is float32 on the wire: a rate of exactly 50 kHz, or a block of exactly
# 10 ms, may come out a few parts in 1e8 beyond its limit (float32 rounding), not outside it.
_SLACK = 1e-6

REASON_UNDECODABLE = 'undecodable'
REASON_NOT_FINITE = 'NaN or infinite samples'
REASON_SATURATED = 'saturated (a sample at range_max)'
REASON_NO_RANGE = 'range_max is no measuring range'
REASON_RATE = 'sample rate outside 5-50 kHz'
REASON_LONG = 'longer than 10 ms'
REASON_EMPTY = 'no samples'
REASON_STAMP = 'header stamp off the clock'
# With use_sim_time, before the first /clock: no time to check a stamp against.
REASON_NO_CLOCK = 'before the clock started'
# Every reason a block is refused, in the order /diagnostics lists their counts.
REASONS = (REASON_UNDECODABLE, REASON_NOT_FINITE, REASON_SATURATED, REASON_NO_RANGE,
           REASON_RATE, REASON_LONG, REASON_EMPTY, REASON_STAMP, REASON_NO_CLOCK)


def scan_problem(sample_rate_hz: float, samples: np.ndarray,
                 range_max: float) -> Optional[str]:
    """Return why a LaserScan block cannot be tracked (one of REASONS), or None."""
    n = len(samples)
    if n == 0:
        return REASON_EMPTY
    if not np.all(np.isfinite(samples)):
        return REASON_NOT_FINITE
    if not (math.isfinite(range_max) and range_max > 0.0):
        return REASON_NO_RANGE
    if not (MIN_RATE_HZ * (1.0 - _SLACK) <= sample_rate_hz <= MAX_RATE_HZ * (1.0 + _SLACK)):
        return REASON_RATE
    if n / sample_rate_hz > MAX_BLOCK_S * (1.0 + _SLACK):
        return REASON_LONG
    # A saturated sensor reports its range limit itself (float32 on the wire, as range_max).
    if float(np.max(np.abs(samples))) >= range_max:
        return REASON_SATURATED
    return None


def sample_problem(value: float) -> Optional[str]:
    """Return why one IMU sample cannot be tracked, or None."""
    return None if math.isfinite(value) else REASON_NOT_FINITE
