"""
The node's damage state survives a SIGKILL: at most one save interval lost, then resumed.

The monitor runs as a process on simulated time; the test drives /clock and stamped joint
states one at a time, each only after the node has answered the previous one, so every
sample stamped before a clock value has been taken when the node's timer sees that value:
what a save holds follows from the test's clock, not from how fast the machine is. The
node's saves are written on a thread of their own, so a busy disk makes them land later in
wall time: after each answer the test waits until the state file holds every sample up to
one save interval (plus the flush period, two timer ticks and two samples) before it - a
save the node's clock made due, which a node that skipped saves on a slow disk never
writes. It is killed then; the file must still hold that much; a restarted node restores
it, takes more samples, and its state at SIGINT equals one offline accumulation of the
samples it kept and the new ones (1e-9).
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
import os
import signal
import subprocess
import sys
import threading

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.bands import band_per_sample
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.state import restore_state, state_path
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.ros.monitor_node import TICK_PERIOD_S
from hypoid_testing.durability_writer import bundled_model
from hypoid_testing.env import ros_env
from hypoid_testing.surface_double import SdofSurface
from hypoid_testing.waiting import wait_for
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = pytest.mark.process

ASSET = 'kill_test/rear'
NAMESPACE = f'/damage_kill_{os.getpid()}'
SAVE_PERIOD_S = 1.0
DIAGNOSTICS_PERIOD_S = 0.5
FLUSH_PERIOD_S = 0.5
DT_NS = 10_000_000
T0_NS = 1_000 * 10**9
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def _sample(k):
    """Pinion speed (rad/s) and torque (N*m) of sample k: a varying load."""
    return 300.0 + 20.0 * math.sin(0.01 * k), 100.0 + 50.0 * math.sin(0.05 * k)


def _start(state_dir):
    params = ['use_sim_time:=true', 'input_mode:=joint_state', 'input_qos:=reliable',
              'stamp_source:=header', 'max_stamp_offset_s:=600.0', 'input_timeout_s:=60.0',
              'mcap_enabled:=false', f'damage_state_directory:={state_dir}',
              f'asset_id:={ASSET}', f'damage_save_period_s:={SAVE_PERIOD_S}',
              f'diagnostics_period_s:={DIAGNOSTICS_PERIOD_S}',
              f'damage_flush_period_s:={FLUSH_PERIOD_S}']
    cmd = [sys.executable, '-m', 'hypoid_testing.run_monitor_double', '--ros-args',
           '-r', f'__ns:={NAMESPACE}']
    for p in params:
        cmd += ['-p', p]
    return subprocess.Popen(cmd, env=ros_env(RCUTILS_LOGGING_BUFFERED_STREAM='0'),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


class Driver:
    """Publishes /clock and joint states, counts the node's answers, keeps its damage status."""

    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('damage_driver', namespace=NAMESPACE,
                                      context=self.context)
        self.lock = threading.Lock()
        self.answers = 0
        self.damage_status = None     # (stamp ns, {key: value}) of the latest
        self.clock_pub = self.node.create_publisher(Clock, '/clock', RELIABLE)
        self.joint_pub = self.node.create_publisher(JointState, 'joint_states', RELIABLE)
        self.node.create_subscription(Float64, 'dynamic_load_factor', self._on_kv, RELIABLE)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag,
                                      RELIABLE)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: B902 - the context shuts down under the spin at the end
            pass

    def _on_kv(self, msg):
        with self.lock:
            self.answers += 1

    def _on_diag(self, msg):
        for status in msg.status:
            values = {v.key: v.value for v in status.values}
            if status.name.endswith(': fatigue damage') and values.get('asset id') == ASSET:
                stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
                with self.lock:
                    self.damage_status = (stamp, values)

    def clock(self, t_ns):
        self.clock_pub.publish(Clock(clock=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)))

    def wait_node_at(self, t_ns):
        """Publish the clock until a damage status stamped at or after ``t_ns`` came."""
        def arrived():
            self.clock(t_ns)
            with self.lock:
                status = self.damage_status
            return status is not None and status[0] >= t_ns and status[1]
        values = wait_for(arrived, poll_s=0.1)
        assert values, 'no fatigue damage status from the node'
        return values

    def send(self, k):
        """Advance the clock to sample k's stamp, send it and wait for the node's answer."""
        t_ns = T0_NS + k * DT_NS
        self.clock(t_ns)
        with self.lock:
            before = self.answers
        msg = JointState()
        msg.header.stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
        msg.name = ['pinion']
        speed, torque = _sample(k)
        msg.velocity, msg.effort = [speed], [torque]
        self.joint_pub.publish(msg)
        assert wait_for(lambda: self.answers > before, poll_s=0.001), f'no answer to {k}'

    def close(self):
        self.executor.shutdown(timeout_sec=2.0)
        self.thread.join(timeout=5.0)
        self.node.destroy_node()
        self.context.try_shutdown()


def _stop(proc, sig):
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=120)
    return out


def _reference(indices):
    """One offline accumulation of the samples ``indices`` (as analyze gives them)."""
    t = np.array([(T0_NS + k * DT_NS) for k in indices], dtype=np.float64) * 1e-9
    w, q = (np.array(v) for v in zip(*(_sample(k) for k in indices)))
    surface = SdofSurface()
    result = analyze_samples(surface, MonitorConfig(input_timeout_s=60.0), speed_times=t,
                             speeds=w, torque_times=t, torques=q, joint_state=True)
    band, _ = band_per_sample(surface, result.speed_rad_s)
    acc = Accumulator(bundled_model(), DurabilityConfig())
    acc.update(result.t_s, result.speed_rad_s, result.torque_n_m, result.peak_force_n, band)
    return acc


def _saved_through(path, t_s):
    """Wait until the state file holds the samples up to ``t_s``; return its last stamp."""
    def held():
        acc = Accumulator(bundled_model(), DurabilityConfig())
        result = restore_state(path, ASSET, check=acc.load_dict)
        last = acc.last[0] if result.status == 'restored' and acc.last else None
        return last if last is not None and last >= t_s else None
    last = wait_for(held, poll_s=0.005)
    assert last is not None, f'the state file does not hold the samples up to {t_s} s'
    return last


def _restored(path):
    acc = Accumulator(bundled_model(), DurabilityConfig())
    result = restore_state(path, ASSET, check=acc.load_dict)
    assert result.status == 'restored', result.message
    return acc


def test_sigkill_loses_at_most_one_interval_and_the_restart_resumes(tmp_path):
    state_dir = tmp_path / 'state'
    path = state_path(str(state_dir), ASSET)
    driver = Driver()
    first = second = None
    try:
        first = _start(state_dir)
        assert wait_for(lambda: driver.joint_pub.get_subscription_count() > 0)
        assert driver.wait_node_at(T0_NS)['state at start'] == 'new'
        # Killed just before the save at T0 + 5 s is due: nearly a whole interval unsaved.
        sent = 498
        bound_s = SAVE_PERIOD_S + FLUSH_PERIOD_S + 2 * TICK_PERIOD_S + 2 * DT_NS * 1e-9
        held_s = T0_NS * 1e-9
        for k in range(sent):
            driver.send(k)
            due_s = (T0_NS + k * DT_NS) * 1e-9 - bound_s
            if due_s > held_s:
                held_s = _saved_through(path, due_s)
        out = _stop(first, signal.SIGKILL)
        assert first.returncode == -signal.SIGKILL, out
        saved = _restored(path)
        kept = saved.totals['samples']
        last_answered_s = (T0_NS + (sent - 1) * DT_NS) * 1e-9
        # The samples kept are the first ones, up to the last flush before the last save.
        assert 0 < kept <= sent
        assert saved.last[0] == (T0_NS + (kept - 1) * DT_NS) * 1e-9
        lost_s = last_answered_s - saved.last[0]
        assert saved.last[0] >= held_s and lost_s <= bound_s, (lost_s, bound_s)
        # The restarted node resumes from the file and goes on.
        second = _start(state_dir)
        values = driver.wait_node_at(T0_NS + sent * DT_NS)
        assert values['state at start'] == 'restored', values
        assert int(values['damage samples']) == kept
        more = range(sent, sent + 150)
        for k in more:
            driver.send(k)
        out = _stop(second, signal.SIGINT)
        assert second.returncode == 0, out
        final = _restored(path)
        want = _reference(list(range(kept)) + list(more))
        assert final.totals['samples'] == kept + len(more)
        for dynamic in (True, False):
            assert final.damage(dynamic) == pytest.approx(want.damage(dynamic), rel=1e-9)
        np.testing.assert_allclose(final.ldd_time_s, want.ldd_time_s, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(final.rainflow.cycles(), want.rainflow.cycles(),
                                   atol=1e-9)
        assert final.totals == pytest.approx(want.totals, rel=1e-9)
    finally:
        for proc in (first, second):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.communicate(timeout=60)
        driver.close()
