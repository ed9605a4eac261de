"""Levels above the separation boundary: the upper orbit of a jump region beside contact."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.surface import above_boundary, nonlinear_nodes as nln
from hypoid_ros.surface.build import build_flank
from hypoid_ros.validation import separating_accuracy as accuracy
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RPM = np.pi / 30.0
# The build's march settings (config/surface.yaml).
MARCH = {'separating_march_periods': 150, 'separating_march_window': 100}


def test_the_levels_above_are_steps_above_one():
    assert above_boundary.levels_above(6, 0.05) == (1.05, 1.1, 1.15, 1.2, 1.25, 1.3)
    assert above_boundary.levels_above(0, 0.05) == ()


@pytest.fixture(scope='module')
def window(analysis):
    """Build the drive flank over 6800-6900 rpm (13 speed nodes) with the bundled options."""
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.surface.options import load_surface_options
    options = load_surface_options(share_path('config', 'surface.yaml'))
    speeds = np.linspace(6800.0, 6900.0, 13) * RPM
    table, levels = build_flank(analysis, 'drive', speeds, options)
    return speeds, table, levels


def test_the_upper_branch_is_followed_above_the_boundary(window, analysis):
    """
    Drive, 6800-6900 rpm: the upper orbit reaches 1.2-1.25 T_sep; beyond it, contact.

    Every node above the boundary holds the contact solution (exact) or, flagged, a
    separating orbit larger by more than 10 % with the contact solution kept as its smaller
    motion; at the middle speed the orbit at 1.1 T_sep is the one the direct reference's
    paths reach beside contact (a sweep down in speed, the march 2 % off it stays), within
    the tolerance (measured: 1388 N by both).
    """
    speeds, table, levels = window
    above = np.flatnonzero(levels.levels > 1.0)
    assert np.allclose(levels.levels[above], (1.05, 1.1, 1.15, 1.2, 1.25, 1.3))
    harmonics = [analysis.contact_harmonics(speeds, 'drive')]
    per_torque = float(analysis.static_force(1.0))
    t_sep = table.separation_torque_n_m
    for column in above:
        s = levels.levels[column]
        contact_max, contact_min = nln.contact_extrema(harmonics, s * t_sep, per_torque)
        two = levels.two_motions[:, column]
        one = ~two
        np.testing.assert_allclose(levels.force_max_n[one, column], contact_max[one], rtol=1e-9)
        np.testing.assert_allclose(levels.force_min_n[one, column], contact_min[one], rtol=1e-9)
        assert (levels.separation_fraction[one, column] == 0.0).all()
        assert (levels.force_max_n[two, column] > 1.1 * contact_max[two]).all()
        assert (levels.force_min_n[two, column] < 0.0).all()
        assert (levels.separation_fraction[two, column] > 0.2).all()
        np.testing.assert_allclose(levels.lower_force_max_n[two, column], contact_max[two],
                                   rtol=1e-9)
    # The branch reaches 1.2 T_sep at most speeds and never the top level 1.3.
    reach = levels.two_motions[:, above]
    assert reach[:, 3].sum() >= 8 and not reach[:, 5].any()
    middle, column = 6, above[1]
    assert levels.two_motions[middle, column]
    static = np.array([per_torque * 1.1 * t_sep[middle]])
    contact_max, _ = nln.contact_extrema(harmonics, 1.1 * t_sep, per_torque)
    found = accuracy.beside_contact(analysis, nln.balance_of(analysis, 'drive'), MARCH,
                                    speeds[middle:middle + 1], static,
                                    contact_max[middle:middle + 1], [0],
                                    accuracy.TOLERANCE_FRACTION, accuracy.TOLERANCE_N)
    (peak, _), _ = found[0]
    assert peak == pytest.approx(levels.force_max_n[middle, column],
                                 abs=accuracy.tolerance_n(peak))


def test_the_surface_gives_the_upper_orbit_beside_contact(example_surface, analysis):
    """
    Drive, 6916.8 rpm, 1.08 T_sep (a point of the 2,000 of the accuracy check).

    Contact holds (light load false), and beside it a stable orbit of 1405 N with the teeth
    apart 44 % of the cycle (the direct reference: a sweep down in speed, the march 2 % off
    it stays); the surface gives that orbit, flagged as on two motions, nonlinear, with the
    contact lost, within the check's tolerance. At 1.4 T_sep, past the branch, the contact
    solution's values, linear.
    """
    speed = 6916.8 * RPM
    t_sep = accuracy.exact_separation_torque(analysis, 'drive', np.array([speed]))[0]
    sample = example_surface.query(speed, 1.08 * t_sep)
    assert not sample.light_load and sample.contact_loss and sample.two_motions
    assert sample.validity == 'nonlinear'
    assert sample.peak_force_n == pytest.approx(1405.0, abs=accuracy.tolerance_n(1405.0))
    assert sample.min_force_n < 0.0 and sample.separation_fraction > 0.3
    arrays = example_surface.query_arrays(np.array([speed]), np.array([1.08 * t_sep]))
    assert arrays.peak_force_n[0] == pytest.approx(sample.peak_force_n, rel=1e-12)
    assert arrays.two_motions[0] and arrays.contact_loss[0] and not arrays.light_load[0]
    past = example_surface.query(speed, 1.4 * t_sep)
    _, contact_max, contact_min, _ = accuracy.direct(analysis, np.array([speed]),
                                                     np.array([1.4 * t_sep]))
    assert past.validity == 'linear' and not past.two_motions and not past.contact_loss
    assert past.peak_force_n == pytest.approx(contact_max[0], abs=accuracy.tolerance_n(
        contact_max[0]))
