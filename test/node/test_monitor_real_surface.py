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

"""The monitor node with the real response surface of the bundled gear pair."""

import os
import subprocess
import sys
import time

from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_testing.real_surface import dangerous_critical
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

pytestmark = [pytest.mark.dds, pytest.mark.process]

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def _env():
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([ROOT] + [p for p in [env.get('PYTHONPATH')] if p])
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _monitor(*ros_args):
    cmd = [sys.executable, '-m', 'hypoid_ros.ros.monitor_node', '--ros-args'] + list(ros_args)
    return subprocess.Popen(cmd, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


@pytest.fixture
def harness(harness_factory, real_surface):
    """Monitor-node harnesses on the real surface of the bundled gear pair."""
    def make(**params):
        return harness_factory(real_surface[1], **params)
    return make


def test_kv_equals_the_real_surface_over_dds(harness, real_surface):
    surface = real_surface[1]
    h = harness()
    h.probe.prime(120.0)
    speeds = [10.0, 200.0, 329.9, 412.4, 600.0, 900.0]
    for speed in speeds:
        h.probe.send(speed, 120.0)
        time.sleep(0.02)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= len(speeds), timeout=3.0)
    assert [v for _, v in h.probe.snapshot('kv')] == [surface.query(s, 120.0).kv
                                                      for s in speeds]


def test_ramp_through_a_real_critical_speed_over_dds(harness, real_surface):
    surface = real_surface[1]
    h = harness(raise_dwell_s=0.05, clear_dwell_s=0.2, trend_horizon_s=0.0)
    (crit,) = dangerous_critical(surface, 1.5, 360.0, 470.0)
    half = surface.zeta * crit.speed_rad_s
    # A light torque, at which the surface predicts K_v above kv_warn in this band (at
    # 100 N*m it does not, and the band raises nothing).
    torque = 13.0
    assert surface.query(crit.speed_rad_s, torque).kv >= 1.5
    h.probe.prime(torque)
    sent = []
    t0 = time.monotonic()
    for k in range(int(200.0 * 3.0) + 1):
        delay = t0 + k / 200.0 - time.monotonic()
        if delay > 0:
            time.sleep(delay)
        speed = 380.0 + 25.0 * k / 200.0
        h.probe.send(speed, torque)
        sent.append((time.monotonic(), speed))
    time.sleep(0.3)

    def speed_at(t):
        return [s for ts, s in sent if ts <= t][-1]
    warnings = h.probe.snapshot('warnings')
    # K_v itself may reach kv_warn just before the band starts (the peak is wider than the
    # band of the least damped mode); the band's own WARN names the harmonic.
    raised = [(t, m) for t, m in warnings if m.level == DiagnosticStatus.WARN
              and f'harmonic {crit.harmonic}' in m.message]
    assert raised, [m.message for _, m in warnings]
    assert abs(speed_at(raised[0][0]) - crit.speed_rad_s) <= half
    cleared = [t for t, m in warnings if t > raised[0][0] and m.level == DiagnosticStatus.OK]
    assert cleared
    assert speed_at(cleared[0]) >= crit.speed_rad_s + 1.5 * half


def test_ready_in_under_two_seconds_with_a_cached_surface(real_surface, namespace):
    path, _ = real_surface
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('ready_probe', namespace=namespace, context=context)
    got = []
    node.create_subscription(Float64, 'dynamic_load_factor', lambda m: got.append(m.data), 10)
    speed = node.create_publisher(Float64, 'pinion_speed', 10)
    torque = node.create_publisher(Float64, 'pinion_torque', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    t0 = time.monotonic()
    proc = _monitor('-r', f'__ns:={namespace}', '-p', f'surface_path:={path}',
                    '-p', 'allow_build:=false')
    try:
        ready = None
        while time.monotonic() - t0 < 10.0 and ready is None:
            torque.publish(Float64(data=100.0))
            speed.publish(Float64(data=300.0))
            executor.spin_once(timeout_sec=0.01)
            if got:
                ready = time.monotonic() - t0
        assert ready is not None, 'no K_v from the monitor process'
    finally:
        proc.terminate()
        out, _ = proc.communicate(timeout=20)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
    assert proc.returncode == 0, out
    assert 'loaded in' in out
    # From process start to the first K_v answered, discovery included.
    print(f'monitor ready after {ready:.2f} s')
    assert ready < 2.0, out


def test_missing_surface_without_build_exits_naming_the_file(tmp_path):
    missing = tmp_path / 'none.npz'
    proc = _monitor('-p', f'surface_path:={missing}', '-p', 'allow_build:=false')
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 1, out
    assert 'start-up failed' in out and f'surface_path={str(missing)!r}' in out


def test_bad_gear_pair_file_exits_naming_it(tmp_path):
    bad = tmp_path / 'pair.yaml'
    bad.write_text('pinion:\n  teeth: -3\n')
    proc = _monitor('-p', f'gear_pair_path:={bad}', '-p', f'surface_path:={tmp_path}/s.npz')
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 1, out
    assert 'start-up failed' in out and 'gear_pair_path=' in out
