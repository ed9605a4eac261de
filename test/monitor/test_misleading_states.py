"""States that say what is wrong: a missing joint, an input flapping between valid and not."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import (
    MonitorCore, STATE_INVALID_INPUT, STATE_JOINT_MISSING, STATE_NO_INPUT, STATE_OK, STATE_STALE)
from hypoid_testing.surface_double import SdofSurface
import pytest

pytestmark = pytest.mark.unit

PERIOD_S = 0.01


def _core():
    return MonitorCore(SdofSurface(), MonitorConfig(input_timeout_s=0.3))


def test_joint_missing_from_the_start_names_the_joint():
    core = _core()
    core.on_joint_missing(0.0, 'pinion', ['wheel', 'axle'])
    event = core.tick(0.05)
    assert event.level == Level.STALE and event.state == (STATE_JOINT_MISSING,)
    assert "'pinion'" in event.message and 'wheel, axle' in event.message
    assert core.diagnostics(0.05).state == (STATE_JOINT_MISSING,)


def test_joint_gone_is_joint_missing_not_stale():
    core = _core()
    t = 0.0
    for _ in range(20):
        core.on_joint_state(t, 120.0, 150.0)
        assert core.step(t).state == (STATE_OK,)
        t += PERIOD_S
    # The joint disappears from the messages, which keep coming.
    events = []
    for _ in range(60):
        core.on_joint_missing(t, 'pinion', ['wheel'])
        events.append(core.tick(t))
        t += PERIOD_S
    changes = [e for e in events if e is not None and not e.periodic]
    assert [e.state for e in changes] == [(STATE_JOINT_MISSING,)], changes
    assert "joint 'pinion' missing" in changes[0].message
    # Within the timeout nothing changed: another publisher's joint states are no fault.
    assert events[: int(0.3 / PERIOD_S) - 1] == [None] * (int(0.3 / PERIOD_S) - 1)
    # The joint returns: evaluated again.
    core.on_joint_state(t, 120.0, 150.0)
    assert core.step(t).state == (STATE_OK,)


def test_messages_stop_altogether_is_plain_stale():
    core = _core()
    core.on_joint_state(0.0, 120.0, 150.0)
    core.step(0.0)
    core.on_joint_missing(0.01, 'pinion', ['wheel'])
    # Nothing at all arrives for longer than the timeout: stale, whatever came last.
    event = core.tick(0.5)
    assert event.state == (STATE_STALE,) and 'speed' in event.message
    fresh = _core()
    assert fresh.tick(0.05).state == (STATE_NO_INPUT,)


def _changes(outs):
    return [(o.warning.level, o.warning.state) for o in outs
            if o is not None and o.warning is not None and not o.warning.periodic]


def test_flapping_input_raises_and_clears_once_through_the_dwells():
    config = MonitorConfig(raise_dwell_s=0.1, clear_dwell_s=1.0)
    core = MonitorCore(SdofSurface(), config)
    outs = []
    t = 0.0
    for k in range(400):
        # Every other speed sample is NaN for 2 s at 200 Hz, then valid for 2 s.
        speed = float('nan') if k % 2 and k < 400 else 120.0
        core.on_torque(t, 150.0)
        core.on_speed(t, speed if t < 2.0 else 120.0)
        outs.append(core.step(t))
        t += 0.005
    for _ in range(400):
        core.on_torque(t, 150.0)
        core.on_speed(t, 120.0)
        outs.append(core.step(t))
        t += 0.005
    assert _changes(outs) == [(Level.OK, (STATE_OK,)), (Level.ERROR, (STATE_INVALID_INPUT,)),
                              (Level.OK, (STATE_OK,))]
    raised = next(o for o in outs if o.warning and o.warning.level == Level.ERROR)
    # Raised once invalid samples had come for the raise dwell without a valid one between?
    # No: a valid sample between restarts the dwell; what lasts is the flapping itself,
    # judged at each sample, so the raise follows the first invalid one by the dwell.
    assert raised.t_s == pytest.approx(0.005 + 0.1, abs=0.0051)
    assert 'speed is NaN' in raised.warning.message
    cleared = [o for o in outs if o.warning and not o.warning.periodic][-1]
    # Cleared once valid samples alone had lasted the clear dwell.
    assert cleared.t_s == pytest.approx(2.0 + 1.0, abs=0.0101)
    # Every invalid sample is still counted, and no value was published from one.
    assert core.pairing.speed.invalid_count == 200
    assert all(o.kv is not None for o in outs if o.speed_rad_s is not None and o.publish)


def test_one_invalid_sample_within_the_dwell_is_counted_not_raised():
    core = MonitorCore(SdofSurface(), MonitorConfig(raise_dwell_s=0.1))
    outs = []
    for k, speed in enumerate([120.0, 120.0, float('inf'), 120.0, 120.0]):
        core.on_torque(0.01 * k, 150.0)
        core.on_speed(0.01 * k, speed)
        outs.append(core.step(0.01 * k))
    assert _changes(outs) == [(Level.OK, (STATE_OK,))]
    assert outs[2].state == (STATE_OK,) and outs[2].kv is None and not outs[2].publish
    assert core.pairing.speed.invalid_count == 1
