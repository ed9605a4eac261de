"""Modal identities, energy fractions, critical speeds, 14dof vs 10dof (theory 5)."""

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

from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics import modes as mds
from hypoid_ros.validation import linear as val
from hypoid_testing import groups
import numpy as np
import pytest

# The validation cases are computed once per process and shared with the validation report.
pytestmark = [pytest.mark.unit, groups.validation]


@pytest.mark.parametrize('dof_model', val.MODAL_DOF_MODELS)
def test_modal_identities(article, dof_model):
    orthonormal = val.modal_mass_orthonormality(dof_model, article)
    assert orthonormal.detail('complete basis')
    assert orthonormal.tolerance == 1e-12
    assert orthonormal.measured < orthonormal.tolerance
    inverse = val.modal_inverse_mass(dof_model, article)
    assert inverse.tolerance == 1e-10
    assert inverse.measured < inverse.tolerance
    # K Phi = M Phi diag(w^2), and the rigid mode has zero stiffness.
    eigen = val.modal_eigen_equation(dof_model, article)
    assert eigen.tolerance == 1e-8
    assert eigen.measured < eigen.tolerance
    rigid = val.modal_rigid_mode(dof_model, article)
    assert rigid.tolerance == 1e-9
    assert rigid.measured < rigid.tolerance
    assert rigid.detail('lowest elastic frequency Hz') > 1.0
    assert all(r.passed for r in (orthonormal, inverse, eigen, rigid))


def test_modal_sum_equals_direct_solve_with_proportional_damping(article):
    result = val.modal_sum_vs_direct(article)
    assert len(result.detail('errors')) == 4
    assert result.tolerance == 1e-9
    assert all(error < 1e-9 for error in result.detail('errors'))
    assert result.measured < result.tolerance
    assert result.passed


def test_modal_damping_gives_each_elastic_mode_the_ratio(article):
    model = mdl.build_model(article, 'drive', '14dof', 'modal')
    modes = mds.modes(model)
    generalised = modes.shapes.T @ model.damping @ modes.shapes
    expected = np.diag(2.0 * model.damping_ratio * modes.omegas_rad_s)
    assert np.abs(generalised - expected).max() < 1e-9 * expected.max()


def test_energy_fractions_and_labels(article):
    model = mdl.build_model(article, 'drive', '14dof')
    modes = mds.modes(model)
    total = sum(modes.energy.values())
    assert np.allclose(total, 1.0, atol=1e-12)
    for fractions in modes.energy.values():
        assert fractions.min() > -1e-12 and fractions.max() < 1.0 + 1e-12
    for r, label in enumerate(modes.labels):
        dominant = max(modes.energy, key=lambda g: modes.energy[g][r])
        assert label.startswith(mds._GROUP_LABELS[dominant])


def test_single_torsional_dof_frequency(article):
    model = mdl.build_model(article, 'drive', '2dof')
    modes = mds.modes(model)
    p, g = article.pinion, article.gear
    lam_p = p.mean_radius_m * math.cos(p.pressure_angle_rad) * math.cos(p.spiral_angle_rad)
    lam_g = g.mean_radius_m * math.cos(g.pressure_angle_rad) * math.cos(g.spiral_angle_rad)
    m_e = 1.0 / (lam_p ** 2 / p.polar_inertia_kg_m2 + lam_g ** 2 / g.polar_inertia_kg_m2)
    assert modes.count == 1
    assert modes.omegas_rad_s[0] == pytest.approx(
        math.sqrt(article.mesh_stiffness_n_per_m / m_e), rel=1e-12)


def test_critical_speeds(article):
    modes = mds.modes(mdl.build_model(article, 'drive', '14dof'))
    items = mds.critical_speeds(modes, article.pinion.teeth, (0.0, 10000.0), range(1, 11))
    assert items, 'expected critical speeds below 10,000 rpm'
    assert [i.speed_rpm for i in items] == sorted(i.speed_rpm for i in items)
    for item in items:
        f = modes.frequencies_hz[item.mode_index]
        assert item.speed_rpm == pytest.approx(60.0 * f / (article.pinion.teeth * item.harmonic))
        assert item.speed_rad_s == pytest.approx(item.speed_rpm * math.pi / 30.0)
        assert 0.0 <= item.speed_rpm <= 10000.0
        assert item.mode_label == modes.labels[item.mode_index]
    count = sum(1 for f in modes.frequencies_hz for h in range(1, 11)
                if 60.0 * f / (article.pinion.teeth * h) <= 10000.0)
    assert len(items) == count


def test_14dof_tends_to_10dof_when_tilt_is_locked(article):
    # Very long bearing spans make the tilt springs rigid: the 14-DOF model must approach
    # the 10-DOF model (which has no tilt DOFs at all).
    stiff = dataclasses.replace(
        article,
        pinion=dataclasses.replace(article.pinion, bearing_span_m=1.0e3),
        gear=dataclasses.replace(article.gear, bearing_span_m=1.0e3))
    f14 = mds.modes(mdl.build_model(stiff, 'drive', '14dof')).frequencies_hz
    f10 = mds.modes(mdl.build_model(stiff, 'drive', '10dof')).frequencies_hz
    assert len(f14) == 13 and len(f10) == 9
    assert f14[:9] == pytest.approx(f10, rel=1e-4)
    assert f14[9] > 100.0 * f10[-1]


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_static_force_identical_across_dof_models(article, flank):
    torque = 100.0 if flank == 'drive' else -100.0
    forces = []
    for dof_model in ('14dof', '10dof', '2dof'):
        model = mdl.build_model(article, flank, dof_model)
        forces.append(model.mesh_stiffness * model.h @ mdl.static_solution(model, torque))
    assert forces == pytest.approx([forces[0]] * 3, rel=1e-10)
