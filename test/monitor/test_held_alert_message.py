"""A held K_v alert names the K_v that raised it and the current one, separately."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.monitor.alert import Latch
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore, STATE_KV_WARN
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.surface_double import SdofSurface
import pytest
from scipy.optimize import brentq

pytestmark = pytest.mark.unit

RATE_HZ = 200.0
TORQUE_N_M = 200.0


def _hold(core, t0, t1, speed):
    out = None
    for k in range(int(round((t1 - t0) * RATE_HZ)) + 1):
        t = t0 + k / RATE_HZ
        core.on_torque(t, TORQUE_N_M)
        core.on_speed(t, speed)
        out = core.step(t) or out
    return out


def test_latch_keeps_the_raising_value_until_it_clears():
    latch = Latch()
    assert not latch.update(0.0, True, False, 0.1, 0.1, value=1.65)
    assert latch.update(0.1, True, False, 0.1, 0.1, value=1.70)
    assert latch.raised_value == 1.70
    # In the hysteresis: neither condition; the raising value stays.
    assert not latch.update(0.2, False, False, 0.1, 0.1, value=1.45)
    assert latch.raised_value == 1.70
    assert latch.update(0.4, False, True, 0.0, 0.0, value=1.2)
    assert latch.raised_value is None


def test_held_kv_warn_gives_raise_and_current_value():
    surface = SdofSurface()
    config = MonitorConfig(**KV_ON).with_values(raise_dwell_s=0.0, clear_dwell_s=0.5,
                                                trend_horizon_s=0.0)
    core = MonitorCore(surface, config)
    raise_speed = 95.0
    kv_raise = surface.kv_at(raise_speed)
    assert kv_raise > config.kv_warn
    raised = _hold(core, 0.0, 0.1, raise_speed)
    assert STATE_KV_WARN in raised.state
    assert f'K_v {kv_raise:.3f} reached kv_warn {config.kv_warn:g}' in core.message
    # A speed where K_v sits between kv_warn_clear and kv_warn: the latch holds.
    mid = 0.5 * (config.kv_warn + config.kv_warn_clear)
    held_speed = brentq(lambda w: surface.kv_at(w) - mid, 10.0, raise_speed)
    held = _hold(core, 0.2, 1.5, held_speed)
    assert STATE_KV_WARN in held.state
    message = core.diagnostics(1.5).message
    assert (f'K_v {kv_raise:.3f} raised kv_warn {config.kv_warn:g}; now {mid:.3f}'
            in message), message
    assert 'reached kv_warn' not in message
    # Below kv_warn_clear for the clear dwell: the alert clears.
    low_speed = brentq(lambda w: surface.kv_at(w) - 1.2, 1.0, held_speed)
    cleared = _hold(core, 1.6, 2.4, low_speed)
    assert STATE_KV_WARN not in cleared.state
