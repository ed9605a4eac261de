"""Validation 4: time integration reproduces the frequency-domain K_v (theory 9.4)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.validation import linear as val
from hypoid_testing import groups
import pytest

# The validation cases are computed once per process and shared with the validation report.
pytestmark = [pytest.mark.unit, groups.validation]


@pytest.mark.parametrize('damping_model', val.TIME_DAMPING_MODELS)
@pytest.mark.parametrize('where', val.TIME_WHERE)
def test_shooting_matches_frequency_domain(damping_model, where):
    result = val.time_vs_frequency(damping_model, where)
    assert result.detail('periodicity residual') < 1e-8
    assert result.tolerance == 0.01
    assert result.measured <= result.tolerance
    assert result.detail('K_v time') == pytest.approx(result.detail('K_v frequency'), rel=0.01)
    # Not a trivial agreement: the resonance is visible.
    if where == 'on_resonance':
        assert result.detail('K_v frequency') - 1.0 > 2.0 * (
            result.detail('K_v off resonance') - 1.0)
    assert result.passed


def test_marching_from_rest_reaches_the_same_steady_state():
    result = val.march_from_rest()
    assert result.detail('K_v frequency') > 1.3
    assert result.tolerance == 0.01
    assert result.measured <= result.tolerance
    assert result.detail('K_v time') == pytest.approx(result.detail('K_v frequency'), rel=0.01)
    assert result.passed


def test_force_cycle_curves_agree_over_the_whole_cycle():
    """The plotted curves, not only their maxima, coincide (theory 9.4)."""
    pair = val.quiet_analysis(None)
    cycle = val.force_cycle(pair, val.mesh_mode_speed(pair, harmonic=2))
    assert len(cycle.phase_rad) == len(cycle.time_domain) == len(cycle.frequency_domain)
    swing = cycle.time_domain.max() - cycle.time_domain.min()
    assert swing > 0.1 * cycle.static_force
    assert (abs(cycle.time_domain - cycle.frequency_domain).max()
            <= 1e-3 * swing)


def test_time_integration_with_gyroscopic_moments_where_they_matter():
    """Own assembly (physical DOFs, moments from I_p W theta' x a) against G in 7.3."""
    result = val.gyroscopic_time_vs_frequency()
    assert result.detail('periodicity residual') < 1e-8
    assert result.tolerance == 1e-4
    assert result.measured <= result.tolerance
    # Without G the frequency-domain cycle would be off by far more than the agreement.
    assert result.detail('gyroscopic effect on the cycle') > 10.0 * result.measured
    assert result.detail('gyroscopic effect on the cycle') > 1e-3
    assert result.detail('K_v time') == pytest.approx(result.detail('K_v frequency'),
                                                      rel=1e-4)
    assert result.passed
