"""The surface at 2,000 random points against direct solves: status and contact values."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.surface import nonlinear_nodes as nln
from hypoid_ros.validation import separating_accuracy as accuracy
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def points(example_surface, analysis):
    return accuracy.random_points(example_surface, analysis, np.random.default_rng(20261223))


def test_points_are_drawn_as_asked(points, analysis):
    kinds = points.kinds
    assert kinds.size == 2000
    assert (kinds == 'separating').sum() == 500 and (kinds == 'boundary').sum() == 200
    assert {'drive', 'coast'} == set(points.flanks)
    for flank in ('drive', 'coast'):
        rows = points.flanks == flank
        t_sep = accuracy.exact_separation_torque(analysis, flank, points.speeds_rad_s[rows])
        torques = points.torques_n_m[rows]
        assert (torques[kinds[rows] == 'separating'] < t_sep[kinds[rows] == 'separating']).all()
        near = kinds[rows] == 'boundary'
        assert (np.abs(torques[near] - t_sep[near]) <= accuracy.BOUNDARY_BAND_N_M).all()
        assert (torques >= 0.0).all()


def test_no_point_has_a_torque_of_the_other_flank(example_surface, analysis):
    """
    A small set (40 points, 4 near the boundary) where T_sep is below the 1 N*m band.

    Drive, 157.8 rpm: T_sep 0.22 N*m; the draw of -0.38 N*m under zero torque would be a coast
    torque judged against the drive flank's contact solution; it is reflected instead.
    """
    points = accuracy.random_points(example_surface, analysis,
                                    np.random.default_rng(20261223), 40, 10, 4)
    assert (points.torques_n_m >= 0.0).all()
    for flank in ('drive', 'coast'):
        rows = (points.flanks == flank) & (points.kinds == 'boundary')
        t_sep = accuracy.exact_separation_torque(analysis, flank, points.speeds_rad_s[rows])
        assert (np.abs(points.torques_n_m[rows] - t_sep) <= accuracy.BOUNDARY_BAND_N_M).all()


def test_status_agrees_everywhere_and_contact_values_are_within_tolerance(
        example_surface, analysis, points):
    """
    Status and contact values at 2,000 points against the contact solution.

    Contact or separation as the contact solution at the point's own speed says, at the
    2,000 points (200 of them within 1 N*m of the boundary), but within the interpolation
    error of T_sep between speed nodes; where contact holds, F_max and F_min within
    max(0.5 %, 22 N) of the direct solve.

    T_sep is interpolated linearly in speed; at seven points inside every speed cell the
    error is at most 0.015 N*m (drive, measured): one point of this set, 0.0008 N*m below
    the boundary at 8023 rpm (coast), reads contact.
    """
    result = accuracy.separating_accuracy(example_surface, analysis, points,
                                          separating_forces=False)
    assert result.status_disagreements <= 1
    assert result.status_margin_n_m < accuracy.T_SEP_INTERPOLATION_N_M
    assert result.contact_points > 1200
    assert result.contact_failures == 0
    assert result.worst_ratio <= 1.0
    assert result.misses == ()


def test_every_point_over_the_tolerance_is_told(example_surface, analysis):
    # Drive, 8178 rpm, 4.51 N*m (0.21 T_sep): the surface 1531 N below a marched rattle
    # whose takes lie too far apart for any value to meet them (the quick benchmark's worst
    # point: 1734 N there, 1658 N here at the speed rounded to 1e-3 rpm). Beside it, a
    # point in contact, within the tolerance.
    points = accuracy.PointSet(flanks=np.array(['drive', 'drive']),
                               speeds_rad_s=np.array([8178.145, 3000.0]) * np.pi / 30.0,
                               torques_n_m=np.array([4.512, 300.0]),
                               kinds=np.array(['separating', 'any']))
    result = accuracy.separating_accuracy(example_surface, analysis, points)
    assert len(result.misses) == sum(result.failures.values()) == 1
    miss = result.misses[0]
    assert set(miss) == set(accuracy.MISS_FIELDS)
    assert (miss['flank'], miss['kind'], miss['reference']) == ('drive', 'separating', 'marched')
    assert miss['speed_rpm'] == pytest.approx(8178.145) and miss['s'] == pytest.approx(0.205,
                                                                                       abs=0.01)
    assert miss['ratio'] == pytest.approx(result.worst_ratio) and miss['ratio'] > 1.0
    assert miss['surface_force_max_n'] == pytest.approx(1531.0, abs=22.0)
    assert miss['reference_force_max_n'] > miss['surface_force_max_n'] + 22.0
    assert miss['undefined_statistic'] == 'apart'


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_kv_never_falls_below_one_while_the_teeth_separate(example_surface, flank):
    """
    K_v = max |F| / F_bar cannot be below 1 where the mean force is F_bar (theory 13.7).

    At 20,000 random loaded points below T_sep of each flank: every defined sample keeps
    its peak at or above the static force (K_v >= 1); an undefined one has no K_v (NaN).
    """
    rng = np.random.default_rng(5)
    table = example_surface.tables[flank]
    speeds = rng.uniform(0.0, example_surface.speed_range_rad_s[1], 20000)
    t_sep = np.interp(speeds, example_surface.speeds_rad_s, table.separation_torque_n_m)
    torques = rng.uniform(0.01, 1.0, speeds.size) * t_sep
    sample = example_surface.query_arrays(speeds, accuracy.FLANK_SIGN[flank] * torques,
                                          nearest=False, bounds=False)
    defined = sample.validity != nln.VALID_UNDEFINED
    assert defined.sum() > 100
    assert (sample.kv[defined] >= 1.0).all()
    assert (sample.peak_force_n[defined] >= sample.static_force_n[defined]).all()
    assert np.isnan(sample.kv[~defined]).all()


def test_between_separating_nodes_the_surface_meets_the_time_integration(
        example_surface, analysis):
    """
    Three points between speed nodes and between levels at the main resonance (drive).

    The time integration from rest (independent of the harmonic balance, theory 13.5) finds
    a periodic orbit at each; the surface is defined there and within max(0.5 %, 22 N) of
    its F_max (measured 0.007, 0.023 and 0.10 of the tolerance), its part apart within 0.01.
    """
    rows = accuracy.time_integration_between_nodes(example_surface, analysis)
    assert len(rows) == 3
    for rpm, torque, peak, shot, apart, shot_apart, ratio, residual, validity in rows:
        assert validity == 'nonlinear' and residual < 1e-8
        assert ratio <= 1.0
        assert apart == pytest.approx(shot_apart, abs=0.01)
        assert apart > 0.2  # well inside the separating regime


# The build's march settings (config/surface.yaml).
MARCH = {'separating_march_periods': 150, 'separating_march_window': 100}


def test_a_statistic_that_moves_with_a_small_change_of_speed_is_not_defined(analysis):
    """
    A marched F_max that moves by more than the tolerance within +-0.05 % of speed.

    Drive, 9447.7 rpm, 0.146 T_sep: rattle; the march from contact peaks at 952 N over its
    window, 1078 N at 9443.9 rpm (measured): 126 N apart against a tolerance of 22 N on
    either, so no force meets both. Coast, 5304.9 rpm, 3.71 N m: a steady rattle of 900 N
    within 2 N at both speeds and over four windows. Only the first is reported.
    """
    speeds = np.array([9447.7, 5304.9]) * np.pi / 30.0
    flanks = ('drive', 'coast')
    found = []
    for k, flank in enumerate(flanks):
        t_sep = accuracy.exact_separation_torque(analysis, flank, speeds[k:k + 1])[0]
        torque = 0.146 * t_sep if flank == 'drive' else 3.71
        static = np.array([float(analysis.static_force(torque))])
        at = speeds[k:k + 1]
        marched = accuracy._marched(analysis, flank, MARCH, at, static, [0])
        reference = {0: marched[0] + ('contact',)}
        found.append(accuracy._unresolved(analysis, flank, MARCH, at, static, reference,
                                          accuracy.TOLERANCE_FRACTION,
                                          accuracy.TOLERANCE_N))
        if flank == 'coast':
            assert marched[0][0] == pytest.approx(900.0, abs=22.0)
    assert found == [{0: 'apart'}, {}]


def test_a_stable_separating_orbit_beside_contact_above_the_separation_torque(analysis):
    """
    Drive, 6916.8 rpm, 1.08 T_sep: contact holds, and beside it a stable separating orbit.

    The upper branch of the jump region below the main resonance reaches above T_sep: the
    sweep down in speed ends on an orbit of 1405 N with the teeth apart 44 % of the cycle
    (measured), which a march started 2 % off it keeps, against the contact solution's
    840 N. At 3000 rpm, 1.08 T_sep, far from a resonance the separation softens, contact
    is the only motion.
    """
    flank = 'drive'
    speeds = np.array([6916.8, 3000.0]) * np.pi / 30.0
    t_sep = accuracy.exact_separation_torque(analysis, flank, speeds)
    static = np.array([float(analysis.static_force(1.08 * t)) for t in t_sep])
    _, contact_max, _, _ = accuracy.direct(analysis, speeds, 1.08 * t_sep)
    found = accuracy.beside_contact(analysis, nln.balance_of(analysis, flank), MARCH, speeds,
                                    static, contact_max, [0, 1], accuracy.TOLERANCE_FRACTION,
                                    accuracy.TOLERANCE_N)
    assert sorted(found) == [0]
    (peak, least), how = found[0]
    assert peak == pytest.approx(1405.0, rel=0.02) and least < 0.0
    assert how == 'paths'
    assert contact_max[0] == pytest.approx(840.0, rel=0.02)
