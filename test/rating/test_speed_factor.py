"""
The speed factor Z_v (ISO 10300-2 equation 2:56) at the speed the pair runs at.

Checked against the formula written out here and in the monitor's permissible contact
stress, which carries Z_v at the operating speed while the root stresses carry no speed
factor (the value ISO/TR 10300-30 Sample 1 publishes at its rating speed: test_sample1.py).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.common.paths import share_path
from hypoid_ros.monitor.tooth_safety import ToothSafety
from hypoid_ros.rating import load_rating_data
from hypoid_ros.rating.contact import speed_factor, SpeedFactor
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _z_v_by_hand(sigma_hlim_mpa, d_m1_mm, n_1_rpm):
    """ISO 10300-2: C_ZL (2:55) with sigma_Hlim in 850..1200, C_Zv = C_ZL + 0.02 (2:57)."""
    s = min(max(sigma_hlim_mpa, 850.0), 1200.0)
    c_zl = 0.08 * (s - 850.0) / 350.0 + 0.83
    c_zv = c_zl + 0.02
    v = math.pi * d_m1_mm * n_1_rpm / 60000.0
    return c_zv + 2.0 * (1.0 - c_zv) / math.sqrt(0.8 + 32.0 / v)


@pytest.fixture(scope='module')
def bundled():
    return load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))


@pytest.mark.parametrize('n_1_rpm', [1000.0, 3000.0, 8000.0])
def test_speed_factor_follows_the_formula(bundled, n_1_rpm):
    want = _z_v_by_hand(bundled.sigma_Hlim_MPa, bundled.pinion.d_m_mm, n_1_rpm)
    assert speed_factor(bundled, n_1_rpm) == pytest.approx(want, rel=1e-14)
    # Array form, and the sign of the speed does not count.
    both = speed_factor(bundled, np.array([n_1_rpm, -n_1_rpm]))
    np.testing.assert_allclose(both, [want, want], rtol=1e-14)


def test_speed_factor_grows_with_speed_and_has_its_limit_at_rest(bundled):
    speeds = np.array([0.0, 100.0, 1000.0, 3000.0, 8000.0, 1.0e6])
    z = speed_factor(bundled, speeds)
    assert np.all(np.diff(z) > 0.0)
    # sigma_Hlim 1500 MPa is read as 1200: C_ZL 0.91, C_Zv 0.93 at rest; towards
    # C_Zv + 2 (1 - C_Zv) / sqrt(0.8) as v_mt grows (4043 m/s at 1e6 rpm: within 1e-3).
    assert z[0] == pytest.approx(0.93, abs=1e-12)
    assert z[-1] == pytest.approx(0.93 + 2.0 * 0.07 / math.sqrt(0.8), rel=1e-3)


def test_monitor_takes_z_v_at_the_operating_speed(bundled):
    safety = ToothSafety(bundled)
    force = 2.0e4
    rating_speed = bundled.n_1_rpm * math.pi / 30.0
    at_rating = safety.safety(force)
    assert safety.safety(force, rating_speed) == pytest.approx(at_rating, rel=1e-12)
    for rpm_a, rpm_b in ((1000.0, 8000.0), (3000.0, 6000.0)):
        a = safety.safety(force, rpm_a * math.pi / 30.0)
        b = safety.safety(force, rpm_b * math.pi / 30.0)
        ratio = (_z_v_by_hand(bundled.sigma_Hlim_MPa, bundled.pinion.d_m_mm, rpm_a) /
                 _z_v_by_hand(bundled.sigma_Hlim_MPa, bundled.pinion.d_m_mm, rpm_b))
        # S_H carries Z_v; the root has no speed factor.
        assert a[0] / b[0] == pytest.approx(ratio, rel=1e-12)
        assert a[1:] == pytest.approx(b[1:], rel=1e-14)
    # 8000 rpm against the rating's 3000 rpm: 2.8 % more permissible contact stress.
    gain = safety.safety(force, 8000.0 * math.pi / 30.0)[0] / at_rating[0]
    assert gain == pytest.approx(1.028, abs=0.001)


def test_each_form_of_a_speed_gives_the_array_forms_value_bit_for_bit(bundled):
    """A float (the monitor's fast path), a numpy scalar, a 0-d array and an int alike."""
    rng = np.random.default_rng(3)
    speeds = np.concatenate([[0.0, 1.0, 3000.0], rng.uniform(-9000.0, 9000.0, 500)])
    want = speed_factor(bundled, speeds)
    once = SpeedFactor(bundled)
    for k, n in enumerate(speeds.tolist()):
        for form in (n, np.float64(n), np.array(n)):
            assert once(form) == want[k] and speed_factor(bundled, form) == want[k]
    assert speed_factor(bundled, 3000) == want[2]
    np.testing.assert_array_equal(once(speeds), want)
