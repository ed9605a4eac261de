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

"""The monitor node over DDS with the analytic surface double."""

import math
import time

from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_testing.surface_double import SdofSurface
import pytest

pytestmark = pytest.mark.dds


def test_kv_equals_surface(harness_factory):
    surface = SdofSurface()
    h = harness_factory(surface)
    speeds = [30.0, 80.0, 97.0, 100.0, 180.0, 320.0]
    h.probe.prime(250.0)
    for speed in speeds:
        h.probe.send(speed, 250.0)
        time.sleep(0.02)
    got = h.wait_for(lambda: len(h.probe.snapshot('kv')) >= len(speeds) and
                     len(h.probe.snapshot('vector')) >= len(speeds))
    assert got, (h.probe.snapshot('kv'), h.probe.snapshot('force'), h.probe.snapshot('vector'))
    kv = [v for _, v in h.probe.snapshot('kv')]
    force = [v for _, v in h.probe.snapshot('force')]
    assert kv == [surface.query(s, 250.0).kv for s in speeds]
    assert force == [surface.query(s, 250.0).peak_force_n for s in speeds]
    _, vec = h.probe.snapshot('vector')[-1]
    ref = surface.query(speeds[-1], 250.0).pinion_force_n
    assert (vec.vector.x, vec.vector.y, vec.vector.z) == ref
    assert vec.header.frame_id == 'pinion_mesh'


def _levels(h, status_name):
    return [(t, s.level, s.message, {kv.key: kv.value for kv in s.values})
            for t, s in h.probe.statuses(status_name)]


def test_ramp_through_critical_warns_in_band_and_clears(harness_factory):
    # 60 -> 140 rad/s in 4 s (20 rad/s^2) through the 100 rad/s critical: set band 95..105,
    # clear band 92.5..107.5.
    h = harness_factory(raise_dwell_s=0.05, clear_dwell_s=0.2, trend_horizon_s=0.0)
    h.probe.prime(200.0)
    sent = []
    rate_hz, duration = 200.0, 4.0
    t0 = time.monotonic()
    for k in range(int(rate_hz * duration) + 1):
        target = t0 + k / rate_hz
        delay = target - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        speed = 60.0 + 20.0 * k / rate_hz
        h.probe.send(speed, 200.0)
        sent.append((time.monotonic(), speed))
    time.sleep(0.3)

    def speed_at(t):
        # Speed of the last sample sent before a receive time.
        before = [s for ts, s in sent if ts <= t]
        return before[-1] if before else None

    warnings = [(t, m) for t, m in h.probe.snapshot('warnings')]
    raised = [(t, m) for t, m in warnings if m.level == DiagnosticStatus.WARN and
              'critical_band' in {kv.key: kv.value for kv in m.values}['state']]
    assert raised, [m.message for _, m in warnings]
    t_raise, msg = raised[0]
    assert 95.0 <= speed_at(t_raise) <= 105.0
    assert 'critical speed 100 rad/s' in msg.message
    assert msg.name.endswith(': mesh dynamics')
    cleared = [(t, m) for t, m in warnings if t > t_raise and m.level == DiagnosticStatus.OK]
    assert cleared, [m.message for _, m in warnings]
    assert speed_at(cleared[0][0]) >= 107.5
    # /diagnostics saw WARN during the crossing and OK at the end.
    levels = [lvl for _, lvl, _, _ in _levels(h, f'{h.node.get_name()}: mesh dynamics')]
    assert DiagnosticStatus.WARN in levels
    assert levels[-1] == DiagnosticStatus.OK


def test_diagnostics_rate_name_and_keys(harness_factory):
    h = harness_factory(diagnostics_period_s=0.5)
    h.probe.prime(150.0)
    for k in range(100):
        h.probe.send(120.0, 150.0)
        time.sleep(0.01)
    name = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: len(h.probe.statuses(name)) >= 3, timeout=3.0)
    times = [t for t, _ in h.probe.statuses(name)]
    assert max(b - a for a, b in zip(times, times[1:])) <= 1.0
    _, level, message, values = _levels(h, name)[-1]
    assert level in (DiagnosticStatus.OK, DiagnosticStatus.STALE)
    for key in ('pinion speed [rad/s]', 'pinion torque [N*m]', 'K_v [-]',
                'peak mesh force [N]', 'mesh frequency [Hz]',
                'nearest critical speed [rad/s]', 'nearest critical mode',
                'nearest critical harmonic', 'margin to critical [rad/s]',
                'time to critical [s]', 'contact margin [N]'):
        assert key in values, key
    assert float(values['K_v [-]']) == pytest.approx(SdofSurface().kv_at(120.0), rel=1e-5)


def test_stale_after_timeout(harness_factory):
    h = harness_factory(input_timeout_s=0.3)
    h.probe.prime(150.0)
    for k in range(20):
        h.probe.send(120.0, 150.0)
        time.sleep(0.01)
    t_last = time.monotonic()

    def stale_warning():
        return [(t, m) for t, m in h.probe.snapshot('warnings')
                if m.level == DiagnosticStatus.STALE and t > t_last]
    got = h.wait_for(stale_warning, timeout=2.0)
    assert got
    t_stale, msg = got[0]
    # Raised after the timeout, within the node's 0.1 s check period plus delivery (with
    # room for a loaded machine).
    assert 0.3 <= t_stale - t_last <= 0.3 + 0.7
    assert 'stale' in msg.message
    name = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: _levels(h, name) and
                      _levels(h, name)[-1][1] == DiagnosticStatus.STALE, timeout=2.0)


def test_nan_and_inf_inputs_publish_no_nan(harness_factory):
    h = harness_factory()
    h.probe.prime(150.0)
    bad = [(float('nan'), 150.0), (float('inf'), 150.0), (-float('inf'), 150.0),
           (1e9, 150.0), (120.0, float('nan')), (120.0, float('inf'))]
    # A valid sample after each bad one makes every bad one a state change of its own.
    for speed, torque in bad:
        h.probe.send(speed, torque)
        time.sleep(0.02)
        h.probe.send(120.0, 150.0)
        time.sleep(0.02)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= len(bad), timeout=3.0)
    time.sleep(0.1)
    values = [v for _, v in h.probe.snapshot('kv')] + [v for _, v in h.probe.snapshot('force')]
    assert all(math.isfinite(v) for v in values)
    # Only the valid samples produced outputs.
    assert len(h.probe.snapshot('kv')) == len(bad)
    for _, vec in h.probe.snapshot('vector'):
        assert all(math.isfinite(x) for x in (vec.vector.x, vec.vector.y, vec.vector.z))
    errors = [m for _, m in h.probe.snapshot('warnings') if m.level == DiagnosticStatus.ERROR]
    assert len(errors) == len(bad)
    assert all(m.message.startswith('invalid input') for m in errors)
    text = ' '.join(m.message for m in errors)
    for word in ('speed is NaN', 'speed is infinite', 'sensor limit', 'torque is NaN',
                 'torque is infinite'):
        assert word in text, word
    for m in errors:
        assert all('nan' not in kv.value.lower() for kv in m.values)
    name = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: _levels(h, name), timeout=2.0)
    _, _, _, kv = _levels(h, name)[-1]
    assert int(kv['invalid speed samples']) == 4
    assert int(kv['invalid torque samples']) == 2


def test_bad_parameter_rejected_over_the_service(harness_factory):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    h = harness_factory()
    client = h.probe.create_client(
        SetParameters, f'{h.node.get_fully_qualified_name()}/set_parameters')
    assert client.wait_for_service(timeout_sec=5.0)

    def set_params(**values):
        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        future = client.call_async(req)
        assert h.wait_for(future.done, timeout=5.0)
        return future.result().results

    # Outside the descriptor range.
    (res,) = set_params(kv_warn=0.5)
    assert not res.successful and 'kv_warn' in res.reason
    # Inside the range but breaking the relation to kv_warn.
    (res,) = set_params(kv_warn_clear=1.8)
    assert not res.successful and 'kv_warn_clear' in res.reason
    # Wrong type.
    (res,) = set_params(decimation='two')
    assert not res.successful
    # Read-only.
    (res,) = set_params(input_mode='joint_state')
    assert not res.successful and 'read-only' in res.reason
    assert h.node.monitor_config.kv_warn == 1.5
    # A valid change goes into the core.
    (res,) = set_params(kv_warn=1.7)
    assert res.successful, res.reason
    assert h.node.core.config.kv_warn == 1.7
    assert h.node.get_parameter('kv_warn').value == 1.7


def test_parameter_descriptors(harness_factory):
    h = harness_factory()
    (kv_warn,) = h.node.describe_parameters(['kv_warn'])
    assert kv_warn.description
    assert kv_warn.floating_point_range[0].from_value == 1.0
    (mode,) = h.node.describe_parameters(['input_mode'])
    assert mode.read_only and 'joint_state' in mode.additional_constraints
    (dec,) = h.node.describe_parameters(['decimation'])
    assert dec.integer_range[0].from_value == 1


def test_joint_state_mode(harness_factory):
    surface = SdofSurface()
    h = harness_factory(surface, input_mode='joint_state', joint_name='pinion')
    time.sleep(0.05)
    for speed in (40.0, 99.0, 150.0):
        h.probe.send_joint(['wheel', 'pinion'], [1.0, speed], [5.0, 300.0])
        time.sleep(0.02)
    h.probe.send_joint(['wheel'], [1.0], [5.0])
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= 3, timeout=3.0)
    kv = [v for _, v in h.probe.snapshot('kv')]
    assert kv == [surface.query(s, 300.0).kv for s in (40.0, 99.0, 150.0)]
    name = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: _levels(h, name) and
                      _levels(h, name)[-1][3].get('joint_states without joint') == '1',
                      timeout=2.0)


def test_rpm_speed_unit(harness_factory):
    surface = SdofSurface()
    h = harness_factory(surface, speed_unit='rpm')
    h.probe.prime(200.0)
    rpm = 1200.0
    h.probe.send(rpm, 200.0)
    assert h.wait_for(lambda: h.probe.snapshot('kv'), timeout=3.0)
    (_, kv), = h.probe.snapshot('kv')
    assert kv == pytest.approx(surface.query(rpm * 2.0 * math.pi / 60.0, 200.0).kv, rel=1e-12)


def test_decimation(harness_factory):
    h = harness_factory(decimation=4)
    h.probe.prime(200.0)
    for k in range(40):
        h.probe.send(50.0 + k, 200.0)
        time.sleep(0.005)
    time.sleep(0.2)
    # Every 4th paired sample, the first included (sensor-data QoS may drop an input on a
    # loaded machine, so count what the node paired).
    paired = h.node.core.paired
    assert paired >= 30
    assert len(h.probe.snapshot('kv')) == (paired + 3) // 4


def test_use_sim_time_drives_timers_and_staleness(harness_factory):
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    h = harness_factory(use_sim_time=True, input_timeout_s=2.0)
    clock_pub = h.probe.create_publisher(Clock, '/clock', 10)
    assert h.wait_for(lambda: clock_pub.get_subscription_count() > 0, timeout=5.0)
    sim = [1000.0]

    def advance(dt):
        sim[0] += dt
        sec = int(sim[0])
        clock_pub.publish(Clock(clock=Time(sec=sec, nanosec=int(round((sim[0] - sec) * 1e9)))))

    advance(0.0)
    time.sleep(0.1)
    h.probe.prime(150.0)
    for k in range(50):
        advance(0.01)
        h.probe.send(120.0, 150.0)
        time.sleep(0.005)
    assert h.wait_for(lambda: h.probe.snapshot('vector'), timeout=3.0)
    _, vec = h.probe.snapshot('vector')[-1]
    assert 1000 <= vec.header.stamp.sec <= 1001
    # Inputs stop; sim time runs 3 s ahead within a fraction of a second of wall time.
    t_wall = time.monotonic()
    for k in range(30):
        advance(0.1)
        time.sleep(0.005)

    def stale():
        return [m for _, m in h.probe.snapshot('warnings') if m.level == DiagnosticStatus.STALE
                and 'stale' in m.message]
    assert h.wait_for(stale, timeout=2.0)
    # The timeout is 2 s of sim time: wall time alone could not have made it stale.
    assert time.monotonic() - t_wall < 2.0
    name = f'{h.node.get_name()}: mesh dynamics'
    stamps = [array.header.stamp.sec for _, array in h.probe.snapshot('diagnostics')]
    assert stamps and all(1000 <= s <= 1004 for s in stamps)
    assert _levels(h, name)


def test_recorder_error_is_an_error_status_and_monitoring_goes_on(harness_factory, tmp_path):
    blocker = tmp_path / 'not_a_directory'
    blocker.write_text('')
    h = harness_factory(mcap_enabled=True, mcap_directory=str(blocker / 'mcap'))
    h.probe.prime(150.0)
    for k in range(20):
        h.probe.send(120.0, 150.0)
        time.sleep(0.01)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= 20, timeout=3.0)
    recorder = f'{h.node.get_name()}: mcap recorder'
    monitor = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: _levels(h, recorder), timeout=3.0)
    _, level, message, values = _levels(h, recorder)[-1]
    assert level == DiagnosticStatus.ERROR
    assert 'not_a_directory' in message and values['error']
    assert int(values['messages dropped']) >= 0
    assert _levels(h, monitor)[-1][1] in (DiagnosticStatus.OK, DiagnosticStatus.STALE)
