"""Life factors Z_NT and Y_NT as S-N curves (docs/rating.md section 6)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.rating import y_nt, z_nt
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def test_corner_points():
    assert z_nt(1.0e+4) == 1.6 and z_nt(5.0e+7) == pytest.approx(1.0)
    assert y_nt(1.0e+2) == 2.5 and y_nt(3.0e+6) == pytest.approx(1.0)
    assert z_nt(1.0e+10, optimum=False) == pytest.approx(0.85)
    assert y_nt(1.0e+10, optimum=False) == pytest.approx(0.85)
    assert z_nt(1.0e+10) == 1.0 and y_nt(1.0e+12) == 1.0


def test_log_linear_between_corners():
    # Halfway in log N between 1e5 and 5e7 the factor is halfway between 1.6 and 1.0.
    middle = 10.0 ** (0.5 * (5.0 + np.log10(5.0e+7)))
    assert z_nt(middle) == pytest.approx(1.3, abs=1e-12)
    middle = 10.0 ** (0.5 * (3.0 + np.log10(3.0e+6)))
    assert y_nt(middle) == pytest.approx(1.75, abs=1e-12)


def test_arrays_and_monotonic():
    cycles = np.logspace(2, 11, 50)
    for curve in (z_nt, y_nt):
        values = curve(cycles, optimum=False)
        assert values.shape == cycles.shape
        assert np.all(np.diff(values) <= 0.0)
