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
import pathlib
import sys

from hypoid_ros.vibration.rig import housing_acceleration
from hypoid_ros.vibration.rig_setup import RigProfile, RigSetup, RUN_UP
import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from rig_reference import swept_acceleration  # noqa: E402, I100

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


def test_sweep_through_the_mesh_mode_is_quasi_stationary():
    """
    Run-up at 125 rpm/s through the mesh mode (order 20, 8241 rpm): the sweep crosses the
    mode's half-power band in 2 zeta n / rate = 6.3 s, against its decay time
    1 / (zeta w) = 1.2 ms; the synthesis must follow the integrated response within
    0.1 % of its RMS (docs/virtual_rig.md, measured 3e-4).
    """
    def time_at(rpm):
        return RUN_UP.lead_in_s + (rpm - RUN_UP.start_rpm) / RUN_UP.rate_rpm_s

    t, reference = swept_acceleration(SETUP, RUN_UP, time_at(7900.0), time_at(8600.0))
    synthesis = housing_acceleration(SETUP, RUN_UP, t)
    # The response at the mode differs from the frozen-speed one by the sweep alone.
    window = 2000
    for start in range(0, len(t) - window, window):
        part = slice(start, start + window)
        assert _rms(reference[part] - synthesis[part]) < 1e-3 * _rms(synthesis[part])
    assert _rms(synthesis) > 0.5
