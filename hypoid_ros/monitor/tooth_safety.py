# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Safety factors of the teeth at the model's dynamic mesh force (docs/rating.md section 13).

The peak total normal mesh force of a mesh cycle (the surface's F_max, N) is rated as the
load itself: F_mt1 = F cos(alpha_n) cos(beta_m1) into ISO 10300-2/-3 Method B1 with
K_v = 1 (docs/rating.md section 9), through the durability module's stress table
(:class:`hypoid_ros.durability.damage.StressTable`), so that no ISO formula is written twice.
The permissible stresses are the rating's (at the data's speed and number of load cycles):

    S_H = min(sigma_HP1, sigma_HP2) / sigma_H,   S_F1 = sigma_FP1 / sigma_F1,
    S_F2 = sigma_FP2 / sigma_F2

One scalar form (plain Python: the live core) and one array form (offline analysis), the
same arithmetic, held against each other by the tests.
"""

import functools
import math
import os
from typing import Tuple

import numpy as np

# The bundled pair's rating data, below the package root (hypoid_ros.paths.share_path).
DEFAULT_RATING = ('config', 'rating', 'gear_pair_rating.yaml')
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
    S_H, S_F1, S_F2 [-] of a gear pair at a peak normal mesh force [N].

    ``rated_normal_force_n``: the normal mesh force at the rating data's torque T_1
    (F_mt1 = 2000 T_1 / d_m1 over cos(alpha_n) cos(beta_m1)), the reference of the amplitude
    limit.
    """

    def __init__(self, data, table=None):
        from hypoid_ros.durability.damage import stress_table
        from hypoid_ros.rating.rate import prepare
        from hypoid_ros.rating.trace import Trace
        self.data = data
        self.table = table if table is not None else stress_table(data)
        prep = prepare(data, Trace())
        self.sigma_hp_mpa = float(min(prep.sigma_HP))
        self.sigma_fp_mpa = (float(prep.sigma_FP[0]), float(prep.sigma_FP[1]))
        self.tangential_per_normal = math.cos(data.alpha_nD_rad) * math.cos(
            data.pinion.beta_m_rad)
        self.rated_normal_force_n = (2000.0 * data.T_1_N_m / data.pinion.d_m_mm /
                                     self.tangential_per_normal)
        self._permissible = np.array([self.sigma_hp_mpa, *self.sigma_fp_mpa])

    @classmethod
    def from_file(cls, path):
        """Build from a rating data YAML file (hypoid_ros.rating.data.load_rating_data)."""
        from hypoid_ros.rating.data import load_rating_data
        return cls(load_rating_data(path))

    def safety(self, peak_force_n: float) -> Tuple[float, float, float]:
        """Return (S_H, S_F1, S_F2) at a peak normal force [N]; inf where it is <= 0."""
        sigma = self.table.stress_scalar(peak_force_n * self.tangential_per_normal)
        if not sigma[0] > 0.0:
            return (math.inf, math.inf, math.inf)
        return (self.sigma_hp_mpa / sigma[0], self.sigma_fp_mpa[0] / sigma[1],
                self.sigma_fp_mpa[1] / sigma[2])

    def safety_array(self, peak_force_n) -> np.ndarray:
        """Array form of :meth:`safety`: [sample, (S_H, S_F1, S_F2)]."""
        force = np.asarray(peak_force_n, dtype=float)
        loaded = force > 0.0
        sigma = self.table.stress(np.where(loaded, force, 1.0) * self.tangential_per_normal)
        out = self._permissible[None, :] / sigma
        out[~loaded] = math.inf
        return out


def rating_file(rating_path: str) -> str:
    """Return the rating data file of a ``rating_path`` parameter (empty: the bundled one)."""
    if rating_path:
        return rating_path
    from hypoid_ros.paths import share_path
    return share_path(*DEFAULT_RATING)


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
    from hypoid_ros.rating.data import RatingDataError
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
