"""Accelerometer blocks outside the input contract are refused, each for its own reason."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.bagio.vibration_cdr import decode_laser_scan, encode_laser_scan
from hypoid_ros.vibration import block_checks as bc
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RANGE = 50.0


def _problem(rate_hz, samples, range_limit=RANGE):
    # Through the wire format, as the node sees a block (float32 samples and range).
    scan = decode_laser_scan(encode_laser_scan(1, 'housing', rate_hz, samples, range_limit))
    return bc.scan_problem(scan.sample_rate_hz, scan.samples, scan.range_max)


def test_blocks_inside_the_contract_pass_at_the_edges_of_it():
    tone = 10.0 * np.sin(np.arange(200) * 0.3)
    assert _problem(20_000.0, tone) is None
    # 5 and 50 kHz, and exactly 10 ms (float32 time_increment rounds the rate).
    assert _problem(5_000.0, np.zeros(50)) is None
    assert _problem(50_000.0, np.zeros(500)) is None
    assert _problem(48_000.0, np.zeros(480)) is None
    # Just under the range limit is a measurement, not saturation.
    assert _problem(20_000.0, np.full(10, np.nextafter(np.float32(RANGE), 0))) is None


@pytest.mark.parametrize('rate_hz, samples, reason', [
    (20_000.0, [1.0, math.nan, 2.0], bc.REASON_NOT_FINITE),
    (20_000.0, [1.0, math.inf], bc.REASON_NOT_FINITE),
    (20_000.0, [1.0, -RANGE, 2.0], bc.REASON_SATURATED),
    (20_000.0, [1.0, RANGE], bc.REASON_SATURATED),
    (4_999.0, [1.0] * 10, bc.REASON_RATE),
    (50_100.0, [1.0] * 10, bc.REASON_RATE),
    (20_000.0, [1.0] * 201, bc.REASON_LONG),
    (20_000.0, [], bc.REASON_EMPTY),
])
def test_a_block_outside_the_contract_is_refused_for_its_reason(rate_hz, samples, reason):
    assert _problem(rate_hz, np.asarray(samples, dtype=float)) == reason


@pytest.mark.parametrize('range_limit', [0.0, -5.0, math.inf, math.nan])
def test_a_block_without_a_measuring_range_is_refused(range_limit):
    assert _problem(20_000.0, np.ones(10), range_limit) == bc.REASON_NO_RANGE


def test_imu_samples_are_refused_only_when_not_finite():
    assert bc.sample_problem(3.5) is None
    assert bc.sample_problem(math.nan) == bc.REASON_NOT_FINITE
    assert bc.sample_problem(-math.inf) == bc.REASON_NOT_FINITE


def test_every_reason_is_listed_once():
    assert len(set(bc.REASONS)) == len(bc.REASONS) == 9
