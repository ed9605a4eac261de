"""K_v: Method B ranges and continuity, Method C and AGMA 2003 against hand computation."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.rating import dynamic_factor as dyn
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def test_method_c_by_hand():
    # Grade B = 8 at 10 m/s: X = 0.25 * 4^0.667, A = 50 + 56 (1 - X).
    x = 0.25 * 4.0 ** 0.667
    a = 50.0 + 56.0 * (1.0 - x)
    assert x == pytest.approx(0.63025, abs=1e-5)
    assert a == pytest.approx(70.7059, abs=1e-4)
    expected = (a / (a + math.sqrt(2000.0))) ** -x
    assert expected == pytest.approx(1.3619, abs=1e-4)
    assert dyn.kv_method_c(10.0, 8) == pytest.approx(expected, rel=1e-12)
    # Speed zero: no dynamic increment.
    assert dyn.kv_method_c(0.0, 8) == 1.0


def test_agma_2003_by_hand():
    # Q_v = 9 at 20 m/s: B = 0.25 * 3^0.667 = 0.52021, A = 76.868.
    b = 0.25 * 3.0 ** 0.667
    a = 50.0 + 56.0 * (1.0 - b)
    assert b == pytest.approx(0.52021, abs=1e-5)
    assert dyn.kv_agma(20.0, 9) == pytest.approx((a / (a + math.sqrt(4000.0))) ** -b)
    assert dyn.kv_agma(20.0, 9) == pytest.approx(1.3666, abs=1e-4)
    # Better accuracy (higher Q_v) gives a smaller factor at the same speed.
    assert dyn.kv_agma(20.0, 11) < dyn.kv_agma(20.0, 9)


def test_curves_take_arrays():
    speeds = np.array([0.0, 5.0, 20.0])
    out = dyn.kv_method_c(speeds, 7)
    assert out.shape == (3,) and out[0] == 1.0 and np.all(np.diff(out) > 0.0)


MB = dyn.MethodB(n_E1_rpm=5000.0, K_sub=0.4, K_main=0.8, K_super=1.3)


def test_method_b_formula_per_range():
    assert MB.kv(0.5 * 5000.0) == pytest.approx(1.0 + 0.5 * 0.4)       # 1:15, N K + 1
    assert MB.kv(1.0 * 5000.0) == pytest.approx(1.8)                   # 1:19, K + 1
    assert MB.kv(2.0 * 5000.0) == pytest.approx(2.3)                   # 1:21, K + 1
    # 1:20: linear between the N = 1.25 and N = 1.5 values.
    assert MB.kv(1.375 * 5000.0) == pytest.approx(0.5 * (1.8 + 2.3))
    for n, name in ((0.75, 'subcritical'), (0.76, 'main resonance'), (1.25, 'main resonance'),
                    (1.3, 'intermediate'), (1.5, 'supercritical')):
        assert MB.range_name(n) == name


def test_method_b_continuous_where_the_standard_joins_ranges():
    eps = 1e-9
    for n in (1.25, 1.5):
        below, above = MB.kv(np.array([n - eps, n + eps]) * 5000.0)
        assert below == pytest.approx(above, abs=1e-6)
    # The subcritical line and the resonance plateau are separate formulas: the standard
    # does not join them at N = 0.75, and the code must not pretend it does.
    below, above = MB.kv(np.array([0.75, 0.75 + eps]) * 5000.0)
    assert below == pytest.approx(1.3) and above == pytest.approx(1.8)


def test_influence_coefficients_table():
    assert dyn.influence_coefficients(1.8) == pytest.approx((0.66, 0.23, 0.90, 0.94,
                                                             0.125 * math.sin(-0.2 * math.pi)
                                                             + 0.875))
    e = 2.6
    cv12, cv3, cv4, cv56, cv7 = dyn.influence_coefficients(e)
    assert cv12 == pytest.approx(0.32 + 0.57 / 2.3)
    assert cv3 == pytest.approx(0.096 / 1.04)
    assert cv4 == pytest.approx(0.44 / 1.16)
    assert cv56 == pytest.approx(0.47 + 0.12 / 0.86)
    assert cv7 == 1.0


def test_running_in_and_stiffness_correction():
    assert dyn.running_in_allowance_um(20.0) == pytest.approx(1.5)
    assert dyn.running_in_allowance_um(80.0) == 3.0
    assert dyn.mesh_stiffness_correction(5000.0, 1.0, 25.0) == 1.0
    assert dyn.mesh_stiffness_correction(1000.0, 1.0, 25.0) == pytest.approx(0.4)
