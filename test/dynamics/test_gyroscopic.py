"""Gyroscopic coupling, speed-dependent modes and Campbell critical speeds (theory 4.8, 5.4)."""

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
from hypoid_ros.dynamics import config as cfg
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics import modes as mds
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.validation import linear as val
from hypoid_testing import groups
import numpy as np
import pytest

# The validation cases are computed once per process and shared with the validation report.
pytestmark = [pytest.mark.unit, groups.validation]

RPM = RPM_TO_RAD_S


_analysis = val.quiet_analysis


def _full_quadratic_frequencies(model, speed):
    return val.full_quadratic_frequencies(model, speed)


def test_disc_whirl_case():
    result = val.spinning_disc_whirl()
    assert result.tolerance == 1e-10
    assert result.measured <= result.tolerance
    assert result.detail('forward whirl turns with the spin')
    assert result.passed


@pytest.mark.parametrize('flank', geo.FLANKS)
def test_campbell_intersections_case(flank):
    result = val.campbell_intersections(flank)
    assert result.tolerance == 1e-7
    assert result.measured <= result.tolerance
    assert result.detail('critical speeds') > 50
    assert result.passed


@pytest.mark.parametrize('spin', [0.0, 300.0, 1500.0, -800.0])
def test_spinning_disc_whirl_closed_form(spin):
    """Jeffcott disc: omega_fb = (+-I_p W + sqrt((I_p W)^2 + 4 I_d k)) / (2 I_d)."""
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    i_p, i_d, k_tilt, k_spin = 0.05, 0.025, 2.0e5, 1.0e4
    outer = np.outer(axis, axis)
    mass = i_p * outer + i_d * (np.eye(3) - outer)
    stiffness = k_tilt * (np.eye(3) - outer) + k_spin * outer
    gyro = mdl.body_gyroscopic(i_p, axis, spin)
    assert np.allclose(gyro, -gyro.T)
    assert np.allclose(gyro @ axis, 0.0)
    m_inv = np.linalg.inv(mass)
    state = np.block([[np.zeros((3, 3)), np.eye(3)], [-m_inv @ stiffness, -m_inv @ gyro]])
    poles, vectors = np.linalg.eig(state)
    upper = poles.imag > 0.0
    omega = poles.imag[upper]
    root = math.sqrt((i_p * spin) ** 2 + 4.0 * i_d * k_tilt)
    forward = (i_p * abs(spin) + root) / (2.0 * i_d)
    backward = (-i_p * abs(spin) + root) / (2.0 * i_d)
    expected = sorted([forward, backward, math.sqrt(k_spin / i_p)])
    assert np.sort(omega) == pytest.approx(expected, rel=1e-10)
    assert np.abs(poles.real).max() < 1e-9 * np.abs(poles).max()
    if spin != 0.0:
        # The faster whirl turns with the spin: the tilt vector Re(v e^{i w t}) rotates
        # about +axis when the spin is positive.
        k = int(np.flatnonzero(upper)[np.argmin(abs(omega - forward))])
        v = vectors[:3, k]
        sense = -float(np.imag(np.cross(np.conj(v), v)) @ axis)
        assert sense * spin > 0.0


@pytest.mark.parametrize('flank', geo.FLANKS)
def test_model_gyroscopic_matrix_of_the_two_bodies(article, flank):
    model = mdl.build_model(article, flank, '14dof')
    g_1 = model.gyroscopic_per_speed
    assert np.array_equal(g_1, -g_1.T)
    theta_p = [model.index(n) for n in ('theta_p_x', 'theta_p_y', 'theta_p_z')]
    theta_g = [model.index(n) for n in ('theta_g_x', 'theta_g_y', 'theta_g_z')]
    # Global frame: x = pinion axis, z = gear axis (theory 3.2); [x]x and [z]x by hand.
    x_cross = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    z_cross = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    ratio = article.pinion.teeth / article.gear.teeth
    assert g_1[np.ix_(theta_p, theta_p)] == pytest.approx(
        -article.pinion.polar_inertia_kg_m2 * x_cross, abs=1e-15)
    assert g_1[np.ix_(theta_g, theta_g)] == pytest.approx(
        -article.gear.polar_inertia_kg_m2 * ratio * z_cross, abs=1e-15)
    rest = np.ones(model.n_dof, dtype=bool)
    rest[theta_p + theta_g] = False
    assert not g_1[rest].any() and not g_1[:, rest].any()
    # The driveline rotation is not coupled: the reduction to the elastic basis is exact.
    assert np.abs(g_1 @ model.rigid_mode).max() < 1e-14 * np.abs(g_1).max()
    for dof in ('10dof', '2dof'):
        assert not mdl.build_model(article, flank, dof).has_gyroscopics


@pytest.mark.parametrize('flank', geo.FLANKS)
def test_speed_dependent_modes_equal_the_full_quadratic_eigenproblem(article, flank):
    model = mdl.build_model(article, flank, '14dof')
    speeds = np.array([0.0, 4000.0, 10000.0]) * RPM
    table = mds.speed_dependent_modes(model, speeds)
    for i, speed in enumerate(speeds):
        assert table.frequencies_hz[i] == pytest.approx(
            _full_quadratic_frequencies(model, speed), rel=1e-8)
    # At rest the modes are today's undamped ones up to the damping's second-order shift.
    assert table.frequencies_hz[0] == pytest.approx(mds.modes(model).frequencies_hz,
                                                    rel=2e-3)
    # Gyroscopics matter: the pinion tilt pair splits by more than 100 Hz by 10,000 rpm.
    shift = np.abs(table.frequencies_hz[2] - table.frequencies_hz[0]).max()
    assert shift > 100.0


@pytest.mark.parametrize('damping_model', cfg.DAMPING_MODELS)
@pytest.mark.parametrize('flank', geo.FLANKS)
def test_receptance_at_speed_equals_dense_solve(article, damping_model, flank):
    pair = _analysis(article, damping_model=damping_model)
    model = pair.model(flank)
    speeds = np.array([0.0, 3000.0, 10000.0]) * RPM
    response = rsp.frequency_response(model, speeds)
    omega = np.geomspace(30.0, 3.0e5, 400)
    grid = np.broadcast_to(omega, (len(speeds), len(omega)))
    mesh = response.mesh_receptance(grid)
    bearing = response.bearing_receptance(grid)
    for i, speed in enumerate(speeds):
        g_direct, b_direct = rsp.direct_receptance(model, omega, speed)
        assert np.abs(mesh[i] / g_direct - 1.0).max() < 1e-9
        assert np.abs(bearing[i] - b_direct).max() < 1e-9 * np.abs(b_direct).max()
    # At rest the speed-dependent response is the stationary one.
    stationary = rsp.frequency_response(model)
    assert np.abs(mesh[0] / stationary.mesh_receptance(omega) - 1.0).max() < 1e-12
    # And the gyroscopic terms change it at speed (near the pinion tilt modes).
    assert np.abs(mesh[2] / mesh[0] - 1.0).max() > 1e-3


def test_campbell_criticals_without_gyroscopics_are_the_classic_ones(article):
    """No tilt DOFs and no damping: f_r is constant and n_c = 60 f_r / (z_p h) exactly."""
    undamped = dataclasses.replace(article, damping_ratio=0.0)
    model = mdl.build_model(undamped, geo.FLANK_DRIVE, '10dof')
    classic = mds.critical_speeds(mds.modes(model), article.pinion.teeth)
    campbell = mds.campbell_critical_speeds(model, article.pinion.teeth)
    assert len(campbell) == len(classic) > 20
    for new, old in zip(campbell, classic):
        assert (new.mode_index, new.harmonic) == (old.mode_index, old.harmonic)
        assert new.speed_rpm == pytest.approx(old.speed_rpm, rel=1e-9)
        assert new.mesh_energy_fraction == pytest.approx(old.mesh_energy_fraction, abs=1e-9)
        assert new.damping_ratio == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize('flank', geo.FLANKS)
def test_campbell_criticals_are_eigenvalues_at_the_mesh_order(article, flank):
    """At each critical speed the full model has a mode at h z_p Omega_c (second method)."""
    model = mdl.build_model(article, flank, '14dof')
    z_p = article.pinion.teeth
    items = mds.campbell_critical_speeds(model, z_p)
    assert len(items) > 50
    for c in items:
        assert c.flank == flank
        order = c.harmonic * z_p * c.speed_rad_s / (2.0 * math.pi)
        frequencies = _full_quadratic_frequencies(model, c.speed_rad_s)
        assert np.abs(frequencies - order).min() < 1e-7 * order
        assert c.frequency_hz == pytest.approx(order, rel=1e-7)
        assert 0.0 < c.damping_ratio < 0.2


def test_critical_damping_ratio_is_the_modes_own(article):
    """With modal damping every mode has zeta at rest: low-speed criticals carry it."""
    model = mdl.build_model(article, geo.FLANK_DRIVE, '14dof', 'modal')
    items = mds.campbell_critical_speeds(model, article.pinion.teeth, (0.0, 100.0))
    assert items
    for c in items:
        assert c.damping_ratio == pytest.approx(article.damping_ratio, rel=2e-3)
    # Element damping: each mode its own ratio (the mesh mode near 0.06, support ~0.02).
    element = mdl.build_model(article, geo.FLANK_DRIVE, '14dof', 'element')
    ratios = {c.damping_ratio for c in mds.campbell_critical_speeds(
        element, article.pinion.teeth, min_mesh_energy_fraction=0.01)}
    assert max(ratios) / min(ratios) > 2.0
