"""
ISO/TR 10300-30:2024 Annex B Sample 2, hypoid with offset a = 15 mm: published values.

Inputs and published results as transcribed in afuentesaz/AGMAStandards (ISO10300Calc),
config/rating/iso_tr_10300_30_sample2.yaml (what is taken as in Sample 1 is said there).
Every value within 1 %, K_v - 1 within 5 %.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_testing.literature import rated_example
import pytest

pytestmark = pytest.mark.literature

# Trace symbol -> published value; angles in degrees.
PUBLISHED = {
    # Virtual cylindrical gears (ISO 10300-1 Annex A).
    'eps_v_alpha': 1.010, 'eps_v_beta': 2.096, 'eps_v_gamma': 3.106, 'b_v_eff': 24.880,
    'b_v': 29.271, 'd_vb2': 342.334, 'p_vet': 10.329, 'g_v_alpha': 10.435,
    'z_vn1': 38.131, 'z_vn2': 255.605, 'beta_B': 18.459, 'rho_t': 19.924,
    'rho_rel': 17.926, 'l_bm': 13.397, 'alpha_eD': 20.0, 'alpha_eC': 20.0,
    # Forces, speeds and load factors (ISO 10300-1).
    'F_mt1': 9366.1, 'F_vmt': 10427.4, 'v_mt': 3.354, 'v_mt2': 2.759, 'K_H-beta': 1.65,
    'K_F0': 1.060, 'K_F-beta': 1.556, 'a_rel': 0.211, 'K_H-alpha': 1.000,
    # Contact (ISO 10300-2) and root (ISO 10300-3).
    'Z_M-B': 0.963, 'Z_E': 191.646, 'Z_L': 0.992, 'Z_R': 0.939, 'Z_hyp': 0.952,
    'F_n': 15298.7, 'Y_eps': 0.625, 'Y_Fa1': 2.047, 'Y_Sa1': 1.903, 'q_s1': 2.910,
    'Y_BS': 1.909, 'Y_R-relT': 0.972, 'Y_delta-relT1': 1.004, 'sigma_FP1': 936.4,
    'Y_Fa2': 2.403, 'Y_Sa2': 1.690, 'q_s2': 2.073, 'Y_delta-relT2': 0.996,
    'sigma_FP2': 929.0,
}


@pytest.fixture(scope='module')
def values():
    return rated_example('iso_tr_10300_30_sample2.yaml')[2]


@pytest.mark.parametrize('symbol', sorted(PUBLISHED))
def test_published_value_within_one_percent(values, symbol):
    assert values[symbol] == pytest.approx(PUBLISHED[symbol], rel=0.01)


def test_dynamic_increment_within_five_percent(values):
    # Published K_v = 1.016 by Method B: the increment 0.016 is what the method computes.
    assert values['K_v-B'] - 1.0 == pytest.approx(0.016, rel=0.05)


def test_offset_takes_the_transverse_load_factor_to_one(values):
    # a_rel = 0.211 lies beyond 0.1 (1:40): K_H-alpha = 1 whatever K*_H-alpha is.
    assert values['K*_H-alpha'] > 1.05 and values['K_H-alpha'] == pytest.approx(1.0, abs=1e-12)


def test_offset_angles_are_the_reports(values):
    assert values['zeta_mp'] == pytest.approx(11.390, abs=0.01)
    assert values['zeta_m'] == pytest.approx(10.603, abs=0.01)
