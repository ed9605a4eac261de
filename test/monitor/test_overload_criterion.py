# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The torque overload criterion: WARN above a configured fraction of the rating torque T_1.

Live (the core stepped per sample) it raises at the first sample above the limit with no
raise dwell, clears after the clear dwell below (1 - criteria_clear_fraction) of it, and
names the limit; offline gives the same states and warnings.
"""

from hypoid_ros.analysis.offline import analyze_samples, step_samples
from hypoid_ros.common.paths import share_path
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.tooth_safety import ToothSafety
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def safety():
    return ToothSafety.from_file(share_path('config', 'rating', 'gear_pair_rating.yaml'))


def _signal(t1):
    t = np.arange(0.0, 6.0, 0.01)
    torque = np.full(t.size, 0.8 * t1)
    torque[(t >= 1.0) & (t < 3.0)] = 1.3 * t1
    # Inside the hysteresis (below the limit, above the clear level): stays raised.
    torque[(t >= 3.0) & (t < 4.0)] = 1.19 * t1
    return t, np.full(t.size, 300.0), torque


def test_overload_raises_and_clears_live_and_offline(example_surface, safety):
    t1 = safety.data.T_1_N_m
    config = MonitorConfig(overload_warn_fraction=1.2, raise_dwell_s=0.0, clear_dwell_s=0.5)
    t, speed, torque = _signal(t1)
    live = step_samples(example_surface, config, t, speed, t, torque, joint_state=True,
                        safety=safety)
    raised = live.has_state('torque_overload')
    np.testing.assert_array_equal(raised, (t >= 1.0) & (t < 4.5 - 1e-9))
    message = next(w.message for w in live.warnings if 'torque_overload' in w.state)
    assert f'of the rating torque ({1.2 * t1:.4g} N*m)' in message
    offline = analyze_samples(example_surface, config, t, speed, t, torque, joint_state=True,
                              safety=safety)
    assert offline.warnings == live.warnings
    np.testing.assert_array_equal(offline.level, live.level)
    assert [offline.state(k) for k in range(len(t))] == [live.state(k) for k in range(len(t))]
    # Off by default.
    quiet = step_samples(example_surface, MonitorConfig(raise_dwell_s=0.0), t, speed, t,
                         torque, joint_state=True, safety=safety)
    assert not quiet.has_state('torque_overload').any()
