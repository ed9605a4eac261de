"""
Face and transverse load factors of ISO 10300-1 (clauses 8 and 9), docs/rating.md section 5.

K_H-beta by Method C from the mounting factor, K_F-beta from it through the lengthwise
curvature factor, K_H-alpha = K_F-alpha by Method B.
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

# K_H-beta-be, ISO 10300-1 Table 4: rows by contact-pattern check, columns by mounting.
_MOUNTING_FACTOR = {
    'full_load': {'both_straddle': 1.00, 'one_cantilever': 1.00, 'both_cantilever': 1.00},
    'light_load': {'both_straddle': 1.05, 'one_cantilever': 1.10, 'both_cantilever': 1.25},
    'not_checked': {'both_straddle': 1.20, 'one_cantilever': 1.32, 'both_cantilever': 1.50},
}


def face_load_factors(data, vg, trace):
    """Return (K_H-beta, K_F-beta) by Method C (1:28, 1:32-1:35)."""
    t = trace.add
    trace.section('ISO 10300-1 clause 8: face load factor')
    be = t('K_H-beta-be', _MOUNTING_FACTOR[data.contact_pattern][data.mounting], '-',
           '1:Table 4', 'mounting factor ({}, {})'.format(data.mounting,
                                                          data.contact_pattern))
    k_h_beta = t('K_H-beta', 1.5 * be, '-', '1:28', 'face load factor, contact stress')
    beta_m2 = data.wheel.beta_m_rad
    if data.r_c0_mm >= vg.R_m2 or beta_m2 <= 0.0:
        k_f0 = 1.0
    else:
        q = t('q', 0.279 / math.log10(math.sin(beta_m2)), '-', '1:35', 'exponent')
        k_f0 = min(max(0.211 * (data.r_c0_mm / vg.R_m2) ** q + 0.789, 1.0), 1.15)
    k_f0 = t('K_F0', k_f0, '-', '1:33', 'lengthwise curvature factor, bending')
    return k_h_beta, t('K_F-beta', k_h_beta / k_f0, '-', '1:32',
                       'face load factor, root stress')


# Relative offset a_rel = 2 a / d_m2 beyond which the offset's lengthwise sliding has taken
# the transverse load factor down to 1 (1:40).
_A_REL_FULL = 0.1


def transverse_load_factor(vg, F_vmt_N, K_A, K_v, K_H_beta, f_p_eff_um, c_gamma, Z_LS,
                           a_rel, trace):
    """
    Return K_H-alpha = K_F-alpha by Method B (1:40, 1:46-1:48).

    K*_H-alpha of the virtual cylindrical gears (1:46-1:48) is limited to [1, eps_v-gamma /
    (eps_v-alpha Z_LS^2)]; the relative offset ``a_rel`` = 2 a / d_m2 then blends it towards
    1, K_H-alpha = K* - (K* - 1) min(a_rel, 0.1) / 0.1 (1:40): without offset K_H-alpha = K*,
    from a_rel = 0.1 on 1.

    ``f_p_eff_um`` is f_pt - y_alpha (um), ``c_gamma`` the mesh stiffness (N/(mm um)).
    """
    t = trace.add
    trace.section('ISO 10300-1 clause 9: transverse load factor, Method B')
    F_mtH = t('F_mtH', F_vmt_N * K_A * K_v * K_H_beta, 'N', '1:47',
              'determinant tangential force')
    bracket = c_gamma * f_p_eff_um / (F_mtH / vg.b_v)
    e = vg.eps_v_gamma
    if e <= 2.0:
        value = 0.9 + 0.4 * e / 2.0 * bracket
    else:
        value = 0.9 + 0.4 * math.sqrt(2.0 * (e - 1.0) / e) * bracket
    upper = e / (vg.eps_v_alpha * Z_LS ** 2)
    star = t('K*_H-alpha', min(max(value, 1.0), upper), '-', '1:46',
             'transverse load factor of the virtual cylindrical gears')
    t('a_rel', a_rel, '-', '1:40', 'relative hypoid offset 2 a / d_m2')
    return t('K_H-alpha', star - (star - 1.0) * min(a_rel, _A_REL_FULL) / _A_REL_FULL, '-',
             '1:40', 'transverse load factor (= K_F-alpha)')
