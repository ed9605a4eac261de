"""Harmonic response, K_v and its limits (validation 1, 3, 6; theory 7 and 8)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import warnings

from hypoid_ros.dynamics import analysis as ana
from hypoid_ros.dynamics import excitation as exc
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.validation import linear as val
from hypoid_testing import groups
import numpy as np
import pytest

# The validation cases are computed once per process and shared with the validation report.
pytestmark = [pytest.mark.unit, groups.validation]

RPM = math.pi / 30.0


def _analysis(config, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        return ana.GearPairAnalysis(config, **kwargs)


@pytest.fixture(scope='module')
def default(article):
    return _analysis(article)


def test_sdof_transmission_error_oracle(article):
    """Validation 1: one torsional DOF against m_e y'' + c y' + k y = -m_e e''."""
    result = val.sdof_transmission_error_oracle(article)
    assert result.tolerance == 1e-6
    assert result.measured <= result.tolerance
    assert result.detail('complex error') <= 1e-6
    assert result.detail('amplitude error') <= 1e-6
    assert result.detail('resonance amplitude error') <= 1e-6
    assert result.passed


@pytest.mark.parametrize('dof_model', val.RECEPTANCE_DOF_MODELS)
@pytest.mark.parametrize('damping_model', val.RECEPTANCE_DAMPING_MODELS)
@pytest.mark.parametrize('flank', geo.FLANKS)
def test_diagonalised_receptance_equals_dense_solve(article, dof_model, damping_model, flank):
    result = val.diagonalised_receptance(dof_model, damping_model, flank, article)
    assert result.tolerance == 1e-9
    assert result.measured <= result.tolerance
    assert result.detail('mesh error') <= 1e-9
    assert result.detail('bearing error vs global scale') <= 1e-9
    assert result.detail('bearing error') <= 1e-9
    assert result.passed


def test_kv_tends_to_one_at_low_speed(article):
    """Validation 3: the free rigid-body mode carries the excitation at low speed."""
    result = val.kv_tends_to_one_at_low_speed(article)
    excess = np.array(result.detail('excess'))
    assert result.tolerance == 1e-6
    assert result.measured < result.tolerance
    assert np.all(excess >= -1e-12)
    assert np.all(np.diff(excess) < 0.0)
    assert excess[-1] < 1e-6
    assert result.detail('K_v at rest') == pytest.approx(1.0, abs=1e-12)
    assert result.passed


def test_stiffness_variation_alone_vanishes_at_low_speed(article):
    """Validation 6: quasi-static stiffness variation does not change the mesh force."""
    result = val.stiffness_variation_alone(article)
    force = float(_analysis(article).static_force(val.TORQUE))
    dynamic = np.array(result.detail('dynamic force N'))
    assert result.detail('TE harmonic max') == 0.0
    assert np.all(np.diff(dynamic) < 0.0)
    assert result.tolerance == 1e-6
    assert result.measured < result.tolerance
    assert dynamic[-1] < 1e-6 * force
    # ... while it does act at speed (the test above is not vacuous).
    assert result.detail('force at 5000 rpm N') > 1.0
    assert result.passed


def test_harmonics_are_linear_in_static_force(default):
    speeds = np.array([1000.0, 5000.0]) * RPM
    h = default.harmonics(speeds)
    torques = np.array([50.0, 100.0, 200.0])
    state = default.steady_state(speeds, torques)
    f = default.static_force(torques)
    coeff = h.coefficients(f)
    extrema = rsp.cycle_extrema(coeff, f[None, :])
    assert state.peak_force == pytest.approx(extrema.peak, rel=1e-12)
    assert state.kv == pytest.approx(extrema.max_abs / f[None, :], rel=1e-12)


def test_cycle_extrema_against_dense_sampling():
    rng = np.random.default_rng(7)
    orders = np.arange(1, 11)
    coeff = rng.normal(size=(50, 10)) + 1j * rng.normal(size=(50, 10))
    coeff /= orders ** 1.5
    static = rng.uniform(-1.0, 3.0, size=50)
    n_dense = 20000
    theta = 2.0 * math.pi * np.arange(n_dense) / n_dense
    dense = static[:, None] + (coeff[:, :, None] * np.exp(
        1j * orders[None, :, None] * theta[None, None, :])).real.sum(axis=1)
    dense_bound = (2.0 * math.pi / n_dense) ** 2 / 8.0 * (np.abs(coeff) * orders ** 2).sum(1)
    coarse = rsp.cycle_extrema(coeff, static, n_phase=64, refine=False)
    refined = rsp.cycle_extrema(coeff, static, n_phase=64)
    hi, lo = dense.max(axis=1), dense.min(axis=1)
    # The stated bound holds for the samples alone (the dense values are within
    # dense_bound of the true extrema) ...
    assert np.all(hi - coarse.peak <= coarse.error_bound + dense_bound)
    assert np.all(coarse.minimum - lo <= coarse.error_bound + dense_bound)
    assert np.all(coarse.error_bound < 0.05 * np.abs(coeff).sum(axis=1))
    # ... and refinement lands between the dense extrema and the true ones.
    assert np.all(refined.peak >= hi - 1e-12)
    assert np.all(refined.peak <= hi + dense_bound)
    assert np.all(refined.minimum <= lo + 1e-12)
    assert np.all(refined.minimum >= lo - dense_bound)


def test_light_load_is_finite_and_flagged(default):
    speeds = np.array([1000.0, 5000.0]) * RPM
    torques = np.array([0.0, 1.0, 100.0])
    state = default.steady_state(speeds, torques)
    assert np.all(np.isfinite(state.kv))
    assert list(state.light_load[0]) == [True, True, False]
    assert state.floor_force == pytest.approx(
        default.config.light_load_floor_fraction * float(default.static_force(100.0)))
    # At zero torque the TE-driven force makes the teeth separate.
    assert np.all(state.contact_loss[:, 0])
    assert np.all(state.flank[:, 0] == 'none')
    h = default.harmonics(speeds)
    expected = rsp.cycle_extrema(h.te, 0.0).max_abs / state.floor_force
    assert state.kv[:, 0] == pytest.approx(expected, rel=1e-12)


def test_contact_loss_flag_follows_minimum_force(article):
    base = _analysis(article)
    modes = base.modes()
    mesh_mode = int(np.argmax(modes.energy['mesh']))
    resonance = 2.0 * math.pi * modes.frequencies_hz[mesh_mode] / article.pinion.teeth
    speeds = np.array([0.2, 1.0]) * resonance
    # A transmission error large enough to unload the teeth at the mesh resonance.
    pair = _analysis(article, excitation=exc.make_excitation(te=[20.0e-6]))
    state = pair.steady_state(speeds, [100.0])
    assert state.contact_loss[:, 0].tolist() == [False, True]
    assert state.min_force[1, 0] < 0.0 < state.min_force[0, 0]
    assert state.kv[1, 0] > 2.0
    assert not base.steady_state(speeds, [100.0]).contact_loss.any()


def test_coast_flank_uses_its_own_line_of_action(default):
    speeds = np.array([3000.0, 7000.0]) * RPM
    state = default.steady_state(speeds, [100.0, -100.0])
    assert state.flank[0].tolist() == ['drive', 'coast']
    assert state.static_force[0, 0] == state.static_force[0, 1]
    drive = rsp.cycle_extrema(default.harmonics(speeds, 'drive').coefficients(
        state.static_force[0, :1]), state.static_force[0, 0])
    coast = rsp.cycle_extrema(default.harmonics(speeds, 'coast').coefficients(
        state.static_force[0, :1]), state.static_force[0, 0])
    assert state.peak_force[:, 0] == pytest.approx(drive.peak[:, 0], rel=1e-12)
    assert state.peak_force[:, 1] == pytest.approx(coast.peak[:, 0], rel=1e-12)
    # Negative speed with negative torque is drive again.
    mirrored = default.steady_state(-speeds, [-100.0])
    assert mirrored.kv[:, 0] == pytest.approx(state.kv[:, 0], rel=1e-12)


def test_bearing_forces_reduce_to_static_at_low_speed(default):
    state = default.steady_state([0.01 * RPM], [100.0])
    model = default.model('drive')
    from hypoid_ros.dynamics import model as mdl
    q = mdl.static_solution(model, 100.0)
    static = np.abs(model.bearing_stiffness * np.einsum('mdq,q->md', model.bearing_map, q))
    assert state.pinion_bearing_peak[0, 0] == pytest.approx(static[0], rel=1e-6)
    assert state.gear_bearing_peak[0, 0] == pytest.approx(static[1], rel=1e-6)
