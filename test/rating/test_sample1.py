"""
ISO/TR 10300-30:2024 Annex A Sample 1: every published intermediate within 1 %.

Spiral bevel pair without offset (z 14/39), inputs and published results as transcribed in
afuentesaz/AGMAStandards (ISO10300Calc), config/rating/iso_tr_10300_30_sample1.yaml.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.paths import share_path
from hypoid_ros.rating import load_rating_data, rate
from hypoid_ros.rating.contact import speed_factor
from hypoid_testing.literature import rated_example
import pytest

pytestmark = pytest.mark.literature

# Published results of Sample 1 (docs/rating.md section 10): trace symbol -> value.
# Angles in degrees (the trace holds radians).
PUBLISHED = {
    'd_v1': 58.350, 'd_v2': 452.804, 'beta_v': 35.0, 'alpha_vet': 23.957, 'm_vt': 3.923,
    'z_v1': 14.875, 'z_v2': 115.431, 'd_va1': 68.023, 'd_va2': 455.984, 'd_vb1': 53.323,
    'd_vb2': 413.796, 'g_v_alpha': 13.120, 'eps_v_alpha': 1.165, 'eps_v_beta': 1.227,
    'eps_v_gamma': 2.392, 'b_v_eff': 21.590, 'rho_rel': 12.459, 'z_vn1': 25.594,
    'z_vn2': 198.613, 'F_mt1': 10925.3, 'K_v-B': 1.020, 'K_H-beta': 1.650,
    'K_H-alpha': 1.161, 'Z_M-B': 0.916, 'Z_LS': 0.935, 'Z_E': 191.646, 'Z_L': 0.992,
    'Z_v': 0.974, 'Z_R': 0.930, 'F_n': 14193.3, 'sigma_H0': 1168.5, 'sigma_H': 1712.8,
    'Y_Fa1': 2.033, 'Y_Sa1': 2.022, 'sigma_F01': 316.5, 'sigma_F1': 680.1,
    'sigma_FP1': 942.0, 'S_F1': 1.385, 'Y_Fa2': 2.480, 'Y_Sa2': 1.706, 'sigma_F02': 325.9,
    'sigma_F2': 700.1, 'sigma_FP2': 929.8, 'S_F2': 1.328,
}


@pytest.fixture(scope='module')
def sample():
    _, summary, values = rated_example('iso_tr_10300_30_sample1.yaml')
    return summary, values


@pytest.mark.parametrize('symbol', sorted(PUBLISHED))
def test_published_value_within_one_percent(sample, symbol):
    _, values = sample
    assert values[symbol] == pytest.approx(PUBLISHED[symbol], rel=0.01)


def test_dynamic_increment_within_five_percent(sample):
    # K_v - 1 = 0.020 is what the dynamic factor adds; 1 % of K_v would hide half of it.
    _, values = sample
    assert values['K_v-B'] - 1.0 == pytest.approx(0.020, rel=0.05)


def test_sample1_stays_within_half_a_percent(sample):
    _, values = sample
    worst = max(abs(values[s] / PUBLISHED[s] - 1.0) for s in PUBLISHED if s != 'K_v-B')
    assert worst < 0.005


def test_summary_keys_carry_the_same_numbers(sample):
    summary, values = sample
    assert summary['K_v_method_b'] == pytest.approx(1.020, rel=0.01)
    assert summary['F_mt1_N'] == pytest.approx(10925.3, rel=1e-4)
    assert summary['sigma_H_MPa'] == values['sigma_H']
    assert summary['S_F1'] == values['S_F1'] and summary['S_F2'] == values['S_F2']
    # Sample 1 runs far below resonance.
    assert summary['speed_range'] == 'subcritical' and summary['N'] < 0.75
    # The data give no accuracy grade or Q_v: those two K_v are absent, not invented.
    assert summary['K_v_method_c'] is None and summary['K_v_agma'] is None


def test_published_life_factors_are_one_at_the_endurance_limit(sample):
    _, values = sample
    for symbol in ('Z_NT1', 'Z_NT2', 'Y_NT1', 'Y_NT2'):
        assert values[symbol] == 1.0


def test_speed_factor_at_the_rating_speed_is_the_published_one():
    data = load_rating_data(share_path('config', 'rating', 'iso_tr_10300_30_sample1.yaml'))
    # ISO/TR 10300-30:2024 Annex A, Sample 1: Z_v = 0.974.
    assert speed_factor(data, data.n_1_rpm) == pytest.approx(0.974, abs=6e-4)
    _, trace = rate(data)
    traced = {e.symbol: e.value for e in trace.entries}
    assert traced['Z_v'] == speed_factor(data, data.n_1_rpm)
