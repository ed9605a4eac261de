"""
Level nodes above the separation boundary, as far as the upper branch of a jump region.

docs/theory.md section 12.4. Below a resonance that the separation softens, the upper
periodic orbit of the jump region reaches above the separation torque: contact holds there
(the contact solution is exact) and a stable separating orbit coexists with it. At drive,
6212 rpm a continuation of the periodic solution through its folds (pseudo-arclength in the
static force) shows the branch connected to contact folding at 0.631 T_sep and again at
1.157 T_sep; at 6917 rpm, 1.08 T_sep the orbit carries 1405 N with the teeth apart 44 % of
the cycle, against the contact solution's 840 N. An alert must be judged on the larger
motion, so the levels ``1 + k step`` (k = 1 .. count) are appended above the boundary,
each node holding the contact solution there, and :mod:`surface.upper_orbits` follows the
upper branch into them from the boundary and the levels below as it does below T_sep: a
node it reaches holds the orbit, flagged, the contact solution as its smaller motion.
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

from hypoid_ros.surface import nonlinear_nodes as nln
import numpy as np


def levels_above(count, step):
    """Return the levels above the boundary: 1 + step, 1 + 2 step, ..., 1 + count step."""
    return tuple(round(1.0 + k * float(step), 12) for k in range(1, int(count) + 1))


def with_contact_above(nodes, levels, harmonics_chunks, separation_torque, per_torque):
    """
    Return the level nodes ``nodes`` with ``levels`` (> 1, ascending) appended, in contact.

    :param nodes: :class:`~hypoid_ros.surface.levels.LevelNodes` whose last level is the
        boundary s = 1 (after :func:`surface.two_motions.with_two_motions`).
    :param harmonics_chunks: the contact harmonics of the speed nodes, chunk by chunk.
    :param separation_torque: T_sep of each speed node (N*m); ``per_torque`` F_bar per N*m.
    :returns: the nodes with a column per level: the contact solution's F_max and F_min at
        ``s T_sep`` (exact), no part apart, no impact, solved where loaded, on one motion.
    """
    if not levels:
        return nodes
    t_sep = np.asarray(separation_torque, dtype=float)
    contact = [nln.contact_extrema(harmonics_chunks, s * t_sep, per_torque) for s in levels]
    loaded = t_sep > 0.0
    width = len(levels)
    column = {
        'force_max_n': np.stack([np.where(loaded, f_max, np.nan) for f_max, _ in contact],
                                axis=1),
        'force_min_n': np.stack([np.where(loaded, f_min, np.nan) for _, f_min in contact],
                                axis=1),
        'separation_fraction': np.where(loaded[:, None], 0.0, np.nan) * np.ones((1, width)),
        'impact': np.zeros((t_sep.size, width), dtype=nodes.impact.dtype),
        'solved': np.repeat(loaded[:, None], width, axis=1),
        'marched': np.zeros((t_sep.size, width), dtype=bool),
        'two_motions': np.zeros((t_sep.size, width), dtype=bool),
        'lower_force_max_n': np.full((t_sep.size, width), np.nan),
        'lower_force_min_n': np.full((t_sep.size, width), np.nan),
    }
    appended = {}
    for name, values in column.items():
        current = getattr(nodes, name)
        if current is None:
            continue
        appended[name] = np.concatenate([current, values.astype(current.dtype)], axis=1)
    return dataclasses.replace(nodes, levels=np.concatenate([nodes.levels, levels]),
                               **appended)
