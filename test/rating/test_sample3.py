"""
ISO/TR 10300-30:2024 Annex C Sample 3, hypoid with the larger offset a = 31.75 mm.

Inputs and published results as transcribed in afuentesaz/AGMAStandards (ISO10300Calc),
config/rating/iso_tr_10300_30_sample3.yaml. The report's own Method B row does not hold
together (its K_v-B = 1.000 against N K + 1 = 1.049 from its N = 0.084 and K = 0.589), and
its stresses were computed with K_v = 1.000: the loaded stresses are checked here with
K_v = 1 given, the geometry and the factors from the data alone.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.rating.rate import stresses
from hypoid_testing.literature import rated_example
import pytest

pytestmark = pytest.mark.literature

# Trace symbol -> published value; angles in degrees. Within 1 %.
PUBLISHED = {
    'd_v1': 56.448, 'd_v2': 325.506, 'beta_v': 33.0, 'alpha_vet': 23.460, 'm_vt': 4.803,
    'z_v1': 11.754, 'z_v2': 67.776, 'u_v': 5.766, 'a_v': 190.977, 'beta_vb': 30.783,
    'd_va1': 68.129, 'd_va2': 329.936, 'd_vb1': 51.782, 'p_vet': 13.841,
    'g_v_alpha': 16.280, 'eps_v_alpha': 1.176, 'b_v_eff': 19.981, 'b_v': 23.507,
    'eps_v_beta': 0.860, 'eps_v_gamma': 2.036, 'z_vn1': 18.988, 'z_vn2': 109.492,
    'd_van1': 88.162, 'd_vbn1': 71.868, 'beta_B': 12.523, 'rho_t': 14.703,
    'rho_rel': 14.012, 'l_bm': 21.377,
    'F_mt1': 9754.6, 'F_vmt': 11567.5, 'v_mt': 12.078, 'v_mt2': 9.150, 'K_H-beta': 1.65,
    'K_F0': 1.011, 'K_F-beta': 1.633, 'a_rel': 0.433, 'K_H-alpha': 1.000,
    'Z_M-B': 0.937, 'Z_E': 191.646, 'Z_L': 0.966, 'Z_R': 1.009, 'Z_LS': 0.961,
    'Z_hyp': 0.829, 'F_n': 14339.0, 'sigma_H0': 1194.5,
    'Y_eps': 0.662, 'Y_Fa1': 2.102, 'Y_Sa1': 1.988, 'q_s1': 3.636, 'Y_BS': 1.014,
    'Y_R-relT': 1.002, 'Y_delta-relT1': 1.010, 'sigma_FP1': 1011.5, 'Y_Fa2': 2.586,
    'Y_Sa2': 1.677, 'q_s2': 2.118, 'Y_delta-relT2': 0.996, 'sigma_FP2': 997.9,
}
# With K_v = 1 as the report: sigma_H within 1 %; the root stresses carry Y_LS = Z_LS^2,
# twice Z_LS's +0.7 % (the contact lines of Table A.2 for eps_v-beta < 1 are placed as for
# eps_v-beta >= 1, docs/rating.md section 3), so within 1.5 %.
LOADED = {'sigma_H_MPa': (1609.2, 0.01), 'sigma_F1_MPa': (568.9, 0.015),
          'sigma_F2_MPa': (590.5, 0.015)}


@pytest.fixture(scope='module')
def example():
    return rated_example('iso_tr_10300_30_sample3.yaml')


@pytest.mark.parametrize('symbol', sorted(PUBLISHED))
def test_published_value_within_one_percent(example, symbol):
    assert example[2][symbol] == pytest.approx(PUBLISHED[symbol], rel=0.01)


@pytest.mark.parametrize('key', sorted(LOADED))
def test_published_stress_at_the_reports_dynamic_factor(example, key):
    data, summary, _ = example
    published, rel = LOADED[key]
    assert stresses(data, summary['F_mt1_N'], K_v=1.0)[key] == pytest.approx(published, rel=rel)
