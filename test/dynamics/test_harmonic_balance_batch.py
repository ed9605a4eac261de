"""The batched harmonic balance against the one-point solve and the contact solution (13.3)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM
from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics import response as rsp
import numpy as np
import pytest

pytestmark = pytest.mark.unit

LIMIT = 1e-9


def balance_of(analysis, flank):
    model = analysis.model(flank)
    return nl.HarmonicBalance(model, analysis.excitation,
                              nl.mesh_law(model, analysis.config.backlash_m),
                              response=analysis.response(flank))


def separating_points(count, seed):
    """Speeds over 1000-10000 rpm (half near the main resonance) and torques 1-40 N m."""
    rng = np.random.default_rng(seed)
    near = count // 2
    rpm = np.concatenate([rng.uniform(7800.0, 8300.0, near),
                          rng.uniform(1000.0, 10000.0, count - near)])
    return rpm * RPM, rng.uniform(1.0, 40.0, count)


def worst_difference(batch, solutions):
    """Largest difference of F_max, F_min (relative to F_max) and the cycle apart."""
    scale = np.array([s.force_max_n for s in solutions])
    forces = np.maximum(np.abs(batch.force_max_n - scale),
                        np.abs(batch.force_min_n - [s.force_min_n for s in solutions]))
    forces = float((forces / np.abs(scale)).max())
    apart = np.abs(batch.separation_fraction - [s.separation_fraction for s in solutions]).max()
    return forces, apart


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_batch_equals_the_one_point_solve(analysis, flank, monkeypatch):
    # Small chunks: the 100 points span several, so a point's freezing and its chunk's
    # neighbours are exercised as in a large batch.
    monkeypatch.setattr(nl, '_CHUNK', 24)
    balance = balance_of(analysis, flank)
    speeds, torques = separating_points(100, seed=11 if flank == 'drive' else 12)
    static = analysis.static_force(torques)
    batch = balance_of(analysis, flank).solve_batch(speeds, static)
    one = [balance.solve(s, f) for s, f in zip(speeds, static)]
    forces, apart = worst_difference(batch, one)
    assert forces <= LIMIT
    assert apart <= LIMIT
    assert list(batch.impact) == [s.impact for s in one]
    assert list(batch.converged) == [s.converged for s in one]
    assert list(batch.iterations) == [s.iterations for s in one]
    # Many points are where the teeth part: the batch is checked in that regime.
    assert (batch.separation_fraction > 0.0).mean() > 0.3
    assert batch.converged.mean() > 0.9
    # A point of the record is the solve's PeriodicSolution, with its force over the cycle.
    k = int(np.argmax(batch.separation_fraction))
    solution = batch.solution(k)
    assert solution.force_max_n == pytest.approx(batch.force_max_n[k], rel=1e-12)
    np.testing.assert_allclose(solution.force_n, one[k].force_n, rtol=0.0,
                               atol=LIMIT * one[k].force_max_n)


def test_batch_from_given_starts_equals_the_one_point_solve(analysis):
    balance = balance_of(analysis, 'drive')
    speeds, torques = separating_points(40, seed=21)
    static = analysis.static_force(torques)
    # Starts from the solutions at 2 N m more, as a continuation in torque would give.
    starts = balance.solve_batch(speeds, analysis.static_force(torques + 2.0)).coefficients
    batch = balance.solve_batch(speeds, static, starts=starts)
    one = [balance.solve(s, f, start=x) for s, f, x in zip(speeds, static, starts)]
    forces, apart = worst_difference(batch, one)
    assert forces <= LIMIT
    assert apart <= LIMIT
    assert list(batch.iterations) == [s.iterations for s in one]


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_contact_points_equal_the_contact_solution(analysis, flank):
    """Where the teeth stay in contact the batch is Hill's linear solve (theory 13.8)."""
    rng = np.random.default_rng(31)
    speeds = rng.uniform(1000.0, 10000.0, 60) * RPM
    static = analysis.static_force(rng.uniform(30.0, 300.0, 60))
    batch = balance_of(analysis, flank).solve_batch(speeds, static)
    contact = batch.impact == nl.IMPACT_NONE
    assert contact.sum() >= 30 and batch.converged[contact].all()
    harmonics = analysis.contact_harmonics(speeds[contact], flank)
    diagonal = np.arange(contact.sum())
    coefficients = harmonics.coefficients(static[contact])[diagonal, diagonal]
    extrema = rsp.cycle_extrema(coefficients, static[contact])
    peak = batch.force_max_n[contact]
    assert np.abs(peak / extrema.peak - 1.0).max() <= LIMIT
    assert np.abs((batch.force_min_n[contact] - extrema.minimum) / peak).max() <= LIMIT


def test_neighbouring_starts_need_fewer_iterations(analysis):
    """A continuation in torque: the last torque's solutions start the next torque's."""
    balance = balance_of(analysis, 'drive')
    speeds = np.linspace(7000.0, 9000.0, 41) * RPM
    before = balance.solve_batch(speeds, analysis.static_force(10.0))
    static = analysis.static_force(np.full(len(speeds), 10.5))
    linear = balance.solve_batch(speeds, static)
    neighbours = balance.solve_batch(speeds, static, starts=before.coefficients)
    both = linear.converged & neighbours.converged & before.converged
    apart = both & (linear.separation_fraction > 0.0)
    assert both.mean() > 0.9 and apart.sum() >= 30
    # Mostly the same solution from either start (elsewhere two coexist).
    same = np.abs(neighbours.force_max_n / linear.force_max_n - 1.0)[apart] <= LIMIT
    assert same.mean() > 0.9
    # In contact Newton needs one step from either start; where the teeth part, the
    # neighbour is the much better start (measured: 119 against 244 iterations).
    assert neighbours.iterations[apart].sum() < 0.7 * linear.iterations[apart].sum()


def test_batch_input_is_checked(analysis):
    balance = balance_of(analysis, 'drive')
    with pytest.raises(ValueError, match='starts'):
        balance.solve_batch([800.0, 900.0], 1000.0, starts=np.zeros((2, 3)))
    with pytest.raises(ValueError, match='speeds_rad_s'):
        balance.solve_batch(np.ones((2, 2)), 1000.0)
