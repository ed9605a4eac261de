"""The surface's P5-P95 bounds between its nodes against direct solves (theory 14)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.validation import bounds_accuracy
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def test_bounds_between_nodes_meet_the_tolerance_of_a_direct_solve(example_surface, analysis):
    """
    50 random contact points of both flanks (seed 20261224), between speed and torque nodes.

    P5, P50 and P95 of max |F| interpolated from the tables, and the query's P95, against
    the bounds solved at the point itself with the build's samples: within max(0.5 %,
    22 N) everywhere (measured: the worst 0.06 of the tolerance). The spread they bound is
    wider than the tolerance at most points, so the check tells bounds from the nominal.
    """
    result = bounds_accuracy.bounds_between_nodes(example_surface, analysis,
                                                  np.random.default_rng(20261224))
    assert result.ratios.size == 50 and set(result.flanks) == {'drive', 'coast'}
    assert (result.ratios <= 1.0).all(), result.summary()
    spread = result.direct_n[:, 2] - result.direct_n[:, 0]
    assert (spread > np.maximum(0.005 * result.direct_n[:, 2], 22.0)).mean() > 0.5
    assert (result.direct_n[:, 0] <= result.direct_n[:, 1]).all()
    assert (result.direct_n[:, 1] <= result.direct_n[:, 2]).all()
