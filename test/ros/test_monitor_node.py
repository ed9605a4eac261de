"""
The monitor node over DDS with the analytic surface double.

Inputs go through ``send_synced`` (each sample taken by the node before the next is sent)
and, where times matter, on simulated time the test drives: what the node computes is then
independent of how a loaded machine schedules its threads, and is compared exactly with the
monitor core run on the same inputs.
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

from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.surface_double import SdofSurface
import numpy as np
import pytest

pytestmark = pytest.mark.dds

SIM_T0 = 1000.0


def _levels(h, status_name):
    return [(t, s.level, s.message, {kv.key: kv.value for kv in s.values})
            for t, s in h.probe.statuses(status_name)]


def _level_byte(level):
    return bytes([int(level)])


def test_kv_equals_surface(harness_factory):
    surface = SdofSurface()
    h = harness_factory(surface)
    speeds = [30.0, 80.0, 97.0, 100.0, 180.0, 320.0]
    for speed in speeds:
        h.send_synced(speed, 250.0)
    got = h.wait_for(lambda: len(h.probe.snapshot('kv')) >= len(speeds) and
                     len(h.probe.snapshot('force')) >= len(speeds) and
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


def _ramp(h, core, rate_hz, duration_s, speed0, accel, torque):
    """Drive node and core alike through a ramp on sim time; return the core's changes."""
    changes = []
    h.set_sim_time(SIM_T0)
    for k in range(int(rate_hz * duration_s) + 1):
        # The node's time is whole nanoseconds of its clock: the core gets the same value
        # (a dwell that ends exactly on a sample is decided by the last bit).
        t_s = h.set_sim_time(SIM_T0 + k / rate_hz)
        speed = speed0 + accel * k / rate_hz
        h.send_synced(speed, torque)
        core.on_torque(t_s, torque)
        core.on_speed(t_s, speed)
        out = core.step(t_s)
        if out.warning is not None and not out.warning.periodic:
            changes.append((out.warning, speed))
    return changes


def test_ramp_through_critical_warns_in_band_and_clears(harness_factory):
    # 60 -> 140 rad/s in 4 s (20 rad/s^2) through the 100 rad/s critical: set band 95..105,
    # clear band 92.5..107.5.
    params = dict(raise_dwell_s=0.05, clear_dwell_s=0.2, trend_horizon_s=0.0)
    surface = SdofSurface()
    h = harness_factory(surface, use_sim_time=True, **params)
    h.wait_sim_clock_connected()
    core = MonitorCore(surface, MonitorConfig(**KV_ON, **params))
    changes = _ramp(h, core, rate_hz=100.0, duration_s=4.0, speed0=60.0, accel=20.0,
                    torque=200.0)
    # The node published exactly the state changes the core makes of the same samples.
    live = h.published_states()
    assert [(_level_byte(w.level), ','.join(w.state), w.message) for w, _ in changes] == \
        live[-len(changes):], live
    raised = [(w, speed) for w, speed in changes
              if w.level == DiagnosticStatus.WARN[0] and 'critical_band' in w.state]
    assert raised, changes
    warning, speed = raised[0]
    # Raised inside the set band, within the raise dwell of entering it.
    assert 95.0 <= speed <= 95.0 + 20.0 * 0.05 + 0.2 + 1e-9
    assert 'critical speed 100 rad/s' in warning.message
    cleared = [speed for w, speed in changes[changes.index(raised[0]):]
               if w.level == DiagnosticStatus.OK[0]]
    assert cleared and cleared[0] >= 107.5
    # A subscriber sees the final state (transient local keeps the latest), and /diagnostics
    # carries the same name.
    assert h.wait_for(lambda: h.probe.snapshot('warnings') and
                      h.probe.snapshot('warnings')[-1][1].message == live[-1][2])
    assert h.probe.snapshot('warnings')[-1][1].name.endswith(': mesh dynamics')


def test_diagnostics_rate_name_and_keys(harness_factory):
    period = 0.5
    h = harness_factory(diagnostics_period_s=period, use_sim_time=True)
    h.wait_sim_clock_connected()
    h.set_sim_time(SIM_T0)
    name = f'{h.node.get_name()}: mesh dynamics'

    def stamped_at_or_after(t_s):
        return [(a.header.stamp.sec + 1e-9 * a.header.stamp.nanosec)
                for _, a in h.probe.snapshot('diagnostics')
                if any(s.name == name for s in a.status) and
                a.header.stamp.sec + 1e-9 * a.header.stamp.nanosec >= t_s - 1e-9]
    # Sim time in 0.1 s steps; at each period boundary the node publishes, stamped then.
    for k in range(1, 31):
        t_s = SIM_T0 + 0.1 * k
        h.set_sim_time(t_s)
        h.send_synced(120.0, 150.0)
        if k % 5 == 0:
            assert h.wait_for(lambda: stamped_at_or_after(t_s)), k
    stamps = sorted(set(stamped_at_or_after(SIM_T0 + period)))
    assert len(stamps) >= 6, stamps
    assert all(b - a == pytest.approx(period, abs=1e-6) for a, b in zip(stamps, stamps[1:]))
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
    timeout = 0.3
    h = harness_factory(input_timeout_s=timeout, max_pairing_age_s=timeout,
                        use_sim_time=True)
    h.wait_sim_clock_connected()
    for k in range(20):
        h.set_sim_time(SIM_T0 + 0.01 * k)
        h.send_synced(120.0, 150.0)
    t_last = SIM_T0 + 0.19

    def stale():
        return [m for m in h.published_warnings
                if m.level == DiagnosticStatus.STALE and 'stale' in m.message]
    # Sim time moves on without inputs: nothing is stale before the timeout has passed...
    t_s = t_last
    while t_s < t_last + timeout - 0.05:
        t_s += 0.05
        h.set_sim_time(t_s)
        assert not stale(), t_s
    # ...and STALE is raised by the next check after it (the node checks every 0.1 s).
    h.set_sim_time(t_last + timeout + 0.15)
    got = h.wait_for(stale)
    assert got and 'stale' in got[0].message
    name = f'{h.node.get_name()}: mesh dynamics'
    h.set_sim_time(t_last + timeout + 1.5)
    assert h.wait_for(lambda: _levels(h, name) and
                      _levels(h, name)[-1][1] == DiagnosticStatus.STALE)


def test_nan_and_inf_inputs_publish_no_nan(harness_factory):
    # Without dwells every invalid sample is an alert of its own (with them a flapping
    # input raises once: test/monitor/test_misleading_states.py).
    h = harness_factory(raise_dwell_s=0.0, clear_dwell_s=0.0)
    bad = [(float('nan'), 150.0), (float('inf'), 150.0), (-float('inf'), 150.0),
           (1e9, 150.0), (120.0, float('nan')), (120.0, float('inf'))]
    # A valid sample after each bad one makes every bad one a state change of its own.
    for speed, torque in bad:
        h.send_synced(speed, torque)
        h.send_synced(120.0, 150.0)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= len(bad) and
                      len(h.probe.snapshot('vector')) >= len(bad))
    values = [v for _, v in h.probe.snapshot('kv')] + [v for _, v in h.probe.snapshot('force')]
    assert all(math.isfinite(v) for v in values)
    # Only the valid samples produced outputs.
    assert len(h.probe.snapshot('kv')) == len(bad)
    for _, vec in h.probe.snapshot('vector'):
        assert all(math.isfinite(x) for x in (vec.vector.x, vec.vector.y, vec.vector.z))
    errors = [m for m in h.published_warnings if m.level == DiagnosticStatus.ERROR]
    assert len(errors) == len(bad)
    assert all(m.message.startswith('invalid input') for m in errors)
    text = ' '.join(m.message for m in errors)
    for word in ('speed is NaN', 'speed is infinite', 'sensor limit', 'torque is NaN',
                 'torque is infinite'):
        assert word in text, word
    for m in errors:
        assert all('nan' not in kv.value.lower() for kv in m.values)
    name = f'{h.node.get_name()}: mesh dynamics'

    def counted():
        levels = _levels(h, name)
        return levels and levels[-1][3]['samples'] == str(2 * len(bad)) and levels[-1]
    got = h.wait_for(counted)
    assert got
    assert int(got[3]['invalid speed samples']) == 4
    assert int(got[3]['invalid torque samples']) == 2


def test_bad_parameter_rejected_over_the_service(harness_factory):
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter
    h = harness_factory()
    client = h.probe.create_client(
        SetParameters, f'{h.node.get_fully_qualified_name()}/set_parameters')
    assert client.wait_for_service(timeout_sec=60.0)

    def set_params(**values):
        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        future = client.call_async(req)
        assert h.wait_for(future.done)
        return future.result().results

    # Outside the descriptor range.
    (res,) = set_params(kv_warn=0.5)
    assert not res.successful and 'kv_warn' in res.reason
    # Inside the range but breaking the relation to kv_warn.
    (res,) = set_params(kv_warn_clear=1.8)
    assert not res.successful and 'kv_warn_clear' in res.reason
    # kv_warn below the present kv_warn_clear (1.4), set alone: the refusal names the
    # order; the same pair in one atomic set is accepted.
    (res,) = set_params(kv_warn=1.3)
    assert not res.successful
    assert 'this set changes kv_warn: set kv_warn_clear in the same atomic set, or first' in (
        res.reason)
    from rcl_interfaces.srv import SetParametersAtomically
    atomic = h.probe.create_client(
        SetParametersAtomically,
        f'{h.node.get_fully_qualified_name()}/set_parameters_atomically')
    assert atomic.wait_for_service(timeout_sec=60.0)
    req = SetParametersAtomically.Request()
    req.parameters = [Parameter('kv_warn', value=1.3).to_parameter_msg(),
                      Parameter('kv_warn_clear', value=1.25).to_parameter_msg()]
    future = atomic.call_async(req)
    assert h.wait_for(future.done)
    assert future.result().result.successful, future.result().result.reason
    assert (h.node.core.config.kv_warn, h.node.core.config.kv_warn_clear) == (1.3, 1.25)
    assert all(r.successful for r in set_params(kv_warn=1.5, kv_warn_clear=1.45))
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
    assert kv_warn.floating_point_range[0].from_value == 0.0
    (mode,) = h.node.describe_parameters(['input_mode'])
    assert mode.read_only and 'joint_state' in mode.additional_constraints
    (dec,) = h.node.describe_parameters(['decimation'])
    assert dec.integer_range[0].from_value == 1


def test_joint_state_mode(harness_factory):
    surface = SdofSurface()
    h = harness_factory(surface, input_mode='joint_state', joint_name='pinion')
    for speed in (40.0, 99.0, 150.0):
        h.send_joint_synced(['wheel', 'pinion'], [1.0, speed], [5.0, 300.0])
    h.send_joint_synced(['wheel'], [1.0], [5.0])
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= 3)
    kv = [v for _, v in h.probe.snapshot('kv')]
    assert kv == [surface.query(s, 300.0).kv for s in (40.0, 99.0, 150.0)]
    name = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: _levels(h, name) and
                      _levels(h, name)[-1][3].get('joint_states without joint') == '1')


def test_rpm_speed_unit(harness_factory):
    surface = SdofSurface()
    h = harness_factory(surface, speed_unit='rpm')
    rpm = 1200.0
    h.send_synced(rpm, 200.0)
    assert h.wait_for(lambda: h.probe.snapshot('kv'))
    (_, kv), = h.probe.snapshot('kv')
    assert kv == pytest.approx(surface.query(rpm * 2.0 * math.pi / 60.0, 200.0).kv, rel=1e-12)


def test_decimation(harness_factory):
    h = harness_factory(decimation=4)
    for k in range(40):
        h.send_synced(50.0 + k, 200.0)
    # Every 4th paired sample, the first included: samples 1, 5, ..., 37.
    assert h.node.core.paired == 40
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= 10)
    assert [v for _, v in h.probe.snapshot('kv')] == [
        SdofSurface().query(50.0 + k, 200.0).kv for k in range(0, 40, 4)]


def test_use_sim_time_drives_timers_and_staleness(harness_factory):
    h = harness_factory(use_sim_time=True, input_timeout_s=2.0)
    h.wait_sim_clock_connected()
    for k in range(50):
        h.set_sim_time(SIM_T0 + 0.01 * k)
        h.send_synced(120.0, 150.0)
    assert h.wait_for(lambda: len(h.probe.snapshot('vector')) >= 50)
    # Outputs carry the sim time of their sample.
    stamps = [v.header.stamp.sec + 1e-9 * v.header.stamp.nanosec
              for _, v in h.probe.snapshot('vector')]
    assert stamps == pytest.approx([SIM_T0 + 0.01 * k for k in range(50)], abs=1e-9)

    def stale():
        return [m for m in h.published_warnings
                if m.level == DiagnosticStatus.STALE and 'stale' in m.message]
    # Wall time passes, sim time stands still: the 2 s timeout is sim time, nothing is stale.
    t_last = SIM_T0 + 0.49
    h.set_sim_time(t_last + 1.9)
    name = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: any(1001 <= a.header.stamp.sec
                                  for _, a in h.probe.snapshot('diagnostics')))
    assert not stale()
    # Sim time passes the timeout: STALE.
    h.set_sim_time(t_last + 2.2)
    assert h.wait_for(stale)
    stamps = [a.header.stamp.sec for _, a in h.probe.snapshot('diagnostics')]
    assert stamps and all(s == 0 or 1000 <= s <= 1003 for s in stamps)
    assert _levels(h, name)


def test_recorder_error_is_an_error_status_and_monitoring_goes_on(harness_factory, tmp_path):
    blocker = tmp_path / 'not_a_directory'
    blocker.write_text('')
    h = harness_factory(mcap_enabled=True, mcap_directory=str(blocker / 'mcap'))
    for k in range(20):
        h.send_synced(120.0, 150.0)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= 20)
    recorder = f'{h.node.get_name()}: mcap recorder'
    monitor = f'{h.node.get_name()}: mesh dynamics'
    assert h.wait_for(lambda: _levels(h, recorder) and _levels(h, monitor))
    _, level, message, values = _levels(h, recorder)[-1]
    assert level == DiagnosticStatus.ERROR
    assert 'not_a_directory' in message and values['error']
    assert _levels(h, monitor)[-1][1] == DiagnosticStatus.OK


def test_joint_states_take_their_header_stamp(harness_factory):
    """A joint state's time is its header stamp when plausible; outputs carry it."""
    h = harness_factory(input_mode='joint_state', joint_name='pinion', use_sim_time=True,
                        max_stamp_offset_s=1.0)
    h.wait_sim_clock_connected()
    h.set_sim_time(SIM_T0)
    clock_ns = int(SIM_T0 * 1e9)
    # Measured 0.3 s before it arrived (a delayed burst): the stamp is the sample's time.
    h.send_joint_synced(['pinion'], [120.0], [150.0], stamp_ns=clock_ns - 300_000_000)
    # 5 s off the clock (another clock): the arrival time is used, and counted.
    h.send_joint_synced(['pinion'], [121.0], [150.0], stamp_ns=clock_ns - 5_000_000_000)
    # No stamp at all: arrival.
    h.send_joint_synced(['pinion'], [122.0], [150.0], stamp_ns=0)
    assert h.wait_for(lambda: len(h.probe.snapshot('vector')) >= 3)
    stamps = [v.header.stamp.sec * 10**9 + v.header.stamp.nanosec
              for _, v in h.probe.snapshot('vector')]
    assert stamps == [clock_ns - 300_000_000, clock_ns, clock_ns]
    name = f'{h.node.get_name()}: mesh dynamics'
    # /diagnostics follows the sim clock: the next period publishes the counts.
    h.set_sim_time(SIM_T0 + 1.0)

    def counted():
        levels = _levels(h, name)
        return levels and levels[-1][3].get('header stamps not used') == '2' and levels[-1]
    got = h.wait_for(counted)
    assert got, _levels(h, name)[-1:]
    assert got[3]['sample time'] == 'header'
    assert 'max_stamp_offset_s' in got[3]['header stamp last refused'] or \
        'not set' in got[3]['header stamp last refused']


def test_a_surface_rebuilt_from_a_damaged_file_is_a_warning(harness_factory):
    surface = SdofSurface()
    # What hypoid_ros.surface.store.load_or_build records when it rebuilt a damaged file.
    surface.metadata = {'origin': 'built',
                        'rebuilt_damaged': 'x.npz is corrupt: its data do not match'}
    h = harness_factory(surface)
    h.send_synced(120.0, 150.0)
    name = f'{h.node.get_name()}: mesh dynamics'

    def warned():
        return [(level, message) for _, level, message, _ in _levels(h, name)
                if level == DiagnosticStatus.WARN and 'surface file rebuilt' in message]
    got = h.wait_for(warned)
    assert got and 'x.npz is corrupt' in got[0][1], _levels(h, name)[-1:]


def test_diagnostics_show_safety_factors_and_the_governing_criterion(harness_factory):
    """At a stress WARN on the criteria surface /diagnostics names S_H, S_F1, S_F2, governs."""
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.monitor.core import STATE_STRESS_WARN
    from hypoid_ros.monitor.tooth_safety import ToothSafety
    from hypoid_testing.criteria_surface import criteria_surface
    safety = ToothSafety.from_file(share_path('config', 'rating', 'gear_pair_rating.yaml'))
    surface = criteria_surface(resonances=((550.0, 3000.0),), torque_max=2600.0)
    # The shipped thresholds (K_v off), as the node runs without overrides.
    h = harness_factory(surface, safety, kv_warn=0.0, kv_error=0.0, raise_dwell_s=0.0)

    def static(torque):
        # A few samples run a few load cycles: the static strength (docs/rating.md 14).
        return safety.safety(surface.query(100.0, torque).peak_force_n, 100.0, 0.0, 0.0)
    from hypoid_ros.monitor import conditions as cond

    def below(s, s_h_min, s_f_min):
        return bool(cond.safety_below(np.array([s]), s_h_min, s_f_min)[0])
    torque = next(float(t) for t in range(400, 2600, 10) if below(static(t), 1.1, 1.56))
    expected = static(torque)
    assert not below(expected, 1.0, 1.3)
    fatigue = safety.safety(surface.query(100.0, torque).peak_force_n, 100.0)
    for _ in range(5):
        h.send_synced(100.0, torque)
    name = f'{h.node.get_name()}: mesh dynamics'

    def warned():
        levels = _levels(h, name)
        return levels and STATE_STRESS_WARN in levels[-1][3].get('state', '')
    assert h.wait_for(warned), _levels(h, name)[-3:]
    _, level, message, values = _levels(h, name)[-1]
    assert level == DiagnosticStatus.WARN
    for key, value in zip(('S_H [-]', 'S_F1 [-]', 'S_F2 [-]'), expected):
        assert float(values[key]) == pytest.approx(value, rel=1e-5)
    # Beside them the fatigue strength at both statistics (equal on this surface).
    assert values['stress statistic'] == 'P95'
    for name, value in zip(('S_H', 'S_F1', 'S_F2'), fatigue):
        for statistic in ('nominal', 'P95'):
            assert float(values[f'{name} {statistic} at design life [-]']) == pytest.approx(
                value, rel=1e-5)
    margin, governing = min(zip((expected[0] / 1.1, expected[1] / 1.56, expected[2] / 1.56),
                                ('S_H', 'S_F1', 'S_F2')))
    assert values['governing criterion'] == governing
    assert float(values['governing margin [-]']) == pytest.approx(margin, rel=1e-5)
    assert 'tooth stress at the dynamic mesh force' in message


def test_samples_before_the_first_clock_are_dropped_and_counted(harness_factory):
    # With use_sim_time, ROS time is 0 until the first /clock: a sample stamped 0 would put
    # decades between it and the next one (dwell times, trends, persisted damage).
    h = harness_factory(use_sim_time=True, input_qos='reliable', diagnostics_period_s=0.5)
    h.wait_sim_clock_connected()
    node, core = h.node, h.node.core
    assert node.get_clock().now().nanoseconds == 0
    for _ in range(5):
        h.probe.send(120.0, 150.0)
    assert h.wait_for(lambda: node.inputs.before_clock == 10), node.inputs.before_clock
    assert core.samples == 0 and core.pairing.torque.count == 0
    assert all(loss.received == 0 for loss in node.inputs.input_loss.values())
    # Once the clock runs, samples are taken at its time, and /diagnostics counts the
    # dropped ones.
    h.set_sim_time(SIM_T0)
    h.send_synced(120.0, 150.0)
    assert core.samples == 1 and node.inputs.before_clock == 10
    name = f'{node.get_name()}: mesh dynamics'
    h.set_sim_time(SIM_T0 + 0.6)
    assert h.wait_for(lambda: any(
        values.get('samples before the clock started') == '10'
        for *_, values in _levels(h, name))), _levels(h, name)[-1:]
