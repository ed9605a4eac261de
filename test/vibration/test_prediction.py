"""
OrderPrediction against the model's bearing forces computed directly (docs/calibration.md 5).

At a table node the nominal amplitude must be |H(f)| |w . (bearing_te + F_bar
bearing_stiffness)| from the analysis's own per-speed (diagonalised) solve, while the table
is built from the direct solve of the uncertainty module: two methods. Between nodes the
cubic interpolation is held to its measured tolerance; nowhere in range is there a NaN.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import math

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.vibration.prediction import MIN_NODE_RPM, OrderPrediction
from hypoid_ros.vibration.records import HousingPath
import numpy as np
import pytest

pytestmark = pytest.mark.unit

PATH = HousingPath(gain=0.02, mode_hz=2000.0, damping_ratio=0.03)
CASES = ((200.0, 'drive'), (-150.0, 'coast'))


@pytest.fixture(scope='module')
def analysis():
    return GearPairAnalysis(load_gear_pair(), warn=False)


@pytest.fixture(scope='module')
def prediction(analysis):
    built = OrderPrediction(analysis, PATH)
    print('OrderPrediction build: {:.3f} s, {} speed nodes'.format(
        built.build_seconds, len(built.speeds_rpm)))
    return built


def direct(analysis, speeds_rpm, torque, flank, weights, orders):
    """|H(f)| |w . (bearing_te + F_bar bearing_stiffness)| of the pinion, per speed and order."""
    h = analysis.harmonics(np.asarray(speeds_rpm) * RPM_TO_RAD_S, flank)
    harmonic = np.asarray(orders) // analysis.pinion_teeth - 1
    force = (h.bearing_te[:, harmonic, 0] + analysis.static_force(abs(torque))
             * h.bearing_stiffness[:, harmonic, 0]) @ weights
    return np.abs(PATH.response(np.outer(speeds_rpm, orders) / 60.0)) * np.abs(force)


@pytest.mark.parametrize('torque, flank', CASES)
def test_nominal_equals_the_direct_bearing_force_at_nodes(analysis, prediction, torque,
                                                          flank):
    nodes = prediction.speeds_rpm[[100, 300, 420, 480, 560]]
    want = direct(analysis, nodes, torque, flank, prediction.weights, prediction.orders)
    got = np.array([prediction.predict(s, torque).nominal for s in nodes])
    assert got == pytest.approx(want, rel=1e-8)
    assert prediction.predict(nodes[0], torque).flank == flank


@pytest.mark.parametrize('torque, flank', CASES)
def test_between_nodes_the_interpolation_holds_its_tolerance(analysis, prediction, torque,
                                                             flank):
    nodes = prediction.speeds_rpm
    middles = 0.5 * (nodes[1:] + nodes[:-1])
    middles = middles[middles > 200.0]
    want = direct(analysis, middles, torque, flank, prediction.weights, prediction.orders)
    got = np.array([prediction.predict(s, torque).nominal for s in middles])
    error = np.abs(got / want - 1.0)
    # Measured: worst 1.1 % (drive, order 10 at the 87 Hz pinion support mode, zeta
    # 0.019), 99 % of the middles below 4e-4, median 1e-6.
    assert error.max() < 0.02
    assert np.percentile(error, 99) < 1e-3


def test_no_nan_in_range_and_the_p95_above_the_nominal(prediction):
    for torque in (-300.0, -50.0, 0.0, 50.0, 300.0):
        for sign in (1.0, -1.0):
            for speed in prediction.speeds_rpm:
                result = prediction.predict(sign * speed, torque)
                assert result.in_range
                assert np.isfinite(result.nominal).all() and np.isfinite(result.band).all()
                if speed >= MIN_NODE_RPM:
                    # Not by construction: the nominal's zero TE phases make it the case
                    # in which TE and stiffness excitation cancel most (theory 14.6).
                    assert (result.band >= result.nominal).all(), (speed, torque)


def test_collapsed_ranges_give_the_nominal_as_band(analysis):
    config = load_gear_pair()
    point = dataclasses.replace(config.uncertainty, damping_ratio_range=(0.05, 0.05),
                                damping_models=('element',), te_scale_range=(1.0, 1.0),
                                te_phase_span_rad=0.0)
    pinned = GearPairAnalysis(dataclasses.replace(config, uncertainty=point), warn=False)
    prediction = OrderPrediction(pinned, PATH, speed_max_rpm=9000.0)
    for speed in (800.0, 5345.0, 6000.0, 8020.0):
        result = prediction.predict(speed, 200.0)
        assert result.band == pytest.approx(result.nominal, rel=1e-9)


def test_the_nominal_statistic_and_the_range_edge(prediction, analysis):
    nominal = OrderPrediction(analysis, PATH, band_statistic='nominal', speed_max_rpm=9000.0)
    result = nominal.predict(5000.0, 120.0)
    assert (result.band == result.nominal).all()
    # Other table nodes (the top speed differs): equal to the interpolation's tolerance.
    assert result.nominal == pytest.approx(prediction.predict(5000.0, 120.0).nominal,
                                           rel=1e-4)
    beyond = nominal.predict(9000.5, 120.0)
    assert not beyond.in_range and np.isnan(beyond.nominal).all()


def test_the_sensor_direction_is_a_unit_weight(analysis, prediction):
    scaled = OrderPrediction(analysis, PATH, direction=(0.0, 3.0, 0.0), speed_max_rpm=9000.0)
    assert scaled.predict(4000.0, 80.0).nominal == pytest.approx(
        prediction.predict(4000.0, 80.0).nominal, rel=1e-4)
    axial = OrderPrediction(analysis, PATH, direction=(0.0, 0.0, 1.0), speed_max_rpm=9000.0)
    node = axial.speeds_rpm[400]
    want = direct(analysis, [node], 80.0, 'drive', np.array([0.0, 0.0, 1.0]), axial.orders)
    assert axial.predict(node, 80.0).nominal == pytest.approx(want[0], rel=1e-8)
    assert not np.allclose(axial.predict(node, 80.0).nominal,
                           prediction.predict(node, 80.0).nominal, rtol=0.05)


def test_one_order_and_refusals(analysis, prediction):
    nominal, band = prediction.amplitude(20, 6000.0, 200.0)
    assert nominal == prediction.predict(6000.0, 200.0).nominal[1] and band >= nominal
    with pytest.raises(ConfigError, match='order'):
        prediction.amplitude(15, 6000.0, 200.0)
    with pytest.raises(ConfigError, match='band_statistic'):
        OrderPrediction(analysis, PATH, band_statistic='p99')
    with pytest.raises(ConfigError, match='direction'):
        OrderPrediction(analysis, PATH, direction=(0.0, 0.0, 0.0))
    with pytest.raises(ConfigError, match='mesh_harmonics'):
        OrderPrediction(analysis, PATH, mesh_harmonics=11)
    assert math.isfinite(prediction.build_seconds)
