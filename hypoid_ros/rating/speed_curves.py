"""
The standards' K_v over pinion speed, for comparison with a dynamic model (docs/rating.md 11).

ISO 10300-1 Method B (reduced mass from solid blanks, and from the members' own inertias
when the data give them), Method C and AGMA 2003, each at the data's pinion torque.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import replace

from hypoid_ros.rating import dynamic_factor as dyn
from hypoid_ros.rating.rate import (
    outer_pitch_speed_m_s, tangential_force_n, virtual_tangential_force)
from hypoid_ros.rating.trace import Trace
from hypoid_ros.rating.virtual_gears import virtual_gears
import numpy as np

# Curve names, in the order they are printed and plotted.
ISO_B_SOLID = 'ISO B (solid)'
ISO_B_INERTIA = 'ISO B (inertias)'
ISO_C = 'ISO C'
AGMA = 'AGMA 2003'


def _method_b(data):
    trace = Trace()
    vg = virtual_gears(data, trace)
    f_vmt = virtual_tangential_force(data, tangential_force_n(data, data.T_1_N_m), trace)
    return vg, dyn.method_b(data, vg, f_vmt, trace)


def kv_over_speed(data, n_1_rpm, torque_n_m=None):
    """
    Return {curve name: K_v array} at pinion speeds ``n_1_rpm`` (rpm).

    :param torque_n_m: pinion torque (N m) for Method B's load terms; default the data's.
    Curves the data cannot give (no inertias, no accuracy grade, no Q_v) are left out.
    """
    if torque_n_m is not None:
        data = replace(data, T_1_N_m=abs(float(torque_n_m)))
    rpm = np.asarray(n_1_rpm, dtype=float)
    vg, solid = _method_b(replace(data, reduced_mass='solid_blanks'))
    curves = {ISO_B_SOLID: np.asarray(solid.kv(rpm), dtype=float)}
    if data.pinion.J_kg_m2 is not None and data.wheel.J_kg_m2 is not None:
        _, inertia = _method_b(replace(data, reduced_mass='inertias'))
        curves[ISO_B_INERTIA] = np.asarray(inertia.kv(rpm), dtype=float)
    v_et2 = outer_pitch_speed_m_s(data, vg, rpm)
    if data.B_ISO17485 is not None:
        curves[ISO_C] = np.asarray(dyn.kv_method_c(v_et2, data.B_ISO17485), dtype=float)
    if data.Q_v_AGMA is not None:
        curves[AGMA] = np.asarray(dyn.kv_agma(v_et2, data.Q_v_AGMA), dtype=float)
    return curves


def resonance_speeds_rpm(data, torque_n_m=None):
    """Return {curve name: n_E1 (rpm)} for the Method B curves of :func:`kv_over_speed`."""
    if torque_n_m is not None:
        data = replace(data, T_1_N_m=abs(float(torque_n_m)))
    out = {ISO_B_SOLID: _method_b(replace(data, reduced_mass='solid_blanks'))[1].n_E1_rpm}
    if data.pinion.J_kg_m2 is not None and data.wheel.J_kg_m2 is not None:
        out[ISO_B_INERTIA] = _method_b(replace(data, reduced_mass='inertias'))[1].n_E1_rpm
    return out
