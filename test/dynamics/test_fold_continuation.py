"""The periodic solution continued through its folds: the branch of a jump region at one speed."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.dynamics import fold_continuation as fc
from hypoid_ros.surface import nonlinear_nodes as nln
from hypoid_ros.validation import separating_accuracy as accuracy
import numpy as np
import pytest

pytestmark = pytest.mark.unit

SPEED = 6212.32 * np.pi / 30.0  # a drive speed node of the bundled surface


@pytest.fixture(scope='module')
def path(analysis):
    t_sep = accuracy.exact_separation_torque(analysis, 'drive', np.array([SPEED]))[0]
    return fc.continued(nln.balance_of(analysis, 'drive'), SPEED,
                        float(analysis.static_force(t_sep)))


def test_the_branch_from_contact_folds_twice(path):
    """
    Drive, 6212 rpm: from contact down to 0.63 T_sep, back up to 1.157, then down to 0.05.

    The folds with the contact switch smoothed over 10 nm (measured 0.6316 and 1.1567 T_sep,
    511.4 and 1316.9 N; over 3 nm 0.6310 and 1.1573 T_sep; over 100 nm 0.629 and 1.150):
    the positions to a few thousandths of T_sep.
    """
    assert path.stop.startswith('s ') and path.s[-1] < 0.05
    assert len(path.folds) == 2
    low, high = (path.s[i] for i in path.folds)
    assert low == pytest.approx(0.631, abs=0.005)
    assert high == pytest.approx(1.157, abs=0.005)
    assert path.force_max_n[path.folds[1]] == pytest.approx(1317.0, rel=0.01)


def test_three_orbits_coexist_inside_the_folds(analysis, path):
    """
    At 0.66 T_sep the branch crosses three times: 503, 579 and 784 N (exact law, measured).

    The lowest is the orbit the levels continue from contact, stable; the middle one is
    unstable (a march started 2 % off it leaves it, for the upper motion); the upper one is
    stable and the largest steady motion there, which the direct reference's paths reach
    (a sweep down in speed from 1.03 times the speed: 827 N at 0.7 T_sep).
    """
    orbits = fc.solutions_at(nln.balance_of(analysis, 'drive'), path, 0.66)
    peaks = sorted({round(orbit.force_max_n) for orbit in orbits})
    assert len(orbits) >= 3
    assert peaks[0] == pytest.approx(503.0, abs=3.0)
    assert any(abs(peak - 579.0) <= 3.0 for peak in peaks)
    assert peaks[-1] == pytest.approx(784.0, abs=3.0)
    march = nln.march_of(analysis, 'drive')
    balance = nln.balance_of(analysis, 'drive')
    chosen = [min(orbits, key=lambda o: abs(o.force_max_n - target)) for target in
              (503.0, 579.0, 784.0)]
    static = np.full(3, 0.66 * path.separation_force_n)
    harmonics = balance.remainder_harmonics(np.full(3, SPEED), static,
                                            np.array([o.coefficients for o in chosen]))
    run = march.run(np.full(3, SPEED), static, 150, 100, orbits=nln.perturbed(harmonics))
    kept = [abs(run.force_max_n[k] - o.force_max_n) <= accuracy.tolerance_n(o.force_max_n)
            for k, o in enumerate(chosen)]
    assert kept == [True, False, True]


def test_the_bundled_surface_holds_the_upper_orbits_of_the_branch(
        example_surface, analysis, path):
    """
    At 6212 rpm, 0.7 and 0.8 T_sep the surface's nodes hold the branch's upper orbit.

    Seeded by the continuation in the build (surface.upper_orbits), flagged as on two
    motions, the lower orbit kept beside it: within the tolerance of the largest orbit the
    continuation gives there (measured 827 and 933 N, the lower 514 and 550 N).
    """
    table = example_surface.tables['drive']
    row = int(np.argmin(np.abs(example_surface.speeds_rad_s - SPEED)))
    balance = nln.balance_of(analysis, 'drive')
    for level in (0.7, 0.8):
        column = int(np.flatnonzero(np.isclose(table.separating_levels, level))[0])
        upper = fc.solutions_at(balance, path, level)[-1].force_max_n
        assert table.level_two_motions[row, column] == 1
        assert table.level_force_max_n[row, column] == pytest.approx(
            upper, abs=accuracy.tolerance_n(upper))
        assert table.level_lower_force_max_n[row, column] < 0.7 * upper
