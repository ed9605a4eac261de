"""
Safety factors of the teeth at the model's dynamic mesh force (docs/rating.md sections 13, 14).

The peak total normal mesh force of a mesh cycle (the surface's F_max, N) is rated as the
load itself: F_mt1 = F cos(alpha_n) cos(beta_m1) into ISO 10300-2/-3 Method B1 with
K_v = 1 (docs/rating.md section 9), through the durability module's stress table
(:class:`hypoid_ros.rating.stress_table.StressTable`), so that no ISO formula is written twice.
The permissible stresses are the rating's, with the two factors the standard ties to the
operating point taken there: the speed factor Z_v at the pinion speed the pair runs at
(hypoid_ros.rating.contact.speed_factor) and the life factors at a number of load cycles
(hypoid_ros.rating.life; pinion N_1, wheel N_2 = N_1 / u, each capped at the member's design
life N_L):

    sigma_HPi = sigma_HPi(rating) Z_v(n) / Z_v(n_1) Z_NT(N_i) / Z_NT(N_Li),
    sigma_FPi = sigma_FPi(rating) Y_NT(N_i) / Y_NT(N_Li),
    S_H = min(sigma_HP1, sigma_HP2) / sigma_H,   S_F1 = sigma_FP1 / sigma_F1,
    S_F2 = sigma_FP2 / sigma_F2

Without cycles the life factors are those of the design life (the fatigue strength); the
monitor gives the cycles run at the stress level (hypoid_ros.monitor.conditions, the stress
runs). The work is split in two: :meth:`ToothSafety.ratios` (stress against the permissible
stress at life factor 1, per member) and :meth:`ToothSafety.with_life`. Each has one
scalar form (plain Python: the live core) and one array form (offline analysis), the same
arithmetic, held against each other by the tests.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import functools
import math
import os
from typing import Optional, Tuple

from hypoid_ros.common.conventions import RPM_TO_RAD_S
import numpy as np

# Largest relative difference between the rating's and the surface's static mesh force per
# torque for the two to describe one gear pair.
SAME_PAIR_TOLERANCE = 1e-6


class RatingLoadError(Exception):
    """
    Rating data that cannot be read or do not fit the surface; ``str()`` says why.

    ``unreadable``: the file is missing or invalid (a configuration error of its path),
    rather than describing another gear pair.
    """

    def __init__(self, message: str, unreadable: bool):
        super().__init__(message)
        self.unreadable = unreadable


class ToothSafety:
    """
    S_H, S_F1, S_F2 [-] of a gear pair at a peak normal mesh force [N], speed and cycles.

    ``rated_normal_force_n``: the normal mesh force at the rating data's torque T_1
    (F_mt1 = 2000 T_1 / d_m1 over cos(alpha_n) cos(beta_m1)), the reference of the amplitude
    limit. Speeds are pinion speeds [rad/s] (their magnitude counts; None: the rating's
    n_1); cycles are pinion load cycles (None: each member's design life N_L).
    """

    def __init__(self, data, table=None):
        from hypoid_ros.rating.contact import SpeedFactor
        from hypoid_ros.rating.life import y_nt, z_nt
        from hypoid_ros.rating.rate import prepare, tangential_force_n
        from hypoid_ros.rating.stress_table import stress_table
        from hypoid_ros.rating.trace import Trace
        self.data = data
        self.table = table if table is not None else stress_table(data)
        prep = prepare(data, Trace())
        self._speed_factor = SpeedFactor(data)
        self._z_v_rating = self._speed_factor(data.n_1_rpm)
        self._life = (functools.partial(z_nt, optimum=data.life_optimum),
                      functools.partial(y_nt, optimum=data.life_optimum))
        self.ratio = float(data.u)
        self.design_life = (float(data.pinion.N_L_cycles), float(data.wheel.N_L_cycles))
        # The permissible stresses at life factor 1 and Z_v = 1 (contact), pinion and wheel.
        self._base = np.array([
            prep.sigma_HP[0] / z_nt(self.design_life[0], data.life_optimum),
            prep.sigma_HP[1] / z_nt(self.design_life[1], data.life_optimum),
            prep.sigma_FP[0] / y_nt(self.design_life[0], data.life_optimum),
            prep.sigma_FP[1] / y_nt(self.design_life[1], data.life_optimum)])
        self._base_scalar = tuple(float(x) for x in self._base)
        # Life factors at the design life and at no cycles (the static strength), in the
        # order of the ratios: Z_NT1, Z_NT2, Y_NT1, Y_NT2.
        self._design_factors = self._factors(None, None)
        self._static_factors = self._factors(0.0, 0.0)
        self.tangential_per_normal = math.cos(data.alpha_nD_rad) * math.cos(
            data.pinion.beta_m_rad)
        self.rated_normal_force_n = (tangential_force_n(data, data.T_1_N_m) /
                                     self.tangential_per_normal)

    @classmethod
    def from_file(cls, path):
        """Build from a rating data YAML file (hypoid_ros.rating.data.load_rating_data)."""
        from hypoid_ros.rating.data import load_rating_data
        return cls(load_rating_data(path))

    def _members_cycles(self, pinion_cycles):
        """(N_1, N_2) of pinion load cycles, capped at the design lives (None: those)."""
        if pinion_cycles is None:
            return self.design_life
        return (min(pinion_cycles, self.design_life[0]),
                min(pinion_cycles / self.ratio, self.design_life[1]))

    def _factors(self, pitting_cycles, root_cycles):
        """Life factors (Z_NT1, Z_NT2, Y_NT1, Y_NT2) at pinion load cycles (None: N_L)."""
        z, y = self._life
        h1, h2 = self._members_cycles(pitting_cycles)
        f1, f2 = self._members_cycles(root_cycles)
        return (z(h1), z(h2), y(f1), y(f2))

    def _z_v_ratio(self, speed_rad_s):
        """Z_v at a pinion speed [rad/s] (a number or an array) over the rating's Z_v."""
        if speed_rad_s is None:
            return 1.0
        return self._speed_factor(speed_rad_s / RPM_TO_RAD_S) / self._z_v_rating

    def ratios(self, peak_force_n: float, speed_rad_s: Optional[float] = None):
        """
        Return (r_H1, r_H2, r_F1, r_F2): permissible stress at life factor 1 over the stress.

        None where the force is <= 0 (nothing is loaded).
        """
        sigma = self.table.stress_scalar(peak_force_n * self.tangential_per_normal)
        if not sigma[0] > 0.0:
            return None
        zv = self._z_v_ratio(speed_rad_s)
        b = self._base_scalar
        return (b[0] * zv / sigma[0], b[1] * zv / sigma[0], b[2] / sigma[1], b[3] / sigma[2])

    def with_life(self, ratios, pitting_cycles: Optional[float] = None,
                  root_cycles: Optional[float] = None) -> Tuple[float, float, float]:
        """
        Return (S_H, S_F1, S_F2) of :meth:`ratios` at pinion load cycles (None: design life).

        ``pitting_cycles`` are those of the contact, ``root_cycles`` of the root; inf where
        ``ratios`` is None.
        """
        if ratios is None:
            return (math.inf, math.inf, math.inf)
        if pitting_cycles is None and root_cycles is None:
            f = self._design_factors
        elif pitting_cycles == 0.0 and root_cycles == 0.0:
            f = self._static_factors
        else:
            f = self._factors(pitting_cycles, root_cycles)
        return (min(ratios[0] * f[0], ratios[1] * f[1]), ratios[2] * f[2], ratios[3] * f[3])

    def safety(self, peak_force_n: float, speed_rad_s: Optional[float] = None,
               pitting_cycles: Optional[float] = None,
               root_cycles: Optional[float] = None) -> Tuple[float, float, float]:
        """Return (S_H, S_F1, S_F2) at a peak normal force [N]; inf where it is <= 0."""
        return self.with_life(self.ratios(peak_force_n, speed_rad_s), pitting_cycles,
                              root_cycles)

    def ratios_array(self, peak_force_n, speed_rad_s=None) -> np.ndarray:
        """
        Array form of :meth:`ratios`: [sample, 4], NaN rows where the force is <= 0.

        A block of one (the live monitor's sample) takes the scalar arithmetic: a numpy call
        costs more than the interpolation (the stress table's two forms agree to 1.4e-15).
        """
        force = np.asarray(peak_force_n, dtype=float)
        if force.size == 1:
            one = self.ratios(float(force.reshape(-1)[0]), None if speed_rad_s is None else
                              float(np.reshape(speed_rad_s, -1)[0]))
            return np.array([one if one is not None else (math.nan,) * 4])
        loaded = force > 0.0
        sigma = self.table.stress(np.where(loaded, force, 1.0) * self.tangential_per_normal)
        out = np.empty((force.size, 4))
        zv = self._z_v_ratio(None if speed_rad_s is None else
                             np.asarray(speed_rad_s, dtype=float))
        b = self._base
        out[:, 0] = b[0] * zv / sigma[:, 0]
        out[:, 1] = b[1] * zv / sigma[:, 0]
        out[:, 2] = b[2] / sigma[:, 1]
        out[:, 3] = b[3] / sigma[:, 2]
        out[~loaded] = np.nan
        return out

    def with_life_array(self, ratios: np.ndarray, pitting_cycles=None,
                        root_cycles=None) -> np.ndarray:
        """
        Array form of :meth:`with_life`: [sample, 3], inf on NaN rows of ``ratios``.

        A block of one takes the scalar arithmetic (the same products and minimum).
        """
        if ratios.shape[0] == 1:
            row = ratios[0].tolist()
            cycles = [None if c is None else float(np.reshape(c, -1)[0])
                      for c in (pitting_cycles, root_cycles)]
            return np.array([self.with_life(None if math.isnan(row[0]) else row, *cycles)])
        z, y = self._life
        f = np.empty(ratios.shape)
        for columns, life, cycles in (((0, 1), z, pitting_cycles), ((2, 3), y, root_cycles)):
            # The factors at the design life and at no cycles are those computed once.
            n = None if cycles is None else np.asarray(cycles, dtype=float)
            if n is None or not n.any():
                known = self._design_factors if n is None else self._static_factors
                f[:, columns[0]] = known[columns[0]]
                f[:, columns[1]] = known[columns[1]]
            else:
                f[:, columns[0]] = life(np.minimum(n, self.design_life[0]))
                f[:, columns[1]] = life(np.minimum(n / self.ratio, self.design_life[1]))
        prod = ratios * f
        out = np.empty((ratios.shape[0], 3))
        np.fmin(prod[:, 0], prod[:, 1], out=out[:, 0])
        out[:, 1:] = prod[:, 2:]
        out[np.isnan(ratios[:, 0])] = math.inf
        return out

    def safety_array(self, peak_force_n, speed_rad_s=None, pitting_cycles=None,
                     root_cycles=None) -> np.ndarray:
        """Array form of :meth:`safety`: [sample, (S_H, S_F1, S_F2)]."""
        return self.with_life_array(self.ratios_array(peak_force_n, speed_rad_s),
                                    pitting_cycles, root_cycles)


@functools.lru_cache(maxsize=4)
def _cached(path: str, mtime_ns: int) -> ToothSafety:
    return ToothSafety.from_file(path)


def load_tooth_safety(rating_path: str, surface=None) -> ToothSafety:
    """
    Load the ToothSafety of a rating data file and check that it fits ``surface``.

    The rating's static normal force per pinion torque (F_n / T_1) must equal the
    surface's drive-flank F_bar / |T| (docs/rating.md section 11) within
    SAME_PAIR_TOLERANCE: else the rating describes another gear pair. A surface without
    tables (a test double) is not checked. Loaded once per file and modification time.

    :raises RatingLoadError: the file cannot be read, is invalid or describes another pair.
    """
    from hypoid_ros.rating.data import rating_file, RatingDataError
    path = os.path.abspath(rating_file(rating_path))
    try:
        safety = _cached(path, os.stat(path).st_mtime_ns)
    except OSError as exc:
        raise RatingLoadError(f'rating data {path}: {exc.strerror or exc}', True) from None
    except RatingDataError as exc:
        raise RatingLoadError(f'rating data {path}: {exc}', True) from None
    tables = getattr(surface, 'tables', None)
    if tables is not None and 'drive' in tables:
        per_torque = safety.rated_normal_force_n / safety.data.T_1_N_m
        model = float(tables['drive'].static_force_per_torque)
        if abs(per_torque - model) > SAME_PAIR_TOLERANCE * model:
            raise RatingLoadError(
                f'rating data {path} describe another gear pair than the surface: static '
                f"mesh force per torque {per_torque:.6g} N/(N*m) against the surface's "
                f"{model:.6g} (set rating_path to the gear pair's rating file)", False)
    return safety
