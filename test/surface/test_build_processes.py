"""
The two flanks built side by side in processes of their own give the surface built in one.

A flank's table depends on nothing of the other's (hypoid_ros.surface.build.build_flank);
the processes are spawned interpreters, whose floating point differs from the caller's at
most in the last bits of a sum's order (measured: 1e-13 of the value at the separating
levels, bit for bit elsewhere and for the bundled surface).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses

from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.surface.build import build_surface
from hypoid_testing.real_surface import coarse_options, gear_pair_path
import numpy as np
import pytest

pytestmark = pytest.mark.process


def test_flanks_built_in_two_processes_equal_the_build_in_one(coarse_surface):
    steps = []
    side_by_side = build_surface(load_gear_pair(gear_pair_path()), coarse_options(),
                                 progress=lambda done, total: steps.append((done, total)),
                                 processes=2)
    assert np.array_equal(side_by_side.speeds_rad_s, coarse_surface.speeds_rad_s)
    assert [c.speed_rad_s for c in side_by_side.critical_speeds] == [
        c.speed_rad_s for c in coarse_surface.critical_speeds]
    for flank, table in coarse_surface.tables.items():
        other = side_by_side.tables[flank]
        for field in dataclasses.fields(table):
            want, got = getattr(table, field.name), getattr(other, field.name)
            if isinstance(want, np.ndarray):
                assert got.shape == want.shape and got.dtype == want.dtype, field.name
                np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12,
                                           err_msg=f'{flank} {field.name}')
            else:
                assert got == want, field.name
    # The progress reaches its total, counted in the same chunks as in one process.
    assert steps[-1][0] == steps[-1][1] and len(steps) == steps[-1][1]
    for flank, achieved in coarse_surface.metadata['separating_error'].items():
        assert side_by_side.metadata['separating_error'][flank] == pytest.approx(
            achieved, rel=1e-9), flank
