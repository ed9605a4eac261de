"""
Interpolation below the separation torque, in fractions of each speed's T_sep.

docs/theory.md section 12.4. At a speed node the solution bends where the teeth start to
separate, at the separation torque T_sep of that speed, and below it with the separated
part of the cycle; T_sep moves from 3 to 23 N*m over the speeds, so the separating nodes of
a speed sit at fixed fractions s = T / T_sep of its own T_sep (:mod:`surface.levels`), with
the boundary s = 1 a node (the contact F_max there, F_min = 0, no separation; the contact
F_min there is a few newtons below zero, the mesh dashpot's pull). Each speed row is
interpolated linearly in s between its two levels around the query, then the two rows are
blended in speed. A row on which the query torque is at or above that row's T_sep uses its
contact values, but below the top level where a level node around it holds the upper orbit
of a jump region (:mod:`surface.above_boundary`, flagged): there the levels' values.
Under the lowest level s_1 (s_1 / HELD_DEPTH <= s < s_1) the impacts that carry the static
force keep their peak and thin out in time (theory 12.4): the lowest level's forces and
impact code, the part of the cycle in contact linear in s from the lowest level's down to
none at s = 0. Zero torque itself is the zero-torque node
(the force-free orbit, theory 13.7). Where a level used has no solution, and under
s_1 / HELD_DEPTH, the value is undefined.

One function for the scalar and the array query (the scalar query calls it with one
sample's numbers, through the same operations written for numbers), so both give the same
numbers.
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

from hypoid_ros.common import elementwise
from hypoid_ros.surface.nonlinear_nodes import VALID_UNDEFINED
import numpy as np


# Under the lowest level s_1 its values hold down to s_1 / HELD_DEPTH: as far as the march
# shows the impacts keeping their peak (theory 12.4); below it, the impacts coming once in
# thousands of mesh periods, nothing is claimed (undefined) but at zero torque itself.
HELD_DEPTH = 128.0


def _lerp(lo, hi, w):
    return (1.0 - w) * lo + w * hi


class _ArrayOps(elementwise.ArrayOps):
    """The element-wise operations of :func:`_row` on numpy arrays."""

    @staticmethod
    def above(levels, s):
        return np.searchsorted(levels, s, side='right')


class _NumberOps(elementwise.NumberOps):
    """The same operations on one sample's numbers (numpy's per-call costs: 20 x more)."""

    above = staticmethod(bisect_right)


def _row(table, row, j, t, ops):
    """Return forces, separated part, impact, undefined, two-motion and upper flags of a row."""
    where = ops.where
    t_sep = table.separation_torque_n_m[row]
    contact = t >= t_sep
    lo_t, hi_t = table.torques_n_m[j], table.torques_n_m[j + 1]
    wt = (t - lo_t) / (hi_t - lo_t)
    lin_max = _lerp(table.force_max_n[row, j], table.force_max_n[row, j + 1], wt)
    lin_min = _lerp(table.force_min_n[row, j], table.force_min_n[row, j + 1], wt)
    # Where T_sep vanishes the row is in contact at every torque (and has no levels used).
    s = t / where(t_sep > 0.0, t_sep, 1.0)
    # The boundary s = 1 is a level, so below T_sep a query always has a level above.
    levels = table.separating_levels
    above = ops.above(levels, s)
    below = above - 1
    lo = ops.maximum(below, 0)
    hi = ops.minimum(above, levels.size - 1)
    s_lo = levels[lo]
    s_hi = levels[hi]
    valid = table.level_validity
    lo_values = (table.level_force_max_n[row, lo], table.level_force_min_n[row, lo],
                 table.level_separation_fraction[row, lo], table.level_impact[row, lo])
    hi_values = (table.level_force_max_n[row, hi], table.level_force_min_n[row, hi],
                 table.level_separation_fraction[row, hi], table.level_impact[row, hi])
    span = s_hi - s_lo
    # The span is empty only under the lowest level, where the weight is not used.
    w = (s - s_lo) / where(span > 0.0, span, 1.0)
    # Under the lowest level (lo = 0): its forces and impact, the part apart linear in s up
    # to the whole cycle at s = 0 (theory 12.4); zero torque is the zero-torque node (13.7).
    under = below < 0
    at_zero = t <= 0.0
    zero = (table.nonlinear_force_max_n[row, 0], table.nonlinear_force_min_n[row, 0],
            table.separation_fraction[row, 0], table.impact[row, 0])
    thinning = (lo_values[0], lo_values[1], _lerp(1.0, lo_values[2], s / s_lo), lo_values[3])
    upper_undefined = valid[row, hi] == VALID_UNDEFINED
    too_light = under & (s * HELD_DEPTH < s_lo)
    undefined = ops.negation(contact) & where(
        under & at_zero, table.validity[row, 0] == VALID_UNDEFINED,
        too_light | (valid[row, lo] == VALID_UNDEFINED) | upper_undefined)
    inside = [_lerp(a, b, w) for a, b in zip(lo_values[:3], hi_values[:3])]
    inside.append(ops.maximum(lo_values[3], hi_values[3]))
    values = [where(under, where(at_zero, z, u), v)
              for z, u, v in zip(zero, thinning, inside)]
    # Two steady motions at a level node used (theory 12.4): the values are the larger one.
    # Above T_sep too, up to the top level (surface.above_boundary): the upper orbit of a
    # jump region beside contact.
    flags = table.level_two_motions
    if flags is None:
        two = upper = contact & False
    else:
        flagged = (flags[row, lo] != 0) | (flags[row, hi] != 0)
        two = ops.negation(contact) & ops.negation(under & at_zero) & flagged
        upper = contact & (t_sep > 0.0) & (s < levels[levels.size - 1]) & flagged
    linear = contact & ops.negation(upper)
    return (where(linear, lin_max, values[0]), where(linear, lin_min, values[1]),
            where(linear, 0.0, values[2]), where(linear, 0, values[3]), undefined,
            two | upper, upper)


def separating_values(table, i, j, ws, t):
    """
    F_max, F_min (N), separated part, impact, undefined, two-motion and upper-orbit flags.

    ``table``: the flank's :class:`~hypoid_ros.surface.table.FlankTable`; ``i``, ``j``: the
    cell (speed, torque node indices), ``ws`` the speed weight, ``t`` the torque magnitude
    (N*m); numbers (one sample) or arrays of one shape. Undefined where a level used is
    undefined (under the lowest level: the lowest, or s below s_1 / HELD_DEPTH; at zero
    torque: the zero-torque node). Two motions where a level node used holds the larger of
    two coexisting steady motions; upper where such a node of a row in contact (at or above
    its T_sep, below the top level) gives that row the upper orbit of a jump region instead
    of the contact values.
    """
    if np.ndim(t) == 0:
        ops = _NumberOps
        low = _row(table, i, j, t, ops)
        high = _row(table, i + 1, j, t, ops)
    else:
        ops = _ArrayOps
        with np.errstate(divide='ignore', invalid='ignore'):
            low = _row(table, i, j, t, ops)
            high = _row(table, i + 1, j, t, ops)
    return (_lerp(low[0], high[0], ws), _lerp(low[1], high[1], ws),
            _lerp(low[2], high[2], ws), ops.maximum(low[3], high[3]), low[4] | high[4],
            low[5] | high[5], (low[6] & (ws < 1.0)) | (high[6] & (ws > 0.0)))
