"""The housing transfer path's accelerance against its analytic limits."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.vibration.records import HousingPath, VibrationBlock
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def test_housing_path_is_the_gain_below_its_mode_and_peaks_at_it():
    path = HousingPath(gain=0.02, mode_hz=2000.0, damping_ratio=0.05)
    assert abs(path.response(1.0)) == pytest.approx(0.02, rel=1e-6)
    # At r = 1: |1 + 2 i zeta| / (2 zeta).
    assert abs(path.response(2000.0)) == pytest.approx(
        0.02 * math.hypot(1.0, 0.1) / 0.1, rel=1e-12)
    # Far above the mode the transmissibility falls as 2 zeta / r.
    assert abs(path.response(2.0e5)) == pytest.approx(0.02 * 0.1 / 100.0, rel=0.02)
    # The phase passes -90 degrees near the mode (the lag of a base-excited mode).
    lag = np.angle(path.response(np.array([1500.0, 2500.0])), deg=True)
    assert lag[0] > -90.0 > lag[1]


def test_block_end_is_one_interval_after_its_last_sample():
    block = VibrationBlock(stamp_ns=1_000_000_000, sample_rate_hz=20000.0,
                           samples=np.zeros(200))
    assert block.end_ns == 1_010_000_000
