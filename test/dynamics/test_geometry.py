"""Ratio identity, line of action and static loads (validation 5, theory section 3)."""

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
import warnings

from hypoid_ros.common.conventions import flank_of
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.validation import linear as val
from hypoid_testing import groups
import numpy as np
import pytest

# The validation cases are computed once per process and shared with the validation report.
pytestmark = [pytest.mark.unit, groups.validation]

TORQUE = 100.0


@pytest.fixture(scope='module')
def derived(article):
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        return geo.resolve_ratio_identity(
            dataclasses.replace(article, ratio_identity='derive'))[0]


def test_ratio_identity_mismatch_of_the_article(article):
    p, g = article.pinion, article.gear
    check = geo.ratio_check(article)
    expected = (g.mean_radius_m * math.cos(g.spiral_angle_rad)
                / (p.mean_radius_m * math.cos(p.spiral_angle_rad)))
    assert check.teeth_ratio == pytest.approx(g.teeth / p.teeth, rel=1e-15)
    assert check.geometry_ratio == pytest.approx(expected, rel=1e-15)
    # The article's numbers: 5.51 against 4.10.
    assert round(check.geometry_ratio, 2) == 5.51
    assert round(check.teeth_ratio, 2) == 4.10
    assert check.mismatch_percent == pytest.approx(100.0 * (expected * p.teeth / g.teeth - 1))
    assert not check.consistent


def test_ratio_choice_keep_warns_and_keeps(article):
    kept = dataclasses.replace(article, ratio_identity='keep')
    with pytest.warns(geo.RatioIdentityWarning, match='data kept'):
        used, _ = geo.resolve_ratio_identity(kept)
    assert used.pinion.mean_radius_m == article.pinion.mean_radius_m


def test_bundled_pair_derives_the_pinion_radius_and_keeps_the_article_value(article):
    """Default geometry is consistent: r_p = r_g cos b_g z_p / (z_g cos b_p) = 38.61 mm."""
    assert article.ratio_identity == 'derive'
    # The article's value stays in the data (57.5 mm pitch diameter).
    assert article.pinion.mean_radius_m == pytest.approx(0.02875, rel=1e-15)
    with pytest.warns(geo.RatioIdentityWarning, match='pinion mean radius set to 38.612 mm'):
        used, check = geo.resolve_ratio_identity(article)
    by_hand = 0.1175 * math.cos(math.radians(30.0)) * 10 / (41 * math.cos(math.radians(50.0)))
    assert used.pinion.mean_radius_m == pytest.approx(by_hand, rel=1e-12)
    assert round(by_hand * 1e3, 2) == 38.61
    assert check.pinion_radius_from_identity_m == pytest.approx(by_hand, rel=1e-12)
    # Power balance holds for the model the analysis builds by default.
    assert val.power_ratio(used) == pytest.approx(1.0, rel=1e-10)


def test_ratio_choice_derive_satisfies_identity(article, derived):
    check = geo.ratio_check(derived)
    assert abs(check.mismatch_percent) < 1e-12
    assert derived.pinion.mean_radius_m != article.pinion.mean_radius_m


@pytest.mark.parametrize('flank', geo.FLANKS)
def test_line_of_action_is_a_unit_normal_with_article_split(article, flank):
    g = geo.mesh_geometry(article, flank)
    assert np.linalg.norm(g.n) == pytest.approx(1.0, abs=1e-15)
    # Frames are orthonormal; shaft angle exactly 90 deg.
    for frame in (g.frame_pinion, g.frame_gear):
        assert np.allclose(frame @ frame.T, np.eye(3), atol=1e-15)
    assert abs(g.frame_pinion[2] @ g.frame_gear[2]) < 1e-15
    force = float(geo.static_mesh_force(article, TORQUE))
    for name, member in (('pinion', article.pinion), ('gear', article.gear)):
        parts = geo.member_forces(g, name, force)
        t, r, a = geo.article_split(member, force)
        assert parts.tooth_tangential == pytest.approx(t, rel=1e-12)
        assert parts.tooth_radial == pytest.approx(r, rel=1e-12)
        assert abs(parts.tooth_axial) == pytest.approx(a, rel=1e-12)
    # The pinion's axial part changes sign with the flank and the hand: the split the
    # surface stores for pinion_mesh_force.
    for hand in (1, -1):
        pair = dataclasses.replace(article, spiral_sign=hand)
        parts = geo.member_forces(geo.mesh_geometry(pair, flank), 'pinion', force)
        assert (parts.tooth_tangential, parts.tooth_radial, parts.tooth_axial) == (
            pytest.approx(geo.pinion_flank_split(pair, force, flank), rel=1e-12))
        assert math.copysign(1.0, parts.tooth_axial) == hand * (
            1.0 if flank == geo.FLANK_DRIVE else -1.0)
    # lambda . axis are the spin radii r cos(a) cos(b), signed by the flank.
    side = 1.0 if flank == geo.FLANK_DRIVE else -1.0
    p = article.pinion
    assert g.pinion_spin_radius_m == pytest.approx(
        side * p.mean_radius_m * math.cos(p.pressure_angle_rad) * math.cos(p.spiral_angle_rad),
        rel=1e-12)


@pytest.mark.parametrize('flank', geo.FLANKS)
def test_bearing_frame_components_follow_pitch_cone_rotation(article, flank):
    g = geo.mesh_geometry(article, flank)
    force = float(geo.static_mesh_force(article, TORQUE))
    sign = article.spiral_sign * (1 if flank == geo.FLANK_DRIVE else -1)
    pinion = geo.member_forces(g, 'pinion', force)
    radial, axial = geo.gleason_bearing_forces(article.pinion,
                                               article.pinion.pitch_cone_angle_rad,
                                               force, sign)
    assert pinion.bearing_radial == pytest.approx(radial, rel=1e-12)
    assert pinion.bearing_axial == pytest.approx(axial, rel=1e-12)
    # The gear's spiral thrust has the opposite sign; its cone angle is the one used.
    gear = geo.member_forces(g, 'gear', force)
    radial, axial = geo.gleason_bearing_forces(article.gear, g.gear_pitch_cone_used_rad,
                                               force, -sign)
    assert gear.bearing_radial == pytest.approx(radial, rel=1e-12)
    assert gear.bearing_axial == pytest.approx(axial, rel=1e-12)
    # Drive thrusts the pinion away from its apex (the configured convention).
    if flank == geo.FLANK_DRIVE:
        assert pinion.bearing_axial > 0.0


def test_static_force_of_the_article_pair(article):
    p = article.pinion
    arm = p.mean_radius_m * math.cos(p.pressure_angle_rad) * math.cos(p.spiral_angle_rad)
    force = geo.static_mesh_force(article, [TORQUE, -TORQUE, 0.0])
    assert force == pytest.approx([TORQUE / arm, TORQUE / arm, 0.0], rel=1e-15)
    # The tangential part is the torque over the mean radius.
    t, _, _ = geo.article_split(p, force[0])
    assert t == pytest.approx(TORQUE / p.mean_radius_m, rel=1e-12)


@pytest.mark.parametrize('dof_model', val.STATIC_DOF_MODELS)
@pytest.mark.parametrize('flank', geo.FLANKS)
def test_static_solution_equal_and_opposite_forces(article, dof_model, flank):
    force = val.static_mesh_force(dof_model, flank, article)
    assert force.tolerance == 1e-10
    assert force.measured <= force.tolerance
    # Eq. 3.6 by hand with the derived pinion radius (the bundled pair's default).
    r_p = 0.1175 * math.cos(math.radians(30.0)) * 10 / (41 * math.cos(math.radians(50.0)))
    by_hand = TORQUE / (r_p * math.cos(math.radians(22.5)) * math.cos(math.radians(50.0)))
    assert round(by_hand, 1) == 4361.1
    assert force.detail('force N') == pytest.approx(by_hand, rel=1e-10)
    # Each body's supports carry exactly the mesh force acting on it.
    balance = val.static_support_balance(dof_model, flank, article)
    assert balance.tolerance == 1e-9
    assert balance.measured <= balance.tolerance
    assert force.passed and balance.passed


def test_power_balance_when_geometry_is_consistent(derived):
    result = val.power_balance_consistent(derived)
    assert result.tolerance == 1e-10
    assert result.measured <= result.tolerance
    assert val.power_ratio(derived) == pytest.approx(1.0, rel=1e-10)
    assert result.passed


def test_power_imbalance_of_the_article_data_equals_the_identity_mismatch(article):
    check = geo.ratio_check(article)
    result = val.power_imbalance_of_the_data(article)
    assert result.tolerance == 1e-10
    assert result.measured <= result.tolerance
    assert result.detail('power ratio') == pytest.approx(
        check.geometry_ratio / check.teeth_ratio, rel=1e-10)
    # The imbalance is real (about 34 %), not a ratio of one against one.
    assert abs(result.detail('power ratio') - 1.0) > 0.1
    assert result.passed


def test_flank_from_torque_relative_to_speed():
    flank = flank_of(np.array([10.0, 10.0, -10.0, -10.0, 5.0]),
                     np.array([100.0, -100.0, 100.0, -100.0, 0.0]))
    assert list(flank) == ['drive', 'coast', 'coast', 'drive', 'none']
    # At rest the torque's sign alone decides, whichever zero the speed is.
    assert flank_of(0.0, 5.0) == 'drive' and flank_of(-0.0, 5.0) == 'drive'
    assert flank_of(-0.0, -5.0) == 'coast' and flank_of(3.0, -0.0) == 'none'
