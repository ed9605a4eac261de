"""The rig's quasi-stationary synthesis against time integration through a resonance."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses

from hypoid_ros.vibration.rig import housing_acceleration
from hypoid_ros.vibration.rig_setup import RigProfile, RigSetup, RUN_UP
from hypoid_testing.rig_reference import swept_acceleration
import numpy as np
import pytest

pytestmark = pytest.mark.unit

# The shaft-order modulation multiplies both alike; left out to compare the dynamics.
SETUP = dataclasses.replace(RigSetup(), runout_modulation=0.0)


def _rms(x):
    return float(np.sqrt(np.mean(x ** 2)))


def test_integration_reproduces_the_steady_state_at_constant_speed():
    """The reference itself: at constant speed it must give the steady harmonic response."""
    steady = RigProfile('steady', 200.0, 8240.0, 8240.0, 1.0, lead_in_s=0.0)
    t, reference = swept_acceleration(SETUP, steady, 0.2, 0.3)
    synthesis = housing_acceleration(SETUP, steady, t)
    assert _rms(reference - synthesis) < 1e-6 * _rms(synthesis)


@pytest.mark.parametrize('mode, lo_rpm, hi_rpm, tolerance', [
    # Order 20 on the gear-pair mesh mode (8241 rpm, 2747 Hz, zeta 0.048): measured 3e-4.
    ('mesh mode', 7900.0, 8600.0, 1e-3),
    # Order 20 on the housing mode (6000 rpm, 2000 Hz, zeta 0.03): measured 1.7e-3.
    ('housing mode', 5900.0, 6100.0, 4e-3),
    # Order 10 on the pinion support mode (5360 rpm, 893 Hz, zeta 0.038): measured 2.2e-3.
    ('pinion support mode', 5200.0, 5450.0, 4e-3)])
def test_sweep_through_a_resonance_is_quasi_stationary(mode, lo_rpm, hi_rpm, tolerance):
    """
    Check the synthesis against the integrated response through one resonance.

    Run-up at 125 rpm/s: a mode of frequency f and damping zeta is crossed in
    2 zeta f / (df/dt) (6.3 s for the mesh mode), against its decay time 1 / (2 pi zeta f)
    (1.2 ms); the synthesis must follow the integrated response within ``tolerance`` of
    its RMS in every 0.1 s (docs/virtual_rig.md: the error falls with the sweep rate).
    """
    def time_at(rpm):
        return RUN_UP.lead_in_s + (rpm - RUN_UP.start_rpm) / RUN_UP.rate_rpm_s

    t, reference = swept_acceleration(SETUP, RUN_UP, time_at(lo_rpm), time_at(hi_rpm))
    synthesis = housing_acceleration(SETUP, RUN_UP, t)
    window = 2000
    worst = max(_rms(reference[k:k + window] - synthesis[k:k + window])
                / _rms(synthesis[k:k + window]) for k in range(0, len(t) - window, window))
    assert worst < tolerance
    # The check can see a difference: the sweep's own lag is resolved (above 1e-6).
    assert worst > 1e-5
