"""Validity of surface nodes, nonlinear nodes, separation torque, band peaks (theory 12.4)."""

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
from hypoid_ros.surface import levels as lv, marched_levels as mlv, nonlinear_nodes as nln
from hypoid_ros.validation import separating_accuracy as accuracy
from hypoid_ros.validation.separating_accuracy import upper_branch
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _contact_deflection_min(analysis, flank, speed, torque):
    """Least mesh deflection over the cycle of the contact solution (m), theory 13.8."""
    static = float(analysis.static_force(torque))
    h = analysis.contact_harmonics([speed], flank)
    theta = np.linspace(0.0, 2.0 * np.pi, 4096, endpoint=False)
    rotor = np.exp(1j * np.outer(np.arange(h.deflection_te.shape[1]), theta))
    return float(((h.deflection_te + static * h.deflection_stiffness) @ rotor).real.min())


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_separation_torque_is_where_the_teeth_part_in_the_harmonic_balance(
        example_surface, analysis, flank):
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    balance = nln.balance_of(analysis, flank)
    for i in (len(speeds) // 3, int(np.argmax(table.separation_torque_n_m)), len(speeds) - 1):
        t_sep = float(table.separation_torque_n_m[i])
        assert t_sep > 0.0
        # The contact solution's deflection reaches zero there (eq. 13.1) ...
        assert _contact_deflection_min(analysis, flank, speeds[i], 1.001 * t_sep) > 0.0
        assert _contact_deflection_min(analysis, flank, speeds[i], 0.999 * t_sep) < 0.0
        # ... the harmonic balance's own boundary (one mesh law on both sides of it).
        above = balance.solve(speeds[i], float(analysis.static_force(1.001 * t_sep)))
        below = balance.solve(speeds[i], float(analysis.static_force(0.999 * t_sep)))
        assert above.converged and above.separation_fraction == 0.0
        assert below.converged and below.separation_fraction > 0.0


def test_every_node_has_a_validity_and_separating_nodes_are_not_linear(example_surface):
    for table in example_surface.tables.values():
        codes = set(np.unique(table.validity).tolist())
        assert codes <= {nln.VALID_LINEAR, nln.VALID_NONLINEAR, nln.VALID_UNDEFINED}
        linear = table.validity == nln.VALID_LINEAR
        assert (table.force_min_n[linear] >= 0.0).all()
        # Where the linear model keeps contact a node is nonlinear only above T_sep, below the
        # top level, on the upper orbit of a jump region beside contact (surface.above_boundary):
        # the larger motion, interpolated from the levels around it.
        rows, columns = np.nonzero(~linear & (table.force_min_n >= 0.0))
        t, t_sep = table.torques_n_m[columns], table.separation_torque_n_m[rows]
        assert ((t >= t_sep) & (t < t_sep * table.separating_levels[-1])).all()
        assert (table.nonlinear_force_max_n[rows, columns] >
                table.force_max_n[rows, columns]).all()
        # Zero torque: the force-free orbit (test_light_load.py).
        zero = table.force_min_n[:, 0] < 0.0
        assert (table.validity[zero, 0] == nln.VALID_NONLINEAR).all()
        nonlinear = table.validity == nln.VALID_NONLINEAR
        assert nonlinear.any()
        linear = ~nonlinear
        assert (table.nonlinear_force_max_n[linear] == table.force_max_n[linear]).all()
        assert (table.separation_fraction[linear] == 0.0).all()


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_separating_level_nodes_against_time_integration(example_surface, analysis, flank):
    """
    Three separating nodes at the main resonance (8000 rpm) against the shooting from rest.

    The node holds the harmonic balance's periodic solution continued from contact, as its
    smaller motion where a larger one coexists (flagged: drive, 8018 rpm, 0.3 T_sep, a
    rattle beside the orbit, test_upper_orbits.py); the time integration of the same law
    (independent, theory 13.5) finds that orbit: F_max within 1 % (13.6 case 4), the part
    of the cycle apart within 0.01 where the node holds the orbit itself. Measured: within
    0.1 % and 0.001 at every level solved there, both flanks.
    """
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    model = analysis.model(flank)
    oscillator = itd.ImpactOscillator(model, analysis.excitation,
                                      nl.mesh_law(model, analysis.config.backlash_m))
    i = int(np.searchsorted(speeds, 8000.0 * np.pi / 30.0))
    for level in (0.3, 0.5, 0.6):
        k = int(np.flatnonzero(np.isclose(table.separating_levels, level))[0])
        assert table.level_validity[i, k] == nln.VALID_NONLINEAR
        assert table.level_separation_fraction[i, k] > 0.2
        static = float(analysis.static_force(level * table.separation_torque_n_m[i]))
        reference = oscillator.periodic(speeds[i], static, rtol=1e-8, tol=1e-8)
        assert reference.residual < 1e-8
        if table.level_two_motions[i, k]:
            assert table.level_lower_force_max_n[i, k] == pytest.approx(
                reference.force_max_n, rel=0.01)
            assert table.level_force_max_n[i, k] > 1.1 * reference.force_max_n
            continue
        assert table.level_force_max_n[i, k] == pytest.approx(reference.force_max_n, rel=0.01)
        assert table.level_separation_fraction[i, k] == pytest.approx(
            reference.separation_fraction, abs=0.01)


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_marched_separating_nodes_against_a_ten_times_longer_march(
        example_surface, analysis, flank):
    """
    Nodes without a periodic solution hold the marched motion's statistics (theory 13.9).

    Near the main resonance (8000 rpm), at the four lowest levels, the marched node nearest
    8000 rpm (a run's end, or every ``separating_march_every``-th node of it): a fresh
    march of the point with the build's settings gives the node's values (the surface
    stores what the march gives, the march is deterministic). Against a march over ten
    times the window the peak of rattle is a statistic of its window, not converged: the
    median of node / long over the four within 0.75 .. 1.05 (measured 0.98 drive, 0.82
    coast; at 60 random marched nodes the tenth percentile is 0.2 to 0.8, theory 13.9).
    A node between two marched ones of its run lies between their values.
    """
    options = example_surface.metadata['options']
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    i = int(np.searchsorted(speeds, 8000.0 * np.pi / 30.0))
    # The nodes without an orbit (a node holding the larger of two motions has one).
    marched = (table.level_solver == nln.SOLVER_TIME_INTEGRATION) & (
        table.level_two_motions == 0)
    chosen = mlv.marched_nodes(marched, options['separating_march_every'])
    levels = np.arange(4)
    rows = np.array([np.flatnonzero(chosen[:, k])[np.argmin(np.abs(
        np.flatnonzero(chosen[:, k]) - i))] for k in levels])
    assert (np.abs(speeds[rows] / speeds[i] - 1.0) < 0.1).all()
    static = (table.separating_levels[levels] * table.static_force_per_torque *
              table.separation_torque_n_m[rows])
    periods, window = options['separating_march_periods'], options['separating_march_window']
    march = nln.march_of(analysis, flank)
    again = march.run(speeds[rows], static, periods, window)
    node = table.level_force_max_n[rows, levels]
    np.testing.assert_allclose(node, again.force_max_n, rtol=1e-9)
    np.testing.assert_allclose(table.level_separation_fraction[rows, levels],
                               again.separation_fraction, atol=1e-9)
    assert (node > static).all()
    long = march.run(speeds[rows], static, periods + 9 * window, 10 * window)
    assert 0.75 <= np.median(node / long.force_max_n) <= 1.05
    # Interpolated nodes: between the marched ends around them, at some level of this flank.
    between = marched & ~chosen
    k = int(np.flatnonzero(between.any(axis=0))[0])
    row = int(np.flatnonzero(between[:, k])[0])
    lower = int(np.flatnonzero(chosen[:row, k])[-1])
    upper = row + int(np.flatnonzero(chosen[row:, k])[0])
    ends = table.level_force_max_n[[lower, upper], k]
    assert ends.min() - 1e-9 <= table.level_force_max_n[row, k] <= ends.max() + 1e-9


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_a_march_that_never_saw_the_steady_motion_is_marched_longer(
        example_surface, analysis, flank):
    """
    A marched node with no statistic is marched again, longer (theory 12.4, 13.9).

    At 200-500 rpm a point marches few of its long mesh periods, and at the low levels
    some windows see the teeth still floating in the backlash (their peak below F_bar:
    no statistic). Such a node of the build is marched again ``separating_march_retry``
    times as long: a fresh march of it with the build's settings has no statistic, one
    that long gives the node's values, a defined nonlinear node.
    """
    options = example_surface.metadata['options']
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    loaded = (speeds > 0.0) & (table.separation_torque_n_m > 0.0)
    unsolved = ((table.level_solver != nln.SOLVER_HARMONIC_BALANCE) &
                (table.level_two_motions == 0) & loaded[:, None])
    chosen = mlv.marched_nodes(unsolved, options['separating_march_every'])
    rpm = speeds * 30.0 / np.pi
    chosen &= ((rpm > 200.0) & (rpm < 500.0))[:, None]
    chosen[:, 3:] = False
    rows, levels = np.nonzero(chosen)
    static = (table.separating_levels[levels] * table.static_force_per_torque *
              table.separation_torque_n_m[rows])
    periods, window = options['separating_march_periods'], options['separating_march_window']
    march = nln.march_of(analysis, flank)
    first = march.run(speeds[rows], static, periods, window)
    blind = np.flatnonzero(~first.finite)[:6]
    assert blind.size > 0
    rows, levels, static = rows[blind], levels[blind], static[blind]
    retry = options['separating_march_retry']
    longer = march.run(speeds[rows], static, retry * periods, retry * window)
    seen = longer.finite
    assert seen.any()
    rows, levels = rows[seen], levels[seen]
    peak, apart = longer.force_max_n[seen], longer.separation_fraction[seen]
    assert (table.level_validity[rows, levels] == nln.VALID_NONLINEAR).all()
    assert (table.level_solver[rows, levels] == nln.SOLVER_TIME_INTEGRATION).all()
    np.testing.assert_allclose(table.level_force_max_n[rows, levels], peak, rtol=1e-9)
    np.testing.assert_allclose(table.level_separation_fraction[rows, levels], apart,
                               atol=1e-9)


def test_band_peaks_come_from_linear_valid_nodes_only(example_surface):
    speeds = example_surface.speeds_rad_s
    excluded_matters = False
    for c in example_surface.critical_speeds:
        # The critical's own half-power band, on its own flank's table.
        zeta = c.damping_ratio
        band = (speeds >= c.speed_rad_s * (1.0 - zeta)) & (speeds <= c.speed_rad_s * (1.0 + zeta))
        expected, with_invalid = 1.0, 1.0
        table = example_surface.tables[c.flank]
        valid, kv = table.loaded_kv()
        assert not np.isfinite(kv[~valid]).any()
        if valid[band].any():
            expected = max(expected, float(np.nanmax(kv[band])))
        static = table.static_force_per_torque * table.torques_n_m[1:]
        every = (np.maximum(table.force_max_n[band, 1:], -table.force_min_n[band, 1:])
                 / static)
        with_invalid = max(with_invalid, float(every.max()))
        assert c.kv_peak == pytest.approx(expected, rel=1e-12)
        excluded_matters |= with_invalid > c.kv_peak + 0.1
    # Separating nodes would have raised some band (the old 3.44 at 7876 rpm).
    assert excluded_matters


def _direct_balance(analysis, flank):
    model = analysis.model(flank)
    return nl.HarmonicBalance(model, analysis.excitation,
                              nl.mesh_law(model, analysis.config.backlash_m),
                              response=analysis.response(flank))


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_the_separation_boundary_is_a_node(example_surface, flank):
    """Just below T_sep at a speed node: the linear F_max there, F_min 0, no separation."""
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    sign = 1.0 if flank == 'drive' else -1.0
    i = int(np.argmax(table.separation_torque_n_m))
    t_sep = float(table.separation_torque_n_m[i])
    linear = example_surface.query(speeds[i], sign * t_sep * (1.0 + 1e-12))
    below = example_surface.query(speeds[i], sign * t_sep * (1.0 - 1e-9))
    assert linear.validity == 'linear' and below.validity == 'nonlinear'
    # The boundary node is the exact contact F_max at T_sep, the linear query above it the
    # torque interpolation of the contact table: 1.1e-6 apart at the largest T_sep (drive).
    assert below.peak_force_n == pytest.approx(linear.peak_force_n, rel=1e-5)
    assert abs(below.min_force_n) < 1e-6 * linear.peak_force_n
    assert below.separation_fraction < 1e-6


def test_between_nodes_the_sign_of_the_minimum_force_is_kept(example_surface, analysis):
    """
    8037 rpm, 20 N*m (drive): teeth apart 8.9 % of the cycle (direct harmonic balance).

    Interpolating across the cell [15.625, 31.25] N*m mixed a nonlinear and a linear node:
    F_max 1913.8 N (4.5 % low) and F_min +63 N (contact). With the boundary as a node the
    minimum force is negative and F_max within 3 % of the direct solve (2004.2 N).
    """
    speed = 8037.0 * np.pi / 30.0
    sample = example_surface.query(speed, 20.0)
    direct = _direct_balance(analysis, 'drive').solve(speed, float(analysis.static_force(20.0)))
    assert direct.converged and direct.separation_fraction > 0.05 and direct.force_min_n < 0.0
    assert sample.validity == 'nonlinear' and sample.contact_loss
    assert sample.min_force_n < 0.0
    assert sample.peak_force_n == pytest.approx(direct.force_max_n, rel=0.03)
    assert sample.separation_fraction == pytest.approx(direct.separation_fraction, abs=0.02)


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_separating_queries_against_direct_harmonic_balance(example_surface, analysis, flank):
    """
    Random defined points below T_sep near the main resonance against direct solves.

    On the upper branch (validation.separating_accuracy.upper_branch). Within 3.5 % of it,
    or, where two periodic solutions coexist, on the other one: the surface's nodes follow
    the branch continued from contact (surface.levels), the upper branch may be the one
    reached in speed (theory 12.4). Such a point is confirmed by the direct solve from the
    contact start landing more than 3.5 % away from the upper branch and within 3.5 % of
    the surface. Where the nodes around hold the marched motion (no periodic solution
    found there by the continuation, theory 13.9), the surface may follow the march
    instead: within max(5 %, 22 N) of the march at the point (the statistic's own scatter
    and the interpolation between levels 0.1 of T_sep apart). Median |F_max error| against
    the upper branch under 1 %. A sample on nodes with two steady motions (theory 12.4) lies
    between the motions at the point (the upper branch, the march from contact a window
    after the build's first): its cell may hold the larger motion at some corners and one
    motion at others (measured, seed 7: 986 N between 775 N and 1067 N at 8991 rpm, 0.53
    T_sep; 1436 N between 1301 N and 1641 N at 7431 rpm, 0.91 T_sep).
    """
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    sign = 1.0 if flank == 'drive' else -1.0
    balance = nln.balance_of(analysis, flank)
    options = example_surface.metadata['options']
    rng = np.random.default_rng(7)
    errors = []
    while len(errors) < 15:
        speed = rng.uniform(7000.0, 9000.0) * np.pi / 30.0
        t_sep = float(np.interp(speed, speeds, table.separation_torque_n_m))
        torque = t_sep - rng.uniform(0.0, min(8.0, t_sep))
        sample = example_surface.query(speed, sign * torque)
        if sample.validity != 'nonlinear':
            continue
        static = float(analysis.static_force(torque))
        direct = upper_branch(balance, speed, static)
        if not direct.converged:
            continue
        if sample.two_motions:
            _between_the_motions(sample, direct, analysis, flank, options, speed, static)
            continue
        error = abs(sample.peak_force_n / direct.force_max_n - 1.0)
        errors.append(error)
        if error > 0.035:
            other = balance.solve(speed, static)
            march = nln.march_of(analysis, flank).run(
                [speed], [static], options['separating_march_periods'],
                options['separating_march_window']).force_max_n[0]
            on_other = (other.converged and
                        abs(other.force_max_n / direct.force_max_n - 1.0) > 0.035 and
                        sample.peak_force_n == pytest.approx(other.force_max_n, rel=0.035))
            on_march = abs(sample.peak_force_n - march) <= max(0.05 * march, 22.0)
            assert on_other or on_march
        elif direct.separation_fraction > 0.02:
            assert sample.min_force_n < 0.0
    assert np.median(errors) < 0.01


def test_levels_are_refined_until_the_midpoints_meet_the_tolerance(analysis):
    """
    surface.levels.solve_levels on 24 speed nodes at the main resonance, drive, depth 2.

    (At the build's tolerance no cell there splits.) Depth 0 keeps the base levels. With
    depth 2 the split cells' midpoints become levels; then at every cell midpoint and speed
    node a direct solve (from the linear solution, with the fallbacks: not the build's
    continuation) meets max(0.1 %, 5 N) against the
    row interpolation wherever both ends and it are solved, except in the cells the build
    reported left over the tolerance.
    """
    flank = 'drive'
    speeds = np.linspace(7800.0, 8300.0, 24) * np.pi / 30.0
    per_torque = float(analysis.static_force(1.0))
    contact = [analysis.contact_harmonics(speeds, flank)]
    t_sep = nln.separation_torque(contact[0], per_torque)
    boundary = (nln.boundary_coefficients(contact, t_sep, per_torque),
                nln.boundary_force_max(contact, t_sep, per_torque))
    balance = nln.balance_of(analysis, flank)
    fraction, force_n = 0.001, 5.0  # tighter than the build's: some cells must split
    kept = lv.solve_levels(balance, speeds, t_sep, per_torque, boundary, 10, fraction, force_n,
                           0.0125, 0, 1)
    assert tuple(kept.levels) == lv.base_levels(10) + (1.0,) and kept.checks > 0
    result = lv.solve_levels(balance, speeds, t_sep, per_torque, boundary, 10, fraction,
                             force_n, 0.0125, 2, 1)
    levels = result.levels
    assert set(lv.base_levels(10)) < set(levels.tolist()) and levels[-1] == 1.0
    # The boundary node is the contact solution at T_sep (F_min 0, none apart).
    assert result.force_max_n[:, -1] == pytest.approx(_contact_max(analysis, speeds, t_sep))
    assert (result.force_min_n[:, -1] == 0.0).all()
    assert result.solved[:, -2].mean() > 0.9  # next to the boundary nearly every speed
    failing = 0
    for k, (lo, hi) in enumerate(zip(levels[:-1], levels[1:])):
        middle = 0.5 * (lo + hi)
        direct = balance.solve_batch(speeds, middle * per_torque * t_sep)
        rows = result.solved[:, k] & result.solved[:, k + 1] & direct.converged
        predicted_max = 0.5 * (result.force_max_n[:, k] + result.force_max_n[:, k + 1])
        predicted_min = 0.5 * (result.force_min_n[:, k] + result.force_min_n[:, k + 1])
        error = np.maximum(np.abs(predicted_max - direct.force_max_n),
                           np.abs(predicted_min - direct.force_min_n))[rows]
        failing += not (error <= np.maximum(fraction * direct.force_max_n[rows], force_n)).all()
    assert failing <= result.unchecked


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_the_levels_start_from_the_contact_solution_at_the_boundary(analysis, flank):
    """
    At T_sep contact holds: the harmonic balance there is the contact solution (13.8).

    The levels start from the contact solution's coefficients; the harmonic balance solved
    from the linear solution at the same points settles on them to round-off, and its F_max
    is the boundary's. At T_sep the deflection grazes zero at one instant, and where a
    sample of the balance's cycle falls a hair apart the two differ most (coast, 9500 rpm:
    1.4e-6 of the largest coefficient, F_max 2.2e-6; elsewhere 5e-16).
    """
    speeds = np.array([1500.0, 5000.0, 8017.0, 9500.0]) * np.pi / 30.0
    per_torque = float(analysis.static_force(1.0))
    contact = [analysis.contact_harmonics(speeds, flank)]
    t_sep = nln.separation_torque(contact[0], per_torque)
    x = nln.boundary_coefficients(contact, t_sep, per_torque)
    direct = nln.balance_of(analysis, flank).solve_batch(speeds, per_torque * t_sep)
    assert direct.converged.all()
    scale = np.abs(direct.coefficients).max(axis=1, keepdims=True)
    assert (np.abs(x - direct.coefficients) <= 1e-5 * scale).all()
    np.testing.assert_allclose(nln.boundary_force_max(contact, t_sep, per_torque),
                               direct.force_max_n, rtol=1e-5)


def _contact_max(analysis, speeds, t_sep):
    """Return the contact F_max at T_sep per speed (the boundary node)."""
    per_torque = float(analysis.static_force(1.0))
    return nln.boundary_force_max([analysis.contact_harmonics(speeds, 'drive')], t_sep,
                                  per_torque)


def _between_the_motions(sample, direct, analysis, flank, options, speed, static):
    """
    Assert that a sample on two motions lies between the motions at its point.

    The motions: the upper branch, the march from contact a window after the build's
    first, and the motion a load ramp brings the gear to (the independent integrator of
    theory 13.5 from rest at half the torque, 40 periods at each tenth up to it,
    validation.separating_accuracy.LOAD_RAMP): coast, 9731 rpm, 0.9 T_sep, the branch with
    the teeth apart 2/3 of the cycle, 2189 N, which neither of the others reaches (909 N).
    Where the largest is a statistic, within the marched nodes' max(5 %, 22 N) of it: coast,
    8991 rpm, 0.514 T_sep, the ramp's rattle 1778 N, the sample 1814 N between nodes of
    1780 N and 1904 N at 0.5 and 0.55 T_sep.
    """
    periods, window = options['separating_march_periods'], options['separating_march_window']
    march = nln.march_of(analysis, flank).run([speed], [static], periods + window,
                                              window).force_max_n[0]
    model = analysis.model(flank)
    oscillator = itd.ImpactOscillator(model, analysis.excitation,
                                      nl.mesh_law(model, analysis.config.backlash_m))
    ramp = oscillator.ramp(speed, static * accuracy.LOAD_RAMP, accuracy.RAMP_PERIODS,
                           accuracy.RAMP_WINDOW)
    motions = (direct.force_max_n, march, ramp.force_max_n)
    # Above a statistic (the march's, the ramp's) the marched nodes' 5 % (see above).
    fraction = 0.005 if max(motions) == direct.force_max_n else 0.05
    tolerance = lv.tolerance_n(max(motions), fraction, 22.0)
    assert min(motions) - tolerance <= sample.peak_force_n <= max(motions) + tolerance


def test_light_load_queries_between_nodes_against_direct_harmonic_balance(
        example_surface, analysis):
    """
    Coast, between the first two loaded nodes (7.8 to 15.6 N*m) below T_sep, any speed.

    Against the direct harmonic balance on the upper branch, as the nodes keep it.
    Measured (seed 11, 10 points): |F_max error| median 1.2 %, worst 3.4 % (the
    interpolation is below the bend); limits 2 % and 5 %. A sample on nodes with two
    steady motions lies between the motions at its point instead (seed 11: 945 N between
    816 N and 1035 N at 9675 rpm).
    """
    options = example_surface.metadata['options']
    table = example_surface.tables['coast']
    speeds = example_surface.speeds_rad_s
    balance = nln.balance_of(analysis, 'coast')
    rng = np.random.default_rng(11)
    errors = []
    while len(errors) < 10:
        i = rng.integers(1, len(speeds) - 1)
        if table.separation_torque_n_m[i] <= 9.0:
            continue
        speed = rng.uniform(speeds[i], speeds[i + 1])
        t_sep = float(np.interp(speed, speeds, table.separation_torque_n_m))
        torque = rng.uniform(table.torques_n_m[1], min(table.torques_n_m[2], t_sep))
        sample = example_surface.query(speed, -torque)
        if sample.validity != 'nonlinear':
            continue
        static = float(analysis.static_force(torque))
        direct = upper_branch(balance, speed, static)
        if not direct.converged:
            continue
        if sample.two_motions:
            _between_the_motions(sample, direct, analysis, 'coast', options, speed, static)
            continue
        errors.append(abs(sample.peak_force_n / direct.force_max_n - 1.0))
        assert sample.separation_fraction == pytest.approx(direct.separation_fraction,
                                                           abs=0.04)
    assert np.median(errors) < 0.02
    assert max(errors) < 0.05
