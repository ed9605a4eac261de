"""
The bundled hypoid pair (45 mm offset): hypoid terms by hand, and agreement with the model.

The rating file config/rating/gear_pair_rating.yaml takes the geometry from the model's
config/gear_pair.yaml (entered once) with the model's ratio-identity choice applied: the
article's pinion mean diameter 57.5 mm violates z_2/z_1 = r_2 cos beta_m2 / (r_1 cos beta_m1)
(docs/theory.md 3.1), and with ``derive`` both use d_m1 = 2 r_2 cos beta_m2 z_1 /
(z_2 cos beta_m1) = 77.2231 mm. These tests hold the two to the same numbers, and the
model's static mesh force to the rating's normal force F_mt1 / (cos alpha_n cos beta_m1).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import replace
import math

from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics import config as model_config, geometry
from hypoid_ros.rating import load_rating_data, rate, RatingDataError, stresses
import pytest
import yaml

pytestmark = pytest.mark.unit

DEG = math.pi / 180.0


def _identity_pinion_diameter_mm(d_m2_mm, beta_m2_deg, beta_m1_deg=50.0, z_1=10, z_2=41):
    """d_m1 (mm) the hypoid ratio identity requires (docs/theory.md 3.1)."""
    return (d_m2_mm * math.cos(beta_m2_deg * DEG) * z_1
            / (z_2 * math.cos(beta_m1_deg * DEG)))


# 235 * 0.866025 * 10 / (41 * 0.642788): the article's wheel, the identity's pinion.
D_M1_MM = _identity_pinion_diameter_mm(235.0, 30.0)


@pytest.fixture(scope='module')
def data():
    return load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))


def _trace(data):
    summary, trace = rate(data)
    return summary, {entry.symbol: entry.value for entry in trace.entries}


def test_hypoid_virtual_gears_by_hand(data):
    _, v = _trace(data)
    # beta_m1 = 50 deg, beta_m2 = 30 deg: the virtual gears' helix angle is the mean.
    assert D_M1_MM == pytest.approx(77.2231, abs=1e-4)
    assert v['beta_v'] == pytest.approx(40.0 * DEG)
    # Offset angle in the pitch plane zeta_mp = beta_m1 - beta_m2 = 20 deg (ISO 23509).
    assert v['zeta_mp'] == pytest.approx(20.0 * DEG)
    # d_v = d_m / cos(delta): 77.2231 / cos 15 and 235 / cos 75 (1:A.1).
    assert v['d_v1'] == pytest.approx(79.9472, abs=1e-3)
    assert v['d_v2'] == pytest.approx(907.970, abs=1e-2)
    # z_v = d_v / m_vt, m_vt = 4.963804 / cos 40 = 6.479866 mm: 79.9472 / 6.479866 and
    # 907.970 / 6.479866. With the offset the virtual pinion is not z / cos(delta) = 10.353
    # teeth: the mean normal module is common to both members, the transverse section of
    # the virtual gears is that of the mean helix angle beta_v.
    assert v['z_v1'] == pytest.approx(12.3380, abs=1e-3)
    assert v['z_v2'] == pytest.approx(140.124, abs=1e-2)
    # rho_t: R_m1 = 77.2231 / (2 sin 15) = 149.184, R_m2 = 235 / (2 sin 75) = 121.645 mm;
    # tan beta_B = tan 40 sin 22.5 = 0.321110; cos50 cos30 / (cos 20 (cos22.5 tan22.5
    # + tan 20 * 0.321110)) = 0.556670 / (0.939693 * 0.499558) = 1.185841;
    # 1 / (1.185841 (1 / (149.184 tan 15) + 1 / (121.645 tan 75))) = 30.981.
    assert v['rho_t'] == pytest.approx(30.981, abs=2e-3)


def test_hypoid_forces_by_hand(data):
    summary, v = _trace(data)
    f_mt1 = 2000.0 * 100.0 / D_M1_MM
    assert summary['F_mt1_N'] == pytest.approx(2589.90, abs=0.01)
    # Offset: pinion and wheel spiral angles differ, so do their tangential forces; the
    # virtual gears carry F_mt1 cos(beta_v) / cos(beta_m1) = 2589.90 * 1.191754.
    assert v['F_mt2'] == pytest.approx(f_mt1 * 0.866025 / 0.642788, rel=1e-5)
    assert summary['F_vmt_N'] == pytest.approx(3086.52, abs=0.02)
    # F_n = 2589.90 / (cos 22.5 cos 50) = 2589.90 / 0.593858.
    assert summary['F_n_N'] == pytest.approx(4361.14, abs=0.02)


def test_limit_pressure_angle_splits_the_flanks(data):
    shifted = replace(data, alpha_lim_rad=2.0 * DEG)
    _, v = _trace(shifted)
    # alpha_eD = alpha_nD - alpha_lim, alpha_eC = alpha_nC + alpha_lim (ISO 23509).
    assert v['alpha_eD'] == pytest.approx(20.5 * DEG)
    assert v['alpha_eC'] == pytest.approx(24.5 * DEG)
    # 1/rho_t goes with 1 / (cos alpha_nD (tan alpha_nD - tan alpha_lim) + tan zeta_mp
    # tan beta_B), beta_B from alpha_eD (1:A.38, A.39).
    _, base = _trace(data)

    def bracket(alpha_lim, alpha_e):
        tan_b = math.tan(40.0 * DEG) * math.sin(alpha_e * DEG)
        return (math.cos(22.5 * DEG) * (math.tan(22.5 * DEG) - math.tan(alpha_lim * DEG))
                + math.tan(20.0 * DEG) * tan_b)

    ratio = bracket(2.0, 20.5) / bracket(0.0, 22.5)
    assert v['rho_t'] == pytest.approx(base['rho_t'] * ratio, rel=1e-12)


def test_method_b_with_the_article_inertias_by_hand(data):
    summary, v = _trace(replace(data, reduced_mass='inertias'))
    # m* = J / (b r^2 cos^2 alpha cos^2 delta): 0.05 / (30 * 0.0386115^2 * 0.853553
    # * cos^2 15) = 1.40377 and 0.80 / (30 * 0.1175^2 * 0.853553 * cos^2 75) = 33.7808 kg/mm,
    # m_red = 1.34777 kg/mm.
    assert v['m*_1'] == pytest.approx(1.40377, rel=1e-5)
    assert v['m*_2'] == pytest.approx(33.7808, rel=1e-5)
    assert v['m_red'] == pytest.approx(1.34777, rel=1e-5)
    # Line load 3086.52 / 24.382 = 127 N/mm >= 100: C_F = 1, c_gamma = 20 N/(mm um);
    # n_E1 = 30000 / (pi 10) sqrt(20 / 1.34777) = 3678.6 rpm.
    assert summary['n_E1_rpm'] == pytest.approx(3678.6, abs=0.5)
    solid, v_solid = _trace(data)
    # Solid virtual blanks: m* = pi rho d_v^2 / (8 cos^2 alpha), d_v = 79.9472 and
    # 907.970 mm: 0.0230837 and 2.97743 kg/mm, m_red = 0.0229061 kg/mm,
    # n_E1 = 30000 / (pi 10) sqrt(20 / 0.0229061) = 28217 rpm.
    assert v_solid['m_red'] == pytest.approx(0.0229061, rel=1e-5)
    assert solid['n_E1_rpm'] == pytest.approx(28217.0, abs=0.5)


def _model_as_used():
    """Return the bundled gear pair as given and with the model's ratio-identity choice."""
    given = model_config.load_gear_pair(share_path('config', 'gear_pair.yaml'))
    return given, geometry.resolve_ratio_identity(given, warn=False)[0]


def test_rating_and_model_files_carry_the_same_geometry(data):
    given, model = _model_as_used()
    # The file keeps the article's value; model and rating both use the derived one.
    assert given.ratio_identity == 'derive'
    assert 2e3 * given.pinion.mean_radius_m == pytest.approx(57.5)
    assert data.pinion.d_m_mm == pytest.approx(D_M1_MM, rel=1e-12)
    assert (data.z_1, data.z_2) == (model.pinion.teeth, model.gear.teeth)
    assert data.a_mm == pytest.approx(model.offset_m * 1e3)
    assert data.Sigma_rad == pytest.approx(model.shaft_angle_rad)
    assert data.T_1_N_m == pytest.approx(model.load_torque_n_m)
    assert data.B_ISO17485 == model.pinion.accuracy_grade == model.gear.accuracy_grade
    for ours, theirs in ((data.pinion, model.pinion), (data.wheel, model.gear)):
        assert ours.d_m_mm == pytest.approx(2e3 * theirs.mean_radius_m)
        assert ours.delta_rad == pytest.approx(theirs.pitch_cone_angle_rad)
        assert ours.beta_m_rad == pytest.approx(theirs.spiral_angle_rad)
        assert ours.J_kg_m2 == pytest.approx(theirs.polar_inertia_kg_m2)
        assert data.alpha_nD_rad == pytest.approx(theirs.pressure_angle_rad)
        assert data.b_mm == pytest.approx(theirs.face_width_m * 1e3)
        assert data.r_c0_mm == pytest.approx(theirs.cutter_diameter_m * 0.5e3)


def test_model_static_mesh_force_equals_rating_normal_force(data):
    _, model = _model_as_used()
    summary, _ = _trace(data)
    # 100 / (0.0386115 cos 22.5 cos 50) = 4361.14 N.
    assert float(geometry.static_mesh_force(model, 100.0)) == pytest.approx(4361.14, abs=0.01)
    for torque in (model.load_torque_n_m, 37.0, 400.0):
        f_model = float(geometry.static_mesh_force(model, torque))
        f_mt1 = 2000.0 * torque / data.pinion.d_m_mm
        f_n = f_mt1 / (math.cos(data.alpha_nD_rad) * math.cos(data.pinion.beta_m_rad))
        assert f_model == pytest.approx(f_n, rel=1e-12)
    assert summary['F_n_N'] == pytest.approx(
        float(geometry.static_mesh_force(model, model.load_torque_n_m)), rel=1e-12)


def test_stresses_for_a_given_force(data):
    summary, _ = _trace(data)
    same = stresses(data, summary['F_mt1_N'])
    for key in ('sigma_H_MPa', 'sigma_F1_MPa', 'sigma_F2_MPa', 'S_H', 'S_F1', 'S_F2'):
        assert same[key] == pytest.approx(summary[key], rel=1e-12)
    # A dynamic force with K_v = 1: the root stress per unit K_H-alpha is linear in the
    # force, the contact stress per sqrt(K_H-alpha) goes with its square root.
    one = stresses(data, 3000.0, K_v=1.0)
    two = stresses(data, 6000.0, K_v=1.0)
    assert two['sigma_F1_MPa'] / two['K_H_alpha'] == pytest.approx(
        2.0 * one['sigma_F1_MPa'] / one['K_H_alpha'], rel=1e-12)
    assert two['sigma_H_MPa'] / math.sqrt(two['K_H_alpha']) == pytest.approx(
        math.sqrt(2.0) * one['sigma_H_MPa'] / math.sqrt(one['K_H_alpha']), rel=1e-12)
    with pytest.raises(ValueError, match='F_mt1_N'):
        stresses(data, float('nan'))


def _linked_copy(tmp_path, edit_pair=None, edit_rating=None):
    """Copy the bundled gear pair and rating files into tmp_path, editing either."""
    with open(share_path('config', 'gear_pair.yaml'), encoding='utf-8') as stream:
        pair = yaml.safe_load(stream)
    with open(share_path('config', 'rating', 'gear_pair_rating.yaml'), encoding='utf-8') as s:
        rating = yaml.safe_load(s)
    (edit_pair or (lambda d: None))(pair)
    (edit_rating or (lambda d: None))(rating)
    (tmp_path / 'pair.yaml').write_text(yaml.safe_dump(pair), encoding='utf-8')
    rating['gear_pair'] = 'pair.yaml'
    (tmp_path / 'rating.yaml').write_text(yaml.safe_dump(rating), encoding='utf-8')
    return tmp_path / 'rating.yaml'


def test_geometry_comes_from_the_gear_pair_file(tmp_path):
    # The pinion's spiral angle: the derived d_m1 follows it and keeps the wheel's normal
    # module, so the rating file's module and depths stay consistent (test_consistency.py).
    def edit(pair):
        pair['pair']['load_torque_N_m'] = 250.0
        pair['pinion']['spiral_angle_deg'] = 48.0

    data = load_rating_data(_linked_copy(tmp_path, edit_pair=edit))
    assert data.T_1_N_m == 250.0
    assert data.pinion.beta_m_rad == pytest.approx(48.0 * DEG)
    # The derived pinion diameter follows the pinion's spiral angle: 74.1829 mm.
    d_m1 = _identity_pinion_diameter_mm(235.0, 30.0, beta_m1_deg=48.0)
    assert data.pinion.d_m_mm == pytest.approx(d_m1, rel=1e-12)
    summary, _ = rate(data)
    assert summary['F_mt1_N'] == pytest.approx(2000.0 * 250.0 / d_m1)
    assert summary['F_mt1_N'] == pytest.approx(6740.10, abs=0.01)


def test_geometry_given_twice_is_rejected(tmp_path):
    def edit(rating):
        rating['pinion']['d_m_mm'] = 60.0

    with pytest.raises(RatingDataError, match=r'pinion\.d_m_mm .*gear pair file'):
        load_rating_data(_linked_copy(tmp_path, edit_rating=edit))


def test_bad_gear_pair_file_names_its_field(tmp_path):
    def edit(pair):
        pair['pinion']['teeth'] = 2

    with pytest.raises(RatingDataError, match=r'pinion\.teeth'):
        load_rating_data(_linked_copy(tmp_path, edit_pair=edit))
