"""Nonlinear mesh with backlash: harmonic balance against its references (theory 13.6)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.validation import nonlinear as nv
from hypoid_testing import groups
import numpy as np
import pytest

# The validation cases are computed once per process and shared with the validation report.
pytestmark = [pytest.mark.unit, groups.validation]


def test_mesh_law_pieces():
    law = nl.MeshLaw(stiffness=2.0e8, damping=1.0e3, backlash=1.0e-4)
    delta = np.array([1.0e-6, -5.0e-5, -1.5e-4])
    force, tangent, damping = law.force(delta, np.full(3, 0.01), np.full(3, 0.1), 0.0)
    # Drive side k(t) delta + c delta', gap nothing, back side k(t) (delta + b) + c delta'.
    assert force == pytest.approx([2.2e8 * 1.0e-6 + 10.0, 0.0, 2.2e8 * -0.5e-4 + 10.0])
    assert tangent == pytest.approx([2.2e8, 0.0, 2.2e8])
    assert damping == pytest.approx([1.0e3, 0.0, 1.0e3])


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_nonlinear_equals_linear_where_contact_holds(flank):
    result = nv.linear_equivalence(flank)
    assert result.tolerance == 1e-6
    assert result.measured <= 1e-6
    assert result.passed


def test_parametric_term_is_kept_and_its_size_shown():
    result = nv.parametric_term_size()
    # Small (the linear model may drop it) but present (the nonlinear model keeps it).
    assert 1e-4 < result.measured <= 0.01
    assert result.passed


def test_time_integration_with_its_own_assembly_reproduces_the_linear_cycle():
    result = nv.time_vs_linear_in_contact()
    assert result.detail('periodicity residual') < 1e-8
    assert result.measured <= 1e-5
    assert result.passed


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_contact_solution_is_the_harmonic_balance_in_contact(flank):
    result = nv.contact_solution_equivalence(flank)
    assert result.tolerance == 1e-9
    assert result.measured <= 1e-9
    assert result.passed


def test_time_integration_of_the_physical_law_reproduces_the_contact_solution():
    result = nv.time_vs_contact_solution()
    assert result.detail('periodicity residual') < 1e-8
    assert result.measured <= 1e-5
    # The linearised law is measurably different there (the check tells the laws apart).
    assert abs(result.detail('F_max linearised') / result.detail('F_max contact') - 1) > 1e-3
    assert result.passed


def test_harmonic_balance_matches_time_integration_when_teeth_separate():
    result = nv.separating_time_vs_harmonic_balance()
    assert result.detail('F_min linear') < 0.0
    assert result.detail('separation HB') > 0.1
    assert result.detail('time rtol 1e-8 vs 1e-10') < 1e-4
    assert result.detail('F_max HB') == pytest.approx(result.detail('F_max time'), rel=0.01)
    # The nonlinear answer is not the linear one: contact loss lowers the peak.
    assert result.detail('F_max HB') < 0.95 * result.detail('F_max linear')
    assert result.passed


def test_sweeps_up_and_down_show_coexisting_solutions_and_a_jump():
    sweeps = nv.jump_sweeps()
    case = sweeps.case()
    assert case.passed
    both = sweeps.coexisting()
    assert len(both) >= 2
    # Sweeping up, the contact branch ends and the response jumps to the separating one.
    up = np.array([s.force_max_n for s in sweeps.up])
    converged = np.array([s.converged for s in sweeps.up])
    after = np.flatnonzero(converged & (sweeps.speeds_rpm > max(both)))
    assert after.size
    assert up[after[0]] > 1.2 * up[sweeps.speeds_rpm == max(both)][0]
    assert sweeps.up[after[0]].separation_fraction > 0.2


def test_sweep_direction_is_checked():
    with pytest.raises(ValueError, match='direction'):
        nl.sweep(None, [1.0], 1.0, 'sideways')


@pytest.mark.parametrize('samples', [256, 385])
def test_jacobian_from_the_transform_equals_the_sampled_product(samples):
    """
    P [diag(a) B + diag(b) B'] from the discrete transform of a and b (theory 13.3).

    The Newton Jacobian is formed from the Fourier coefficients of the law's slopes in
    O(H^2) instead of the product of the sampled matrices, O(N H^2); both are exact for the
    sampled cycle, so they agree to round-off (also on the odd grid of the fallback).
    """
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    analysis = GearPairAnalysis(share_path('config', 'gear_pair.yaml'), warn=False)
    model = analysis.model('drive')
    balance = nl.HarmonicBalance(model, analysis.excitation,
                                 nl.mesh_law(model, analysis.config.backlash_m),
                                 samples=samples, response=analysis.response('drive'))
    rng = np.random.default_rng(13)
    for _ in range(3):
        a, b = rng.normal(size=samples), rng.normal(size=samples)
        # A contact pattern: slopes that vanish over part of the cycle, as in the gap.
        a[rng.uniform(size=samples) < 0.3] = 0.0
        dense = balance._projection @ (a[:, None] * balance._basis + b[:, None] * balance._slope)
        np.testing.assert_allclose(balance._local(a, b), dense, rtol=0.0,
                                   atol=1e-12 * np.abs(dense).max())
