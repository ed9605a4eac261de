"""
Virtual cylindrical gears of ISO 10300-1 Annex A (Method B1), docs/rating.md section 3.

The bevel or hypoid pair is replaced at its mean point by a cylindrical pair in the
transverse section of the mean helix angle beta_v = (beta_m1 + beta_m2) / 2. Lengths in mm,
angles in rad. Hypoid offset enters through the offset angles zeta_mp (= beta_m1 - beta_m2)
and zeta_m, which project the wheel's face width into the virtual gears' (A.19-A.22) and
incline their zone of action (A.35), the effective pressure angles alpha_eD = alpha_nD -
alpha_lim, alpha_eC = alpha_nC + alpha_lim, and the relative curvature (A.39);
docs/rating.md section 3 derives each.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class VirtualGears:
    """Virtual cylindrical gear pair, mm and rad (ISO 10300-1 Annex A symbols)."""

    d_v1: float
    d_v2: float
    a_v: float
    beta_v: float
    alpha_eD: float
    alpha_eC: float
    alpha_vet: float
    m_vt: float
    z_v1: float
    z_v2: float
    u_v: float
    beta_vb: float
    d_va1: float
    d_va2: float
    d_vb1: float
    d_vb2: float
    p_vet: float
    g_v_alpha: float
    eps_v_alpha: float
    b_v: float
    b_v_eff: float
    eps_v_beta: float
    gamma: float
    eps_v_gamma: float
    R_m1: float
    R_m2: float
    rho_t: float
    beta_B: float
    rho_rel: float
    z_vn1: float
    z_vn2: float
    d_van1: float
    d_van2: float
    d_vbn1: float
    d_vbn2: float
    f_max: float


def virtual_gears(data, trace):
    """Compute the virtual cylindrical gears (ISO 10300-1 Annex A) and trace each value."""
    p, w = data.pinion, data.wheel
    t = trace.add
    m = data.m_mn_mm
    trace.section('ISO 10300-1 Annex A: virtual cylindrical gears')
    beta_v = t('beta_v', (p.beta_m_rad + w.beta_m_rad) / 2.0, 'rad', '1:A.8',
               'helix angle of the virtual gears')
    # Each member's pitch cone is developed at the mean point into its back cone (Tredgold):
    # d_v = d_m / cos(delta) for any offset, and the tooth numbers follow from the common
    # transverse module, z_v = d_v / m_vt (A.1, A.13-A.15); without offset z_v = z / cos(delta).
    d_v1 = t('d_v1', p.d_m_mm / math.cos(p.delta_rad), 'mm', '1:A.1',
             'reference diameter, virtual pinion')
    d_v2 = t('d_v2', w.d_m_mm / math.cos(w.delta_rad), 'mm', '1:A.1',
             'reference diameter, virtual wheel')
    a_v = t('a_v', (d_v1 + d_v2) / 2.0, 'mm', '1:A.5', 'centre distance of the virtual pair')
    alpha_eD = t('alpha_eD', data.alpha_eD_rad, 'rad', '1:A.10',
                 'effective pressure angle, drive flank (alpha_nD - alpha_lim)')
    alpha_eC = t('alpha_eC', data.alpha_eC_rad, 'rad', '1:A.10',
                 'effective pressure angle, coast flank (alpha_nC + alpha_lim)')
    alpha_vet = t('alpha_vet', math.atan(math.tan(alpha_eD) / math.cos(beta_v)), 'rad',
                  '1:A.10', 'transverse pressure angle of the virtual gears (drive)')
    d_vb1 = t('d_vb1', d_v1 * math.cos(alpha_vet), 'mm', '1:A.9', 'base diameter, pinion')
    d_vb2 = t('d_vb2', d_v2 * math.cos(alpha_vet), 'mm', '1:A.9', 'base diameter, wheel')
    m_vt = t('m_vt', m / math.cos(beta_v), 'mm', '1:A.13', 'transverse module')
    z_v1 = t('z_v1', d_v1 / m_vt, '-', '1:A.14', 'number of teeth, virtual pinion')
    z_v2 = t('z_v2', d_v2 / m_vt, '-', '1:A.15', 'number of teeth, virtual wheel')
    u_v = t('u_v', z_v2 / z_v1, '-', '1:A.15', 'ratio of the virtual gears')
    beta_vb = t('beta_vb', math.asin(math.sin(beta_v) * math.cos(alpha_eD)), 'rad', '1:A.16',
                'helix angle at the base circle')
    d_va1 = t('d_va1', d_v1 + 2.0 * p.h_am_mm, 'mm', '1:A.6', 'tip diameter, pinion')
    d_va2 = t('d_va2', d_v2 + 2.0 * w.h_am_mm, 'mm', '1:A.6', 'tip diameter, wheel')
    p_vet = t('p_vet', math.pi * m * math.cos(alpha_vet) / math.cos(beta_v), 'mm', '1:A.17',
              'transverse base pitch')
    g_v_alpha = t('g_v_alpha', 0.5 * (
        math.sqrt(d_va1 ** 2 - d_vb1 ** 2) - d_v1 * math.sin(alpha_vet)
        + math.sqrt(d_va2 ** 2 - d_vb2 ** 2) - d_v2 * math.sin(alpha_vet)),
        'mm', '1:A.18', 'length of the path of contact')
    eps_v_alpha = t('eps_v_alpha', g_v_alpha / p_vet, '-', '1:A.23', 'transverse contact ratio')
    t('zeta_mp', data.zeta_mp_rad, 'rad', '23509:72', 'offset angle in the pitch plane '
      '(beta_m1 - beta_m2)')
    t('zeta_m', data.zeta_m_rad, 'rad', '23509:71', 'offset angle in the axial plane')
    half = data.zeta_mp_rad / 2.0
    theta_mp = t('theta_mp', math.atan(math.sin(w.delta_rad) * math.tan(data.zeta_m_rad)),
                 'rad', '1:A.21', 'auxiliary angle for the virtual face width')
    gamma_p = t("gamma'", theta_mp - half, 'rad', '1:A.20',
                'projected auxiliary angle for the length of contact lines')
    b2_eff = data.b_eff_to_b * data.b_mm
    # The wheel's effective face width lies along the wheel's tooth trace; the virtual gears'
    # lies along the mean trace, zeta_mp / 2 from both members' (A.19).
    b_v_eff = t('b_v_eff', (b2_eff / math.cos(half) - g_v_alpha * math.cos(alpha_vet)
                            * math.tan(half)) / (1.0 - math.tan(gamma_p) * math.tan(half)),
                'mm', '1:A.19', 'effective face width of the virtual gears')
    b_v = t('b_v', data.b_mm * b_v_eff / b2_eff, 'mm', '1:A.22',
            'face width of the virtual gears')
    gamma = t('gamma', math.atan(math.tan(gamma_p) / math.cos(alpha_vet)), 'rad', '1:A.35',
              'auxiliary angle for the length of contact lines')
    eps_v_beta = t('eps_v_beta', b_v_eff * math.sin(beta_v) / (math.pi * m), '-', '1:A.24',
                   'face contact ratio')
    eps_v_gamma = t('eps_v_gamma', eps_v_alpha + eps_v_beta, '-', '1:A.25',
                    'virtual contact ratio')
    R_m1 = t('R_m1', p.d_m_mm / (2.0 * math.sin(p.delta_rad)), 'mm', '-',
             'mean cone distance, pinion')
    R_m2 = t('R_m2', w.d_m_mm / (2.0 * math.sin(w.delta_rad)), 'mm', '-',
             'mean cone distance, wheel')
    beta_B = t('beta_B', math.atan(math.tan(beta_v) * math.sin(alpha_eD)), 'rad', '1:A.38',
               'inclination of the contact line')
    curvature = (math.cos(p.beta_m_rad) * math.cos(w.beta_m_rad) / math.cos(data.zeta_mp_rad)
                 / (math.cos(data.alpha_nD_rad)
                    * (math.tan(data.alpha_nD_rad) - math.tan(data.alpha_lim_rad))
                    + math.tan(data.zeta_mp_rad) * math.tan(beta_B))
                 * (1.0 / (R_m1 * math.tan(p.delta_rad)) + 1.0 / (R_m2 * math.tan(w.delta_rad))))
    rho_t = t('rho_t', 1.0 / curvature, 'mm', '1:A.39',
              'relative curvature radius, normal section at the mean point (drive)')
    rho_rel = t('rho_rel', abs(rho_t) * math.cos(beta_B) ** 2, 'mm', '1:A.37',
                'relative curvature radius normal to the contact line')
    incline = math.tan(gamma) + math.tan(beta_vb)
    f_max = t('f_max', 0.5 * (g_v_alpha + b_v_eff * abs(incline)) * math.cos(beta_vb), 'mm',
              '1:A.33', 'largest distance of a contact line from the middle one')
    cos2 = math.cos(beta_vb) ** 2
    z_vn1 = t('z_vn1', z_v1 / (cos2 * math.cos(beta_v)), '-', '1:A.41',
              'teeth of the virtual pinion, normal section')
    z_vn2 = t('z_vn2', z_v2 / (cos2 * math.cos(beta_v)), '-', '1:A.42',
              'teeth of the virtual wheel, normal section')
    d_van1 = t('d_van1', z_vn1 * m + 2.0 * p.h_am_mm, 'mm', '1:A.44',
               'tip diameter, normal section, pinion')
    d_van2 = t('d_van2', z_vn2 * m + 2.0 * w.h_am_mm, 'mm', '1:A.44',
               'tip diameter, normal section, wheel')
    d_vbn1 = t('d_vbn1', z_vn1 * m * math.cos(alpha_eD), 'mm', '1:A.45',
               'base diameter, normal section, pinion')
    d_vbn2 = t('d_vbn2', z_vn2 * m * math.cos(alpha_eD), 'mm', '1:A.45',
               'base diameter, normal section, wheel')
    return VirtualGears(
        d_v1=d_v1, d_v2=d_v2, a_v=a_v, beta_v=beta_v, alpha_eD=alpha_eD, alpha_eC=alpha_eC,
        alpha_vet=alpha_vet, m_vt=m_vt, z_v1=z_v1, z_v2=z_v2, u_v=u_v, beta_vb=beta_vb,
        d_va1=d_va1, d_va2=d_va2, d_vb1=d_vb1, d_vb2=d_vb2, p_vet=p_vet, g_v_alpha=g_v_alpha,
        eps_v_alpha=eps_v_alpha, b_v=b_v, b_v_eff=b_v_eff, eps_v_beta=eps_v_beta, gamma=gamma,
        eps_v_gamma=eps_v_gamma, R_m1=R_m1, R_m2=R_m2, rho_t=rho_t, beta_B=beta_B,
        rho_rel=rho_rel, z_vn1=z_vn1, z_vn2=z_vn2, d_van1=d_van1, d_van2=d_van2,
        d_vbn1=d_vbn1, d_vbn2=d_vbn2, f_max=f_max)


def contact_line_length(vg, f):
    """
    Length l_b of the contact line at distance f (mm) from the middle one (1:A.26-A.36).

    l_b0 is the length of the middle contact line across the zone of action (width
    b_v,eff, length g_v-alpha, lines inclined at beta_vb, its tip and root edges inclined
    at the auxiliary angle gamma of A.35, which the offset gives): g_v-alpha / (cos beta_vb
    (tan gamma + tan beta_vb)) (A.29-A.32), at most b_v,eff / cos beta_vb; the elliptical
    contact pattern of A.36 shortens the lines towards the ends of the zone, which is how
    l_b depends on f (docs/rating.md section 3 states this reading).
    """
    beta = vg.beta_vb
    length0 = vg.b_v_eff / math.cos(beta)
    incline = math.tan(vg.gamma) + math.tan(beta)
    if incline > 1e-12:
        length0 = min(length0, vg.g_v_alpha / (math.cos(beta) * incline))
    ratio2 = (f / vg.f_max) ** 2 if vg.f_max > 0.0 else 0.0
    k = 1.0 - math.sqrt(vg.b_v_eff / vg.b_v)
    return length0 * (1.0 - math.sqrt(ratio2 + k * k * (1.0 - ratio2)))
