"""The housing path estimate: its mode from path peaks, its gain away from resonance."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.vibration.calibration import calibrate
from hypoid_ros.vibration.prediction import OrderPrediction
from hypoid_ros.vibration.records import HousingPath, OrderAmplitudes
from hypoid_ros.vibration.transfer_path import estimate_gain, estimate_path
from hypoid_testing.calibration_truth import housing_resonance
import numpy as np
import pytest

pytestmark = pytest.mark.unit

TRUE_PATH = HousingPath(gain=0.02, mode_hz=2000.0, damping_ratio=0.03)


def test_mode_and_damping_are_the_inverse_variance_means():
    first = housing_resonance()
    # Order 30 at 4010 rpm: 2005 Hz, with twice the first one's speed interval.
    second = dataclasses.replace(first, order=30.0, speed_rpm=4010.0,
                                 speed_ci_rpm=(3986.0, 4034.0), frequency_hz=2005.0,
                                 damping_ratio=0.034, damping_ci=(0.028, 0.040))
    estimate = estimate_path([first, second])
    # sigma_f = order / 60 * sigma_speed: 4 / 1.96 and 12 / 1.96 Hz -> weights 9 : 1.
    assert estimate.mode_hz == pytest.approx((9 * 2000.0 + 2005.0) / 10.0, rel=1e-12)
    # sigma_zeta: 0.003 / 1.96 and 0.006 / 1.96 -> weights 4 : 1.
    assert estimate.damping_ratio == pytest.approx((4 * 0.03 + 0.034) / 5.0, rel=1e-12)
    lo, hi = estimate.mode_ci_hz
    sigma = [4.0 / 1.96, 12.0 / 1.96]
    assert hi - lo == pytest.approx(
        2 * 1.96 * (1 / (1 / sigma[0] ** 2 + 1 / sigma[1] ** 2)) ** 0.5, rel=1e-4)
    assert estimate.gain is None
    with pytest.raises(ConfigError, match='gain'):
        estimate.path()
    assert estimate.path(gain=0.5).response(1.0) == pytest.approx(0.5, rel=1e-6)


def test_no_path_peak_is_a_rigid_housing():
    path = estimate_path([]).path(gain=0.02)
    assert np.abs(path.response(np.array([10.0, 2000.0, 9000.0]))) == pytest.approx(
        [0.02] * 3, rel=1e-15)


def _blocks(analysis):
    speeds = np.linspace(4500.0, 9500.0, 41)
    harmonics = analysis.harmonics(speeds * RPM_TO_RAD_S, 'drive')
    static = analysis.static_force(200.0)
    blocks = []
    for k, speed in enumerate(speeds):
        # Measured: the model's radial pinion bearing force (computed directly, not from the
        # table) through the true path; near any resonance spoilt tenfold, which the
        # estimate must leave out.
        force = np.abs(harmonics.bearing_te[k, :3, 0, 1]
                       + static * harmonics.bearing_stiffness[k, :3, 0, 1])
        orders = np.array([10.0, 20.0, 30.0])
        amplitude = np.abs(TRUE_PATH.response(orders * speed / 60.0)) * force
        near = (np.abs(orders * speed / 60.0 / 2000.0 - 1.0) < 0.09) | (
            np.abs(orders * speed / 60.0 / 2673.0 - 1.0) < 0.18)
        blocks.append(OrderAmplitudes(
            t_ns=k, speed_rpm=speed, speed_spread_rpm=0.0, torque_n_m=200.0, flank='drive',
            orders=orders, amplitude=np.where(near, 10.0 * amplitude, amplitude),
            observable=np.ones(3, dtype=bool)))
    return blocks


def test_the_gain_comes_back_from_amplitudes_away_from_resonance():
    analysis = GearPairAnalysis(load_gear_pair(), warn=False)
    estimate = estimate_path([housing_resonance()])
    unit = OrderPrediction(analysis, estimate.path(gain=1.0), band_statistic='nominal')
    blocks = _blocks(analysis)
    found = estimate_gain(estimate, unit, blocks)
    assert found.gain == pytest.approx(0.02, rel=2e-3)
    assert found.gain_ci[0] <= found.gain <= found.gain_ci[1]
    assert estimate_gain(estimate, unit, []) is estimate


def test_calibrate_estimates_the_gain_from_order_amplitudes():
    config = load_gear_pair()
    blocks = _blocks(GearPairAnalysis(config, warn=False))
    found = calibrate(config, [housing_resonance()], order_amplitudes=blocks)
    assert found.path.gain == pytest.approx(0.02, rel=2e-3)
    assert found.path.path().mode_hz == pytest.approx(2000.0)
