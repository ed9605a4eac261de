"""The monitor node with the real response surface of the bundled gear pair."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import subprocess
import sys

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
from hypoid_testing.env import ros_env
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.real_surface import dangerous_critical, loading
from hypoid_testing.waiting import wait_for
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

pytestmark = [pytest.mark.dds, pytest.mark.process]

SIM_T0 = 1000.0


def _monitor(*ros_args):
    cmd = [sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args'] + list(ros_args)
    return subprocess.Popen(cmd, env=ros_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


@pytest.fixture
def harness(harness_factory, real_surface):
    """Monitor-node harnesses on the real surface of the bundled gear pair."""
    def make(**params):
        return harness_factory(real_surface[1], **params)
    return make


def test_kv_equals_the_real_surface_over_dds(harness, real_surface):
    surface = real_surface[1]
    h = harness()
    speeds = [10.0, 200.0, 329.9, 412.4, 600.0, 900.0]
    for speed in speeds:
        h.send_synced(speed, 120.0)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= len(speeds))
    assert [v for _, v in h.probe.snapshot('kv')] == [surface.query(s, 120.0).kv
                                                      for s in speeds]


def test_ramp_through_a_real_critical_speed_over_dds(harness, real_surface):
    surface = real_surface[1]
    params = dict(raise_dwell_s=0.05, clear_dwell_s=0.2, trend_horizon_s=0.0)
    h = harness(use_sim_time=True, **params)
    h.wait_sim_clock_connected()
    (crit,) = dangerous_critical(surface, 1.5, 360.0, 470.0, 'drive')
    # The band of this mode, from its own damping ratio.
    half = crit.damping_ratio * crit.speed_rad_s
    # A light torque on the critical's flank, at which the surface predicts K_v above
    # kv_warn in this band (at 100 N*m it does not, and the band raises nothing).
    torque = loading(crit, 17.0)
    assert surface.query(crit.speed_rad_s, torque).kv >= 1.5
    # Through the band and past its clearing edge (1.5 half-widths) in 3 s.
    start, stop = crit.speed_rad_s - 2.5 * half, crit.speed_rad_s + 3.5 * half
    core = MonitorCore(surface, MonitorConfig(**KV_ON, **params))
    changes = []
    rate_hz = 100.0
    for k in range(int(rate_hz * 3.0) + 1):
        t_s = h.set_sim_time(SIM_T0 + k / rate_hz)
        speed = start + (stop - start) * k / (3.0 * rate_hz)
        h.send_synced(speed, torque)
        core.on_torque(t_s, torque)
        core.on_speed(t_s, speed)
        out = core.step(t_s)
        if out.warning is not None and not out.warning.periodic:
            changes.append((out.warning, speed))
    # The node made exactly the core's state changes of the same samples.
    live = h.published_states()
    assert [(bytes([int(w.level)]), ','.join(w.state), w.message) for w, _ in changes] == \
        live[-len(changes):], live
    # K_v itself may reach kv_warn just before the band starts (the peak is wider than the
    # band of the least damped mode); the band's own WARN names the harmonic.
    raised = [(w, speed) for w, speed in changes
              if w.level == DiagnosticStatus.WARN[0] and 'critical_band' in w.state]
    assert raised, [w.message for w, _ in changes]
    warning, speed = raised[0]
    assert abs(speed - crit.speed_rad_s) <= half
    assert f'harmonic {crit.harmonic}' in warning.message
    cleared = [speed for w, speed in changes[changes.index(raised[0]):]
               if w.level == DiagnosticStatus.OK[0]]
    assert cleared
    assert cleared[0] >= crit.speed_rad_s + 1.5 * half


def test_process_with_a_cached_surface_answers(real_surface, namespace):
    """The monitor process loads a cached surface and answers (start-up time: benchmark)."""
    path, surface = real_surface
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('ready_probe', namespace=namespace, context=context)
    got = []
    node.create_subscription(Float64, 'dynamic_load_factor', lambda m: got.append(m.data), 10)
    speed = node.create_publisher(Float64, 'pinion_speed', 10)
    torque = node.create_publisher(Float64, 'pinion_torque', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    proc = _monitor('-r', f'__ns:={namespace}', '-p', f'surface_path:={path}',
                    '-p', 'allow_build:=false')
    try:
        # Samples until an answer comes: the process may still be starting.
        def answered():
            torque.publish(Float64(data=100.0))
            speed.publish(Float64(data=300.0))
            executor.spin_once(timeout_sec=0.05)
            return got or proc.poll() is not None
        assert wait_for(answered, poll_s=0.0), 'no K_v from the monitor process'
        assert got, 'the monitor process ended'
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=60)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
    assert proc.returncode == 0, out
    assert 'loaded in' in out
    assert got[0] == surface.query(300.0, 100.0).kv


def test_process_publishes_a_flagged_bound_beyond_the_torque_range(real_surface, namespace):
    """A torque beyond the surface's range: K_v published (the bound), WARN naming it."""
    path, surface = real_surface
    lo, hi = surface.torque_range_n_m
    overload = 2.0 * hi
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('beyond_probe', namespace=namespace, context=context)
    got, statuses = [], []
    node.create_subscription(Float64, 'dynamic_load_factor', lambda m: got.append(m.data), 10)

    def on_diagnostics(msg):
        # The status is named after the node ('<node name>: mesh dynamics'), not its
        # namespace; this test's domain carries only this monitor.
        statuses.extend(s for s in msg.status if s.name.endswith(': mesh dynamics'))
    node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
    speed = node.create_publisher(Float64, 'pinion_speed', 10)
    torque = node.create_publisher(Float64, 'pinion_torque', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    proc = _monitor('-r', f'__ns:={namespace}', '-p', f'surface_path:={path}',
                    '-p', 'allow_build:=false')

    def flagged(status):
        return values_of(status).get('surface status') == 'beyond_range_bound'
    try:
        def answered():
            torque.publish(Float64(data=overload))
            speed.publish(Float64(data=300.0))
            executor.spin_once(timeout_sec=0.05)
            return (got and any(flagged(s) for s in statuses)) or proc.poll() is not None
        assert wait_for(answered, poll_s=0.0), 'no flagged bound from the monitor process'
        assert got, 'the monitor process ended'
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=60)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
    assert proc.returncode == 0, out
    bound = surface.query(300.0, overload)
    assert bound.status == 'beyond_range_bound' and math.isfinite(bound.kv)
    assert got[-1] == bound.kv
    status = [s for s in statuses if flagged(s)][-1]
    # At least a WARN: twice the range's torque also breaches the tooth stress minima, whose
    # ERROR follows after its raise dwell (when the last status was sent is up to the machine).
    assert status.level in (DiagnosticStatus.WARN, DiagnosticStatus.ERROR)
    assert 'beyond_range_bound' in values_of(status)['state'].split(',')
    assert 'beyond the torque range' in status.message
    assert f'{overload:.4g} N*m' in status.message and f'{lo:.4g}..{hi:.4g} N*m' in status.message
    values = values_of(status)
    assert values['values are bounds'] == 'true'
    assert values['K_v [-]'] != 'n/a'


def values_of(status):
    return {kv.key: kv.value for kv in status.values}


def test_missing_surface_without_build_exits_naming_the_file(tmp_path):
    missing = tmp_path / 'none.npz'
    proc = _monitor('-p', f'surface_path:={missing}', '-p', 'allow_build:=false')
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 1, out
    assert 'start-up failed' in out and f'surface_path={str(missing)!r}' in out


def test_bad_gear_pair_file_exits_naming_it(tmp_path):
    bad = tmp_path / 'pair.yaml'
    bad.write_text('pinion:\n  teeth: -3\n')
    proc = _monitor('-p', f'gear_pair_path:={bad}', '-p', f'surface_path:={tmp_path}/s.npz')
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 1, out
    assert 'start-up failed' in out and 'gear_pair_path=' in out
