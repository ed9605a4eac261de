"""
Interpolation below the separation torque, with the separation boundary as a node.

docs/theory.md section 12.4. At a speed node the solution bends where the teeth start to
separate, at the separation torque T_sep of that speed: above it the contact extremes
hold exactly, below it the nonlinear ones. Interpolating across a torque cell that contains
T_sep mixes the two (a nonlinear node below, a linear node above) and misses the bend:
at 8037 rpm, 20 N*m that gave F_max 4.5 % low and a positive F_min where the teeth
separate. Here each speed row is interpolated in torque between its separating nodes
below T_sep and, as the last node, the boundary itself: (T_sep, the contact F_max there,
F_min = 0, no separation; the contact F_min there is a few newtons below zero, the mesh
dashpot's pull), then the two rows are blended in speed. A row on which the query torque
is at or above that row's T_sep uses its contact values.

One function for the scalar and the array query (the scalar query calls it with scalars),
so both give the same numbers.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.surface.nonlinear_nodes import VALID_UNDEFINED
import numpy as np


def _lerp(lo, hi, w):
    return (1.0 - w) * lo + w * hi


def _row(table, row, j, t):
    """Return forces, separated part, impact, undefined flag of one speed row at ``t``."""
    torques = table.torques_n_m
    lo_t, hi_t = torques[j], torques[j + 1]
    width = hi_t - lo_t
    t_sep = table.separation_torque_n_m[row]
    contact = t >= t_sep
    wt = (t - lo_t) / width
    lin_max = _lerp(table.force_max_n[row, j], table.force_max_n[row, j + 1], wt)
    lin_min = _lerp(table.force_min_n[row, j], table.force_min_n[row, j + 1], wt)
    # The upper neighbour: the next node while it still separates, else the boundary.
    node_above = hi_t < t_sep
    boundary_max = _lerp(table.force_max_n[row, j], table.force_max_n[row, j + 1],
                         np.clip((t_sep - lo_t) / width, 0.0, 1.0))
    nl_max, nl_min = table.nonlinear_force_max_n, table.nonlinear_force_min_n
    apart, impact, validity = table.separation_fraction, table.impact, table.validity
    hi_max = np.where(node_above, nl_max[row, j + 1], boundary_max)
    hi_min = np.where(node_above, nl_min[row, j + 1], 0.0)
    hi_apart = np.where(node_above, apart[row, j + 1], 0.0)
    hi_impact = np.where(node_above, impact[row, j + 1], 0)
    top = np.where(node_above, hi_t, t_sep)
    # In a contact row the weight is not used (and top - lo_t may vanish there).
    w = (t - lo_t) / np.where(contact, 1.0, top - lo_t)
    # The zero-torque node (the force-free orbit, theory 13.7) is the limit T -> 0, not a
    # value to interpolate from: between it and the next node the solution rises steeply
    # and jumps between branches (13.7), so a loaded torque in that cell is undefined.
    undefined = ~contact & ((validity[row, j] == VALID_UNDEFINED) | (
        node_above & (validity[row, j + 1] == VALID_UNDEFINED)) | ((lo_t <= 0.0) & (t > 0.0)))
    return (np.where(contact, lin_max, _lerp(nl_max[row, j], hi_max, w)),
            np.where(contact, lin_min, _lerp(nl_min[row, j], hi_min, w)),
            np.where(contact, 0.0, _lerp(apart[row, j], hi_apart, w)),
            np.where(contact, 0, np.maximum(impact[row, j], hi_impact)),
            undefined)


def separating_values(table, i, j, ws, t):
    """
    F_max, F_min (N), separated part, impact code and undefined flag below T_sep.

    ``table``: the flank's :class:`~hypoid_ros.surface.table.FlankTable`; ``i``, ``j``: the
    cell (speed, torque node indices), ``ws`` the speed weight, ``t`` the torque magnitude
    (N*m); scalars or arrays of one shape. Undefined where a separating node used is
    undefined, or the cell is the one next to zero torque and the torque is not zero (the
    forces are then not meaningful).
    """
    with np.errstate(divide='ignore', invalid='ignore'):
        low = _row(table, i, j, t)
        high = _row(table, i + 1, j, t)
    return (_lerp(low[0], high[0], ws), _lerp(low[1], high[1], ws),
            _lerp(low[2], high[2], ws), np.maximum(low[3], high[3]), low[4] | high[4])
