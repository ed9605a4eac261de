"""
Separating nodes on the upper periodic branch of a jump region (theory 12.4).

Below a resonance that the separation softens, two periodic orbits coexist just under the
separation torque (and the upper one above it): the lower one, near the contact solution,
which the continuation down in s from contact follows, and an upper one with the teeth
apart for a large part of the cycle (coast, 7109 rpm, 0.9 T_sep: 947 N and 1328 N). The
march from the contact start settles on the lower one, so neither :mod:`surface.levels` nor
:mod:`surface.two_motions` reaches the upper. Paths from where only the upper branch is
left do: at every ``every``-th speed node an orbit node whose level below holds a larger
F_max by more than the tolerance (the jump in s, the sign of a branch the node is not on)
is reached down in speed from 1.03 times its speed and up in torque from 0.7 times its
torque, six steps each, and the larger settled end kept; and at every ``fold_every``-th
speed node above 2000 rpm the branch connected to contact is continued through its folds
(:mod:`dynamics.fold_continuation`), and where it crosses a level with a stable orbit
larger than the node, that orbit is a seed too (drive, 6212 rpm, 0.7 T_sep: 827 N, where
the two paths end on the 514 N of the lower orbit); and an unstable orbit it crosses, where
the march 2 % off it leaves for a motion larger than the node's, is the seed of a front of
its own (drive, 7126 rpm, 0.2 T_sep: the march from the 578 N orbit leaves for a rattle of
about 1000 N beside the node's stable 396 N). Where that orbit is larger than
the node by more than the tolerance, the branch is followed to the neighbouring nodes (in
speed and in s, each from the orbit next to it; a node not reached from one neighbour is
tried from the next found beside it) until it falls within the tolerance of what they hold
or ends (the next orbit Newton settles on from a neighbour's may be another larger one:
coast, 9731 rpm, 0.9 T_sep, 2133 N with the teeth apart 2/3 of the cycle, which a load ramp
from half the torque reaches too); where Newton does not settle from the neighbour's orbit,
it is tried on the law with the contact switches smoothed, and the branch is followed on
from what settles there. An orbit found is kept where a march started 2 % off it
(theory 13.9) stays within the tolerance of it: an unstable orbit is no motion (of a node's
orbits found, the largest that stays); where the march leaves it for a motion larger than
the node's, and than the node's stable orbits found, by more than the tolerance, the node
takes the march's statistics (the front crosses onto the unstable middle orbit where it
meets the upper one in speed). Where
Newton does not settle at a node beside the branch (its 12 iterations from the neighbour's
orbit: at coast, 7109 rpm, 0.925 T_sep between two converged nodes of 1328 N and 1396 N),
the march is started on its last iterate, and where it stays within the tolerance of it the
node takes the march's statistics; the branch is followed on from settled orbits only. Such
a node holds the larger motion, keeps what it held as its lower one, and is flagged, as the
nodes of :mod:`surface.two_motions` are. Last, a node off the branch between two nodes on
it (in s or in speed), below both by more than the tolerance, is marched on the orbit
midway between theirs and takes the march where it is larger (a gap Newton left).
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

from hypoid_ros.dynamics import fold_continuation
from hypoid_ros.surface import nonlinear_nodes as nln
from hypoid_ros.surface.levels import agree, exceeds, NEWTON_ITERATIONS, NODE_FIELDS
from hypoid_ros.surface.levels import tolerance_n
from hypoid_ros.surface.two_motions import checked_speed_nodes
import numpy as np

# The sweep down in speed that reaches the upper branch: from 3 % above the node, in six
# steps (the speed grid's own spacing near the main resonance is about 0.25 %, so each step
# is a close start; the accuracy reference of theory 12.4 sweeps from 1.03 and 1.06).
SWEEP_SPAN = 1.03
SWEEP_STEPS = 6
# The continuation up in torque starts from this fraction of the node's torque.
TORQUE_START = 0.7
_NEIGHBOURS = ((-1, 0), (1, 0), (0, -1), (0, 1))
# Passes of the gap filling (_gaps_filled): a gap filled in one is a neighbour in the next.
GAP_PASSES = 2
# The continuation through the folds (_folded): at most this many steps per speed node.
FOLD_STEPS = 2000
# Nor below this speed (rad/s, 2000 rpm): there the continuation wanders (100-500 rpm, drive:
# 2,000 steps and 5-18 folds, 3 s a speed node, against 0.6-1.3 s above 2000 rpm), and the
# levels there are mostly the marched rattle (theory 12.4).
FOLD_MIN_SPEED_RAD_S = 2000.0 * np.pi / 30.0


@dataclasses.dataclass
class _Orbits:
    """
    Upper orbits found, one row per node: where, the solution there, whether it settled.

    ``converged``: settled on the exact law; ``smoothed``: settled only on the law with the
    contact switches smoothed (:func:`_followed`), which the branch is followed on from.
    """

    rows: np.ndarray
    columns: np.ndarray
    x: np.ndarray
    values: dict
    converged: np.ndarray
    smoothed: np.ndarray = None

    def __post_init__(self):
        if self.smoothed is None:
            self.smoothed = np.zeros(self.converged.shape, dtype=bool)

    def part(self, keep):
        """Return the rows ``keep`` (a mask or indices)."""
        return _Orbits(self.rows[keep], self.columns[keep], self.x[keep],
                       {name: v[keep] for name, v in self.values.items()},
                       self.converged[keep], self.smoothed[keep])

    def joined(self, other):
        """Return these orbits and ``other`` together."""
        return _Orbits(*(np.concatenate([a, b]) for a, b in (
            (self.rows, other.rows), (self.columns, other.columns), (self.x, other.x))),
            {name: np.concatenate([self.values[name], other.values[name]])
             for name in NODE_FIELDS},
            np.concatenate([self.converged, other.converged]),
            np.concatenate([self.smoothed, other.smoothed]))

    def put(self, at, other):
        """Set the rows ``at`` (indices) to those of ``other`` (as many rows)."""
        self.x[at] = other.x
        for name in NODE_FIELDS:
            self.values[name][at] = other.values[name]
        self.converged[at] = other.converged
        self.smoothed[at] = other.smoothed


def with_upper_orbits(nodes, balance, march, speeds, static_at_boundary, every, periods,
                      window, fraction, force_n, fold_every=0):
    """
    Return the level nodes ``nodes`` with the upper periodic branch where they miss it.

    :param nodes: :class:`~hypoid_ros.surface.levels.LevelNodes` after
        :func:`surface.two_motions.with_two_motions`.
    :param balance: the flank's harmonic balance; ``march`` its
        :class:`~hypoid_ros.dynamics.marching.MeshMarch`.
    :param speeds: the speed nodes (rad/s); ``static_at_boundary`` F_bar at T_sep there.
    :param every: seed at every ``every``-th speed node (0: no search).
    :param periods: mesh periods marched; ``window``: the last ones the statistics take.
    :param fraction: relative tolerance, ``force_n`` the absolute one (N).
    :param fold_every: seed also at every ``fold_every``-th speed node from the
        continuation through the folds (:func:`_folded`; 0: none).
    :returns: the nodes with ``upper_orbits`` ([speed, level], True where the node holds an
        upper orbit the march keeps), the nodes set here flagged in ``two_motions`` with
        what they held as ``lower_force_*``, and ``upper_orbit_solves`` (points solved).
    """
    upper = np.zeros(nodes.solved.shape, dtype=bool)
    if every == 0 or periods == 0:
        return dataclasses.replace(nodes, upper_orbits=upper)
    loaded = (static_at_boundary > 0.0) & (speeds > 0.0)
    marched = nodes.marched if nodes.marched is not None else np.zeros_like(nodes.solved)
    held = (nodes.solved | marched) & loaded[:, None]
    forces = nodes.levels[None, :] * static_at_boundary[:, None]
    f_max = nodes.force_max_n
    below = np.full_like(f_max, np.nan)
    below[:, 1:] = f_max[:, :-1]
    jump = exceeds(below, f_max, fraction, force_n)
    seeds = nodes.solved & loaded[:, None] & checked_speed_nodes(len(speeds), every)[:, None]
    seeds &= jump
    reached, solves = _reached(balance, speeds, forces, seeds, f_max, fraction, force_n)
    # The stable upper branch and, apart from it, the unstable orbits the march leaves for a
    # larger motion: each followed on its own, so that neither takes the other's nodes.
    fronts = [(reached, seeds)]
    if fold_every:
        stable, leaving, count = _folded(
            balance, march, speeds, static_at_boundary, nodes.levels, f_max,
            checked_speed_nodes(len(speeds), fold_every) & loaded &
            (speeds >= FOLD_MIN_SPEED_RAD_S), periods, window, fraction, force_n)
        solves += count
        seeded = np.zeros_like(seeds)
        seeded[leaving.rows, leaving.columns] = True
        fronts = [(reached.joined(stable), seeds), (leaving, seeded)]
    found = reached.part(np.zeros(0, dtype=int))
    for front, on_branch in fronts:
        spread, count = _spread(balance, speeds, forces, front, held, on_branch, f_max,
                                fraction, force_n)
        found, solves = found.joined(spread), solves + count
    kept, branch = _kept(nodes, march, balance, speeds, forces, found, periods, window,
                         fraction, force_n, solves)
    return _gaps_filled(kept, branch, march, balance, speeds, forces, held, periods, window,
                        fraction, force_n)


def _spread(balance, speeds, forces, front, held, on_branch, f_max, fraction, force_n):
    """
    Follow the branch of ``front`` to the neighbouring nodes while it is above them.

    Each step solves the neighbours of the front not ``on_branch`` yet (:func:`_followed`);
    those settled (or settled on the smoothed law) above what the node holds by more than
    the tolerance are the next front. Returns (the front's orbits and all found after, the
    points solved).
    """
    on_branch = on_branch.copy()
    found, solves = front, 0
    while front.rows.size:
        tried, count = _followed(balance, speeds, forces, front, held, on_branch)
        solves += count
        larger = exceeds(tried.values['force_max_n'], f_max[tried.rows, tried.columns],
                         fraction, force_n)
        onward = (tried.converged | tried.smoothed) & larger
        front = tried.part(onward)
        on_branch[front.rows, front.columns] = True
        # A node not reached from this neighbour is tried again from the next one found
        # beside it (at most four); the march starts on its last iterate all the same.
        found = found.joined(front).joined(tried.part(~tried.converged & ~onward))
    return found, solves


def _solved(balance, rows, columns, speeds, forces, starts, **options):
    """Solve the nodes [rows, columns] at ``speeds`` in one batch: :class:`_Orbits`."""
    batch = balance.solve_batch(speeds, forces[rows, columns], starts=starts, **options)
    return _Orbits(rows, columns, batch.coefficients,
                   {name: np.asarray(getattr(batch, name)) for name in NODE_FIELDS},
                   np.asarray(batch.converged))


def _reached(balance, speeds, forces, seeds, f_max, fraction, force_n):
    """
    Reach each seed node along two paths; keep the larger settled end where above the node.

    Down in speed from SWEEP_SPAN times the node's speed, and up in torque from
    TORQUE_START times its torque, each in SWEEP_STEPS steps (below the jump region's fold
    only the separating branch is left).
    """
    rows, columns = np.nonzero(seeds)
    steps = np.linspace(0.0, 1.0, SWEEP_STEPS + 1)
    along_speed = _path_end(balance, rows, columns, [
        (speeds[rows] * (SWEEP_SPAN + (1.0 - SWEEP_SPAN) * w), forces[rows, columns])
        for w in steps])
    along_torque = _path_end(balance, rows, columns, [
        (speeds[rows], forces[rows, columns] * (TORQUE_START + (1.0 - TORQUE_START) * w))
        for w in steps])
    take = along_torque.converged & (~along_speed.converged | (
        along_torque.values['force_max_n'] > along_speed.values['force_max_n']))
    best = along_speed
    best.x[take] = along_torque.x[take]
    best.converged[take] = True
    for name in NODE_FIELDS:
        best.values[name][take] = along_torque.values[name][take]
    larger = exceeds(best.values['force_max_n'], f_max[rows, columns], fraction, force_n)
    return best.part(best.converged & larger), 2 * rows.size * (SWEEP_STEPS + 1)


def _folded(balance, march, speeds, static_at_boundary, levels, f_max, which, periods,
            window, fraction, force_n):
    """
    Return the stable orbits above the nodes that the continuation through the folds finds.

    At each speed node ``which`` the branch connected to contact is continued through its
    folds from T_sep (:mod:`dynamics.fold_continuation`: drive, 6212 rpm, its upper part
    from 0.63 to 1.157 T_sep, 784 N at 0.66 T_sep, where the seeds' paths reach nothing
    above the 514 N of the lower orbit); where it crosses a level the exact law is solved
    from there. Returns (stable, leaving, the points solved), per node at most one of each
    (:class:`_Orbits`): the largest orbit larger than the node by more than the tolerance
    that a march started 2 % off it stays beside (the middle part of the branch, between
    its folds, is unstable), and the orbit the march leaves for the largest motion larger
    than the node's by more than the tolerance (drive, 7126 rpm, 0.2 T_sep: orbits of 382,
    578 and 700 N, the march from 578 N leaves for a rattle of about 1000 N; the node holds
    396 N).
    """
    rows, columns, starts = [], [], []
    for r in np.flatnonzero(which):
        try:
            path = fold_continuation.continued(balance, speeds[r], static_at_boundary[r],
                                               smoothing_m=fold_continuation.COARSE_SMOOTHING_M,
                                               max_steps=FOLD_STEPS)
        except RuntimeError:
            continue
        for c, level in enumerate(levels):
            for x in fold_continuation.crossings(path, level):
                rows.append(r)
                columns.append(c)
                starts.append(x)
    rows, columns = np.array(rows, dtype=int), np.array(columns, dtype=int)
    if not rows.size:
        none = _Orbits(rows, columns, np.zeros((0, balance.size)),
                       {name: np.zeros(0) for name in NODE_FIELDS}, np.zeros(0, bool))
        return none, none, 0
    forces = levels[None, :] * static_at_boundary[:, None]
    # Near a fold the path's point is not always a close start: a direct solve from it.
    solved = _solved(balance, rows, columns, speeds[rows], forces, np.array(starts))
    solved = solved.part(exceeds(solved.values['force_max_n'], f_max[rows, columns],
                                 fraction, force_n))
    if not solved.rows.size:
        return solved, solved, int(rows.size)
    run, stays = _march_beside(march, balance, speeds, forces, solved, periods, window,
                               fraction, force_n)
    node = f_max[solved.rows, solved.columns]
    leaves = _leaves(run, stays, node, fraction, force_n)
    orbit = solved.values
    # Where Newton stopped short (near the fold: drive, 6212 rpm, 1.05 T_sep) and the
    # march stays beside its iterate, the march's values, as _kept takes them.
    for name in NODE_FIELDS:
        orbit[name] = np.where(solved.converged, orbit[name], np.asarray(getattr(run, name)))
    stable = solved.part(stays & exceeds(orbit['force_max_n'], node, fraction, force_n))
    leaving, peak = solved.part(leaves), run.force_max_n[leaves]
    return (stable.part(_largest_per_node(stable.rows, stable.columns,
                                          stable.values['force_max_n'], levels.size)),
            leaving.part(_largest_per_node(leaving.rows, leaving.columns, peak, levels.size)),
            int(rows.size))


def _largest_per_node(rows, columns, peak, width):
    """Return the indices of the largest ``peak`` of each node [rows, columns], by node."""
    key = rows * width + columns
    order = np.lexsort((-peak, key))
    return order[np.concatenate([[True], key[order][1:] != key[order][:-1]])] if key.size \
        else order


def _apart(run):
    """
    Return where a march's window saw the teeth apart: a motion the march may stand for.

    A march in contact all its window is no other motion: in contact the one steady motion
    is the contact solution (a march that has not quite decayed to it above T_sep lies a
    tolerance above it: drive, 9744-10000 rpm, 1.3 T_sep, 1147 N against 1123 N).
    """
    return np.asarray(run.separation_fraction) > 0.0


def _leaves(run, stays, node_force_max_n, fraction, force_n):
    """
    Return where the march off an orbit leaves it for a motion larger than the node's.

    Larger by more than the tolerance, and a motion (:func:`_apart`); ``stays`` from
    :func:`_march_beside`.
    """
    return run.finite & ~stays & _apart(run) & exceeds(run.force_max_n, node_force_max_n,
                                                       fraction, force_n)


def _march_beside(march, balance, speeds, forces, orbits, periods, window, fraction,
                  force_n):
    """
    March 2 % off each of ``orbits`` (:class:`_Orbits`); return (the run, where it stays).

    Stays: its F_max and F_min within the tolerance of the orbit's (a stable orbit, or
    where Newton stopped short, the steady motion beside its last iterate, where the march
    stands for a motion: :func:`_apart`).
    """
    r, c = orbits.rows, orbits.columns
    static = forces[r, c]
    run = march.run(speeds[r], static, periods, min(window, periods),
                    orbits=nln.perturbed(balance.remainder_harmonics(speeds[r], static,
                                                                     orbits.x)))
    orbit = orbits.values
    return run, run.finite & (orbits.converged | _apart(run)) & agree(
        run.force_max_n, run.force_min_n, orbit['force_max_n'], orbit['force_min_n'],
        tolerance_n(orbit['force_max_n'], fraction, force_n))


def _path_end(balance, rows, columns, path):
    """
    Solve the nodes [rows, columns] along ``path`` [(speeds, forces)]; return the end.

    The first point starts from the linear solution (Newton's fallbacks on, as a direct
    solve); each step continues from the step before, settled or not (near the jump
    Newton's 12 iterations now and then stop short of the residual, and the next step
    settles from there: coast 7126 rpm, 0.875 T_sep); the end must settle.
    """
    x = None
    for speed, force in path:
        options = {} if x is None else {'max_iterations': NEWTON_ITERATIONS,
                                        'fallbacks': False}
        batch = balance.solve_batch(speed, force, starts=x, **options)
        x = batch.coefficients
    return _Orbits(rows, columns, x,
                   {name: np.array(getattr(batch, name)) for name in NODE_FIELDS},
                   np.array(batch.converged))


def _followed(balance, speeds, forces, front, held, on_branch):
    """
    Solve the neighbours of ``front`` not on the branch yet, each from its orbit.

    Where Newton does not settle on the exact law (its discontinuous sampled residual:
    drive, 6073-6135 rpm, 0.9 T_sep, one neighbour in three), it is run from the same start
    on the law with the contact switches smoothed over
    fold_continuation.COARSE_SMOOTHING_M, and on the exact law again from there; an orbit
    settled on the smoothed law only is ``smoothed`` (the march takes its values, and the
    branch is followed on from it). Returns (the solutions, the points solved).
    """
    n, m = on_branch.shape
    targets = {}
    for k in range(front.rows.size):
        for dr, dc in _NEIGHBOURS:
            r, c = front.rows[k] + dr, front.columns[k] + dc
            if 0 <= r < n and 0 <= c < m and held[r, c] and not on_branch[r, c]:
                targets[(r, c)] = k
    rows = np.array([r for r, _ in targets], dtype=int)
    columns = np.array([c for _, c in targets], dtype=int)
    source = np.array(list(targets.values()), dtype=int)
    if not targets:
        return front.part(source), 0
    options = {'max_iterations': NEWTON_ITERATIONS, 'fallbacks': False}
    tried = _solved(balance, rows, columns, speeds[rows], forces, front.x[source], **options)
    left = np.flatnonzero(~tried.converged)
    if left.size:
        r, c = rows[left], columns[left]
        soft = _solved(fold_continuation.smoothed(balance, fold_continuation.COARSE_SMOOTHING_M),
                       r, c, speeds[r], forces, front.x[source[left]], **options)
        exact = _solved(balance, r, c, speeds[r], forces, soft.x, **options)
        only_soft = soft.converged & ~exact.converged
        soft.smoothed, soft.converged = only_soft, np.zeros_like(only_soft)
        tried.put(left[exact.converged], exact.part(exact.converged))
        tried.put(left[only_soft], soft.part(only_soft))
    return tried, rows.size + 2 * left.size


def _kept(nodes, march, balance, speeds, forces, found, periods, window, fraction, force_n,
          solves):
    """
    March 2 % off each orbit found; set the nodes where the march stays beside it or leaves.

    Stays: the orbit (where Newton settled) or the march beside it (where not) is set. Leaves
    for a steady motion larger than the node's, and than the stable orbits found at the
    node, by more than the tolerance: the march is set (surface.two_motions sets such a
    motion too). The front of :func:`_followed` crosses from
    the upper orbit onto the unstable middle one where the two meet in speed (drive, 6083
    rpm, 0.9 T_sep: orbits of 595, 985 and 1068 N; the march from 985 N leaves for 1084 N).
    """
    upper = np.zeros(nodes.solved.shape, dtype=bool)
    two = np.array(nodes.two_motions) if nodes.two_motions is not None else upper.copy()
    lower = [np.array(a) if a is not None else np.full(upper.shape, np.nan)
             for a in (nodes.lower_force_max_n, nodes.lower_force_min_n)]
    values = {name: np.array(getattr(nodes, name)) for name in NODE_FIELDS}
    # The starts of a node: its converged orbits (one of those within the tolerance of each
    # other), else its first iterate; the largest that the march keeps is set.
    key = found.rows * upper.shape[1] + found.columns
    settled_at = np.zeros(upper.size, dtype=bool)
    settled_at[key[found.converged]] = True
    order = np.lexsort((-found.values['force_max_n'], ~found.converged, key))
    keep, last = [], {}
    for i in order:
        if found.converged[i]:
            peak = found.values['force_max_n'][i]
            if key[i] in last and last[key[i]] - peak <= tolerance_n(peak, fraction, force_n):
                continue
            last[key[i]] = peak
            keep.append(i)
        elif not settled_at[key[i]] and key[i] not in last:
            last[key[i]] = np.inf
            keep.append(i)
    found = found.part(np.array(keep, dtype=int))
    r, c = found.rows, found.columns
    if r.size:
        run, stays = _march_beside(march, balance, speeds, forces, found, periods, window,
                                   fraction, force_n)
        leaves = _leaves(run, stays, values['force_max_n'][r, c], fraction, force_n)
        stays &= exceeds(run.force_max_n, values['force_max_n'][r, c], fraction, force_n)
        orbit = found.values
        settled = stays & found.converged
        beside = stays & ~found.converged
        # A march that leaves an orbit stands for a node's motion only where it is larger
        # than the node's stable orbits by more than the tolerance.
        at = r * upper.shape[1] + c
        top = np.full(upper.size, -np.inf)
        np.maximum.at(top, at[settled], orbit['force_max_n'][settled])
        leaves &= exceeds(run.force_max_n, top[at], fraction, force_n)
        # Of a node's motions, the largest.
        peak = np.where(settled, orbit['force_max_n'],
                        np.where(beside | leaves, run.force_max_n, -np.inf))
        first = np.zeros(stays.size, dtype=bool)
        first[_largest_per_node(found.rows, found.columns, peak, upper.shape[1])] = True
        settled &= first
        # Where Newton settled, the orbit; where not, the march that stays beside its last
        # iterate (the steady motion is there; the balance's 32 harmonics do not resolve it),
        # or that leaves the orbit for the larger motion.
        marched = (beside | leaves) & first
        _set(values, two, lower, r[settled], c[settled],
             {name: orbit[name][settled] for name in NODE_FIELDS})
        _set(values, two, lower, r[marched], c[marched],
             {name: np.asarray(getattr(run, name))[marched] for name in NODE_FIELDS})
        upper[r[settled], c[settled]] = True
        # The branch the gaps are filled from: the orbits the march stays beside.
        found = found.part((settled | beside) & first)
    return dataclasses.replace(
        nodes, upper_orbits=upper, two_motions=two, lower_force_max_n=lower[0],
        lower_force_min_n=lower[1], upper_orbit_solves=int(solves), **values), found


def _set(values, two, lower, rows, columns, source):
    """
    Set the nodes [rows, columns] to ``source`` {field: values}, flagged as on two motions.

    A node that held two motions already keeps its smaller one; else what it held is.
    """
    fresh = ~two[rows, columns]
    lower[0][rows[fresh], columns[fresh]] = values['force_max_n'][rows[fresh], columns[fresh]]
    lower[1][rows[fresh], columns[fresh]] = values['force_min_n'][rows[fresh], columns[fresh]]
    for name in NODE_FIELDS:
        values[name][rows, columns] = source[name]
    two[rows, columns] = True


def _gaps_filled(nodes, branch, march, balance, speeds, forces, held, periods, window,
                 fraction, force_n):
    """
    March the gaps of the branch; set those where the march is larger than what they held.

    ``branch``: the nodes :func:`_kept` set, with the coefficients their march started on.
    A gap (:func:`gaps`) is a node where Newton stopped short from both neighbours (drive,
    7212 rpm, 0.95 T_sep: the lower orbit's 1023 N between upper-branch nodes of 1457 and
    1489 N at the speed nodes either side; coast, 9862 rpm, 0.85 T_sep: 896 N between
    1917 and 2103 N at 0.825 and 0.9). It is marched on the orbit midway between its
    neighbours' (the mean of their coefficients); where the march lies above what it held
    by more than the tolerance it takes the march's statistics (1468 N and 1982 N there),
    flagged, what it held kept as its smaller motion.
    GAP_PASSES times, the nodes set counting as on the branch in the next.
    """
    n, m = nodes.solved.shape
    starts = np.full((n, m, branch.x.shape[1]), np.nan)
    starts[branch.rows, branch.columns] = branch.x
    on = np.zeros((n, m), dtype=bool)
    on[branch.rows, branch.columns] = True
    values = {name: np.array(getattr(nodes, name)) for name in NODE_FIELDS}
    two = np.array(nodes.two_motions)
    lower = [np.array(nodes.lower_force_max_n), np.array(nodes.lower_force_min_n)]
    for _ in range(GAP_PASSES):
        rows, columns, x = gaps(on, held, values['force_max_n'], starts, fraction, force_n)
        if rows.size == 0:
            break
        static = forces[rows, columns]
        run = march.run(speeds[rows], static, periods, min(window, periods),
                        orbits=balance.remainder_harmonics(speeds[rows], static, x))
        up = run.finite & _apart(run) & exceeds(
            run.force_max_n, values['force_max_n'][rows, columns], fraction, force_n)
        r, c = rows[up], columns[up]
        _set(values, two, lower, r, c,
             {name: np.asarray(getattr(run, name))[up] for name in NODE_FIELDS})
        on[r, c] = True
        starts[r, c] = x[up]
    return dataclasses.replace(nodes, two_motions=two, lower_force_max_n=lower[0],
                               lower_force_min_n=lower[1], **values)


def gaps(on, held, force_max_n, starts, fraction, force_n):
    """
    Return (rows, columns, starts) of the gaps of a branch: [speed, level] nodes.

    A gap is a node held (``held``) and not on the branch (``on``) whose two neighbours in
    s at its speed, or else in speed at its level, are on it, each with an F_max above the
    node's by more than the tolerance; its start is the mean of their ``starts``
    ([speed, level, coefficients]).
    """
    found = {}
    for dr, dc in ((0, 1), (1, 0)):
        rows, columns = np.nonzero(held & ~on)
        before = (rows - dr, columns - dc)
        after = (rows + dr, columns + dc)
        inside = ((before[0] >= 0) & (before[1] >= 0) & (after[0] < on.shape[0]) &
                  (after[1] < on.shape[1]))
        rows, columns = rows[inside], columns[inside]
        before = (before[0][inside], before[1][inside])
        after = (after[0][inside], after[1][inside])
        between = np.flatnonzero(on[before] & on[after] & exceeds(
            np.minimum(force_max_n[before], force_max_n[after]), force_max_n[rows, columns],
            fraction, force_n))
        midway = 0.5 * (starts[before[0][between], before[1][between]] +
                        starts[after[0][between], after[1][between]])
        for k, x in zip(between, midway):
            found.setdefault((int(rows[k]), int(columns[k])), x)
    keys = sorted(found)
    width = starts.shape[2]
    return (np.array([r for r, _ in keys], dtype=int), np.array([c for _, c in keys], dtype=int),
            np.array([found[key] for key in keys]).reshape(len(keys), width))
