"""
Torque nodes placed where the separating solution bends (docs/theory.md section 12.4).

Below the largest separation torque every torque cell is checked at its midpoint (the
midpoint of its separating part): the harmonic balance there (section 13) against what the
query would interpolate at each speed node from the cell's ends (the boundary node of
:mod:`hypoid_ros.surface.separating` included). Where the error at any speed node exceeds
the tolerance, max(fraction x F_max, force), the midpoint becomes a node, and both halves
are checked in turn, down to a smallest cell. The solutions computed for the check are
kept and serve as the new nodes' values. The achieved error is that of the cells that
passed their check; cells stopped at the smallest step are counted, not judged.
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

from hypoid_ros.dynamics.response import cycle_extrema
from hypoid_ros.surface import nonlinear_nodes as nln
import numpy as np


@dataclass(frozen=True)
class Refinement:
    """The refined torque axis, the solutions computed on it, and the achieved error."""

    torques_n_m: np.ndarray
    solved: dict
    # Largest error found at an accepted cell's midpoint, in units of its tolerance, and
    # the worst absolute F_max / F_min errors (N) there.
    error_ratio: float
    error_n: float
    checks: int
    # Cells left unchecked at the smallest step (their parent cell exceeded the tolerance).
    unchecked: int


def boundary_force_max(harmonics_chunks, separation_torque, per_torque):
    """Return the linear F_max (N) at each speed node's separation torque (the boundary)."""
    peaks = []
    at = 0
    for harmonics in harmonics_chunks:
        count = harmonics.te.shape[0]
        static = per_torque * separation_torque[at:at + count]
        coefficients = harmonics.te + static[:, None] * harmonics.stiffness
        peaks.append(cycle_extrema(coefficients, static).peak)
        at += count
    return np.concatenate(peaks)


def _predicted(t, low, high, lo_t, hi_t, t_sep, boundary_max):
    """Return the query's row interpolation at speed nodes (surface/separating.py)."""
    node_above = hi_t < t_sep
    top = np.where(node_above, hi_t, t_sep)
    hi_max = np.where(node_above, high[0], boundary_max)
    hi_min = np.where(node_above, high[1], 0.0)
    w = (t - lo_t) / (top - lo_t)
    return (1.0 - w) * low[0] + w * hi_max, (1.0 - w) * low[1] + w * hi_min


def refine_torques(balance, static_per_torque, speeds, separation_torque, boundary_max,
                   base, fraction, force_n, min_step, max_depth):
    """
    Refine the torque axis ``base`` (N*m, first 0) in the separating regime.

    :param balance: the flank's :class:`~hypoid_ros.dynamics.nonlinear.HarmonicBalance`.
    :param static_per_torque: F_bar per N*m.
    :param separation_torque: T_sep per speed node; ``boundary_max`` the linear F_max there.
    :param fraction: relative tolerance of F_max and F_min (of the direct F_max);
        ``force_n`` the absolute one (N): the larger applies.
    :param min_step: no cell narrower than this (N*m) is split.
    :param max_depth: halvings allowed per cell of ``base`` (0: ``base`` is kept as it is).
    :returns: :class:`Refinement`.
    """
    top = float(separation_torque.max())
    solved = {}

    def solve(t):
        if t not in solved:
            solved[t] = nln.solve_runs(balance, speeds, t < separation_torque,
                                       static_per_torque * t)
        return solved[t]

    zero = (np.full(len(speeds), np.nan),) * 2
    nodes = [float(t) for t in base]
    cells = [(a, b, 0) for a, b in zip(nodes[:-1], nodes[1:]) if a < top]
    if max_depth <= 0:
        cells = []
    worst_ratio, worst_n, checks, unchecked = 0.0, 0.0, 0, 0
    while cells:
        a, b, depth = cells.pop()
        m = 0.5 * (a + min(b, top))
        if m - a < min_step or depth >= max_depth:
            unchecked += 1
            continue
        direct = solve(m)
        checks += 1
        low = zero if a <= 0.0 else solve(a)
        high = solve(b) if b < top else zero
        rows = direct[4] & np.isfinite(direct[0])
        p_max, p_min = _predicted(m, low, high, a, b, separation_torque, boundary_max)
        error = np.maximum(np.abs(p_max - direct[0]), np.abs(p_min - direct[1]))[rows]
        tolerance = np.maximum(fraction * direct[0], force_n)[rows]
        # An undefined end (zero torque, or no converged solution) is an unbounded error.
        ratio = np.where(np.isfinite(error), error / tolerance, np.inf)
        if ratio.size and ratio.max() > 1.0:
            nodes.append(m)
            cells += [(a, m, depth + 1), (m, b, depth + 1)]
        elif ratio.size:
            worst_ratio = max(worst_ratio, float(ratio.max()))
            worst_n = max(worst_n, float(error.max()))
    torques = np.array(sorted(nodes))
    kept = {t: v for t, v in solved.items() if t in set(torques.tolist())}
    return Refinement(torques_n_m=torques, solved=kept, error_ratio=worst_ratio,
                      error_n=worst_n, checks=checks, unchecked=unchecked)
