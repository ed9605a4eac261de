"""
The whole ISO 10300 Method B1 rating of one load case, and the stresses for any force.

:func:`rate` traces every intermediate value; :func:`stresses` gives the contact and root
stresses and safety factors for a tangential force and dynamic factor of the caller's
choosing (e.g. a model's dynamic mesh force in place of K_v F_mt1), docs/rating.md section 9.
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

from hypoid_ros.rating import contact, dynamic_factor as dyn, load_factors, root
from hypoid_ros.rating.trace import Trace
from hypoid_ros.rating.virtual_gears import virtual_gears


@dataclass(frozen=True)
class Prepared:
    """The load-independent part of the rating."""

    data: object
    vg: object
    contact: object
    root: object
    K_H_beta: float
    K_F_beta: float
    sigma_HP: tuple
    sigma_FP: tuple


def prepare(data, trace):
    """Compute the geometry, the load-independent factors and the permissible stresses."""
    vg = virtual_gears(data, trace)
    k_h_beta, k_f_beta = load_factors.face_load_factors(data, vg, trace)
    contact_geometry = contact.contact_geometry(data, vg, trace)
    root_geometry = root.root_geometry(data, vg, contact_geometry.Z_LS,
                                       contact_geometry.l_bm, trace)
    return Prepared(data=data, vg=vg, contact=contact_geometry, root=root_geometry,
                    K_H_beta=k_h_beta, K_F_beta=k_f_beta,
                    sigma_HP=contact.permissible_contact(data, vg, trace),
                    sigma_FP=root.permissible_root(data, root_geometry, trace))


def virtual_tangential_force(data, F_mt1_N, trace):
    """Trace F_mt1 and F_mt2 and return F_vmt (N), the virtual gears' force (1:1-1:3)."""
    t = trace.add
    trace.section('ISO 10300-1 clause 6: forces')
    F_mt1 = t('F_mt1', F_mt1_N, 'N', '1:1', 'pinion tangential force at the mean point')
    t('F_mt2', F_mt1 * math.cos(data.wheel.beta_m_rad) / math.cos(data.pinion.beta_m_rad),
      'N', '1:3', 'wheel tangential force at the mean point (common normal force)')
    beta_v = (data.pinion.beta_m_rad + data.wheel.beta_m_rad) / 2.0
    return t('F_vmt', F_mt1 * math.cos(beta_v) / math.cos(data.pinion.beta_m_rad), 'N',
             '1:2', 'tangential force of the virtual gears')


def _loaded(prep, F_mt1_N, K_v, trace):
    """Stresses and safety factors for one force and dynamic factor (the load part)."""
    data, vg, t = prep.data, prep.vg, trace.add
    F_vmt = virtual_tangential_force(data, F_mt1_N, trace)
    mb = dyn.method_b(data, vg, F_vmt, trace)
    if K_v is None:
        K_v = mb.kv(data.n_1_rpm)
    K_v = t('K_v', K_v, '-', '1:7', 'dynamic factor used in the stresses')
    f_pt = max(data.pinion.f_pt_um, data.wheel.f_pt_um)
    f_p_eff = max(f_pt - dyn.running_in_allowance_um(f_pt), 0.0)
    c_gamma = 20.0 * dyn.mesh_stiffness_correction(F_vmt, data.K_A, vg.b_v_eff)
    K_H_alpha = load_factors.transverse_load_factor(
        vg, F_vmt, data.K_A, K_v, prep.K_H_beta, f_p_eff, c_gamma, prep.contact.Z_LS,
        2.0 * data.a_mm / data.wheel.d_m_mm, trace)
    f_n, _, sigma_h = contact.contact_stress(prep.contact, vg, F_mt1_N, data,
                                             data.K_A * K_v * prep.K_H_beta * K_H_alpha, trace)
    _, sigma_f = root.root_stresses(prep.root, vg, data, F_vmt,
                                    data.K_A * K_v * prep.K_F_beta * K_H_alpha, trace)
    trace.section('Safety factors')
    s_h1 = t('S_H1', prep.sigma_HP[0] / sigma_h, '-', '2:5', 'pitting safety, pinion')
    s_h2 = t('S_H2', prep.sigma_HP[1] / sigma_h, '-', '2:5', 'pitting safety, wheel')
    s_h = t('S_H', min(s_h1, s_h2), '-', '2:5', 'pitting safety of the pair')
    s_f1 = t('S_F1', prep.sigma_FP[0] / sigma_f[0], '-', '3:5', 'root safety, pinion')
    s_f2 = t('S_F2', prep.sigma_FP[1] / sigma_f[1], '-', '3:5', 'root safety, wheel')
    return dict(F_mt1_N=F_mt1_N, F_vmt_N=F_vmt, F_n_N=f_n, K_v=K_v, K_H_alpha=K_H_alpha,
                sigma_H_MPa=sigma_h, sigma_F1_MPa=sigma_f[0], sigma_F2_MPa=sigma_f[1],
                S_H=s_h, S_F1=s_f1, S_F2=s_f2, method_b=mb)


def stresses(data, F_mt1_N, K_v=None):
    """
    Return the contact and root stresses and safety factors for a pinion tangential force.

    :param data: :class:`hypoid_ros.rating.data.RatingData`.
    :param F_mt1_N: pinion tangential force at the mean point (N), > 0.
    :param K_v: dynamic factor; None gives Method B at the data's pinion speed and this force.
        Pass K_v = 1 with a dynamic force to rate the force itself.
    :returns: dict with ``sigma_H_MPa``, ``sigma_F1_MPa``, ``sigma_F2_MPa``, ``S_H``,
        ``S_F1``, ``S_F2``, ``K_v``, ``K_H_alpha``, ``F_n_N``.
    """
    if not (F_mt1_N > 0.0 and math.isfinite(F_mt1_N)):
        raise ValueError('F_mt1_N = {!r}: expected a finite force > 0 N'.format(F_mt1_N))
    trace = Trace()
    out = _loaded(prepare(data, trace), F_mt1_N, K_v, trace)
    out.pop('method_b')
    return out


def outer_pitch_speed_m_s(data, vg, n_1_rpm):
    """Wheel outer pitch-line speed v_et2 (m/s) at pinion speed n_1 (1:23)."""
    return math.pi * data.d_e2_mm * n_1_rpm / data.u / 60000.0


def tangential_force_n(data, torque_n_m):
    """Pinion tangential force F_mt1 = 2000 T_1 / d_m1 (N) at the mean point, ISO 10300-1 (1:1)."""
    return 2000.0 * torque_n_m / data.pinion.d_m_mm


def rate(data):
    """
    Rate the data's load case; return (summary dict, :class:`Trace`).

    The summary's keys are the ``--json`` top-level keys of the ``rating`` command.
    """
    trace = Trace()
    prep = prepare(data, trace)
    F_mt1 = tangential_force_n(data, data.T_1_N_m)
    loaded = _loaded(prep, F_mt1, None, trace)
    mb = loaded.pop('method_b')
    t = trace.add
    trace.section('Dynamic factor at the rating speed: Methods B and C, AGMA 2003')
    n_ref = t('N', data.n_1_rpm / mb.n_E1_rpm, '-', '1:8', 'reference speed n_1 / n_E1')
    v_et2 = t('v_et2', outer_pitch_speed_m_s(data, prep.vg, data.n_1_rpm), 'm/s', '1:23',
              'wheel outer pitch-line speed')
    kv_b = t('K_v-B', mb.kv(data.n_1_rpm), '-', '1:15..21',
             'Method B, {} range'.format(mb.range_name(n_ref)))
    kv_c = kv_agma = None
    if data.B_ISO17485 is not None:
        kv_c = t('K_v-C', dyn.kv_method_c(v_et2, data.B_ISO17485), '-', '1:22',
                 'Method C, ISO 17485 grade {}'.format(data.B_ISO17485))
        t('v_et2,max', dyn.method_c_max_speed_m_s(data.B_ISO17485), 'm/s', '1:27',
          'highest speed Method C is stated for')
    if data.Q_v_AGMA is not None:
        kv_agma = t('K_v-AGMA', dyn.kv_agma(v_et2, data.Q_v_AGMA), '-', 'AGMA 2003',
                    'AGMA 2003, Q_v = {}'.format(data.Q_v_AGMA))
    summary = dict(
        source=data.source, K_v_method_b=kv_b, K_v_method_c=kv_c, K_v_agma=kv_agma,
        n_E1_rpm=mb.n_E1_rpm, N=n_ref, speed_range=mb.range_name(n_ref), v_et2_m_s=v_et2,
        K_H_beta=prep.K_H_beta, K_F_beta=prep.K_F_beta, sigma_HP1_MPa=prep.sigma_HP[0],
        sigma_HP2_MPa=prep.sigma_HP[1], sigma_FP1_MPa=prep.sigma_FP[0],
        sigma_FP2_MPa=prep.sigma_FP[1])
    summary.update(loaded)
    return summary, trace
