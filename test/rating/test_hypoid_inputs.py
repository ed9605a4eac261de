"""The hypoid inputs: taken or derived (ISO 23509), an inconsistent set refused by key."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
import math

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.paths import share_path
from hypoid_ros.rating import load_rating_data, RatingDataError
from hypoid_ros.rating.data import rating_data_from_dict
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def sample2():
    return safe_yaml.load_file(share_path('config', 'rating', 'iso_tr_10300_30_sample2.yaml'))


def _load(raw, **pair):
    raw = copy.deepcopy(raw)
    for key, value in pair.items():
        if value is None:
            raw['pair'].pop(key, None)
        else:
            raw['pair'][key] = value
    return rating_data_from_dict(raw, 'edited')


def test_left_out_quantities_are_derived_as_given(sample2):
    given = _load(sample2)
    derived = _load(sample2, zeta_mp_deg=None, zeta_m_deg=None, zeta_R_deg=None,
                    m_et2_mm=None, alpha_lim_deg=None, alpha_eC_deg=None)
    assert math.degrees(derived.zeta_mp_rad) == pytest.approx(11.390, abs=1e-9)
    # tan zeta_m = tan 11.390 sin 68.321 (Sigma = 90 deg) = 10.6033 deg, the report's 10.603.
    assert math.degrees(derived.zeta_m_rad) == pytest.approx(10.603, abs=2e-3)
    # alpha_lim from alpha_eD: 17.748 - 20 = -2.252 deg, so alpha_eC = 22.252 - 2.252 = 20.
    assert math.degrees(derived.alpha_lim_rad) == pytest.approx(-2.252, abs=1e-9)
    assert math.degrees(derived.alpha_eC_rad) == pytest.approx(20.0, abs=1e-9)
    assert derived.m_et2_mm == pytest.approx(170.0 / 42.0)
    assert derived.R_e2_mm == pytest.approx(170.0 / (2.0 * math.sin(math.radians(68.321))))
    assert derived.zeta_R_rad is None and given.zeta_R_rad is not None
    for name in ('zeta_mp_rad', 'zeta_m_rad', 'alpha_lim_rad', 'd_e2_mm'):
        assert getattr(derived, name) == pytest.approx(getattr(given, name), rel=1e-12)


@pytest.mark.parametrize('key, value', [
    ('zeta_mp_deg', 12.0), ('zeta_m_deg', 10.0), ('alpha_eD_deg', 20.5),
    ('alpha_eC_deg', 19.0), ('m_et2_mm', 4.2), ('R_e2_mm', 89.6)])
def test_a_contradicting_value_is_refused_by_its_key(sample2, key, value):
    with pytest.raises(RatingDataError, match=r'pair\.{} = {}'.format(key, value)):
        _load(sample2, **{key: value})


def test_one_outer_size_and_one_pressure_split_are_needed(sample2):
    with pytest.raises(RatingDataError, match=r'pair\.d_e2_mm'):
        _load(sample2, d_e2_mm=None, m_et2_mm=None)
    with pytest.raises(RatingDataError, match=r'pair\.alpha_lim_deg'):
        _load(sample2, alpha_lim_deg=None, alpha_eD_deg=None)


def test_no_offset_needs_equal_spiral_angles(sample2):
    raw = copy.deepcopy(sample2)
    for key in ('zeta_mp_deg', 'zeta_m_deg', 'zeta_R_deg'):
        raw['pair'].pop(key)
    raw['pair']['a_mm'] = 0.0
    with pytest.raises(RatingDataError, match=r'wheel\.beta_m_deg'):
        rating_data_from_dict(raw, 'no offset')


def test_unknown_keys_stay_rejected(sample2):
    with pytest.raises(RatingDataError, match=r'pair\.zeta_x_deg .*no such field'):
        _load(sample2, zeta_x_deg=1.0)


def test_bundled_pair_derives_its_offset_angles():
    data = load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))
    # beta_m1 = 50, beta_m2 = 30 deg: zeta_mp = 20 deg; tan zeta_m = tan 20 sin 75.
    assert math.degrees(data.zeta_mp_rad) == pytest.approx(20.0)
    assert math.tan(data.zeta_m_rad) == pytest.approx(
        math.tan(math.radians(20.0)) * math.sin(math.radians(75.0)), rel=1e-12)
