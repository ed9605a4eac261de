"""
The separating nodes without a periodic solution: statistics of the marched motion.

docs/theory.md 12.4 and 13.9. Where the harmonic balance settles at no level node (below
about half of T_sep near the resonances) the steady motion is mostly not periodic: runs of
mesh cycles apart, then impacts. Such a node takes the statistics of a long run of the
motion (:class:`~hypoid_ros.dynamics.marching.MeshMarch`): the largest and the smallest
mesh force over the run's last mesh periods, the part of the time apart, the impact code.
Along each level, the unsolved speed nodes form runs; each run is marched at both its ends
and at every ``every``-th node between, and its other nodes take the values linear in
speed between the marched ones around them (the statistics do not resolve a finer speed
structure than the spacing of their own window's scatter).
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

import numpy as np

_FIELDS = ('force_max_n', 'force_min_n', 'separation_fraction')


def runs(unsolved):
    """
    Yield (level, first, end) of each run of ``unsolved`` [speed, level] nodes.

    A run is a maximal range first .. end - 1 of consecutive unsolved speed nodes of one
    level.
    """
    for level in range(unsolved.shape[1]):
        edges = np.diff(np.concatenate([[0], unsolved[:, level].astype(np.int8), [0]]))
        for first, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            yield level, int(first), int(end)


def marched_nodes(unsolved, every):
    """
    Return the [speed, level] nodes to march: both ends of each run of ``unsolved``.

    Between a run's ends every ``every``-th node of it is marched too.
    """
    chosen = np.zeros_like(unsolved)
    for level, first, end in runs(unsolved):
        chosen[first:end:every, level] = True
        chosen[end - 1, level] = True
    return chosen


def with_marched(nodes, march, speeds, static_at_boundary, every, periods, window, retry=1):
    """
    Return the level nodes ``nodes`` with their loaded unsolved nodes set by ``march``.

    :param nodes: :class:`~hypoid_ros.surface.levels.LevelNodes` of the harmonic balance.
    :param march: the flank's :class:`~hypoid_ros.dynamics.marching.MeshMarch`.
    :param speeds: the speed nodes (rad/s); ``static_at_boundary`` F_bar at T_sep there.
    :param every: march every ``every``-th node of a run (and its ends).
    :param periods: mesh periods marched; ``window``: the last ones the statistics take.
    :param retry: a node whose window never saw the steady motion (no statistic) is
        marched again ``retry`` times as long, window too (1: not again).
    :returns: the nodes with ``marched`` set ([speed, level], True where marched or
        interpolated between marched nodes) and ``marched_share`` / ``periodic_share``:
        the part of the unsolved nodes marched and of those the part settled periodic.
    """
    # A node at rest has no mesh period to march (and no dynamic response to know).
    loaded = (static_at_boundary > 0.0) & (speeds > 0.0)
    unsolved = ~nodes.solved & loaded[:, None]
    if periods == 0:
        return dataclasses.replace(nodes, marched=np.zeros_like(unsolved))
    chosen = marched_nodes(unsolved, every)
    rows, columns = np.nonzero(chosen)
    forces = nodes.levels[columns] * static_at_boundary[rows]
    run = march.run(speeds[rows], forces, periods, min(window, periods))
    again = np.flatnonzero(~run.finite)
    if retry > 1 and again.size:
        longer = march.run(speeds[rows[again]], forces[again], retry * periods,
                           retry * min(window, periods))
        for field in dataclasses.fields(run):
            getattr(run, field.name)[again] = getattr(longer, field.name)
    good = run.finite
    values = {name: np.array(getattr(nodes, name)) for name in _FIELDS}
    impact = np.array(nodes.impact)
    marched = np.zeros_like(unsolved)
    marched[rows[good], columns[good]] = True
    for name in _FIELDS:
        values[name][rows[good], columns[good]] = getattr(run, name)[good]
    impact[rows[good], columns[good]] = run.impact[good]
    _between(values, impact, unsolved, marched, speeds)
    filled = unsolved & np.isfinite(values['force_max_n'])
    return dataclasses.replace(
        nodes, impact=impact, marched=filled, marched_share=float(good.sum()) / max(
            int(unsolved.sum()), 1),
        periodic_share=float(run.periodic[good].mean()) if good.any() else 0.0, **values)


def _between(values, impact, unsolved, marched, speeds):
    """Set the unsolved nodes between two marched nodes of their run, linear in speed."""
    for level, first, end in runs(unsolved):
        known = first + np.flatnonzero(marched[first:end, level])
        if known.size < 2:
            continue
        inside = np.arange(known[0], known[-1] + 1)
        todo = inside[~marched[inside, level]]
        for name in _FIELDS:
            values[name][todo, level] = np.interp(speeds[todo], speeds[known],
                                                  values[name][known, level])
        # The impact code of the nearer marched node (a code does not interpolate).
        upper = np.searchsorted(known, todo)
        lower = known[upper - 1]
        upper = known[upper]
        nearer = np.where(speeds[todo] - speeds[lower] <= speeds[upper] - speeds[todo],
                          lower, upper)
        impact[todo, level] = impact[nearer, level]
