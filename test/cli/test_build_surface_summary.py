"""build_surface's summary of the separating regime: refined or not, it says which."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy

from hypoid_ros.cli import build_surface as build_cli
import pytest

pytestmark = pytest.mark.unit


def _with_checks(surface, checks):
    """Return a shallow copy of ``surface`` whose build says ``checks`` midpoint checks."""
    other = copy.copy(surface)
    other.metadata = copy.deepcopy(surface.metadata)
    for achieved in other.metadata['separating_error'].values():
        achieved.update(midpoint_checks=checks, worst_over_tolerance=0.42, worst_n=9.5)
    return other


def test_an_unchecked_separating_regime_is_not_reported_as_checked(coarse_surface):
    lines = build_cli.summary(_with_checks(coarse_surface, 0))
    regime = [line for line in lines if 'separating regime' in line]
    assert len(regime) == 2
    assert all('not checked' in line and 'worst' not in line for line in regime)


def test_a_refined_separating_regime_reports_its_achieved_error(coarse_surface):
    lines = build_cli.summary(_with_checks(coarse_surface, 7))
    regime = [line for line in lines if 'separating regime' in line]
    assert len(regime) == 2
    assert all('worst midpoint error 0.42 of the tolerance (9.5 N) over 7 checks' in line
               for line in regime)
