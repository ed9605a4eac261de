"""
In-process harness: the monitor node and a probe node on one executor in a background thread.

Both nodes talk over DDS like separate processes do; the probe publishes inputs and
records every output with its receive time. A SingleThreadedExecutor: rclpy's
MultiThreadedExecutor spends so much time contending for the GIL that the test's own
publishing thread falls behind by an order of magnitude.

Tests that must not depend on how fast a loaded machine delivers use the synchronised
calls: ``send_synced`` publishes the torque, waits until the node has judged it, then the
speed, and waits until the node has evaluated it (the node judges on a thread of its own,
hypoid_ros/ros/judging_thread.py: the waits are woken by it too); ``set_sim_time``
publishes /clock and waits until the node's clock shows it. Samples on two topics then
pair exactly as sent, and dwell times and timeouts run on the test's clock, whatever the
scheduling.

``published_warnings`` is every resonance_warning the node published, in order, recorded in
process: the topic keeps only the latest state (depth 1, transient local), so a subscriber may
miss a state that is replaced at once, by design.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import contextlib
import threading
import time

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.ros.monitor_node import MonitorNode, WARNING_QOS
from hypoid_testing.waiting import EVENT_TIMEOUT_S, wait_for
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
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
        self.clock_pub = self.create_publisher(Clock, '/clock', RELIABLE)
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

    def send_joint(self, names, velocity, effort, stamp_ns=None):
        """Publish a joint state stamped ``stamp_ns`` (default: the probe's clock now)."""
        msg = JointState()
        if stamp_ns is None:
            msg.header.stamp = self.get_clock().now().to_msg()
        else:
            msg.header.stamp = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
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

    def __init__(self, context, namespace, surface, safety=None, **params):
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        self.node = MonitorNode(surface=surface, safety=safety, namespace=namespace,
                                context=context, parameter_overrides=overrides)
        self.probe = Probe(context, namespace)
        self.published_warnings = []
        publish = self.node.outputs.warning_pub.publish

        def record_and_publish(msg):
            # The node publishes the serialized bytes (the ones it records).
            self.published_warnings.append(
                deserialize_message(msg, DiagnosticStatus) if isinstance(msg, bytes) else msg)
            publish(msg)
        self.node.outputs.warning_pub.publish = record_and_publish
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.executor.add_node(self.probe)
        self._context = context
        self._closing = threading.Event()
        # Notified after every callback the executor ran and every sample the node's
        # judging thread judged: the waits below end when what they wait for has happened,
        # not at their next poll (a 20 ms poll made each synchronised sample cost 40-60 ms).
        self.progress = threading.Condition()
        self.node.judging.on_judged = self._notify
        # Cleared by paused(): the spin stops after its current spin_once and says so.
        self._running = threading.Event()
        self._running.set()
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _notify(self):
        with self.progress:
            self.progress.notify_all()

    def _spin(self):
        try:
            while not self._closing.is_set() and self._context.ok():
                while not (self._running.is_set() or self._closing.is_set()):
                    self._stopped.set()
                    self._running.wait(0.1)
                self._stopped.clear()
                self.executor.spin_once(timeout_sec=0.1)
                self._notify()
        except Exception:  # noqa: B902 - the context shuts down under the spin at the end
            pass

    @contextlib.contextmanager
    def paused(self):
        """
        Stop the executor for the body of a ``with``: the node takes nothing meanwhile.

        Entered once the spin's current wait ends (at most its 0.1 s timeout): the node's
        input queues then fill as they would behind a callback that holds the executor.
        """
        self._stopped.clear()
        self._running.clear()
        try:
            if not self._stopped.wait(EVENT_TIMEOUT_S):
                raise TimeoutError('the executor did not stop')
            yield
        finally:
            self._running.set()

    def wait_connected(self, timeout=EVENT_TIMEOUT_S):
        """Wait until the monitor sees the probe's publishers and vice versa."""
        node = self.node
        inputs = [self.probe.speed_pub, self.probe.torque_pub] \
            if node.node_config.input_mode == 'float64' else [self.probe.joint_pub]
        outputs = [pub for _, pub in node.outputs.endpoints()]
        if not wait_for(lambda: all(p.get_subscription_count() > 0 for p in inputs + outputs),
                        timeout, wake=self.progress):
            raise TimeoutError('monitor and probe did not discover each other')

    def wait_for(self, predicate, timeout=EVENT_TIMEOUT_S):
        """Return predicate()'s first truthy value (its last value after ``timeout``)."""
        return wait_for(predicate, timeout, wake=self.progress)

    def _await(self, condition, what):
        if not wait_for(condition, wake=self.progress):
            raise TimeoutError(f'the monitor node did not {what}')

    def send_synced(self, speed, torque):
        """Publish torque, wait until the node has it; publish speed, wait for its step."""
        core = self.node.core
        torques, samples = core.pairing.torque.count, core.samples
        self.probe.torque_pub.publish(Float64(data=float(torque)))
        self._await(lambda: core.pairing.torque.count > torques, 'take the torque sample')
        self.probe.speed_pub.publish(Float64(data=float(speed)))
        self._await(lambda: core.samples > samples, 'evaluate the speed sample')

    def send_joint_synced(self, names, velocity, effort, stamp_ns=None):
        """Publish a joint state and wait until the node has evaluated or counted it."""
        core = self.node.core
        samples, missing = core.samples, self.node.inputs.joint_missing
        self.probe.send_joint(names, velocity, effort, stamp_ns)
        inputs = self.node.inputs
        self._await(lambda: core.samples > samples or inputs.joint_missing > missing,
                    'take the joint state')

    def set_sim_time(self, t_s):
        """
        Publish /clock at ``t_s`` and wait until the node's clock shows it.

        Return the time as the node stamps its inputs with it (``nanoseconds * 1e-9``).
        """
        sec = int(t_s // 1)
        nanosec = int(round((t_s - sec) * 1e9))
        if nanosec >= 1_000_000_000:
            sec, nanosec = sec + 1, nanosec - 1_000_000_000
        target = sec * 1_000_000_000 + nanosec
        self.probe.clock_pub.publish(Clock(clock=Time(sec=sec, nanosec=nanosec)))
        self._await(lambda: self.node.get_clock().now().nanoseconds >= target,
                    f'reach sim time {t_s}')
        return target * 1e-9

    def wait_sim_clock_connected(self):
        """Wait until the node subscribes to the probe's /clock."""
        self._await(lambda: self.probe.clock_pub.get_subscription_count() > 0,
                    'subscribe to /clock')

    def published_states(self):
        """[(level, state, message)] of the state changes published, in order."""
        out = []
        for msg in self.published_warnings:
            values = {kv.key: kv.value for kv in msg.values}
            if values['repeat'] == 'false':
                out.append((msg.level, values['state'], msg.message))
        return out

    def close(self):
        self._closing.set()
        self.executor.shutdown(timeout_sec=2.0)
        self._thread.join(timeout=5.0)
        self.node.destroy_node()
        self.probe.destroy_node()
