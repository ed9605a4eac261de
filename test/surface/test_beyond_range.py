"""Beyond the torque range: a bound checked against direct dynamic solves (theory 12.5)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import math

from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics.response import cycle_extrema
from hypoid_ros.rating.data import load_rating_data
from hypoid_ros.rating.rated_torque import rated_torque
from hypoid_ros.surface.options import load_surface_options, SurfaceOptions
from hypoid_ros.surface.sample import STATUS_BEYOND_RANGE, STATUS_OK, VALIDITY_LINEAR
from hypoid_ros.surface.table import CODE_BEYOND_RANGE, Surface
import numpy as np
import pytest

pytestmark = pytest.mark.unit

MULTIPLES = (1.2, 1.5, 2.0, 3.0)
SIGN = {'drive': 1.0, 'coast': -1.0}
# Range margin over the rated torque (theory 12.5).
MARGIN = 1.25


def _test_speeds(surface):
    """Speed nodes near 3.46 rad/s, across the range and at the first critical speeds."""
    speeds = surface.speeds_rad_s
    targets = [3.46, 100.0, 300.0, 500.0, 800.0, 1000.0] + [
        c.speed_rad_s for c in surface.critical_speeds[:6]]
    return np.unique([int(np.argmin(np.abs(speeds - x))) for x in targets])


def _direct_peak(analysis, speeds, flank, torque_n_m):
    static = float(analysis.static_force(torque_n_m))
    harmonics = analysis.contact_harmonics(speeds, flank)
    extrema = cycle_extrema(harmonics.coefficients(np.array([static])),
                            np.array([[static]]), n_phase=256)
    return extrema.peak[:, 0], extrema.minimum[:, 0]


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_bound_holds_and_is_tight_at_speed_nodes(example_surface, analysis, flank):
    nodes = _test_speeds(example_surface)
    speeds = example_surface.speeds_rad_s[nodes]
    edge = example_surface.tables[flank].torques_n_m[-1]
    for multiple in MULTIPLES:
        torque = multiple * edge
        direct_max, direct_min = _direct_peak(analysis, speeds, flank, torque)
        q = example_surface.query_arrays(speeds, SIGN[flank] * torque)
        assert (q.status == CODE_BEYOND_RANGE).all()
        # Rigorous at the nodes (convexity): above the direct solve but for round-off.
        assert (q.peak_force_n >= direct_max * (1.0 - 1e-12)).all()
        assert (q.min_force_n <= direct_min * (1.0 + 1e-12)).all()
        # Tight: within 1e-4 of the direct peak from 1.2 to 3 times the edge torque.
        assert (q.peak_force_n <= direct_max * (1.0 + 1e-4)).all()
        assert (q.kv >= direct_max / q.static_force_n * (1.0 - 1e-12)).all()


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_bound_between_speed_nodes_within_the_interpolation_error(example_surface, analysis,
                                                                  flank):
    """Between nodes the edge values are interpolated, as every in-range query (12.2)."""
    nodes = _test_speeds(example_surface)
    grid = example_surface.speeds_rad_s
    speeds = 0.5 * (grid[nodes] + grid[np.minimum(nodes + 1, grid.size - 1)])
    edge = example_surface.tables[flank].torques_n_m[-1]
    for multiple in (1.0,) + MULTIPLES:
        direct_max, _ = _direct_peak(analysis, speeds, flank, multiple * edge)
        q = example_surface.query_arrays(speeds, SIGN[flank] * multiple * edge)
        # Measured: at most 6e-7 below the direct peak, the same at the edge itself.
        assert (q.peak_force_n >= direct_max * (1.0 - 1e-5)).all()
        assert (q.peak_force_n <= direct_max * (1.0 + 1e-4)).all()


def test_scaling_the_edge_force_is_not_a_bound(example_surface, analysis):
    """F_max(T_e) |T| / T_e falls below the direct peak: the slope max(1 + S) is needed."""
    nodes = _test_speeds(example_surface)
    speeds = example_surface.speeds_rad_s[nodes]
    table = example_surface.tables['drive']
    edge = table.torques_n_m[-1]
    direct_max, _ = _direct_peak(analysis, speeds, 'drive', 1.5 * edge)
    scaled = table.force_max_n[nodes, -1] * 1.5
    assert (scaled < direct_max).any()
    bound = example_surface.query_arrays(speeds, 1.5 * edge).peak_force_n
    assert (bound >= direct_max * (1.0 - 1e-12)).all()


def test_bound_is_continuous_at_the_edge(example_surface):
    edge = example_surface.tables['drive'].torques_n_m[-1]
    speed = 523.4
    inside = example_surface.query(speed, edge)
    beyond = example_surface.query(speed, edge * (1.0 + 1e-9))
    assert inside.status == STATUS_OK and beyond.status == STATUS_BEYOND_RANGE
    assert beyond.validity == VALIDITY_LINEAR
    assert beyond.peak_force_n == pytest.approx(inside.peak_force_n, rel=1e-8)
    assert beyond.kv == pytest.approx(inside.kv, rel=1e-8)
    assert not beyond.contact_loss and not beyond.light_load
    assert beyond.pinion_force_n[0] == pytest.approx(inside.pinion_force_n[0], rel=1e-8)


def test_beyond_the_speed_range_stays_out_of_range(example_surface):
    top = example_surface.speed_range_rad_s[1]
    edge = example_surface.tables['drive'].torques_n_m[-1]
    sample = example_surface.query(top * 1.01, 2.0 * edge)
    assert sample.status == 'out_of_range' and sample.kv == 0.0


def test_default_range_covers_the_rated_torque_on_both_flanks():
    data = load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))
    configured = load_surface_options(share_path('config', 'surface.yaml'))
    for options in (SurfaceOptions(), configured):
        for flank in ('drive', 'coast'):
            rated = rated_torque(data, flank).torque_n_m
            assert options.torque_max_n_m(flank) >= MARGIN * rated, (flank, rated)


def test_the_former_torque_nodes_stay_nodes(example_surface):
    """
    0..500 N*m every 15.625 (drive) and 0..250 every 7.8125 (coast) are still nodes.

    The separating regime adds nodes between them (theory 12.4), below the separation
    torque only.
    """
    for flank, top, count in (('drive', 500.0, 33), ('coast', 250.0, 33)):
        table = example_surface.tables[flank]
        torques = table.torques_n_m
        former = np.linspace(0.0, top, count)
        assert np.isin(former, torques).all(), flank
        added = np.setdiff1d(torques[torques <= top], former)
        assert (added < table.separation_torque_n_m.max()).all(), flank


def _narrow(surface, flank, nodes):
    """Return the surface with ``flank``'s table cut to its first ``nodes`` torque nodes."""
    table = surface.tables[flank]
    cut = {name: getattr(table, name)[:, :nodes] for name in (
        'force_max_n', 'force_min_n', 'nonlinear_force_max_n', 'nonlinear_force_min_n',
        'validity', 'separation_fraction', 'impact')}
    tables = dict(surface.tables)
    tables[flank] = dataclasses.replace(table, torques_n_m=table.torques_n_m[:nodes], **cut)
    return Surface(surface.speeds_rad_s, tables, surface.pinion_teeth,
                   surface.critical_speeds, surface.zeta, surface.metadata)


def test_edge_below_the_separation_torque(example_surface, analysis):
    """
    An edge inside the separating region: undefined below T_sep, a bound above it.

    With the drive table cut at 15.625 N*m, below the 23 N*m separation torque near
    8000 rpm: between the edge and T_sep the linear model separates and nothing was solved
    beyond the grid (undefined, K_v NaN); above T_sep the linear bound holds again, the
    linear edge force being a point of the same convex F_max (theory 12.5).
    """
    narrow = _narrow(example_surface, 'drive', 2)
    table = narrow.tables['drive']
    k = int(np.argmax(table.separation_torque_n_m))
    speed = float(narrow.speeds_rad_s[k])
    t_sep = float(table.separation_torque_n_m[k])
    edge = float(table.torques_n_m[-1])
    assert edge < t_sep
    inside = narrow.query(speed, 0.5 * (edge + t_sep))
    assert inside.status == STATUS_BEYOND_RANGE and inside.validity == 'undefined'
    assert math.isnan(inside.kv) and inside.contact_loss
    arrays = narrow.query_arrays([speed, speed], [0.5 * (edge + t_sep), 2.0 * t_sep])
    assert math.isnan(arrays.kv[0]) and bool(arrays.contact_loss[0])
    above = narrow.query(speed, 2.0 * t_sep)
    assert above.status == STATUS_BEYOND_RANGE and above.validity == VALIDITY_LINEAR
    assert not above.contact_loss and above.kv == arrays.kv[1]
    direct_max, _ = _direct_peak(analysis, np.array([speed]), 'drive', 2.0 * t_sep)
    assert above.peak_force_n >= direct_max[0] * (1.0 - 1e-12)


def test_the_refuted_scaling_case_by_hand(example_surface, analysis):
    """Drive, 3.46 rad/s, 1.5 x 500 N*m: direct 32708.895 N, scaled 32708.688 N (12.5)."""
    table = example_surface.tables['drive']
    i = int(np.argmin(np.abs(example_surface.speeds_rad_s - 3.46)))
    j = int(np.flatnonzero(table.torques_n_m == 500.0)[0])
    speed = example_surface.speeds_rad_s[i]
    direct, _ = _direct_peak(analysis, np.array([speed]), 'drive', 750.0)
    scaled = 1.5 * table.force_max_n[i, j]
    # Eq. 12.6 from the 500 N*m node as the edge.
    bound = table.force_max_n[i, j] + (table.static_force_per_torque * 250.0 *
                                       table.stiffness_factor_max[i])
    assert direct[0] == pytest.approx(32708.895, abs=1e-3)
    assert scaled == pytest.approx(32708.688, abs=1e-3)
    # 1.3 mN above the direct solve: the peak's phase moves a little between the node and
    # 1.5 times its torque (the bound's slope is the steepest of any phase).
    assert scaled < direct[0] <= bound <= direct[0] * (1.0 + 1e-7)
