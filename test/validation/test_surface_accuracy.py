"""
The surface against the direct frequency-domain computation at random points.

The tolerance, 0.5 % of K_v, is the accuracy the monitor's thresholds need (warning levels
are set in steps of about 0.05 in K_v around 1.5 to 2.5). Half of the 10,000 points lie
within +/- 2 zeta n_crit of a critical speed, where the response changes fastest.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from pathlib import Path

from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.validation.surface_accuracy import surface_accuracy
import numpy as np
import pytest

pytestmark = pytest.mark.unit

GEAR_PAIR = Path(__file__).resolve().parents[2] / 'config' / 'gear_pair.yaml'
TOLERANCE = 0.005


def test_surface_within_half_percent_of_direct_computation(example_surface):
    report = surface_accuracy(example_surface, GearPairAnalysis(GEAR_PAIR, warn=False))
    print(report)
    assert report.points == 10000 and report.points_near_critical == 5000
    assert report.all_in_range
    assert report.kv_error_max <= TOLERANCE
    assert report.min_force_error_max <= TOLERANCE
    # Contact-loss flags may only disagree within the tolerance of the boundary.
    assert report.contact_disagreement_margin <= TOLERANCE


def test_surface_peaks_sit_on_critical_speeds(example_surface):
    """The largest K_v over speed at the load torque lies in a critical-speed band."""
    speeds = np.linspace(1.0, example_surface.speed_range_rad_s[1], 20000)
    result = example_surface.query_arrays(speeds, 100.0)
    peak_speed = speeds[np.argmax(result.kv)]
    zeta = 0.05
    assert any(abs(peak_speed - c.speed_rad_s) <= 2.0 * zeta * c.speed_rad_s
               for c in example_surface.critical_speeds)
