"""The standards' K_v over speed agree with the single-speed rating at every speed."""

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
from hypoid_ros.rating.speed_curves import (
    AGMA, ISO_B_INERTIA, ISO_B_SOLID, ISO_C, kv_over_speed, resonance_speeds_rpm)
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def data():
    return load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))


@pytest.mark.parametrize('rpm', [1000.0, 2000.0, 5000.0, 8000.0, 10000.0])
def test_curves_match_the_rating_at_each_speed(data, rpm):
    curves = kv_over_speed(data, np.array([rpm]))
    solid, _ = rate(replace(data, n_1_rpm=rpm))
    inertias, _ = rate(replace(data, n_1_rpm=rpm, reduced_mass='inertias'))
    assert curves[ISO_B_SOLID][0] == pytest.approx(solid['K_v_method_b'], rel=1e-12)
    assert curves[ISO_B_INERTIA][0] == pytest.approx(inertias['K_v_method_b'], rel=1e-12)
    assert curves[ISO_C][0] == pytest.approx(solid['K_v_method_c'], rel=1e-12)
    assert curves[AGMA][0] == pytest.approx(solid['K_v_agma'], rel=1e-12)


def test_torque_enters_method_b_only(data):
    rpm = np.array([3000.0, 9000.0])
    light, heavy = kv_over_speed(data, rpm, 50.0), kv_over_speed(data, rpm, 400.0)
    # The pitch-deviation term of K is per unit load: a lighter load gives a larger K_v.
    assert np.all(light[ISO_B_SOLID] > heavy[ISO_B_SOLID])
    np.testing.assert_array_equal(light[ISO_C], heavy[ISO_C])


def test_article_inertias_lower_the_resonance_by_their_mass_ratios(data):
    # n_E1 goes with 1 / sqrt(m_red), and each member's m* with its polar inertia over
    # r^2: the article's inertias are k_i = J_i / J_solid,i times those of solid blanks
    # (J_solid = pi rho b d^4 / 32), so m_red grows by a factor between min k_i and max k_i
    # and the resonance speed falls by one between their square roots.
    def solid_inertia_kg_m2(member):
        d_m = member.d_m_mm * 1e-3
        return math.pi * data.rho_kg_per_mm3 * 1e9 * data.b_mm * 1e-3 * d_m ** 4 / 32.0

    k = [m.J_kg_m2 / solid_inertia_kg_m2(m) for m in (data.pinion, data.wheel)]
    # Pinion d_m1 = 77.22 mm (the model's derived radius): 0.05 / 8.222e-4 = 60.8;
    # wheel d_m2 = 235 mm: 0.80 / 0.07051 = 11.3.
    assert k == pytest.approx([60.81, 11.35], abs=0.01)
    speeds = resonance_speeds_rpm(data)
    drop = speeds[ISO_B_SOLID] / speeds[ISO_B_INERTIA]
    assert math.sqrt(min(k)) < drop < math.sqrt(max(k))


def test_absent_data_leave_curves_out(data):
    bare = replace(data, B_ISO17485=None, Q_v_AGMA=None,
                   pinion=replace(data.pinion, J_kg_m2=None))
    assert list(kv_over_speed(bare, np.array([1000.0]))) == [ISO_B_SOLID]
