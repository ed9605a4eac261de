"""Vehicle model turning the WLTC class 3b trace into pinion speed and torque."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import pathlib

from hypoid_ros.analysis import drive_cycle as dc
import numpy as np
import pytest

pytestmark = pytest.mark.unit

CYCLE = pathlib.Path(__file__).resolve().parents[2] / 'bags' / 'drive_cycles' / 'wltc_class3b.csv'
BRZ = dc.VehicleModel()


@pytest.fixture(scope='module')
def wltc():
    return dc.load_drive_cycle(CYCLE, dc.WLTC_CLASS3B_SHA256)


@pytest.fixture(scope='module')
def load(wltc):
    return dc.pinion_load(wltc, dc.sample_times(1800, 50))


def test_wltc_distance_matches_gtr15(wltc):
    # GTR 15 Annex 1: 23.266 km for class 3b.
    assert wltc.distance_m() == pytest.approx(23266.0, rel=0.005)


def test_max_pinion_speed_from_131_3_kmh(load):
    expected = (41 / 10) * (131.3 / 3.6) / 0.32
    assert expected == pytest.approx(467.30, abs=0.01)
    assert load.pinion_speed_rad_s.max() == pytest.approx(expected, rel=1e-12)
    assert load.time_s[np.argmax(load.pinion_speed_rad_s)] == pytest.approx(1724.0)
    assert load.pinion_speed_rad_s.min() >= 0.0


def test_standstill_carries_no_torque(load):
    # The cycle starts with 11 s at rest.
    at_rest = load.time_s < 11.0
    assert np.all(load.pinion_speed_rad_s[at_rest] == 0.0)
    assert np.all(load.pinion_torque_n_m[at_rest] == 0.0)


def test_acceleration_is_the_derivative_of_speed(wltc):
    # Sampled finely, central differences of v converge on a (PCHIP's a has kinks at the
    # 1 s knots, where the difference error is of order dt).
    fine = dc.pinion_load(wltc, dc.sample_times(1800, 1000))
    finite = np.gradient(fine.vehicle_speed_m_s, 0.001)
    assert np.max(np.abs(finite - fine.acceleration_m_s2)[1:-1]) < 0.005


def test_braking_loads_the_coast_side(load):
    # Town braking: the deceleration force m a outweighs the road load there.
    v = load.vehicle_speed_m_s
    braking = (load.acceleration_m_s2 < -0.5) & (v > 1.0) & (v < 15.0)
    assert braking.sum() > 1000
    assert np.all(load.pinion_torque_n_m[braking] < 0.0)
    # On overrun the axle losses reduce the torque reaching the pinion: T_w eta / i.
    v = load.vehicle_speed_m_s[braking]
    force = 120.1 + 3.435 * v + 0.3820 * v ** 2 + 1417.0 * load.acceleration_m_s2[braking]
    assert np.allclose(load.pinion_torque_n_m[braking], 0.32 * force * 0.95 / 4.1)


def test_cruise_torque_is_the_road_load():
    cruise = dc.DriveCycle(np.arange(0.0, 61.0), np.full(61, 100.0))
    result = dc.pinion_load(cruise, [30.0])
    v = 100.0 / 3.6
    road = 120.1 + 3.435 * v + 0.3820 * v ** 2
    assert result.pinion_torque_n_m[0] == pytest.approx(0.32 * road / (4.1 * 0.95))
    assert result.pinion_speed_rad_s[0] == pytest.approx(4.1 * v / 0.32)
    assert result.acceleration_m_s2[0] == 0.0


def test_grade_adds_weight_component():
    cruise = dc.DriveCycle(np.arange(0.0, 11.0), np.full(11, 50.0))
    flat = dc.pinion_load(cruise, [5.0]).tractive_force_n[0]
    uphill = dc.pinion_load(cruise, [5.0], dc.VehicleModel(grade_rad=math.atan(0.05)))
    assert uphill.tractive_force_n[0] - flat == pytest.approx(
        1417.0 * 9.80665 * math.sin(math.atan(0.05)))


def test_peak_torques_are_plausible_for_the_car(load):
    # WLTC 3b peaks near 1.7 m/s^2: about 210 N*m drive and -195 N*m coast at the pinion.
    assert 150.0 < load.pinion_torque_n_m.max() < 260.0
    assert -260.0 < load.pinion_torque_n_m.min() < -120.0


def test_invalid_model_and_file_rejected(tmp_path):
    with pytest.raises(ValueError, match='axle_efficiency'):
        dc.VehicleModel(axle_efficiency=1.2)
    with pytest.raises(ValueError, match='SHA-256'):
        bad = tmp_path / 'cycle.csv'
        bad.write_text('time_s,speed_kmh\n0,0.0\n1,1.0\n')
        dc.load_drive_cycle(bad, dc.WLTC_CLASS3B_SHA256)
