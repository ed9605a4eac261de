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
In-process harness: the monitor node and a probe node on one executor in a background thread.

Both nodes talk over DDS like separate processes do; the probe publishes inputs and
records every output with its receive time. A SingleThreadedExecutor: rclpy's
MultiThreadedExecutor spends so much time contending for the GIL that the test's own
publishing thread falls behind by an order of magnitude.
"""

import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.ros.monitor_node import MonitorNode, WARNING_QOS
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


class Probe(Node):
    """Publishes pinion speed/torque (or joint states) and records the monitor's outputs."""

    def __init__(self, context, namespace):
        super().__init__('probe', namespace=namespace, context=context)
        self.lock = threading.Lock()
        self.kv = []
        self.force = []
        self.vector = []
        self.warnings = []
        self.diagnostics = []
        self.speed_pub = self.create_publisher(Float64, 'pinion_speed', RELIABLE)
        self.torque_pub = self.create_publisher(Float64, 'pinion_torque', RELIABLE)
        self.joint_pub = self.create_publisher(JointState, 'joint_states', RELIABLE)
        self.create_subscription(Float64, 'dynamic_load_factor',
                                 self._store(self.kv, lambda m: m.data), RELIABLE)
        self.create_subscription(Float64, 'dynamic_mesh_force',
                                 self._store(self.force, lambda m: m.data), RELIABLE)
        self.create_subscription(Vector3Stamped, 'pinion_mesh_force',
                                 self._store(self.vector, lambda m: m), RELIABLE)
        self.create_subscription(DiagnosticStatus, 'resonance_warning',
                                 self._store(self.warnings, lambda m: m), WARNING_QOS)
        self.create_subscription(DiagnosticArray, '/diagnostics',
                                 self._store(self.diagnostics, lambda m: m), RELIABLE)

    def _store(self, bucket, convert):
        def callback(msg):
            with self.lock:
                bucket.append((time.monotonic(), convert(msg)))
        return callback

    def prime(self, torque, settle_s=0.02):
        """
        Publish a first torque and let it arrive.

        Samples on two topics are not ordered with respect to each other; without a torque
        already there, the first speed sample has nothing to pair with.
        """
        self.torque_pub.publish(Float64(data=float(torque)))
        time.sleep(settle_s)

    def send(self, speed, torque):
        """Publish torque, then speed (the speed sample triggers an output)."""
        self.torque_pub.publish(Float64(data=float(torque)))
        self.speed_pub.publish(Float64(data=float(speed)))

    def send_joint(self, names, velocity, effort):
        msg = JointState()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.name = list(names)
        msg.velocity = [float(v) for v in velocity]
        msg.effort = [float(e) for e in effort]
        self.joint_pub.publish(msg)

    def snapshot(self, name):
        with self.lock:
            return list(getattr(self, name))

    def clear(self):
        with self.lock:
            for bucket in (self.kv, self.force, self.vector, self.warnings, self.diagnostics):
                bucket.clear()

    def statuses(self, status_name):
        """All received /diagnostics statuses named ``status_name``, in order."""
        out = []
        for t, array in self.snapshot('diagnostics'):
            for status in array.status:
                if status.name == status_name:
                    out.append((t, status))
        return out


class Harness:
    """Monitor node + probe spinning in a background thread."""

    def __init__(self, context, namespace, surface, **params):
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        self.node = MonitorNode(surface=surface, namespace=namespace, context=context,
                                parameter_overrides=overrides)
        self.probe = Probe(context, namespace)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.probe)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: B902 - the context shuts down under the spin at the end
            pass

    def wait_connected(self, timeout=5.0):
        """Wait until the monitor sees the probe's publishers and vice versa."""
        deadline = time.monotonic() + timeout
        subs = [self.probe.speed_pub, self.probe.torque_pub] \
            if self.node.node_config.input_mode == 'float64' else [self.probe.joint_pub]
        while time.monotonic() < deadline:
            if all(p.get_subscription_count() > 0 for p in subs) and \
                    self.node._kv_pub.get_subscription_count() > 0 and \
                    self.node._warning_pub.get_subscription_count() > 0:
                return
            time.sleep(0.02)
        raise TimeoutError('monitor and probe did not discover each other')

    def wait_for(self, predicate, timeout=5.0, period=0.01):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = predicate()
            if value:
                return value
            time.sleep(period)
        return predicate()

    def close(self):
        self.executor.shutdown(timeout_sec=2.0)
        self._thread.join(timeout=5.0)
        self.node.destroy_node()
        self.probe.destroy_node()
