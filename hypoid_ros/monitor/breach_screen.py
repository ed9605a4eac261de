"""
Torques at which a dangerous band cannot predict a breach: a screen before the query.

A band is judged at the torque now applied by a surface query at its critical speed
(conditions.breach). With the stress criteria almost every band is dangerous somewhere in
the torque range (its top lies above the rated torque), so the offline pass would query
the surface at every band for most samples. The screen answers, per torque cell of the
flank table (between two torque nodes), whether a breach is possible there at all, from
bounds that hold for every torque in the cell:

- the cell lies above the separation torque at both speed nodes around the critical speed
  and above ``light_load_torque_n_m``: the query is linear there, defined, not light, and
  the teeth do not separate;
- bilinear interpolation stays within its four corners, so the peak force (nominal or
  P95), F_max and F_min are bounded by the corners' extremes, and K_v by the largest peak
  over the static force at the cell's lower torque;
- the tooth stresses grow with the force (ISO 10300-2/-3), so the safety factors are
  bounded below by those at the largest peak (at the critical speed, where the query is,
  and the fatigue strength, as the prediction judges them).

A cell passes when none of these bounds breaches a WARN limit (with a relative margin of
1e-9 for rounding): no torque in it can give a breach, and the query is skipped. Every
other cell (separation, light load, beyond the torque range, a breach possible) goes to
the query, so the screen never changes a result; test/monitor/test_breach_screen.py
checks that against the query on dense torques.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from bisect import bisect_right
import math

from hypoid_ros.common.conventions import CODE_COAST, FLANK_COAST, flank_code, FLANK_DRIVE
from hypoid_ros.monitor.conditions import BAND_P95
from hypoid_ros.surface.memo import memo_of, surface_memo
from hypoid_ros.surface.table import P95
import numpy as np

# Relative margin on the bounds: interpolation rounding can exceed a corner by a few ulps.
_MARGIN = 1e-9


def passing_cells(surface, table, speed_rad_s: float, limits, safety) -> np.ndarray:
    """
    Return, per torque cell of ``table``, whether no torque in it can predict a breach.

    ``table``: the FlankTable the query at ``speed_rad_s`` (the critical speed) uses;
    ``limits``: conditions.Limits; ``safety``: a ToothSafety, or None (no stress criteria).
    A speed outside the table passes nothing.
    """
    speeds = surface.speeds_rad_s
    torques = np.asarray(table.torques_n_m, dtype=float)
    cells = torques.size - 1
    if not speeds[0] <= speed_rad_s <= speeds[-1] or cells < 1:
        return np.zeros(max(cells, 0), dtype=bool)
    i = min(int(np.searchsorted(speeds, speed_rad_s, side='right')), speeds.size - 1) - 1
    rows = slice(i, i + 2)
    low = torques[:-1]
    t_sep = float(np.max(table.separation_torque_n_m[rows]))
    per_torque = float(table.static_force_per_torque)
    ok = (low > t_sep * (1.0 + _MARGIN) + 1e-12) & (low >= limits.light_load_torque_n_m) & (
        per_torque > 0.0)

    def corner_max(values):
        v = np.asarray(values)[rows]
        return np.maximum(np.max(v[:, :-1], axis=0), np.max(v[:, 1:], axis=0))

    f_min = -corner_max(-np.asarray(table.force_min_n))
    nominal = np.maximum(corner_max(table.force_max_n), -f_min)
    peak = nominal
    if limits.band_statistic == BAND_P95:
        peak = corner_max(table.peak_abs_bounds_n[P95])
    peak = peak * (1.0 + _MARGIN)
    if limits.kv_warn > 0.0:
        with np.errstate(divide='ignore'):
            ok &= peak / (per_torque * low) < limits.kv_warn * (1.0 - _MARGIN)
    if limits.amplitude_warn_n > 0.0:
        # The amplitude is (peak - F_min) / 2 with the nominal peak max(F_max, -F_min).
        ok &= (nominal - f_min) * 0.5 * (1.0 + _MARGIN) <= limits.amplitude_warn_n
    if safety is not None and (limits.s_h_warn > 0.0 or limits.s_f_warn > 0.0):
        s = safety.safety_array(peak, np.full(peak.shape, speed_rad_s))
        ok &= (s[:, 0] >= limits.s_h_warn * (1.0 + _MARGIN)) & (
            np.minimum(s[:, 1], s[:, 2]) >= limits.s_f_warn * (1.0 + _MARGIN))
    return ok


class Screen:
    """The passing cells of each critical speed of one surface, limits and rating."""

    def __init__(self, surface, limits, safety):
        self.surface = surface
        self.limits = limits
        self.safety = safety
        tables = getattr(surface, 'tables', None)
        # A test double without tables is not screened.
        self.tables = (None if tables is None or not hasattr(surface, 'speeds_rad_s') else
                       [tables[FLANK_DRIVE], tables[FLANK_COAST]])
        self._passing = {}
        self._knots = (None if self.tables is None else
                       [t.torques_n_m.tolist() for t in self.tables])

    def cells_of(self, speeds, torques):
        """
        Flank (0 drive, 1 coast) and torque cell of each sample's query at a critical speed.

        The query's speed has the sample's sign; zero torque is judged on the drive flank,
        as the surface does. The cell is -1 beyond the flank's torque range.
        """
        speeds, torques = np.asarray(speeds, dtype=float), np.asarray(torques, dtype=float)
        # The query's speed: the critical speed with the sample's sign (-0.0 negative).
        flank = (flank_code(np.copysign(1.0, speeds), torques) == CODE_COAST).astype(np.intp)
        cell = np.full(torques.size, -1, dtype=np.intp)
        if self.tables is not None:
            t = np.abs(torques)
            for code, table in enumerate(self.tables):
                members = flank == code
                knots = table.torques_n_m
                j = np.minimum(np.searchsorted(knots, t[members], side='right'),
                               knots.size - 1) - 1
                cell[members] = np.where(t[members] > knots[-1], -1, j)
        return flank, cell

    def may_breach(self, critical_speed_rad_s: float, speed: float, torque: float) -> bool:
        """
        Scalar form: whether the query at the critical speed may breach for one sample.

        ``speed``, ``torque``: the sample's signed pinion speed and torque, as
        :meth:`cells_of` takes them.
        """
        if self.tables is None:
            return True
        code = 1 if flank_code(math.copysign(1.0, speed), torque) == CODE_COAST else 0
        knots = self._knots[code]
        t = abs(torque)
        if not t <= knots[-1]:
            return True
        j = min(bisect_right(knots, t), len(knots) - 1) - 1
        return not self.passing(critical_speed_rad_s)[code, j]

    @property
    def passing_width(self) -> int:
        """Columns of :meth:`passing`: the most torque cells of a flank, and one more."""
        return 1 if self.tables is None else 1 + max(
            t.torques_n_m.size - 1 for t in self.tables)

    def passing(self, speed_rad_s: float) -> np.ndarray:
        """
        Return [flank, cell] whether no torque of the cell can breach at the speed.

        The last column is never passing: cell -1 of :meth:`cells_of` (beyond the range,
        or no screen) indexes it.
        """
        hit = self._passing.get(speed_rad_s)
        if hit is None:
            hit = np.zeros((2, self.passing_width), dtype=bool)
            if self.tables is not None:
                for code, table in enumerate(self.tables):
                    cells = passing_cells(self.surface, table, speed_rad_s, self.limits,
                                          self.safety)
                    hit[code, :cells.size] = cells
            self._passing[speed_rad_s] = hit
        return hit


def screen_for(surface, limits, safety) -> Screen:
    """Return the Screen of a surface, limits and rating, kept for the surface's life."""
    memo = memo_of(_MEMO, surface)
    key = (limits, id(safety))
    hit = memo.get(key)
    if hit is None or hit.safety is not safety:
        hit = memo[key] = Screen(surface, limits, safety)
    return hit


_MEMO = surface_memo()
