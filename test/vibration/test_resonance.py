"""
Resonance identification against analytic single-degree-of-freedom responses.

A mode of known natural frequency and damping swept through by order 20 of a run-up
(tracked from the raw signal) is identified within 0.2 % in speed and 5 % in damping, its
95 % intervals covering the truth; it is matched to the model's critical speed, and a
mode the model does not have (a housing mode at 2000 Hz) is left to the transfer path.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.critical_speed import CriticalSpeed
from hypoid_ros.vibration.order_map import order_cut
from hypoid_ros.vibration.records import SOURCE_GEAR, SOURCE_PATH
from hypoid_ros.vibration.resonance import identify_in_cuts, identify_resonances
from hypoid_ros.vibration.tracking import track_orders
import numpy as np
import pytest

pytestmark = pytest.mark.unit

HOUSING_HZ, HOUSING_ZETA = 2000.0, 0.03


@pytest.fixture(scope='module')
def both_flanks():
    """Return the bundled pair's critical speeds of mesh harmonics 1-3 on both flanks."""
    analysis = GearPairAnalysis(warn=False)
    return analysis.critical_speeds((0, 10000), harmonics=(1, 2, 3), flank=('drive', 'coast'))


@pytest.fixture(scope='module')
def critical_speeds(both_flanks):
    """Return the drive-flank critical speeds."""
    return [cs for cs in both_flanks if cs.flank == 'drive']


def _mesh_mode(critical_speeds, harmonic, flank='drive'):
    return next(cs for cs in critical_speeds if cs.harmonic == harmonic and cs.flank == flank
                and cs.mode_label == 'gear-pair mesh')


def _within(value, interval):
    return interval[0] <= value <= interval[1]


@pytest.fixture(scope='module')
def swept(critical_speeds, synthetic):
    """Order 20 and 30 of a run-up through the mesh mode and a housing mode, tracked."""
    mode = _mesh_mode(critical_speeds, 2)
    f_n, zeta = mode.frequency_hz, mode.damping_ratio

    def response(order, f):
        r, rh = f / f_n, f / HOUSING_HZ
        gear = 2.0 * zeta / (1.0 - r * r + 2j * zeta * r)
        housing = 2.0 * HOUSING_ZETA / (1.0 - rh * rh + 2j * HOUSING_ZETA * rh)
        return gear + 0.5 * np.exp(1j) * housing

    rec = synthetic.make_runup({20: 1.0, 30: 0.6}, n0=4500.0, n1=9500.0, duration=20.0,
                               snr_db=20.0, seed=5, response=response)
    return track_orders(rec.blocks, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m)


def test_the_mesh_mode_swept_by_order_20_is_identified_and_matched(swept, critical_speeds):
    mode = _mesh_mode(critical_speeds, 2)
    speed, amplitude = order_cut(swept, 20)
    found = identify_resonances(speed, amplitude, 20, 'drive', critical_speeds)
    gear = [item for item in found if item.source == SOURCE_GEAR]
    assert len(gear) == 1
    item = gear[0]
    assert item.speed_rpm == pytest.approx(mode.speed_rpm, rel=0.002)
    assert item.damping_ratio == pytest.approx(mode.damping_ratio, rel=0.05)
    assert _within(mode.speed_rpm, item.speed_ci_rpm)
    assert _within(mode.damping_ratio, item.damping_ci)
    assert item.frequency_hz == pytest.approx(20 * item.speed_rpm / 60.0, rel=1e-12)
    assert item.matched == mode
    assert item.shift_percent == pytest.approx(
        100.0 * (item.speed_rpm - mode.speed_rpm) / mode.speed_rpm, rel=1e-12)
    # The SDOF's peak is 1 (the truth's |gear term| at resonance) on the housing's tail.
    assert item.peak_amplitude == pytest.approx(1.0, rel=0.1)


def test_a_housing_mode_is_left_to_the_transfer_path(swept, critical_speeds):
    speed, amplitude = order_cut(swept, 20)
    found = identify_resonances(speed, amplitude, 20, 'drive', critical_speeds)
    path = [item for item in found if item.source == SOURCE_PATH]
    assert len(path) == 1 and len(found) == 2
    item = path[0]
    assert item.matched is None and item.shift_percent is None
    assert item.frequency_hz == pytest.approx(HOUSING_HZ, rel=0.002)
    assert item.speed_rpm == pytest.approx(60.0 * HOUSING_HZ / 20.0, rel=0.002)
    assert item.damping_ratio == pytest.approx(HOUSING_ZETA, rel=0.05)
    assert _within(HOUSING_HZ * 3.0, item.speed_ci_rpm)


def test_the_same_frequency_on_several_orders_is_flagged(swept, critical_speeds):
    found = identify_in_cuts(swept, (20.0, 30.0), 'drive', critical_speeds)
    mesh = [item for item in found if item.source == SOURCE_GEAR]
    # Order 30 crosses the mesh mode at 5346 rpm; its housing crossing (4000 rpm) lies
    # below the run-up.
    assert sorted(item.order for item in mesh) == [20.0, 30.0]
    assert all(item.also_on_orders == (50.0 - item.order,) for item in mesh)
    order_30 = next(item for item in mesh if item.order == 30.0)
    assert order_30.matched == _mesh_mode(critical_speeds, 3)
    housing = [item for item in found if item.source == SOURCE_PATH]
    assert [item.also_on_orders for item in housing] == [()]


def test_a_coast_down_finds_the_coast_flank_mode(synthetic, both_flanks):
    # The coast mode (2658 Hz at 7975 rpm on order 20) lies 0.6 % below the drive mode:
    # within tolerance of both, it must be matched to the coast flank's.
    coast = _mesh_mode(both_flanks, 2, 'coast')
    response = synthetic.sdof(coast.frequency_hz, coast.damping_ratio)
    rec = synthetic.make_runup({20: 1.0}, n0=9500.0, n1=6500.0, duration=12.0, snr_db=20.0,
                               seed=9, torque=-150.0, response=response)
    out = track_orders(rec.blocks, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m)
    assert all(item.flank == 'coast' for item in out)
    speed, amplitude = order_cut(out, 20)
    (item,) = identify_resonances(speed, amplitude, 20, 'coast', both_flanks)
    assert item.matched == coast and item.source == SOURCE_GEAR
    assert item.speed_rpm == pytest.approx(coast.speed_rpm, rel=0.002)
    assert item.damping_ratio == pytest.approx(coast.damping_ratio, rel=0.05)
    assert _within(coast.speed_rpm, item.speed_ci_rpm)
    assert _within(coast.damping_ratio, item.damping_ci)


def _analytic_cut(f_n, zeta, order=20.0, background=0.0, points=400):
    speed = np.linspace(0.7, 1.3, points) * 60.0 * f_n / order
    r = order * speed / 60.0 / f_n
    return speed, np.abs(2.0 * zeta / (1.0 - r * r + 2j * zeta * r) + background)


def test_a_noise_free_sdof_cut_is_fitted_exactly():
    speed, amplitude = _analytic_cut(2673.0, 0.06, background=0.1 + 0.05j)
    (item,) = identify_resonances(speed, amplitude, 20.0, 'coast', [])
    assert item.frequency_hz == pytest.approx(2673.0, rel=1e-7)
    assert item.damping_ratio == pytest.approx(0.06, rel=1e-6)
    assert item.source == SOURCE_PATH and item.flank == 'coast'


def _critical(speed_rpm, harmonic, flank):
    return CriticalSpeed(speed_rad_s=speed_rpm * np.pi / 30.0,
                         frequency_hz=harmonic * 10 * speed_rpm / 60.0, mode_index=5,
                         mode_label='test', harmonic=harmonic, flank=flank)


def test_matching_takes_the_flank_the_harmonic_and_the_tolerance():
    speed, amplitude = _analytic_cut(2673.0, 0.06)   # 8019 rpm on order 20
    near = _critical(8500.0, 2, 'drive')             # 5.7 % above
    other_flank = _critical(8019.0, 2, 'coast')
    other_harmonic = _critical(8019.0, 3, 'drive')
    either = _critical(8100.0, 2, None)
    (item,) = identify_resonances(speed, amplitude, 20, 'drive',
                                  [near, other_flank, other_harmonic])
    assert item.matched == near and item.shift_percent == pytest.approx(-5.66, abs=0.01)
    (item,) = identify_resonances(speed, amplitude, 20, 'drive', [near], tolerance=0.05)
    assert item.source == SOURCE_PATH
    (item,) = identify_resonances(speed, amplitude, 20, 'drive', [near, either])
    assert item.matched == either
    # A sideband order is no mesh harmonic: nothing to match.
    speed_19, amplitude_19 = _analytic_cut(2673.0, 0.06, order=19.0)
    (item,) = identify_resonances(speed_19, amplitude_19, 19, 'drive', [near, either])
    assert item.source == SOURCE_PATH


@pytest.mark.parametrize('keyword, value', [('order', 0.0), ('tolerance', 1.5)])
def test_bad_identification_options_name_the_field(keyword, value):
    speed, amplitude = _analytic_cut(2673.0, 0.06)
    args = {'order': 20.0, 'tolerance': 0.1}
    args[keyword] = value
    with pytest.raises(ConfigError) as caught:
        identify_resonances(speed, amplitude, args['order'], 'drive', [],
                            tolerance=args['tolerance'])
    assert caught.value.field == keyword


def test_a_mode_on_the_tail_of_a_stronger_one_is_found():
    # As on the rig: the mesh mode (1 at resonance) sits on the tail of a housing mode
    # 2.7 times higher, whose valley hides the mesh peak's low-side half-power point.
    speed = np.linspace(4500.0, 9500.0, 500)
    f = 20.0 * speed / 60.0

    def mode(f_n, zeta):
        r = f / f_n
        return 2.0 * zeta / (1.0 - r * r + 2j * zeta * r)

    amplitude = np.abs(mode(2711.0, 0.048) + 2.7 * np.exp(0.5j) * mode(2000.0, 0.03))
    found = identify_resonances(speed, amplitude, 20, 'drive', [])
    assert [round(item.frequency_hz, -1) for item in found] == [2000.0, 2710.0]
    mesh = found[1]
    assert mesh.frequency_hz == pytest.approx(2711.0, rel=0.003)
    assert mesh.damping_ratio == pytest.approx(0.048, rel=0.1)
