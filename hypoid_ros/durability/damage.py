"""
Damage per load cycle of the four failure modes, docs/durability.md sections 2 and 3.

The stresses come from the rating's stress table (:mod:`hypoid_ros.rating.stress_table`:
the ISO 10300 stresses with K_v = 1 over the pinion tangential force), the S-N curves from
:mod:`hypoid_ros.durability.sn_curve`.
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

from hypoid_ros.durability.sn_curve import SNCurve
from hypoid_ros.rating.life import y_nt, Y_NT_POINTS, z_nt, Z_NT_POINTS
from hypoid_ros.rating.rate import prepare, tangential_force_n
from hypoid_ros.rating.stress_table import STRESS_KEYS, stress_table
from hypoid_ros.rating.trace import Trace
import numpy as np

# Failure modes: (name, stress key of rating.stresses, member index 0 pinion / 1 wheel).
MODES = (('pitting_pinion', 'sigma_H_MPa', 0), ('pitting_wheel', 'sigma_H_MPa', 1),
         ('bending_pinion', 'sigma_F1_MPa', 0), ('bending_wheel', 'sigma_F2_MPa', 1))
MODE_NAMES = tuple(m[0] for m in MODES)
# Each mode's column of the stress table (pinion and wheel share the contact stress).
MODE_COLUMN = tuple(STRESS_KEYS.index(key) for _, key, _ in MODES)


def endurance_stresses(data):
    """
    Return the permissible stresses at life factor 1 (MPa) per mode.

    sigma_HP and sigma_FP of the rating include Z_NT and Y_NT at the data's N_L; dividing
    by those factors gives the S-N curves' reference values.
    """
    prep = prepare(data, Trace())
    members = (data.pinion, data.wheel)
    out = []
    for name, _, member in MODES:
        n_l = members[member].N_L_cycles
        if name.startswith('pitting'):
            out.append(prep.sigma_HP[member] / z_nt(n_l, data.life_optimum))
        else:
            out.append(prep.sigma_FP[member] / y_nt(n_l, data.life_optimum))
    return tuple(out)


# Runs of equal forces are looked for in arrays of this size and more, and taken when there
# are at most this many of them per value (the search and the expansion cost about a fifth
# of an evaluation).
_RUNS_FROM = 64
_RUNS_AT_MOST = 0.8


class DamageModel:
    """
    Damage per tooth load cycle for each mode, from a pinion tangential force.

    :param data: :class:`hypoid_ros.rating.data.RatingData` (geometry, material, life).
    :param below_endurance: 'haibach', 'elementary' or 'none' (docs/durability.md
        section 3).
    """

    def __init__(self, data, below_endurance='haibach'):
        self.data = data
        self.table = stress_table(data)
        ends = endurance_stresses(data)
        self.curves = tuple(
            SNCurve(Z_NT_POINTS if name.startswith('pitting') else Y_NT_POINTS, end,
                    data.life_optimum, below_endurance)
            for (name, _, _), end in zip(MODES, ends))
        # Pinion tangential force per normal mesh force (docs/rating.md section 9) and per
        # pinion torque (F_mt1 = 2000 T / d_m1, d_m1 in mm).
        self.tangential_per_normal = math.cos(data.alpha_nD_rad) * math.cos(
            data.pinion.beta_m_rad)
        self.tangential_per_torque = tangential_force_n(data, 1.0)
        # Load cycles of one tooth per pinion revolution: pinion 1, wheel z_1 / z_2.
        self.cycles_per_revolution = tuple(
            1.0 if member == 0 else data.z_1 / data.z_2 for _, _, member in MODES)

    def fingerprint(self):
        """Return what a stored damage sum depends on: S-N curves, teeth, force factors."""
        return {
            'curves': [[list(map(list, c.points)), c.sigma_end_mpa, c.optimum,
                        c.below_endurance] for c in self.curves],
            'teeth': [self.data.z_1, self.data.z_2],
            'tangential_per_normal': self.tangential_per_normal,
            'tangential_per_torque': self.tangential_per_torque,
        }

    def damage_per_cycle(self, tangential_force_n):
        """
        Return 1 / N_f [sample, mode] for pinion tangential forces F_mt1 (N).

        A force held over consecutive samples (a torque signal slower than the samples, a
        test rig's constant torque) is evaluated once per run of equal values.
        """
        force = np.atleast_1d(np.asarray(tangential_force_n, dtype=float))
        if force.size >= _RUNS_FROM:
            starts = np.flatnonzero(np.concatenate([[True], force[1:] != force[:-1]]))
            if starts.size <= _RUNS_AT_MOST * force.size:
                return np.repeat(self._per_cycle(force[starts]),
                                 np.diff(np.append(starts, force.size)), axis=0)
        return self._per_cycle(force)

    def _per_cycle(self, tangential_force_n):
        return self.damage_at_log_stress(self.table.log_stress(tangential_force_n))

    def damage_at_log_stress(self, log_sigma):
        """Return 1 / N_f [sample, mode] for log10 sigma [sample, stress] (STRESS_KEYS)."""
        out = np.empty((log_sigma.shape[0], len(MODES)))
        for j, curve in enumerate(self.curves):
            # Pinion and wheel share the contact stress: of the same material, one curve.
            same = [i for i in range(j) if MODE_COLUMN[i] == MODE_COLUMN[j] and
                    self.curves[i] == curve]
            out[:, j] = out[:, same[0]] if same else curve.damage_at_log_stress(
                log_sigma[:, MODE_COLUMN[j]])
        return out
