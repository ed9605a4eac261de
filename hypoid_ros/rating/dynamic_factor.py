"""
Dynamic factor K_v of ISO 10300-1 (Methods B and C) and AGMA 2003, docs/rating.md section 4.

Method B: the pinion resonance speed n_E1 from the mesh stiffness and the reduced mass of
the pair, the reference speed N = n_1 / n_E1, and one formula per speed range. Method C:
the empirical curve in the wheel's outer pitch-line speed and the ISO 17485 accuracy grade.
AGMA 2003: the same curve form in the AGMA transmission accuracy number Q_v. The speed
functions take numpy arrays, so one call gives a K_v curve over speed.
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

import numpy as np

# Speed ranges of Method B (ISO 10300-1, 7.6): N <= 0.75 subcritical,
# 0.75 < N <= 1.25 main resonance, 1.25 < N < 1.5 intermediate, N >= 1.5 supercritical.
N_SUBCRITICAL = 0.75
N_RESONANCE = 1.25
N_SUPERCRITICAL = 1.5


@dataclass(frozen=True)
class MethodB:
    """Speed-independent part of Method B: resonance speed and the three constants K."""

    n_E1_rpm: float
    K_sub: float
    K_main: float
    K_super: float

    def range_name(self, n):
        """Name the speed range of the dimensionless speed n (ISO 10300-1, 7.6)."""
        if n <= N_SUBCRITICAL:
            return 'subcritical'
        if n <= N_RESONANCE:
            return 'main resonance'
        if n < N_SUPERCRITICAL:
            return 'intermediate'
        return 'supercritical'

    def kv(self, n_1_rpm):
        """K_v at pinion speed(s) n_1 (rpm), all ranges (1:15, 1:19, 1:20, 1:21)."""
        n = np.asarray(n_1_rpm, dtype=float) / self.n_E1_rpm
        kv_main = 1.0 + self.K_main
        kv_super = 1.0 + self.K_super
        # The intermediate range joins the main resonance value at N = 1.25 to the
        # supercritical value at N = 1.5 linearly (1:20).
        kv_mid = kv_super + (kv_main - kv_super) * (N_SUPERCRITICAL - n) / (
            N_SUPERCRITICAL - N_RESONANCE)
        out = np.where(n <= N_SUBCRITICAL, 1.0 + n * self.K_sub,
                       np.where(n <= N_RESONANCE, kv_main,
                                np.where(n < N_SUPERCRITICAL, kv_mid, kv_super)))
        return float(out) if out.ndim == 0 else out


def influence_coefficients(eps_v_gamma):
    """
    Return c_v1+c_v2, c_v3, c_v4, c_v5+c_v6, c_v7 for the contact ratio (ISO 10300-1 Table 3).

    The table has one column for eps_v-gamma <= 2 and formulas in eps_v-gamma above; c_v7
    has its own three ranges.
    """
    e = eps_v_gamma
    if e <= 2.0:
        cv12, cv3, cv4, cv56 = 0.32 + 0.34, 0.23, 0.90, 0.47 + 0.47
    else:
        cv12 = 0.32 + 0.57 / (e - 0.3)
        cv3 = 0.096 / (e - 1.56)
        cv4 = (0.57 - 0.05 * e) / (e - 1.44)
        cv56 = 0.47 + 0.12 / (e - 1.74)
    if e <= 1.5:
        cv7 = 0.75
    elif e <= 2.5:
        cv7 = 0.125 * math.sin(math.pi * (e - 2.0)) + 0.875
    else:
        cv7 = 1.0
    return cv12, cv3, cv4, cv56, cv7


def running_in_allowance_um(f_pt_um):
    """y_alpha (um) for case-hardened or nitrided gears: 0.075 f_pt, at most 3 um (1:51)."""
    return min(0.075 * f_pt_um, 3.0)


def mesh_stiffness_correction(F_vmt_N, K_A, b_v_eff_mm):
    """C_F = 1 at line loads F_vmt K_A / b_v,eff >= 100 N/mm, else proportional (1:12, 1:13)."""
    load = F_vmt_N * K_A / b_v_eff_mm
    return 1.0 if load >= 100.0 else load / 100.0


def reduced_mass_kg_per_mm(data, vg, trace):
    """
    Reduced mass per unit face width m_red (kg/mm) of the virtual gears (1:10).

    Method B's resonance is that of the virtual cylindrical pair, so each member's mass per
    face width on the line of action is that of its virtual gear: ``solid_blanks``, a solid
    disc of the virtual reference diameter, m* = pi rho d_v^2 / (8 cos^2 alpha_n) (1:14,
    d_v = d_m / cos delta, docs/rating.md section 4); ``inertias``, the member's own polar
    inertia J in place of the solid disc of its mean diameter, m* = J / (b (d_m/2)^2 cos^2
    alpha_n cos^2 delta) -- the same value for a solid disc, J = pi rho b d_m^4 / 32.
    """
    t = trace.add
    cos2 = math.cos((data.alpha_nD_rad + data.alpha_nC_rad) / 2.0) ** 2
    members = []
    for index, member, d_v in ((1, data.pinion, vg.d_v1), (2, data.wheel, vg.d_v2)):
        if data.reduced_mass == 'inertias':
            radius_m = member.d_m_mm / 2000.0
            value = member.J_kg_m2 / (data.b_mm * radius_m ** 2 * cos2
                                      * math.cos(member.delta_rad) ** 2)
            how = 'from the polar inertia'
        else:
            value = math.pi * data.rho_kg_per_mm3 * d_v ** 2 / (8.0 * cos2)
            how = 'solid virtual blank'
        members.append(t('m*_{}'.format(index), value, 'kg/mm', '1:14',
                         'mass per face width on the line of action, ' + how))
    m1, m2 = members
    return t('m_red', m1 * m2 / (m1 + m2), 'kg/mm', '1:10', 'reduced mass per face width')


def method_b(data, vg, F_vmt_N, trace):
    """Set up Method B (ISO 10300-1, 7.6) for the rating load; trace every value."""
    t = trace.add
    trace.section('ISO 10300-1 clause 7: dynamic factor, Method B')
    # The larger single pitch deviation of the pair governs (the wheel's in most pairs).
    f_pt = t('f_pt', max(data.pinion.f_pt_um, data.wheel.f_pt_um), 'um', '1:7.6',
             'governing single pitch deviation')
    y_alpha = t('y_alpha', running_in_allowance_um(f_pt), 'um', '1:51', 'running-in allowance')
    C_F = t('C_F', mesh_stiffness_correction(F_vmt_N, data.K_A, vg.b_v_eff), '-', '1:12',
            'correction for light line loads')
    c_gamma = t('c_gamma', 20.0 * C_F, 'N/(mm um)', '1:11', 'mesh stiffness per face width')
    c_single = t("c'", 14.0 * C_F, 'N/(mm um)', '1:18', 'single stiffness per face width')
    m_red = reduced_mass_kg_per_mm(data, vg, trace)
    # c_gamma / m_red in N/(um kg) = 1e6 s^-2; 30000 / pi turns rad/ms into rpm.
    n_E1 = t('n_E1', 30000.0 / (math.pi * data.z_1) * math.sqrt(c_gamma / m_red), 'rpm',
             '1:9', 'resonance speed of the pinion')
    f_p_eff = t('f_p,eff', max(f_pt - y_alpha, 0.0), 'um', '1:17',
                'effective pitch deviation')
    cv12, cv3, cv4, cv56, cv7 = influence_coefficients(vg.eps_v_gamma)
    t('c_v1+c_v2', cv12, '-', '1:Table 3', 'influence coefficients')
    t('c_v3', cv3, '-', '1:Table 3', 'influence coefficient')
    t('c_v4', cv4, '-', '1:Table 3', 'influence coefficient')
    t('c_v5+c_v6', cv56, '-', '1:Table 3', 'influence coefficients')
    t('c_v7', cv7, '-', '1:Table 3', 'influence coefficient')
    deviation_load = vg.b_v_eff * f_p_eff * c_single / (F_vmt_N * data.K_A)
    return MethodB(
        n_E1_rpm=n_E1,
        K_sub=t('K_sub', deviation_load * cv12 + cv3, '-', '1:16',
                'constant K, subcritical range'),
        K_main=t('K_main', deviation_load * cv12 + cv4, '-', '1:19',
                 'constant K, main resonance range'),
        K_super=t('K_super', deviation_load * cv56 + cv7, '-', '1:21',
                  'constant K, supercritical range'))


def _empirical_curve(v_et_m_s, exponent):
    """Evaluate [A / (A + sqrt(200 v_et))]^-X, A = 50 + 56 (1 - X): the shared curve form."""
    a = 50.0 + 56.0 * (1.0 - exponent)
    v = np.asarray(v_et_m_s, dtype=float)
    out = (a / (a + np.sqrt(200.0 * v))) ** -exponent
    return float(out) if out.ndim == 0 else out


def method_c_exponent(grade_b):
    """X = 0.25 (B - 4)^0.667 for ISO 17485 accuracy grade B (1:25)."""
    return 0.25 * (grade_b - 4.0) ** 0.667


def kv_method_c(v_et2_m_s, grade_b):
    """ISO 10300-1 Method C K_v (1:22-1:25) at the wheel's outer pitch-line speed (m/s)."""
    return _empirical_curve(v_et2_m_s, method_c_exponent(grade_b))


def agma_exponent(q_v):
    """B = 0.25 (12 - Q_v)^0.667 for the AGMA transmission accuracy number Q_v."""
    return 0.25 * (12.0 - q_v) ** 0.667


def kv_agma(v_et_m_s, q_v):
    """AGMA 2003 K_v at the outer pitch-line speed v_et (m/s), SI form of the standard."""
    return _empirical_curve(v_et_m_s, agma_exponent(q_v))


def method_c_max_speed_m_s(grade_b):
    """Highest wheel pitch-line speed (m/s) Method C is stated for: (A + 13 - B)^2 / 200."""
    a = 50.0 + 56.0 * (1.0 - method_c_exponent(grade_b))
    return (a + 13.0 - grade_b) ** 2 / 200.0
