"""
Separating nodes at fractions of each speed's separation torque (docs/theory.md 12.4).

Below the separation torque T_sep(speed) the teeth part for part of each mesh cycle and the
solution bends with the torque in a way that a torque grid shared by all speeds misses
(T_sep itself moves from 3 to 23 N*m over the speed range). The separating nodes therefore
sit at fixed fractions s = T / T_sep of each speed's own separation torque, the boundary
s = 1 always a node (the contact solution there, exact). At every speed the periodic
solution is continued down in s from the contact solution at the boundary, all speeds of
a level in one batch of the harmonic balance, each start the solution of the level above;
where Newton does not settle from there (the periodic branch ends or turns, or the
contacts become too short for the harmonics kept: theory 13.7) the level is continued in
speed from a neighbouring speed node's solution at the same level; a speed node solved by
neither stays unsolved (undefined) at that level, and its lower levels continue from the
neighbours only. The levels are refined where the interpolation in
s between two of them differs from a direct solve at their midpoint by more than the
tolerance at any checked speed.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
from dataclasses import dataclass
from typing import Optional

from hypoid_ros.surface import nonlinear_nodes as nln
from hypoid_ros.surface.separating import separating_values
import numpy as np


def base_levels(cells, low_halvings=0):
    """
    Return the levels a surface starts from: [0, 1] in ``cells`` cells, the end ones halved.

    Fractions of T_sep, ascending in (0, 1); closer near the boundary, where the separated
    part of the cycle grows fastest with falling torque, and near zero torque, where the
    contacts shorten. 10 cells: 0.05, 0.1, 0.15, 0.2, 0.3, ..., 0.8, 0.85, 0.9, 0.95. Below
    the lowest, ``low_halvings`` levels more, each half the one above (3: 0.025, 0.0125,
    0.00625): towards zero torque the teeth float for most of the time and the rattle
    impacts do not fade with the load (theory 13.9), so the values there are not the
    zero-torque node's.
    """
    count = int(cells)
    uniform = [k / count for k in range(1, count)]
    halves = [(k + 0.5) / count for k in (0, 1, count - 2, count - 1) if 0 <= k < count]
    low = [0.5 / count / 2 ** k for k in range(1, int(low_halvings) + 1)]
    return tuple(sorted({round(v, 12) for v in uniform + halves + low}))


@dataclass(frozen=True)
class LevelNodes:
    """
    The separating nodes of one flank: [speed, level] values, levels ascending in (0, 1].

    The last level is the boundary s = 1 (the contact solution there, BOUNDARY_FORCE_MIN_N).
    Forces in N; NaN (and impact 0) where ``solved`` is False. ``error_ratio``: the largest
    midpoint error of an accepted level cell in units of its tolerance, ``error_n`` the
    largest absolute F_max / F_min error there (N), ``checks`` the midpoints compared and
    ``unchecked`` the cells left over the tolerance at the smallest step or the depth limit.
    ``marched``: the nodes without a periodic solution set from the marched motion
    (:mod:`surface.marched_levels`; None: none), ``marched_share`` the part of the unsolved
    nodes marched, ``periodic_share`` the part of those that settled on a periodic orbit.
    ``two_motions`` and ``lower_force_*``: the nodes holding the larger of two motions and
    the smaller there (:mod:`surface.two_motions`, :mod:`surface.upper_orbits`);
    ``upper_orbits`` those holding the upper periodic orbit of a jump region.
    """

    levels: np.ndarray
    force_max_n: np.ndarray
    force_min_n: np.ndarray
    separation_fraction: np.ndarray
    impact: np.ndarray
    solved: np.ndarray
    error_ratio: float
    error_n: float
    checks: int
    unchecked: int
    marched: Optional[np.ndarray] = None
    marched_share: float = 0.0
    periodic_share: float = 0.0
    two_motions: Optional[np.ndarray] = None
    lower_force_max_n: Optional[np.ndarray] = None
    lower_force_min_n: Optional[np.ndarray] = None
    two_motion_marches: int = 0
    upper_orbits: Optional[np.ndarray] = None
    upper_orbit_solves: int = 0


# Newton iterations per point: from the close start of a continuation Newton settles in
# 2 to 10 where it settles at all (12: 2 % fewer nodes solved than 40, in 40 % of the time).
NEWTON_ITERATIONS = 12
# The boundary node s = 1, the top level (theory 12.4): the contact F_max there, no part of
# the cycle apart, no impact, and F_min 0 (the contact solution's F_min there is a few
# newtons below zero, the mesh dashpot's pull, within the tolerance).
BOUNDARY_FORCE_MIN_N = 0.0
# The values of a separating node (LevelNodes' fields, as the harmonic balance and the
# march name them).
NODE_FIELDS = ('force_max_n', 'force_min_n', 'separation_fraction', 'impact')


class _Continuation:
    """Solutions per level of every speed node, continued in torque and then in speed."""

    def __init__(self, balance, speeds, separation_torque, per_torque, boundary):
        self.balance = balance
        self.speeds = np.asarray(speeds, dtype=float)
        self.static_at_boundary = per_torque * np.asarray(separation_torque, dtype=float)
        self.loaded = self.static_at_boundary > 0.0
        self.found = {}
        # The boundary: contact holds, and the contact solution there (13.8) is exact.
        x, force_max = boundary
        values = self._empty()
        values['solved'] = self.loaded.copy()
        values['x'][self.loaded] = x[self.loaded]
        values['force_max_n'][self.loaded] = force_max[self.loaded]
        values['force_min_n'][self.loaded] = BOUNDARY_FORCE_MIN_N
        values['separation_fraction'][self.loaded] = 0.0
        self.found[1.0] = values

    def _empty(self):
        n = len(self.speeds)
        values = {'solved': np.zeros(n, dtype=bool), 'x': np.zeros((n, self.balance.size)),
                  'impact': np.zeros(n, dtype=np.int8)}
        values.update({name: np.full(n, np.nan) for name in NODE_FIELDS[:3]})
        return values

    def _solve(self, parts, values):
        """
        Solve ``parts`` [(level, rows, starts)] in one batch; keep the converged answers.

        Every point of a batch is independent (its own speed, force and start): batching
        the levels together pays the harmonic balance's fixed costs once.
        """
        parts = [(level, rows, starts) for level, rows, starts in parts if rows.size]
        if not parts:
            return
        rows = np.concatenate([r for _, r, _ in parts])
        forces = np.concatenate([level * self.static_at_boundary[r] for level, r, _ in parts])
        starts = None if parts[0][2] is None else np.concatenate([x for _, _, x in parts])
        batch = self.balance.solve_batch(self.speeds[rows], forces, starts=starts,
                                         max_iterations=NEWTON_ITERATIONS, fallbacks=False)
        at = 0
        for level, part, _ in parts:
            good = batch.converged[at:at + part.size]
            into = values[level]
            into['solved'][part[good]] = True
            into['x'][part[good]] = batch.coefficients[at:at + part.size][good]
            for name in NODE_FIELDS:
                into[name][part[good]] = getattr(batch, name)[at:at + part.size][good]
            at += part.size

    def solve(self, levels, rows=None):
        """
        Solve new ``levels``; each from the nearest known level above, at ``rows`` only.

        First in torque: at every speed node solved at that level above, from its solution
        (levels in descending order, so a new level can continue another one). Then, with
        ``rows`` None, in speed: a node left unsolved starts from the solution of a solved
        neighbouring node of the same level (the grid resolves every resonance, so a
        neighbour is a close start), the front moving one node per pass, all levels' fronts
        in one batch. Returns {level: values} (kept when ``rows`` is None).
        """
        values = {}
        for level in sorted(levels, reverse=True):
            known = {**self.found, **values}
            above = known[min(k for k in known if k > level)]
            take = above['solved'] & (True if rows is None else rows)
            values[level] = self._empty()
            self._solve([(level, np.flatnonzero(take), above['x'][take])], values)
        if rows is None:
            tried = {level: np.zeros(len(self.speeds), dtype=bool) for level in values}
            while True:
                parts = []
                for level, into in values.items():
                    solved = into['solved']
                    left = np.concatenate([[False], solved[:-1]])
                    right = np.concatenate([solved[1:], [False]])
                    front = np.flatnonzero(~solved & ~tried[level] & self.loaded &
                                           (left | right))
                    tried[level][front] = True
                    source = np.where(left[front], front - 1, front + 1)
                    parts.append((level, front, into['x'][source]))
                if not any(rows.size for _, rows, _ in parts):
                    break
                self._solve(parts, values)
            self.found.update(values)
        return values


def tolerance_n(f_max, fraction, force_n):
    """Return the separating regime's tolerance (N): max(``fraction`` x F_max, ``force_n``)."""
    return np.maximum(fraction * np.asarray(f_max, dtype=float), force_n)


def agree(f_max, f_min, other_max, other_min, tolerance):
    """Return whether two motions' F_max and F_min (N) each differ by at most ``tolerance``."""
    return np.maximum(np.abs(np.subtract(f_max, other_max)),
                      np.abs(np.subtract(f_min, other_min))) <= tolerance


def exceeds(peak, reference, fraction, force_n):
    """Return where ``peak`` lies above ``reference`` by more than the tolerance of ``peak``."""
    peak = np.asarray(peak, dtype=float)
    with np.errstate(invalid='ignore'):
        return peak - reference > tolerance_n(peak, fraction, force_n)


def solve_levels(balance, speeds, separation_torque, per_torque, boundary, cells, fraction,
                 force_n, min_step, max_depth, check_every, low_halvings=0):
    """
    Solve and refine the separating levels of one flank (theory 12.4).

    :param balance: the flank's :class:`~hypoid_ros.dynamics.nonlinear.HarmonicBalance`.
    :param speeds: speed nodes (rad/s); ``separation_torque`` T_sep there (N*m);
        ``per_torque`` F_bar per N*m.
    :param boundary: the contact solution at T_sep of each speed node: its coefficients
        (:func:`~hypoid_ros.surface.nonlinear_nodes.boundary_coefficients`) and F_max (N).
    :param cells: the base levels' cells, ``low_halvings`` the levels below them
        (:func:`base_levels`).
    :param fraction: relative tolerance of F_max and F_min (of the direct F_max);
        ``force_n`` the absolute one (N): the larger applies.
    :param min_step: no level cell narrower than this (fraction of T_sep) is split;
        ``max_depth``: halvings allowed per cell of the base levels.
    :param check_every: the midpoints are compared at every ``check_every``-th speed node,
        each solved there from the level above it (in torque only).
    :returns: :class:`LevelNodes`.
    """
    run = _Continuation(balance, speeds, separation_torque, per_torque, boundary)
    checked = np.zeros(len(run.speeds), dtype=bool)
    checked[::check_every] = True
    base = base_levels(cells, low_halvings)
    run.solve(base)
    bounds = base + (1.0,)
    cells = list(zip(bounds[:-1], bounds[1:]))
    worst_ratio, worst_n, checks, unchecked = 0.0, 0.0, 0, 0
    for depth in range(max_depth + 1):
        middles = run.solve([0.5 * (lo + hi) for lo, hi in cells], rows=checked)
        split = []
        for lo, hi in cells:
            middle = 0.5 * (lo + hi)
            low, high, direct = run.found[lo], run.found[hi], middles[middle]
            rows = checked & low['solved'] & high['solved'] & direct['solved']
            if not rows.any():
                continue
            checks += 1
            predicted_max = 0.5 * (low['force_max_n'] + high['force_max_n'])
            predicted_min = 0.5 * (low['force_min_n'] + high['force_min_n'])
            error = np.maximum(np.abs(predicted_max - direct['force_max_n']),
                               np.abs(predicted_min - direct['force_min_n']))[rows]
            ratio = error / tolerance_n(direct['force_max_n'][rows], fraction, force_n)
            if ratio.max() > 1.0 and depth < max_depth and middle - lo >= min_step:
                split.append((lo, hi))
                continue
            unchecked += int(ratio.max() > 1.0)
            worst_ratio = max(worst_ratio, float(ratio.max()))
            worst_n = max(worst_n, float(error.max()))
        if not split:
            break
        # The split cells' midpoints become levels, solved at every speed node.
        run.solve([0.5 * (lo + hi) for lo, hi in split])
        cells = [half for lo, hi in split for half in ((lo, 0.5 * (lo + hi)),
                                                       (0.5 * (lo + hi), hi))]
    ordered = np.array(sorted(run.found))
    table = {name: np.stack([run.found[k][name] for k in ordered], axis=1)
             for name in NODE_FIELDS + ('solved',)}
    return LevelNodes(levels=ordered, error_ratio=worst_ratio, error_n=worst_n, checks=checks,
                      unchecked=unchecked, **table)


def _solver_between(table, rows, t):
    """
    Solver of record of torque nodes at ``rows`` below T_sep: the levels around them.

    The marched statistics (theory 13.9) where either level around the node is one, else
    the harmonic balance.
    """
    levels = table.separating_levels
    if table.level_solver is None:
        return nln.SOLVER_HARMONIC_BALANCE
    above = np.searchsorted(levels, t / table.separation_torque_n_m[rows], side='right')
    last = levels.size - 1
    around = table.level_solver[rows, np.clip(above - 1, 0, last)], np.where(
        above <= last, table.level_solver[rows, np.minimum(above, last)], nln.SOLVER_LINEAR)
    marched = (around[0] == nln.SOLVER_TIME_INTEGRATION) | (
        around[1] == nln.SOLVER_TIME_INTEGRATION)
    return np.where(marched, nln.SOLVER_TIME_INTEGRATION, nln.SOLVER_HARMONIC_BALANCE)


def torque_nodes_below_separation(table):
    """
    Return ``table`` with its loaded torque nodes below T_sep set from the separating nodes.

    The values the query gives there (:func:`surface.separating.separating_values` at each
    speed node), so the node tables and the query never disagree: nonlinear where defined
    (solver: the harmonic balance of the levels), undefined otherwise, linear above T_sep
    but where the upper orbit of a jump region stands beside contact (below the top level).
    """
    n_speed, n_torque = table.force_max_n.shape
    rows, columns = np.meshgrid(np.arange(n_speed), np.arange(1, n_torque), indexing='ij')
    rows, columns = rows.ravel(), columns.ravel()
    t = table.torques_n_m[columns]
    t_sep = table.separation_torque_n_m[rows]
    near = t < t_sep * table.separating_levels[-1]
    rows, columns, t, t_sep = rows[near], columns[near], t[near], t_sep[near]
    # A node is the lower end of its speed cell (the last speed: the upper end).
    cell = np.minimum(rows, n_speed - 2)
    weight = (rows - cell).astype(float)
    j = np.minimum(columns, n_torque - 2)
    f_max, f_min, apart, impact, undefined, _, upper = separating_values(table, cell, j,
                                                                         weight, t)
    below = t < t_sep
    undefined &= below
    arrays = {name: np.array(getattr(table, name)) for name in (
        'nonlinear_force_max_n', 'nonlinear_force_min_n', 'separation_fraction', 'impact',
        'validity', 'solver')}
    done = (below | upper) & ~undefined
    r, c = rows[done], columns[done]
    arrays['nonlinear_force_max_n'][r, c] = f_max[done]
    arrays['nonlinear_force_min_n'][r, c] = f_min[done]
    arrays['separation_fraction'][r, c] = apart[done]
    arrays['impact'][r, c] = impact[done]
    arrays['validity'][r, c] = nln.VALID_NONLINEAR
    arrays['solver'][r, c] = _solver_between(table, r, t[done])
    arrays['validity'][rows[undefined], columns[undefined]] = nln.VALID_UNDEFINED
    return dataclasses.replace(table, **arrays)
