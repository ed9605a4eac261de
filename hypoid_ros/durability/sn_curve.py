"""
S-N curves from the ISO 10300 life factors and their inverse, docs/durability.md section 3.

The permissible stress at N_L cycles is sigma_end * f(N_L), with f = Z_NT (pitting) or Y_NT
(root) as :mod:`hypoid_ros.rating.life` defines them (log-linear in N_L between the
corners) and sigma_end the permissible stress at factor 1. :meth:`SNCurve.cycles_to_failure`
inverts that function exactly: N_f(sigma) is the N_L at which sigma is permissible.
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
from functools import cached_property
import math

import numpy as np

LN10 = math.log(10.0)


@dataclass(frozen=True)
class SNCurve:
    """
    A life-factor curve as an S-N curve.

    :param points: ((N_L, factor), ...) corners, N_L ascending, factor non-increasing.
    :param sigma_end_mpa: permissible stress at factor 1 (MPa).
    :param optimum: the curve stays at 1.0 beyond its knee (rating.life's ``optimum``).
    :param below_endurance: the reading below the lowest factor (section 3): 'none' (ISO
        10300's curve: no damage there), 'elementary' (the last sloped segment continued,
        exponent k) or 'haibach' (exponent 2k - 1).
    """

    points: tuple
    sigma_end_mpa: float
    optimum: bool
    below_endurance: str

    @cached_property
    def _corners(self):
        # Computed once: the curve is frozen, and every damage evaluation needs them.
        corners = np.array(self.points, dtype=float)
        if self.optimum:
            corners[-1, 1] = 1.0
        # The sloped part ends where the factor first reaches its lowest value.
        last = int(np.argmax(corners[:, 1] <= corners[:, 1].min()))
        return np.log10(corners[:last + 1, 0]), corners[:last + 1, 1]

    @property
    def lowest_factor(self):
        """f_end, the lowest life factor of the curve (1.0 at the knee with ``optimum``)."""
        return float(self._corners[1][-1])

    @cached_property
    def slope_exponent(self):
        """k, the log-log slope of the last sloped segment: N ~ sigma^-k there."""
        log_n, f = self._corners
        return (log_n[-1] - log_n[-2]) / (math.log10(f[-2]) - math.log10(f[-1]))

    @cached_property
    def haibach_exponent(self):
        """2k - 1, k the log-log slope of the last sloped segment (Haibach)."""
        return 2.0 * self.slope_exponent - 1.0

    @cached_property
    def tail_exponent(self):
        """Return the exponent of this reading below the lowest factor (None: no damage)."""
        return {'haibach': self.haibach_exponent, 'elementary': self.slope_exponent}.get(
            self.below_endurance)

    def log_cycles_to_failure(self, sigma_mpa):
        """
        Return log10 N_f, N_f the cycles at which ``sigma_mpa`` is permissible (inf: none).

        Above the static factor the first segment is extended (shorter lives than the flat
        static limit would give; N_f >= 1). Below the lowest factor: inf ('none'),
        N_end (f_end / r)^k ('elementary') or N_end (f_end / r)^(2k - 1) ('haibach'). Zero
        stress gives inf.
        """
        with np.errstate(divide='ignore'):
            return self.log_cycles_at_log_stress(
                np.log10(np.atleast_1d(np.asarray(sigma_mpa, dtype=float))))

    def log_cycles_at_log_stress(self, log_sigma):
        """
        :meth:`log_cycles_to_failure` of log10 sigma (an array; -inf for zero stress).

        Below the lowest factor the result is linear in log sigma, so there the stress
        itself is never formed; the damage of a whole drive cycle mostly lies there.
        """
        log_n, f = self._corners
        log_r = log_sigma - math.log10(self.sigma_end_mpa)
        below = log_r < math.log10(f[-1])
        exponent = self.tail_exponent
        if exponent is not None:
            out = log_n[-1] + exponent * (math.log10(f[-1]) - log_r)
        else:
            out = np.full(log_r.shape, np.inf)
        sloped = np.flatnonzero(~below)
        if sloped.size:
            r = np.exp(log_r[sloped] * LN10)
            # np.interp needs ascending abscissae: the factor reversed.
            on_curve = np.interp(r, f[::-1], log_n[::-1])
            slope = (log_n[1] - log_n[0]) / (f[1] - f[0])
            out[sloped] = np.where(r > f[0], np.maximum(log_n[0] + (r - f[0]) * slope, 0.0),
                                   on_curve)
        return out

    def cycles_to_failure(self, sigma_mpa):
        """Return N_f (cycles) at ``sigma_mpa`` (inf where no damage), as above."""
        with np.errstate(over='ignore'):
            n_f = np.exp(self.log_cycles_to_failure(sigma_mpa) * LN10)
        return float(n_f[0]) if np.ndim(sigma_mpa) == 0 else n_f

    def damage_at_log_stress(self, log_sigma):
        """Return 1 / N_f, Miner's damage of one cycle, at log10 sigma (an array)."""
        return np.exp(self.log_cycles_at_log_stress(log_sigma) * -LN10)
