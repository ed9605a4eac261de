"""Separating nodes on the upper periodic branch of a jump region (theory 12.4)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.dynamics import impact_timedomain as itd
from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.surface import levels as lv, nonlinear_nodes as nln, upper_orbits
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RPM = np.pi / 30.0

# Nodes of the bundled surface below the main resonance (flank, rpm, level): the jump
# region, where the continuation from contact and the march from the contact start settle
# on the lower orbit; the boundary level s = 1 among them.
UPPER = (('coast', 7108.8, 0.95), ('drive', 7125.9, 0.95), ('coast', 7108.8, 1.0))


def _node(example_surface, flank, rpm, level):
    """Return (table, row, column) of the node nearest ``rpm`` at ``level``."""
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    row = int(np.argmin(np.abs(speeds - rpm * RPM)))
    column = int(np.flatnonzero(np.isclose(table.separating_levels, level))[0])
    assert abs(speeds[row] / (rpm * RPM) - 1.0) < 0.001
    return table, row, column


@pytest.mark.parametrize('flank, rpm, level', UPPER)
def test_an_upper_orbit_node_holds_the_motion_the_independent_integration_finds(
        example_surface, analysis, flank, rpm, level):
    """
    The node holds the upper orbit, the lower one beside it, and is flagged.

    The harmonic balance's orbit on the upper branch (its solver of record) lies far above
    the lower orbit the node keeps (coast, 7109 rpm, 0.95 T_sep: 1396 N against 951 N). The
    event-driven integrator of theory 13.5 (another method, in physical coordinates)
    started from rest over 150 mesh periods settles on the upper motion: its peak over the
    last 100 within 1 % of the node's (measured 0.35 %, 0.56 % and 0.13 %), the part of
    the cycle apart within 0.02 (measured at most 0.001).
    """
    table, row, k = _node(example_surface, flank, rpm, level)
    assert table.level_solver[row, k] == nln.SOLVER_HARMONIC_BALANCE
    assert table.level_two_motions[row, k] == 1
    upper, lower = table.level_force_max_n[row, k], table.level_lower_force_max_n[row, k]
    assert upper - lower > 0.3 * upper
    model = analysis.model(flank)
    oscillator = itd.ImpactOscillator(model, analysis.excitation,
                                      nl.mesh_law(model, analysis.config.backlash_m))
    static = level * table.static_force_per_torque * table.separation_torque_n_m[row]
    rest = oscillator.long_run(example_surface.speeds_rad_s[row], static, 150, 100)
    assert rest.force_max_n == pytest.approx(upper, rel=0.01)
    assert rest.separation_fraction == pytest.approx(table.level_separation_fraction[row, k],
                                                     abs=0.02)


def test_a_query_in_the_jump_region_gives_the_upper_motion_and_says_so(
        example_surface, analysis):
    """
    The worst point of the accuracy check before the upper branch: coast, 7105 rpm, 10.6 N*m.

    The surface gave 957 N there, the harmonic balance swept down in speed 1427 N
    (validation.separating_accuracy.upper_branch); the query now gives the upper motion
    within the tolerance of that direct solve and flags two motions.
    """
    speed, torque = 7105.0 * RPM, 10.6
    sample = example_surface.query(-speed, torque)
    assert sample.flank == 'coast' and sample.validity == 'nonlinear'
    assert sample.two_motions
    balance = nln.balance_of(analysis, 'coast')
    static = float(analysis.static_force(torque))
    span = speed * np.linspace(1.0, 1.03, 7)
    direct = nl.sweep(balance, span.tolist(), static, 'down')[0]
    assert direct.converged
    assert sample.peak_force_n == pytest.approx(
        direct.force_max_n, abs=lv.tolerance_n(direct.force_max_n, 0.005, 22.0))


def test_a_gap_is_a_node_below_both_its_neighbours_on_the_branch():
    """
    Gaps: held, off the branch, between two branch nodes in s or else in speed, below both.

    Their start is the mean of the neighbours' coefficients (in s where both apply).
    """
    on = np.zeros((4, 5), dtype=bool)
    held = np.ones((4, 5), dtype=bool)
    force = np.full((4, 5), 500.0)
    starts = np.zeros((4, 5, 2))
    on[1, [1, 3]] = True        # in s around (1, 2)
    force[1, [1, 3]] = [900.0, 1000.0]
    starts[1, 1], starts[1, 3] = [1.0, 2.0], [3.0, 6.0]
    on[[0, 2], 3] = True        # around (1, 3) in speed, but (1, 3) is on the branch
    force[[0, 2], 3] = 900.0
    on[[1, 3], 4] = True        # in speed around (2, 4)
    force[[1, 3], 4] = [900.0, 521.0]   # 521 N: not above 500 N by more than 22 N
    on[[0, 2], 0] = True        # in speed around (1, 0), which is not held
    force[[0, 2], 0] = 900.0
    held[1, 0] = False
    rows, columns, x = upper_orbits.gaps(on, held, force, starts, 0.005, 22.0)
    assert list(zip(rows.tolist(), columns.tolist())) == [(1, 2)]
    assert x.tolist() == [[2.0, 4.0]]
    force[3, 4] = 600.0         # now above by more than the tolerance
    rows, columns, x = upper_orbits.gaps(on, held, force, starts, 0.005, 22.0)
    assert list(zip(rows.tolist(), columns.tolist())) == [(1, 2), (2, 4)]


def test_the_continuation_through_the_folds_seeds_the_stable_upper_orbits(analysis):
    """
    Drive, 6212 rpm: the continuation through the folds gives the upper orbits as seeds.

    Where the nodes hold the lower orbit (0.66 and 0.7 T_sep: 503 and 514 N) the branch
    connected to contact crosses each level three times (lower, unstable middle, upper);
    the seed is the largest a march 2 % off it keeps: 784 N and 827 N (the middle ones,
    579 and 638 N, leave). Above the boundary at 1.05 T_sep, beside the contact solution's
    633 N, the upper motion of about 1210 N (Newton stops short there from the path; the
    march stays beside its iterate, 1217 N; the middle orbit, 1147 N, leaves); at 1.3 T_sep,
    past the fold at 1.157, none.
    """
    speeds = np.array([6212.32 * RPM])
    flank = 'drive'
    from hypoid_ros.validation import separating_accuracy as accuracy
    t_sep = accuracy.exact_separation_torque(analysis, flank, speeds)
    static = np.array([float(analysis.static_force(t_sep[0]))])
    levels = np.array([0.66, 0.7, 1.05, 1.3])
    held = np.array([[503.0, 514.0, 633.0, 708.0]])
    orbits, _, solved = upper_orbits._folded(
        nln.balance_of(analysis, flank), nln.march_of(analysis, flank), speeds, static,
        levels, held, np.array([True]), 150, 100, 0.005, 22.0)
    assert solved >= 7
    found = dict(zip(orbits.columns.tolist(), orbits.values['force_max_n'].tolist()))
    assert sorted(found) == [0, 1, 2]
    assert found[0] == pytest.approx(784.0, abs=22.0)
    assert found[1] == pytest.approx(827.0, abs=22.0)
    assert found[2] == pytest.approx(1210.0, abs=22.0)
    assert orbits.converged[:2].all() and (orbits.rows == 0).all()


def test_the_continuation_seeds_an_unstable_orbit_the_march_leaves_for_a_larger_motion(
        analysis):
    """
    Drive, 7126 rpm, 0.2 and 0.3 T_sep: below the branch's loop a rattle beside the orbit.

    The nodes hold the stable lower orbit (382 and 510 N; the march from contact and from
    rest settles there). The branch connected to contact crosses 0.2 T_sep three times,
    382, 578 and 700 N, and 0.3 T_sep at 510, 1042 and 1047 N: no larger orbit is stable,
    but the march 2 % off the 578 N orbit leaves for a rattle of about 1000 N, and off the
    1042 N one for about 1100 N. Those orbits are seeds (of a front of their own), their
    marches larger than the nodes by more than the tolerance.
    """
    speeds = np.array([7125.9 * RPM])
    flank = 'drive'
    from hypoid_ros.validation import separating_accuracy as accuracy
    t_sep = accuracy.exact_separation_torque(analysis, flank, speeds)
    static = np.array([float(analysis.static_force(t_sep[0]))])
    levels = np.array([0.2, 0.3])
    held = np.array([[396.0, 556.0]])
    balance, march = nln.balance_of(analysis, flank), nln.march_of(analysis, flank)
    stable, orbits, solved = upper_orbits._folded(balance, march, speeds, static, levels,
                                                  held, np.array([True]), 150, 100, 0.005,
                                                  22.0)
    assert solved == 6 and stable.rows.size == 0
    assert orbits.columns.tolist() == [0, 1] and orbits.converged.all()
    np.testing.assert_allclose(orbits.values['force_max_n'], [578.0, 1042.0], atol=22.0)
    forces = levels[None, :] * static[:, None]
    run, stays = upper_orbits._march_beside(march, balance, speeds, forces, orbits, 150, 100,
                                            0.005, 22.0)
    assert not stays.any()
    assert (run.force_max_n > np.array([900.0, 1000.0])).all()


def test_at_the_main_resonance_a_node_beside_the_stable_orbit_holds_the_upper_one(
        example_surface, analysis):
    """
    Drive, 8018 rpm, 0.3 T_sep: two stable orbits, 840 N and 1844 N (teeth apart 74 %).

    The march from contact and the shooting from rest settle on 840 N. The march 2 % off
    the upper orbit reads it 25 N high at 64 steps a period (1869 N), more than the
    tolerance, so the continuation's seed is the march's motion; at 256 steps the march
    stays within the tolerance of the orbit (1846 N): a stable motion. The node holds it,
    flagged, with 840 N as its smaller motion.
    """
    from hypoid_ros.dynamics.marching import MeshMarch
    from hypoid_ros.validation import separating_accuracy as accuracy
    table, row, column = _node(example_surface, 'drive', 8018.0, 0.3)
    speed = example_surface.speeds_rad_s[row]
    static = float(analysis.static_force(0.3 * table.separation_torque_n_m[row]))
    lower, upper = accuracy.fold_orbits(analysis, 'drive', speed, static)
    assert lower.force_max_n == pytest.approx(840.0, abs=22.0)
    assert upper.force_max_n == pytest.approx(1844.0, abs=22.0)
    assert upper.separation_fraction > 0.7
    balance, model = nln.balance_of(analysis, 'drive'), analysis.model('drive')
    fine = MeshMarch(model, analysis.excitation, nl.mesh_law(model, analysis.config.backlash_m),
                     steps=256)
    run = fine.run(np.array([speed]), np.array([static]), 150, 100,
                   orbits=nln.perturbed(balance.remainder_harmonics(
                       np.array([speed]), np.array([static]), upper.coefficients[None])))
    assert run.force_max_n[0] == pytest.approx(upper.force_max_n, abs=22.0)
    assert table.level_two_motions[row, column]
    assert table.level_lower_force_max_n[row, column] == pytest.approx(lower.force_max_n,
                                                                       rel=0.01)
    assert table.level_force_max_n[row, column] == pytest.approx(upper.force_max_n, rel=0.02)


def test_where_the_march_leaves_an_orbit_for_a_larger_motion_the_node_takes_the_march(
        analysis):
    """
    Drive, 6083 rpm, 0.9 T_sep: the node on the lower orbit, the unstable middle one found.

    The branch connected to contact crosses the level three times (continuation through
    the folds): 595 N (stable, the node's), 985 N (unstable) and 1068 N (stable). Where the
    following of the branch lands on the middle orbit, the march 2 % off it leaves it for
    the upper motion: the node takes the march (1084 N, within the tolerance of the upper
    orbit), flagged on two motions with the lower orbit as its smaller one, and not as an
    orbit it settled on; nor is it a node the gaps are filled from.
    """
    from hypoid_ros.dynamics import fold_continuation
    from hypoid_ros.validation import separating_accuracy as accuracy
    flank, level = 'drive', 0.9
    speeds = np.array([6083.3 * RPM])
    balance = nln.balance_of(analysis, flank)
    t_sep = accuracy.exact_separation_torque(analysis, flank, speeds)[0]
    separation_force = float(analysis.static_force(t_sep))
    path = fold_continuation.continued(balance, speeds[0], separation_force,
                                       smoothing_m=fold_continuation.COARSE_SMOOTHING_M,
                                       max_steps=upper_orbits.FOLD_STEPS)
    lower, middle, upper = fold_continuation.solutions_at(balance, path, level)
    np.testing.assert_allclose([lower.force_max_n, middle.force_max_n, upper.force_max_n],
                               [595.0, 985.0, 1068.0], atol=22.0)
    fields = lv.NODE_FIELDS
    nodes = lv.LevelNodes(levels=np.array([level]), solved=np.array([[True]]), error_ratio=0.0,
                          error_n=0.0, checks=0, unchecked=0,
                          **{name: np.array([[getattr(lower, name)]]) for name in fields})
    found = upper_orbits._Orbits(np.array([0]), np.array([0]), middle.coefficients[None],
                                 {name: np.array([getattr(middle, name)]) for name in fields},
                                 np.array([True]))
    kept, branch = upper_orbits._kept(nodes, nln.march_of(analysis, flank), balance, speeds,
                                      np.array([[level * separation_force]]), found, 150,
                                      100, 0.005, 22.0, 0)
    assert kept.two_motions[0, 0] and not kept.upper_orbits[0, 0]
    assert kept.force_max_n[0, 0] == pytest.approx(upper.force_max_n, abs=22.0)
    assert kept.separation_fraction[0, 0] > 0.0
    assert kept.lower_force_max_n[0, 0] == lower.force_max_n
    assert branch.rows.size == 0


def test_no_node_is_flagged_for_a_motion_in_contact(example_surface):
    # In contact the one steady motion is the contact solution: a flagged node's larger
    # motion has the teeth apart for part of the cycle (a march not quite decayed to
    # contact above T_sep lay a tolerance above it at 43 nodes before this rule).
    for table in example_surface.tables.values():
        flagged = table.level_two_motions == 1
        assert flagged.sum() > 1000
        assert (table.level_separation_fraction[flagged] > 0.0).all()


def test_a_neighbour_newton_leaves_on_the_exact_law_settles_on_the_smoothed_law(analysis):
    """
    Drive, 0.9 T_sep: from the upper orbit at 6083.3 rpm to the speed node 0.17 % below.

    Newton's 12 iterations from the neighbour's orbit stop short on the exact law there
    (its sampled residual jumps where a sample crosses the contact: the residual stays near
    2e-3); on the law with the contact switches smoothed over 100 nm they settle, on the
    upper orbit (1074 N against 1068 N at the node beside): the branch is followed on from
    it (``smoothed``), its values to be the march's.
    """
    from hypoid_ros.dynamics import fold_continuation
    from hypoid_ros.validation import separating_accuracy as accuracy
    flank, level = 'drive', 0.9
    speeds = np.array([6083.3, 6083.3 * (1.0 - 0.0017)]) * RPM
    balance = nln.balance_of(analysis, flank)
    t_sep = accuracy.exact_separation_torque(analysis, flank, speeds)
    static = np.array([float(analysis.static_force(t)) for t in t_sep])
    path = fold_continuation.continued(balance, speeds[0], static[0],
                                       smoothing_m=fold_continuation.COARSE_SMOOTHING_M,
                                       max_steps=upper_orbits.FOLD_STEPS)
    upper = fold_continuation.solutions_at(balance, path, level)[-1]
    assert upper.force_max_n == pytest.approx(1068.0, abs=22.0)
    front = upper_orbits._Orbits(np.array([0]), np.array([0]), upper.coefficients[None],
                                 {name: np.array([getattr(upper, name)])
                                  for name in lv.NODE_FIELDS}, np.array([True]))
    on_branch = np.array([[True], [False]])
    tried, solved = upper_orbits._followed(balance, speeds, level * static[:, None], front,
                                           np.ones((2, 1), dtype=bool), on_branch)
    assert tried.rows.tolist() == [1] and solved == 3
    assert not tried.converged[0] and tried.smoothed[0]
    assert tried.values['force_max_n'][0] == pytest.approx(upper.force_max_n, abs=22.0)
