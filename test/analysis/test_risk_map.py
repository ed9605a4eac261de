"""
The risk map's numbers: S_H over speed x torque at the P95 peak force and at the static load.

Checked against the tooth safety evaluated point by point (the same judging the monitor
does), and by what the physics demand: the dynamic force is never below the static one
(K_v >= 1 at the P95), so S_H at the P95 is never above the static S_H, and at standstill
both agree; S_H falls with torque on each flank.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.analysis.risk_map import risk_grid, write_risk_map
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.tooth_safety import load_tooth_safety
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def grid(example_surface):
    safety = load_tooth_safety('', example_surface)
    return safety, risk_grid(example_surface, safety, speed_points=41, torque_points=33)


def test_grid_is_the_point_by_point_judging(example_surface, grid):
    safety, (rpm, torque, dynamic, static) = grid
    for i, j in ((5, 3), (20, 30), (40, 10), (12, 25)):
        sample = example_surface.query(rpm[i] * RPM_TO_RAD_S, torque[j])
        want = safety.safety(sample.peak_force_p95_n, rpm[i] * RPM_TO_RAD_S)[0]
        assert dynamic[j, i] == pytest.approx(want, rel=1e-12)
        want = safety.safety(sample.static_force_n, rpm[i] * RPM_TO_RAD_S)[0]
        assert static[j, i] == pytest.approx(want, rel=1e-12)


def test_dynamics_only_lower_the_safety(grid):
    _, (rpm, torque, dynamic, static) = grid
    defined = np.isfinite(dynamic) & np.isfinite(static)
    assert defined.sum() > 0.9 * (defined.size - rpm.size)   # all but zero torque
    assert np.all(dynamic[defined] <= static[defined] * (1.0 + 1e-12))
    # At standstill the peak force is the static one.
    still = defined[:, 0]
    np.testing.assert_allclose(dynamic[still, 0], static[still, 0], rtol=1e-6)
    # More torque, less safety, on both flanks (static: a power law of the force).
    drive, coast = torque > 0.0, torque < 0.0
    assert np.all(np.diff(static[drive, 10]) < 0.0)
    assert np.all(np.diff(static[coast, 10]) > 0.0)


def test_map_is_written(example_surface, grid, tmp_path):
    safety, _ = grid
    path = tmp_path / 'risk.png'
    rng = np.random.default_rng(3)
    write_risk_map(str(path), example_surface, safety, MonitorConfig(),
                   (rng.uniform(0.0, 500.0, 1000), rng.uniform(-200.0, 300.0, 1000)))
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
