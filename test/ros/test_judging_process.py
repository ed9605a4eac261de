"""
The monitor process and its judging thread: nothing taken is lost at SIGINT, a failure ends it.

A burst of joint states (each one speed and torque: one output per sample, no pairing
across topics) is published as fast as the driver can, and SIGINT follows as soon as the
first output arrives, while the node's judging thread may still hold many of them. After
the exit every sample the node took (recorded as received) was judged: its outputs are in
the bag and it is in the saved damage state, counted. A sample whose judging raises ends
the process with exit status 1 and the failure in its log, after the node finished its
damage state.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import signal
import subprocess
import sys

from hypoid_testing.env import ros_env
from hypoid_testing.readers import folder_counts
from hypoid_testing.run_monitor_double import FAILING_SPEED_ENV
from hypoid_testing.state_files import saved_samples
from hypoid_testing.waiting import wait_for
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

pytestmark = pytest.mark.process

ASSET = 'judging_process'
BURST = 3000
FAILING_SPEED = 123.25


def _start(tmp_path, namespace, **env):
    params = ['input_mode:=joint_state', 'joint_name:=pinion', 'input_qos:=reliable',
              f'mcap_directory:={tmp_path / "mcap"}', 'mcap_queue_size:=1000000',
              f'damage_state_directory:={tmp_path / "state"}', f'asset_id:={ASSET}']
    cmd = [sys.executable, '-m', 'hypoid_testing.run_monitor_double', '--ros-args',
           '-r', f'__ns:={namespace}']
    for p in params:
        cmd += ['-p', p]
    return subprocess.Popen(cmd, env=ros_env(RCUTILS_LOGGING_BUFFERED_STREAM='0', **env),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


class Driver:
    """A node publishing joint states of the pinion to the monitor."""

    def __init__(self, namespace):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('judging_driver', namespace=namespace,
                                      context=self.context)
        self.pub = self.node.create_publisher(
            JointState, 'joint_states',
            QoSProfile(depth=BURST, reliability=ReliabilityPolicy.RELIABLE))
        self.outputs = 0
        self.node.create_subscription(Float64, 'dynamic_mesh_force', self._output, 10)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _output(self, _msg):
        self.outputs += 1

    def wait_judged(self):
        """Wait until the monitor has judged a sample (its first output arrived)."""
        def judged():
            self.executor.spin_once(timeout_sec=0.05)
            return self.outputs > 0
        assert wait_for(judged), 'no output of the monitor'

    def wait_matched(self):
        assert wait_for(lambda: self.pub.get_subscription_count() > 0 and
                        self.node.count_publishers('dynamic_mesh_force') > 0), \
            'monitor not found'

    def send(self, speed):
        msg = JointState()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.name, msg.velocity, msg.effort = ['pinion'], [float(speed)], [150.0]
        self.pub.publish(msg)

    def close(self):
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def _run(proc, driver, speeds, sig=None):
    """
    Wait for the node, send ``speeds``; signal ``sig`` (None: none); return its output.

    The signal follows the burst as soon as the node has judged a sample (its first output:
    SIGINT before the first delivery would leave nothing taken to check), while its judging
    thread may still hold many.
    """
    try:
        driver.wait_matched()
        for speed in speeds:
            driver.send(speed)
        if sig is not None:
            driver.wait_judged()
            proc.send_signal(sig)
        out, _ = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
        driver.close()
    return out


def test_every_sample_taken_before_sigint_is_judged_recorded_and_saved(tmp_path):
    namespace = f'/judging_sigint_{os.getpid()}'
    proc = _start(tmp_path, namespace)
    out = _run(proc, Driver(namespace), [100.0 + 0.01 * k for k in range(BURST)],
               signal.SIGINT)
    assert proc.returncode == 0, out
    recorded = folder_counts(tmp_path / 'mcap')
    taken = recorded.get('joint_states', 0)
    assert taken > 0, (recorded, out)
    for output in ('dynamic_load_factor', 'dynamic_mesh_force', 'pinion_mesh_force'):
        assert recorded[output] == taken, (output, recorded)
    assert saved_samples(tmp_path / 'state', ASSET) == taken
    assert 'messages dropped' not in out and 'not judged' not in out, out


def test_a_failure_in_the_judging_ends_the_process_with_exit_status_1(tmp_path):
    namespace = f'/judging_failure_{os.getpid()}'
    proc = _start(tmp_path, namespace, **{FAILING_SPEED_ENV: repr(FAILING_SPEED)})
    # No signal: the failure alone ends the process.
    out = _run(proc, Driver(namespace), [100.0, 101.0, FAILING_SPEED, 102.0])
    assert proc.returncode == 1, out
    assert 'the judging thread failed' in out, out
    assert f'surface query failed at {FAILING_SPEED} rad/s' in out, out
    assert 'JudgingFailed' in out, out
    # The node finished first: its damage state and its bag.
    assert 'fatigue damage state saved to' in out, out
    assert folder_counts(tmp_path / 'mcap').get('joint_states', 0) >= 3
