"""The shaft angle integrated from speed samples, against closed forms."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.vibration.angle import FittedProfile, RevolutionProfile
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def test_linear_interpolation_integrates_a_ramp_exactly_and_inverts_it():
    # n(t) = 6000 + 1000 t rpm from t = 0: revolutions since 0.0123 s in closed form.
    t = np.linspace(0.0, 0.2, 201) + np.r_[0.0, np.full(200, 3e-5)]
    speed = 6000.0 + 1000.0 * t
    start = 0.0123
    profile = RevolutionProfile.build(start, t, speed)

    def revolutions(x):
        return (6000.0 * x + 500.0 * x * x) / 60.0 - (6000.0 * start + 500.0 * start ** 2) / 60.0

    np.testing.assert_allclose(profile.cumulative, revolutions(t), rtol=0, atol=1e-12)
    targets = np.linspace(0.0, revolutions(0.19), 50)
    times = profile.time_at(targets)
    np.testing.assert_allclose(revolutions(times), targets, rtol=0, atol=1e-11)
    assert profile.speed_range(0.1) == pytest.approx((6012.3, 6100.0), rel=1e-12)


@pytest.mark.parametrize('degree', [1, 2])
def test_a_fitted_polynomial_passes_a_constant_jerk_or_acceleration(degree):
    t = np.linspace(0.0, 0.1, 101)
    jerk = 0.0 if degree == 1 else 2.0e4
    speed = -(5000.0 + 3000.0 * t + jerk * t * t)  # the sign does not matter: |speed|
    start = 0.004
    profile = FittedProfile.fit(RevolutionProfile.build(start, t, speed), t, speed, degree)

    def revolutions(x):
        def integral(y):
            return (5000.0 * y + 1500.0 * y * y + jerk * y ** 3 / 3.0) / 60.0
        return integral(x) - integral(start)

    targets = np.linspace(0.0, revolutions(0.09), 40)
    np.testing.assert_allclose(revolutions(profile.time_at(targets)), targets, atol=1e-10)
    lo, hi = profile.speed_range(0.05)
    assert lo == pytest.approx(5000.0 + 3000.0 * start + jerk * start ** 2, rel=1e-9)
    assert hi == pytest.approx(5000.0 + 150.0 + jerk * 0.0025, rel=1e-9)
