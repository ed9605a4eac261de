"""
Rating data must describe one gear pair: module, diameters, teeth, spiral angles, depths.

The bundled pair's geometry (config/gear_pair.yaml after ``ratio_identity: derive``):
d_m1 = 77.2231 mm, d_m2 = 235 mm, beta_m 50 / 30 deg, z 10 / 41, so both members give
m_mn = 235 cos 30 / 41 = 4.963804 mm; the ASSUMED proportions of the rating file scale
with it (docs/rating.md section 2).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.cli import rating as cli
from hypoid_ros.common.paths import share_path
from hypoid_ros.rating import load_rating_data, RatingDataError
from hypoid_ros.rating.consistency import relations, TOLERANCE
from hypoid_ros.rating.data import rating_data_from_dict
import pytest
import yaml

pytestmark = pytest.mark.unit

DEG = math.pi / 180.0
# 235 * 0.8660254 / 41 and 77.2231 * 0.6427876 / 10, by hand.
M_MN_MM = 4.963804
# The module the article's pinion diameter gives: 57.5 cos 50 / 10.
M_ARTICLE_PINION_MM = 3.696029
RATING = ('config', 'rating', 'gear_pair_rating.yaml')


def _yaml(*parts):
    with open(share_path(*parts), encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def _rating(raw):
    return rating_data_from_dict(raw, 'edited.yaml', share_path('config', 'rating'))


def _scaled(raw, factor):
    """Scale the module and every length the ASSUMED proportions tie to it."""
    raw['pair']['m_mn_mm'] *= factor
    for member in ('pinion', 'wheel'):
        for key in ('h_am_mm', 'h_fm_mm', 'rho_a0_mm'):
            raw[member][key] *= factor
    return raw


def test_module_by_hand():
    assert 235.0 * math.cos(30.0 * DEG) / 41 == pytest.approx(M_MN_MM, abs=1e-6)
    d_m1 = 235.0 * math.cos(30.0 * DEG) * 10 / (41 * math.cos(50.0 * DEG))
    assert d_m1 * math.cos(50.0 * DEG) / 10 == pytest.approx(M_MN_MM, abs=1e-6)
    assert 57.5 * math.cos(50.0 * DEG) / 10 == pytest.approx(M_ARTICLE_PINION_MM, abs=1e-6)


def test_bundled_data_hold_every_relation_and_their_stated_proportions():
    data = load_rating_data(share_path(*RATING))
    for relation in relations(data):
        assert relation.holds, relation
    m = data.m_mn_mm
    assert m == pytest.approx(M_MN_MM, abs=1e-4)
    p, w = data.pinion, data.wheel
    # The yaml's ASSUMED proportions, to the 0.001 mm the file is written to.
    for value, factor in ((p.h_am_mm, 1.35), (w.h_am_mm, 0.65), (p.h_fm_mm, 0.9),
                          (w.h_fm_mm, 1.6), (p.rho_a0_mm, 0.25), (w.rho_a0_mm, 0.25)):
        assert value == pytest.approx(factor * M_MN_MM, abs=5e-4)
    # ISO 17485 grade 6: f_pt = (0.003 d_m + 0.3 m_mn + 5) 2^((6-4)/2) um.
    for member in (p, w):
        f_pt = (0.003 * member.d_m_mm + 0.3 * M_MN_MM + 5.0) * 2.0
        assert member.f_pt_um == pytest.approx(f_pt, abs=5e-3)


def test_sample1_holds_every_relation():
    data = load_rating_data(share_path('config', 'rating', 'iso_tr_10300_30_sample1.yaml'))
    assert all(relation.holds for relation in relations(data))


def test_module_of_the_article_pinion_diameter_is_refused():
    raw = _yaml(*RATING)
    raw['pair']['m_mn_mm'] = 3.696
    with pytest.raises(RatingDataError, match=r'pair\.m_mn_mm = 3\.696: expected within '
                                              r'0\.5 % of the pinion normal module .*'
                                              r'= 4\.9638 mm'):
        _rating(raw)


@pytest.mark.parametrize('factor', [1.0 - 0.8 * TOLERANCE, 1.0 + 0.8 * TOLERANCE])
def test_module_within_the_tolerance_is_accepted(factor):
    assert _rating(_scaled(_yaml(*RATING), factor)).m_mn_mm == pytest.approx(
        factor * M_MN_MM, rel=2e-5)


@pytest.mark.parametrize('factor', [1.0 - 1.2 * TOLERANCE, 1.0 + 1.2 * TOLERANCE])
def test_module_beyond_the_tolerance_is_refused(factor):
    with pytest.raises(RatingDataError, match=r'pair\.m_mn_mm'):
        _rating(_scaled(_yaml(*RATING), factor))


def test_depths_left_at_another_module_are_refused():
    raw = _yaml(*RATING)
    raw['pinion'].update(h_am_mm=4.990, h_fm_mm=3.326)
    raw['wheel'].update(h_am_mm=2.402, h_fm_mm=5.914)
    # 4.990 against 2.402 + 0.7 x 4.9638 = 5.877 mm.
    with pytest.raises(RatingDataError, match=r'pinion\.h_am_mm = 4\.99: .*: 5\.8767 mm'):
        _rating(raw)


def test_dedendum_off_the_basic_crown_gear_is_refused():
    raw = _yaml(*RATING)
    # (1.25 + 0.35) 4.9638 = 7.942 mm; 1 % of m_mn more is beyond 0.5 %.
    raw['wheel']['h_fm_mm'] = 7.942 + 0.01 * M_MN_MM
    with pytest.raises(RatingDataError, match=r'wheel\.h_fm_mm = 7\.991638: .*: 7\.9421 mm'):
        _rating(raw)


def _linked(tmp_path, pair_edit, rating_edit=None):
    pair = _yaml('config', 'gear_pair.yaml')
    pair_edit(pair)
    rating = _yaml(*RATING)
    if rating_edit:
        rating_edit(rating)
    (tmp_path / 'pair.yaml').write_text(yaml.safe_dump(pair), encoding='utf-8')
    rating['gear_pair'] = 'pair.yaml'
    (tmp_path / 'rating.yaml').write_text(yaml.safe_dump(rating), encoding='utf-8')
    return tmp_path / 'rating.yaml'


def _keep(pair):
    pair['options']['ratio_identity'] = 'keep'


def test_kept_article_data_are_refused_by_the_ratio_identity(tmp_path):
    # keep: the rating is judged as used, i.e. with the article's d_m1 = 57.5 mm, whose
    # identity value 235 cos 30 / (57.5 cos 50) = 5.506 is 34 % off 41 / 10. Even with the
    # module and depths of that pinion the pair is refused: its wheel gives 4.964 mm.
    def article_module(rating):
        rating['pair']['m_mn_mm'] = 3.696

    refusal = (r'pinion\.d_m_mm = 57\.5: .*ratio identity .*4\.1000 .*= 5\.5063; '
               r'it requires d_m1 = 77\.2231 mm')
    for edit in (None, article_module):
        with pytest.raises(RatingDataError, match=refusal):
            load_rating_data(_linked(tmp_path, _keep, edit))


def test_kept_consistent_data_are_rated_as_given(tmp_path):
    d_m1 = 235.0 * math.cos(30.0 * DEG) * 10 / (41 * math.cos(50.0 * DEG))

    def consistent(pair):
        _keep(pair)
        pair['pinion']['pitch_diameter_mm'] = round(d_m1, 3)

    data = load_rating_data(_linked(tmp_path, consistent))
    assert data.pinion.d_m_mm == pytest.approx(77.223)


def test_rating_command_refuses_inconsistent_data_with_exit_2(tmp_path, capsys):
    raw = _yaml(*RATING)
    raw['pair']['m_mn_mm'] = 3.696
    raw['gear_pair'] = str(share_path('config', 'gear_pair.yaml'))
    path = tmp_path / 'rating.yaml'
    path.write_text(yaml.safe_dump(raw), encoding='utf-8')
    assert cli.main([str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert 'pair.m_mn_mm = 3.696' in err and '4.9638 mm' in err
