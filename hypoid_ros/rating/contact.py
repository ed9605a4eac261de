"""
Contact stress of ISO 10300-2 Method B1 and its permissible value, docs/rating.md section 7.

sigma_H0 = sqrt(F_n / (l_bm rho_rel)) Z_M-B Z_LS Z_E (2:2) from the normal force at the
mean point, sigma_H = sigma_H0 sqrt(K_A K_v K_H-beta K_H-alpha) (2:1); the permissible
stress sigma_HP = sigma_Hlim Z_NT Z_X Z_L Z_v Z_R Z_W Z_K Z_hyp (2:4) and S_H = sigma_HP /
sigma_H (2:5). Stresses in N/mm^2 (MPa), forces in N, lengths in mm.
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

from hypoid_ros.rating.life import z_nt
from hypoid_ros.rating.virtual_gears import contact_line_length
import numpy as np

# Bevel gear factor of Method B1 (2: 6.5): the larger permissible stress of bevel gears,
# whose contact pattern is localised, against cylindrical test gears.
Z_K_BEVEL = 1.2


@dataclass(frozen=True)
class ContactGeometry:
    """Load-independent factors of the contact stress."""

    l_bm: float
    Z_M_B: float
    Z_LS: float
    Z_E: float


def contact_geometry(data, vg, trace):
    """Compute l_bm, Z_M-B, Z_LS and Z_E (2:6-2:10, 2:51) and trace them."""
    t = trace.add
    trace.section('ISO 10300-2 Method B1: contact stress factors')
    if vg.eps_v_beta >= 1.0:
        f1 = f2 = vg.eps_v_alpha
    elif vg.eps_v_beta > 0.0:
        f1 = 2.0 + (vg.eps_v_alpha - 2.0) * vg.eps_v_beta
        f2 = 2.0 * vg.eps_v_alpha - 2.0 + (2.0 - vg.eps_v_alpha) * vg.eps_v_beta
    else:
        f1, f2 = 2.0, 2.0 * (vg.eps_v_alpha - 1.0)
    t('F_1', f1, '-', '2:Table 4', 'mid-zone auxiliary value, pinion')
    t('F_2', f2, '-', '2:Table 4', 'mid-zone auxiliary value, wheel')
    root1 = math.sqrt(math.sqrt((vg.d_va1 / vg.d_vb1) ** 2 - 1.0) - f1 * math.pi / vg.z_v1)
    root2 = math.sqrt(math.sqrt((vg.d_va2 / vg.d_vb2) ** 2 - 1.0) - f2 * math.pi / vg.z_v2)
    z_mb = t('Z_M-B', math.tan(vg.alpha_vet) / (root1 * root2), '-', '2:6', 'mid-zone factor')
    e_ls = t('e_LS', 3.0 if data.profile_crowning == 'low' else 1.5, '-', '2:Table 5',
             'exponent of the peak load distribution ({} crowning)'.format(
                 data.profile_crowning))
    # Middle line at f = 0, tip and root lines one normal base pitch either side when the
    # face contact ratio is at least 1 (1:Table A.2).
    f_tip = t('f_t', vg.p_vet * math.cos(vg.beta_vb), 'mm', '1:Table A.2',
              'distance of the tip contact line')
    l_bm = t('l_bm', contact_line_length(vg, 0.0), 'mm', '1:A.26', 'middle contact line')
    l_bt = t('l_bt', contact_line_length(vg, f_tip), 'mm', '1:A.26',
             'tip (and root) contact line')
    peak_tip = t('p*_t', 1.0 - abs(f_tip / vg.f_max) ** e_ls, '-', '2:7',
                 'related peak load, tip (and root) line')
    area_mid = t('A*_m', math.pi / 4.0 * l_bm, 'mm', '2:8', 'related area, middle line')
    area_tip = t('A*_t', math.pi / 4.0 * peak_tip * l_bt, 'mm', '2:8',
                 'related area, tip (and root) line')
    z_ls = t('Z_LS', math.sqrt(area_mid / (area_mid + 2.0 * area_tip)), '-', '2:10',
             'load sharing factor')
    z_e = t('Z_E', math.sqrt(1.0 / (2.0 * math.pi * (1.0 - data.nu ** 2) / data.E_MPa)),
            'sqrt(MPa)', '2:51', 'elasticity factor (both members of one material)')
    return ContactGeometry(l_bm=l_bm, Z_M_B=z_mb, Z_LS=z_ls, Z_E=z_e)


def v_mt_m_s(d_m_mm, n_rpm):
    """Tangential speed at the mean point (m/s), 1:5."""
    return math.pi * d_m_mm * n_rpm / 60000.0


def _film_sigma_hlim(data):
    """sigma_Hlim as the film factors take it: their constants hold for 850..1200 MPa."""
    return min(max(data.sigma_Hlim_MPa, 850.0), 1200.0)


def _c_zl(data):
    """Material constant C_ZL of the lubricant factor (2:55)."""
    return 0.08 * (_film_sigma_hlim(data) - 850.0) / 350.0 + 0.83


def speed_factor(data, n_1_rpm):
    """
    Speed factor Z_v (2:56) at the pinion speed ``n_1_rpm`` (a number or a numpy array).

    Z_v = C_Zv + 2 (1 - C_Zv) / sqrt(0.8 + 32 / v_mt), C_Zv = C_ZL + 0.02 (2:57), v_mt
    [m/s] at the mean point (1:5) of that speed; at standstill the limit C_Zv. The
    rating takes it at the data's n_1; the monitor at the speed the pair runs at, per
    sample (:class:`SpeedFactor`; a number: plain Python, the same arithmetic as the
    array form).
    """
    return SpeedFactor(data)(n_1_rpm)


class SpeedFactor:
    """:func:`speed_factor` of one gear pair's data, its constants taken once."""

    def __init__(self, data):
        """Take C_Zv (2:57) and the pinion's mean diameter from ``data``."""
        self.c_zv = _c_zl(data) + 0.02
        self.d_m_mm = data.pinion.d_m_mm

    def __call__(self, n_1_rpm):
        """Return Z_v at the pinion speed ``n_1_rpm`` (a number or a numpy array)."""
        c_zv = self.c_zv
        # A float (the monitor's sample) is told from an array without numpy's dispatch.
        if isinstance(n_1_rpm, float) or np.ndim(n_1_rpm) == 0:
            v_mt = abs(v_mt_m_s(self.d_m_mm, float(n_1_rpm)))
            return c_zv if v_mt == 0.0 else _z_v(c_zv, v_mt, math.sqrt)
        v_mt = np.abs(v_mt_m_s(self.d_m_mm, np.asarray(n_1_rpm, dtype=float)))
        with np.errstate(divide='ignore'):
            return _z_v(c_zv, v_mt, np.sqrt)


def _z_v(c_zv, v_mt, sqrt):
    """Return 2:56 for v_mt > 0 (a float or an array; at 0 the array form gives C_Zv)."""
    return c_zv + 2.0 * (1.0 - c_zv) / sqrt(0.8 + 32.0 / v_mt)


def permissible_contact(data, vg, trace):
    """Return (sigma_HP1, sigma_HP2), pinion and wheel (2:4), with film and life factors."""
    t = trace.add
    trace.section('ISO 10300-2: permissible contact stress')
    s_lim = _film_sigma_hlim(data)
    c_zl = _c_zl(data)
    z_l = t('Z_L', c_zl + 4.0 * (1.0 - c_zl) / (1.2 + 134.0 / data.nu_40_mm2_per_s) ** 2, '-',
            '2:54', 'lubricant factor')
    t('v_mt', v_mt_m_s(data.pinion.d_m_mm, data.n_1_rpm), 'm/s', '1:5',
      'tangential speed at the mean point')
    z_v = t('Z_v', speed_factor(data, data.n_1_rpm), '-', '2:56', 'speed factor')
    rz10 = t('Rz_10', data.Rz_flank_um * (10.0 / vg.rho_rel) ** (1.0 / 3.0), 'um', '2:58',
             'mean relative roughness')
    c_zr = 0.12 + (1000.0 - s_lim) / 5000.0
    z_r = t('Z_R', (3.0 / rz10) ** c_zr, '-', '2:59', 'roughness factor')
    z_x = t('Z_X', 1.0, '-', '2:8.5', 'size factor')
    z_w = t('Z_W', 1.0, '-', '2:8.3', 'work hardening factor (both surface hardened)')
    z_k = t('Z_K', Z_K_BEVEL, '-', '2:6.5', 'bevel gear factor')
    z_hyp = hypoid_factor(data, vg, trace)
    common = data.sigma_Hlim_MPa * z_x * z_l * z_v * z_r * z_w * z_k * z_hyp
    results = []
    for index, member in ((1, data.pinion), (2, data.wheel)):
        life = t('Z_NT{}'.format(index), z_nt(member.N_L_cycles, data.life_optimum), '-',
                 '2:Table 6', 'life factor at N_L = {:.3g}'.format(member.N_L_cycles))
        results.append(t('sigma_HP{}'.format(index), common * life, 'MPa', '2:4',
                         'permissible contact stress'))
    return tuple(results)


def hypoid_factor(data, vg, trace):
    """
    Hypoid factor Z_hyp (2:12) from the sliding along the contact line at the mean point.

    Both flanks' velocities in the common tangent plane, split into lengthwise (s) and
    profile (h) parts: sliding v_g,s = v_mt1 sin beta_m1 - v_mt2 sin beta_m2 (lengthwise only
    at the pitch point), sum v_Sigma,s = v_mt1 sin beta_m1 + v_mt2 sin beta_m2, v_Sigma,h =
    2 v_mt1 cos beta_m1 sin alpha_nD; the sliding parallel to the contact line (inclined at
    beta_B) and the sum velocity across it set Z_hyp = 1 - 0.3 (v_g,par / v_Sigma,vert - 0.15),
    at most 1 (docs/rating.md section 7). Without offset v_g,s = 0 and Z_hyp = 1.
    """
    t = trace.add
    p, w = data.pinion, data.wheel
    v1 = v_mt_m_s(p.d_m_mm, data.n_1_rpm)
    v2 = t('v_mt2', v_mt_m_s(w.d_m_mm, data.n_1_rpm / data.u), 'm/s', '1:5',
           'tangential speed at the mean point, wheel')
    s1, s2 = v1 * math.sin(p.beta_m_rad), v2 * math.sin(w.beta_m_rad)
    beta_b = vg.beta_B
    v_par = t('v_g,par', abs(s1 - s2) * math.cos(beta_b), 'm/s', '2:12',
              'sliding velocity parallel to the contact line')
    v_vert = t('v_Sigma,vert', 2.0 * v1 * math.cos(p.beta_m_rad) * math.sin(data.alpha_nD_rad)
               * math.cos(beta_b) + (s1 + s2) * math.sin(beta_b), 'm/s', '2:12',
               'sum velocity perpendicular to the contact line')
    return t('Z_hyp', min(1.0, 1.0 - 0.3 * (v_par / v_vert - 0.15)), '-', '2:12',
             'hypoid factor')


def contact_stress(geometry, vg, F_mt1_N, data, load_factor_product, trace):
    """Return (F_n, sigma_H0, sigma_H) for the pinion mean tangential force (2:1-2:3)."""
    t = trace.add
    trace.section('ISO 10300-2 Method B1: contact stress')
    f_n = t('F_n', F_mt1_N / (math.cos(data.alpha_nD_rad) * math.cos(data.pinion.beta_m_rad)),
            'N', '2:3', 'normal force at the mean point')
    sigma_h0 = t('sigma_H0', math.sqrt(f_n / (geometry.l_bm * vg.rho_rel)) * geometry.Z_M_B
                 * geometry.Z_LS * geometry.Z_E, 'MPa', '2:2', 'nominal contact stress')
    sigma_h = t('sigma_H', sigma_h0 * math.sqrt(load_factor_product), 'MPa', '2:1',
                'contact stress')
    return f_n, sigma_h0, sigma_h
