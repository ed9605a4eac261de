"""
Separating nodes where two steady motions coexist: the larger one, flagged (theory 12.4).

The continuation of :mod:`surface.levels` follows one periodic orbit per node, the one it
reaches from contact. A larger steady motion can coexist with it: a rattle reached from the
contact start that climbs far above the orbit, or the motion an unstable orbit leaves for.
An alert must be judged on the larger motion. So at every ``every``-th speed node the
orbit nodes are marched from the contact start as well (the march of
:mod:`surface.marched_levels`, the same settings); a node whose march is larger than its
orbit by more than the tolerance (and, where by less than 10 %, in the window after too)
has two steady motions. Around such a node, and next to a node the march already holds
whose F_max is above the orbit beside it (the rattle's edge), every orbit node of the
speed cell is marched too. A node with two motions holds the marched (larger) one, keeps
the orbit as its lower motion, and is flagged; the query flags a sample that uses one.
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

from hypoid_ros.surface.levels import exceeds, NODE_FIELDS
import numpy as np

# A march within this factor of the orbit's F_max is confirmed a window later (a slow
# approach to the orbit reads a few per cent above it; nine in ten of the second motions
# found lie more than 10 % above their orbit).
CLOSE = 1.1


def checked_speed_nodes(count, every):
    """Return the mask of the ``count`` speed nodes checked: every ``every``-th and the last."""
    checked = np.zeros(count, dtype=bool)
    checked[::every] = True
    checked[-1] = True
    return checked


def cells_to_march(orbit, marched, two, every, force_max_n, fraction, force_n):
    """
    Return the [speed, level] orbit nodes between the checked speed nodes to march.

    Between two checked speed nodes (:func:`checked_speed_nodes`) a node is marched where
    it is an orbit node and either checked node of its cell, at its level, has two motions,
    or a node of the cell the march holds (no orbit there, its ends included) has an F_max
    (``force_max_n``) above the node's orbit by more than the tolerance: a rattle beside
    the orbit, which the march from contact may reach at the orbit node too (coast,
    5300 rpm, 0.3 T_sep: nodes of 484 N orbits between marched ones of 795-814 N, the
    march from contact at them 804-809 N).
    """
    n = orbit.shape[0]
    rows = np.arange(n)
    low = (rows // every) * every
    high = np.minimum(low + every, n - 1)
    rattle = np.where(marched & np.isfinite(force_max_n), force_max_n, -np.inf)
    # The largest marched F_max of each cell [k every, (k + 1) every], both ends included.
    largest = np.maximum.reduceat(rattle, np.arange(0, n, every), axis=0)
    largest = np.maximum(largest, rattle[np.minimum(np.arange(0, n, every) + every, n - 1)])
    beside = exceeds(largest[rows // every], force_max_n, fraction, force_n)
    between = ~checked_speed_nodes(n, every)
    return orbit & between[:, None] & (two[low] | two[high] | beside)


def with_two_motions(nodes, march, speeds, static_at_boundary, every, periods, window,
                     fraction, force_n):
    """
    Return the level nodes ``nodes`` with their orbits checked for a larger motion.

    :param nodes: :class:`~hypoid_ros.surface.levels.LevelNodes` after the march of the
        nodes without an orbit (:func:`surface.marched_levels.with_marched`).
    :param march: the flank's :class:`~hypoid_ros.dynamics.marching.MeshMarch`.
    :param speeds: the speed nodes (rad/s); ``static_at_boundary`` F_bar at T_sep there.
    :param every: check every ``every``-th speed node (0: no check).
    :param periods: mesh periods marched; ``window``: the last ones the statistics take.
    :param fraction: relative tolerance, ``force_n`` the absolute one (N).
    :returns: the nodes with ``two_motions`` ([speed, level], True where the node holds the
        larger of two motions), ``lower_force_max_n`` / ``lower_force_min_n`` (the orbit
        there, NaN elsewhere) and ``two_motion_marches`` (the points marched).
    """
    two = np.zeros(nodes.solved.shape, dtype=bool)
    if every == 0 or periods == 0:
        return _with_lower(nodes, two, 0)
    loaded = (static_at_boundary > 0.0) & (speeds > 0.0)
    orbit = nodes.solved & loaded[:, None]
    marched = nodes.marched if nodes.marched is not None else np.zeros_like(orbit)
    values = {name: np.array(getattr(nodes, name)) for name in NODE_FIELDS}
    first = orbit & checked_speed_nodes(len(speeds), every)[:, None]
    marches = _mark_larger(first, nodes, march, speeds, static_at_boundary, periods, window,
                           fraction, force_n, two, values)
    second = cells_to_march(orbit, marched, two, every, values['force_max_n'], fraction,
                            force_n)
    marches += _mark_larger(second, nodes, march, speeds, static_at_boundary, periods,
                            window, fraction, force_n, two, values)
    return dataclasses.replace(_with_lower(nodes, two, marches), **values)


def _with_lower(nodes, two, marches):
    """Return ``nodes`` with the flags ``two`` and their orbits as the smaller motions."""
    return dataclasses.replace(
        nodes, two_motions=two, two_motion_marches=marches,
        lower_force_max_n=np.where(two, nodes.force_max_n, np.nan),
        lower_force_min_n=np.where(two, nodes.force_min_n, np.nan))


def _mark_larger(which, nodes, march, speeds, static_at_boundary, periods, window, fraction,
                 force_n, two, values):
    """
    March the nodes ``which`` from contact; set and flag those above their orbit.

    A march larger than the orbit in its window, but by less than CLOSE, is marched again
    a window longer: a slow approach to the orbit (at 8000 rpm, drive, 0.3 T_sep the
    window's peak falls from 862 N to 850 N and 846 N over two and four windows more, the
    orbit 840 N) is no second motion; the node is flagged where the later window is larger
    too, and takes its values. Returns the points marched.
    """
    rows, columns = np.nonzero(which)
    if rows.size == 0:
        return 0
    window = min(window, periods)
    forces = nodes.levels[columns] * static_at_boundary[rows]
    orbit_max = nodes.force_max_n[rows, columns]
    run = march.run(speeds[rows], forces, periods, window)
    larger = _larger(run, orbit_max, fraction, force_n)
    close = np.flatnonzero(larger & (run.force_max_n < CLOSE * orbit_max))
    later = march.run(speeds[rows[close]], forces[close], periods + window, window)
    larger[close] = _larger(later, orbit_max[close], fraction, force_n)
    for field in dataclasses.fields(later):
        getattr(run, field.name)[close] = getattr(later, field.name)
    r, c = rows[larger], columns[larger]
    two[r, c] = True
    for name in NODE_FIELDS:
        values[name][r, c] = getattr(run, name)[larger]
    return int(rows.size + close.size)


def _larger(run, orbit_max, fraction, force_n):
    """Return where the marched F_max exceeds the orbit's by more than the tolerance."""
    return run.finite & exceeds(run.force_max_n, orbit_max, fraction, force_n)
