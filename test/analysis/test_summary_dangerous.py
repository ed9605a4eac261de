"""The offline summary marks a band dangerous exactly when the live core raises in it."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.analysis.summary import summarize
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore, STATE_CRITICAL_BAND
from hypoid_testing.surface_double import DEFAULT_MODES, SdofSurface
import numpy as np
import pytest

pytestmark = pytest.mark.unit

TORQUE_N_M = 200.0


def _live_raises_at(surface, config, speed):
    """Hold ``speed`` [rad/s] for 1 s in the live core; whether critical_band is raised."""
    core = MonitorCore(surface, config)
    for k in range(200):
        t = k / 200.0
        core.on_torque(t, TORQUE_N_M)
        core.on_speed(t, speed)
        core.step(t)
    return STATE_CRITICAL_BAND in core.diagnostics(1.0).state


# kv_warn below every peak, exactly at one peak (the boundary), and between peaks.
@pytest.mark.parametrize('kv_warn', sorted({1.2} | {m[4] for m in DEFAULT_MODES}))
def test_summary_dangerous_matches_live_rule(kv_warn):
    surface = SdofSurface()
    config = MonitorConfig().with_values(
        kv_warn=kv_warn, kv_warn_clear=kv_warn - 0.1, kv_error=max(kv_warn + 0.5, 2.0))
    times = np.arange(0.0, 1.0, 0.005)
    speeds = np.full_like(times, 1.0)
    summary = summarize(analyze_samples(surface, config, times, speeds, times,
                                        np.full_like(times, TORQUE_N_M)), surface, config)
    by_speed = {b.speed_rad_s: b.dangerous for b in summary.bands}
    assert len(by_speed) == len(surface.critical_speeds)
    for c in surface.critical_speeds:
        assert by_speed[c.speed_rad_s] == _live_raises_at(surface, config, c.speed_rad_s), (
            c.speed_rad_s, c.kv_peak, kv_warn)
