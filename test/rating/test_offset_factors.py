"""The offset's factors by their limits: K_H-alpha's blend (1:40) and Z_hyp (2:12)."""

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
from hypoid_ros.rating import load_rating_data, rate
import pytest

pytestmark = pytest.mark.unit


def _values(data):
    return {e.symbol: e.value for e in rate(data)[1].entries}


@pytest.fixture(scope='module')
def sample2():
    return load_rating_data(share_path('config', 'rating', 'iso_tr_10300_30_sample2.yaml'))


@pytest.mark.parametrize('a_rel', [0.0, 0.025, 0.05, 0.1, 0.3])
def test_transverse_load_factor_blends_linearly_to_one(sample2, a_rel):
    v = _values(replace(sample2, a_mm=a_rel * sample2.wheel.d_m_mm / 2.0))
    assert v['a_rel'] == pytest.approx(a_rel, rel=1e-12, abs=1e-15)
    star = v['K*_H-alpha']
    assert star > 1.1
    expected = star - (star - 1.0) * min(a_rel, 0.1) / 0.1
    assert v['K_H-alpha'] == pytest.approx(expected, rel=1e-12)


def test_hypoid_factor_is_one_without_lengthwise_sliding(sample2):
    # Equal spiral angles and members of one pitch-line speed component along the tooth
    # (v_mt1 sin beta_m1 = v_mt2 sin beta_m2): no sliding along the contact line, and the
    # formula's 1 + 0.3 * 0.15 is capped at 1.
    wheel = replace(sample2.wheel, beta_m_rad=sample2.pinion.beta_m_rad,
                    d_m_mm=sample2.pinion.d_m_mm * sample2.u)
    v = _values(replace(sample2, wheel=wheel, zeta_mp_rad=0.0, zeta_m_rad=0.0))
    assert v['v_g,par'] == pytest.approx(0.0, abs=1e-12)
    assert v['Z_hyp'] == 1.0


def test_hypoid_factor_by_hand(sample2):
    v = _values(sample2)
    v1 = math.pi * 53.384 * 1200.0 / 60000.0
    v2 = math.pi * 141.877 * 1200.0 / 42.0 * 13.0 / 60000.0
    b1, b2, a_n = math.radians(50.0), math.radians(38.610), math.radians(17.748)
    beta_b = v['beta_B']
    par = (v1 * math.sin(b1) - v2 * math.sin(b2)) * math.cos(beta_b)
    vert = (2.0 * v1 * math.cos(b1) * math.sin(a_n) * math.cos(beta_b)
            + (v1 * math.sin(b1) + v2 * math.sin(b2)) * math.sin(beta_b))
    assert v['Z_hyp'] == pytest.approx(1.0 - 0.3 * (par / vert - 0.15), rel=1e-12)
