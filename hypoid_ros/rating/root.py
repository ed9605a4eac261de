"""
Tooth root stress of ISO 10300-3 Method B1 and its permissible value, docs/rating.md section 8.

sigma_F0 = F_vmt / (b_v m_mn) Y_Fa Y_Sa Y_eps Y_BS Y_LS (3:2) per member, sigma_F =
sigma_F0 K_A K_v K_F-beta K_F-alpha (3:1), sigma_FP = sigma_Flim Y_ST Y_NT Y_delta-relT
Y_R-relT Y_X (3:4), S_F = sigma_FP / sigma_F (3:5). The tooth form of generated gears is
found in the normal section of the virtual gears (3: 6.4.1.2). N/mm^2, N, mm.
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

from hypoid_ros.rating.life import y_nt

# Stress correction factor of the standard reference test gear (3: 6.2).
Y_ST = 2.0
# Slip-layer thickness rho' of case-hardened steel (3: Table 4), mm.
RHO_SLIP_CASE_HARDENED_MM = 0.003


@dataclass(frozen=True)
class ToothForm:
    """Tooth form of one member, normal section (mm, rad)."""

    theta: float
    s_Fn: float
    rho_F: float
    h_Fa: float
    alpha_Fan: float
    Y_Fa: float
    Y_Sa: float
    q_s: float


def _involute(angle):
    return math.tan(angle) - angle


def _fillet_angle(g, h, z_vn):
    """Solve theta = 2 G / z_vn tan(theta) - H (3:10) by fixed-point iteration, rad."""
    theta = math.pi / 6.0
    for _ in range(200):
        nxt = 2.0 * g / z_vn * math.tan(theta) - h
        if abs(nxt - theta) < 1e-12:
            return nxt
        theta = nxt
    raise ArithmeticError('root fillet angle (ISO 10300-3 formula 10) did not converge')


def tooth_form(data, vg, member, z_vn, d_van, d_vbn, label, trace):
    """Compute Y_Fa (3:6-3:17) and Y_Sa (3:24-3:26) of one member and trace them."""
    t = trace.add
    m = data.m_mn_mm
    alpha_e, alpha_n = vg.alpha_eD, data.alpha_nD_rad
    h_a0 = t('h_a0', data.k_hfp * m, 'mm', '3:6.4.1.2', 'tool addendum')
    rho = member.rho_a0_mm
    e = t('E' + label, (math.pi / 4.0 - member.x_sm) * m - h_a0 * math.tan(alpha_e)
          - rho * (1.0 - math.sin(alpha_e)) / math.cos(alpha_e) - member.s_pr_mm,
          'mm', '3:7', 'auxiliary quantity E')
    g = t('G' + label, rho / m - h_a0 / m + member.x_hm, '-', '3:8', 'auxiliary quantity G')
    h = t('H' + label, 2.0 / z_vn * (math.pi / 2.0 - e / m) - math.pi / 3.0, '-', '3:9',
          'auxiliary quantity H')
    theta = t('theta' + label, _fillet_angle(g, h, z_vn), 'rad', '3:10', 'fillet angle')
    s_fn = t('s_Fn' + label, m * z_vn * math.sin(math.pi / 3.0 - theta)
             + math.sqrt(3.0) * m * (g / math.cos(theta) - rho / m), 'mm', '3:11',
             'root chord at the 30 deg tangent')
    rho_f = t('rho_F' + label, rho + 2.0 * g * g * m / (
        math.cos(theta) * (z_vn * math.cos(theta) ** 2 - 2.0 * g)), 'mm', '3:13',
        'root fillet radius at the 30 deg tangent')
    alpha_an = t('alpha_an' + label, math.acos(d_vbn / d_van), 'rad', '3:16',
                 'pressure angle at the tip, normal section')
    gamma_a = t('gamma_a' + label, (math.pi / 2.0 + 2.0 * (member.x_hm * math.tan(alpha_e)
                                                           + member.x_sm)) / z_vn
                + _involute(alpha_e) - _involute(alpha_an), 'rad', '3:17', 'auxiliary angle')
    alpha_fan = t('alpha_Fan' + label, alpha_an - gamma_a, 'rad', '3:15',
                  'load application angle at the tip')
    h_fa = t('h_Fa' + label, m / 2.0 * (
        (math.cos(gamma_a) - math.sin(gamma_a) * math.tan(alpha_fan)) * d_van / m
        - z_vn * math.cos(math.pi / 3.0 - theta) - g / math.cos(theta) + rho / m),
        'mm', '3:14', 'bending moment arm')
    y_fa = t('Y_Fa' + label, 6.0 * (h_fa / m) * math.cos(alpha_fan)
             / ((s_fn / m) ** 2 * math.cos(alpha_n)), '-', '3:6', 'tooth form factor')
    l_a = s_fn / h_fa
    q_s = t('q_s' + label, s_fn / (2.0 * rho_f), '-', '3:26', 'notch parameter')
    y_sa = t('Y_Sa' + label, (1.2 + 0.13 * l_a) * q_s ** (1.0 / (1.21 + 2.3 / l_a)), '-',
             '3:24', 'stress correction factor')
    return ToothForm(theta=theta, s_Fn=s_fn, rho_F=rho_f, h_Fa=h_fa, alpha_Fan=alpha_fan,
                     Y_Fa=y_fa, Y_Sa=y_sa, q_s=q_s)


@dataclass(frozen=True)
class RootGeometry:
    """Load-independent factors of the root stress, per member (index 0 pinion, 1 wheel)."""

    forms: tuple
    Y_eps: float
    Y_BS: float
    Y_LS: float


def root_geometry(data, vg, z_ls, l_bm, trace):
    """
    Compute the tooth forms and the shared factors Y_eps, Y_BS, Y_LS (3:27-3:36).

    ``z_ls`` is the contact load sharing factor and ``l_bm`` the middle contact line (mm),
    both from :func:`hypoid_ros.rating.contact.contact_geometry`.
    """
    t = trace.add
    trace.section('ISO 10300-3 Method B1: tooth form, pinion')
    pinion = tooth_form(data, vg, data.pinion, vg.z_vn1, vg.d_van1, vg.d_vbn1, '1', trace)
    trace.section('ISO 10300-3 Method B1: tooth form, wheel')
    wheel = tooth_form(data, vg, data.wheel, vg.z_vn2, vg.d_van2, vg.d_vbn2, '2', trace)
    trace.section('ISO 10300-3 Method B1: root stress factors')
    y_eps_alpha = 0.25 + 0.75 / vg.eps_v_alpha
    if vg.eps_v_beta >= 1.0:
        y_eps = 0.625
    else:
        y_eps = y_eps_alpha - vg.eps_v_beta * (y_eps_alpha - 0.625)
    y_eps = t('Y_eps', y_eps, '-', '3:27', 'contact ratio factor')
    if vg.beta_v <= 0.0:
        y_bs = 1.0
    else:
        b_a = t('b_a', vg.b_v / math.cos(vg.beta_v), 'mm', '3:34', 'developed tooth length')
        l_bb = t('l_bb', l_bm * math.cos(vg.beta_vb)
                 / math.cos(vg.beta_v), 'mm', '3:35',
                 'model face width covered by the contact line')
        depth = (data.pinion.h_am_mm + data.pinion.h_fm_mm + data.wheel.h_am_mm
                 + data.wheel.h_fm_mm)
        x = 2.0 * b_a / depth
        a_bs = -0.0182 * x * x + 0.4736 * x - 0.32
        b_bs = -0.0032 * x * x + 0.0526 * x + 0.712
        c_bs = -0.0050 * x * x + 0.0850 * x + 0.54
        y_bs = a_bs / c_bs * (l_bb / b_a - 1.05 * b_bs) ** 2 + 1.0
    y_bs = t('Y_BS', y_bs, '-', '3:30', 'bevel spiral angle factor')
    y_ls = t('Y_LS', z_ls ** 2, '-', '3:36', 'load sharing factor')
    return RootGeometry(forms=(pinion, wheel), Y_eps=y_eps, Y_BS=y_bs, Y_LS=y_ls)


def root_stresses(geometry, vg, data, F_vmt_N, load_factor_product, trace):
    """Return (sigma_F01, sigma_F02), (sigma_F1, sigma_F2) in MPa (3:1, 3:2)."""
    t = trace.add
    trace.section('ISO 10300-3 Method B1: root stress')
    nominal, loaded = [], []
    for index, form in enumerate(geometry.forms, start=1):
        s0 = t('sigma_F0{}'.format(index), F_vmt_N / (vg.b_v * data.m_mn_mm) * form.Y_Fa
               * form.Y_Sa * geometry.Y_eps * geometry.Y_BS * geometry.Y_LS, 'MPa', '3:2',
               'nominal root stress')
        nominal.append(s0)
        loaded.append(t('sigma_F{}'.format(index), s0 * load_factor_product, 'MPa', '3:1',
                        'root stress'))
    return tuple(nominal), tuple(loaded)


def permissible_root(data, geometry, trace):
    """Return (sigma_FP1, sigma_FP2) in MPa (3:4) with the relative and life factors."""
    t = trace.add
    trace.section('ISO 10300-3: permissible root stress')
    y_r = t('Y_R-relT', 1.674 - 0.529 * (data.Rz_root_um + 1.0) ** 0.1, '-', '3:40',
            'relative surface condition factor (case hardened)')
    y_x = t('Y_X', min(max(1.05 - 0.01 * data.m_mn_mm, 0.8), 1.0), '-', '3:8.1',
            'size factor (case hardened)')
    rho_slip = RHO_SLIP_CASE_HARDENED_MM
    out = []
    for index, (member, form) in enumerate(zip((data.pinion, data.wheel), geometry.forms),
                                           start=1):
        chi = 0.2 * (1.0 + 2.0 * form.q_s)
        y_delta = t('Y_delta-relT{}'.format(index), (1.0 + math.sqrt(rho_slip * chi))
                    / (1.0 + math.sqrt(rho_slip * 1.2)), '-', '3:43',
                    'relative notch sensitivity factor')
        y_life = t('Y_NT{}'.format(index), y_nt(member.N_L_cycles, data.life_optimum), '-',
                   '3:Table 5', 'life factor at N_L = {:.3g}'.format(member.N_L_cycles))
        out.append(t('sigma_FP{}'.format(index), data.sigma_Flim_MPa * Y_ST * y_life
                     * y_delta * y_r * y_x, 'MPa', '3:4', 'permissible root stress'))
    return tuple(out)
