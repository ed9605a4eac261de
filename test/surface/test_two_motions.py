"""Separating nodes where two steady motions coexist: the larger one, flagged (theory 12.4)."""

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
from hypoid_ros.surface import levels as lv, nonlinear_nodes as nln, two_motions
from hypoid_ros.validation import separating_accuracy as accuracy
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RPM = np.pi / 30.0


def test_the_cells_around_two_motions_and_below_a_rattle_are_marched():
    """
    Checked every 4th speed node: the cells with two motions at an end, and orbits below a rattle.

    A cell is marched where an end has two motions; an orbit node of it is marched where a
    node of the cell the march holds (its ends included) peaks above that orbit by more
    than the tolerance. Only orbit nodes, never the checked ends.
    """
    n = 13
    orbit = np.ones((n, 4), dtype=bool)
    marched = np.zeros((n, 4), dtype=bool)
    two = np.zeros((n, 4), dtype=bool)
    force = np.full((n, 4), 500.0)
    two[4, 0] = True            # level 0: cells 0-4 and 4-8
    marched[12, 1:3] = True     # levels 1, 2: the last node marched
    orbit[12, 1:3] = False
    force[12, 1] = 523.0        # above the orbits of cell 8-12 by more than 22 N
    force[12, 2] = 521.0        # not
    orbit[10, 1] = False        # no orbit there: nothing to march
    marched[[4, 6, 8], 3] = True  # level 3: both ends of cell 4-8 marched and one inside
    orbit[[4, 6, 8], 3] = False
    force[[4, 8], 3] = 510.0
    force[6, 3] = 600.0         # the rattle inside the cell, above the orbits of 5 and 7
    force[7, 3] = 590.0         # but not above this one by more than the tolerance
    got = two_motions.cells_to_march(orbit, marched, two, 4, force, 0.005, 22.0)
    assert np.flatnonzero(got[:, 0]).tolist() == [1, 2, 3, 5, 6, 7]
    assert np.flatnonzero(got[:, 1]).tolist() == [9, 11]
    assert not got[:, 2].any()
    assert np.flatnonzero(got[:, 3]).tolist() == [5]


def _node(table, speeds, flank_rpm, level):
    """Return (row, column) of the flagged node nearest ``flank_rpm`` at ``level``."""
    k = int(np.flatnonzero(np.isclose(table.separating_levels, level))[0])
    rows = np.flatnonzero(table.level_two_motions[:, k] == 1)
    return int(rows[np.argmin(np.abs(speeds[rows] - flank_rpm * RPM))]), k


# Flagged nodes of the bundled surface (flank, rpm, level) and the motion from rest there.
FROM_REST = (('drive', 9000.0, 0.5), ('coast', 8135.0, 0.15))


@pytest.mark.parametrize('flank, rpm, level', FROM_REST)
def test_a_flagged_node_holds_the_larger_motion_the_independent_integration_finds(
        example_surface, analysis, flank, rpm, level):
    """
    At a node with two motions the larger is the one an independent integration reaches.

    The node holds a marched motion (theory 13.9) above the harmonic balance's orbit, which
    it keeps as its lower motion. The event-driven integrator of theory 13.5 (another
    method, in physical coordinates), started from rest over the same 150 mesh periods and
    brought up by the load ramp of the accuracy check (validation.separating_accuracy:
    from half the torque), reaches the larger motion: the larger peak of the two over the
    last periods within 10 % of the node's (a rattle's peak over a window scatters by
    several per cent) and above the orbit by more than the tolerance; the part of the cycle
    apart within 0.03.
    Coast 8135 rpm, 0.15 T_sep: from rest 1576 N against the node's 1569 N. Drive 9000 rpm,
    0.5 T_sep, where the march 2 % off the unstable middle orbit leaves for the rattle
    (surface.upper_orbits): from rest 976 N, the ramp 2238 N, the node 2074 N.
    """
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    row, k = _node(table, speeds, rpm, level)
    assert abs(speeds[row] / (rpm * RPM) - 1.0) < 0.01
    assert table.level_solver[row, k] == nln.SOLVER_TIME_INTEGRATION
    upper, lower = table.level_force_max_n[row, k], table.level_lower_force_max_n[row, k]
    tolerance = lv.tolerance_n(upper, 0.005, 22.0)
    assert upper - lower > tolerance
    options = example_surface.metadata['options']
    model = analysis.model(flank)
    oscillator = itd.ImpactOscillator(model, analysis.excitation,
                                      nl.mesh_law(model, analysis.config.backlash_m))
    static = level * table.static_force_per_torque * table.separation_torque_n_m[row]
    rest = oscillator.long_run(speeds[row], static, options['separating_march_periods'],
                               options['separating_march_window'])
    ramp = oscillator.ramp(speeds[row], static * accuracy.LOAD_RAMP, accuracy.RAMP_PERIODS,
                           accuracy.RAMP_WINDOW)
    larger = max((rest, ramp), key=lambda run: run.force_max_n)
    assert larger.force_max_n == pytest.approx(upper, rel=0.10)
    assert larger.force_max_n - lower > tolerance
    assert larger.separation_fraction == pytest.approx(
        table.level_separation_fraction[row, k], abs=0.03)


def test_a_query_on_a_flagged_node_says_so_and_gives_the_larger_motion(example_surface):
    """
    The worst point of the accuracy check before the flag: coast, 8134 rpm, 3.93 N*m.

    The harmonic balance's orbit there gives 542 N, the march from the contact start 1712 N
    (validation.separating_accuracy); the query now gives the rattle (1624 N, its
    interpolation between the marched nodes around it) and says that two motions coexist;
    in contact, and on a node of one motion, it does not.
    """
    sample = example_surface.query(-8134.0 * RPM, 3.93)
    assert sample.validity == 'nonlinear' and sample.two_motions
    assert sample.flank == 'coast'
    assert 1400.0 < sample.peak_force_n < 1800.0
    assert not example_surface.query(-8134.0 * RPM, 100.0).two_motions
    # At a node of one motion below T_sep, an orbit whose neighbours have one motion too
    # (the four cells around it, whichever the query takes at a node): its value.
    table = example_surface.tables['drive']
    speeds = example_surface.speeds_rad_s
    one = (table.level_solver == nln.SOLVER_HARMONIC_BALANCE) & (table.level_two_motions == 0)
    alone = np.ones_like(one[1:-1, 1:-1])
    for dr in (-1, 0, 1):
        for dk in (-1, 0, 1):
            alone &= one[1 + dr:one.shape[0] - 1 + dr, 1 + dk:one.shape[1] - 1 + dk]
    alone &= (speeds[1:-1] > 5000.0 * RPM)[:, None]
    alone &= (table.separating_levels[1:-1] < 1.0)[None, :]
    row, k = np.argwhere(alone)[0] + 1
    torque = table.separating_levels[k] * table.separation_torque_n_m[row]
    sample = example_surface.query(speeds[row], torque)
    assert sample.validity == 'nonlinear' and not sample.two_motions
    assert sample.peak_force_n == pytest.approx(table.level_force_max_n[row, k], rel=1e-6)
