"""
The monitor node's inputs: raw subscriptions, the time of each sample, decoding, draining.

Each input gets its time (a joint state its header stamp when set and within
``max_stamp_offset_s`` of the node clock, ``stamp_source: header``; everything else the node
clock at arrival, so ``use_sim_time`` and replayed bags drive it; with ``use_sim_time`` the
node takes /clock in its drain of the queued samples too, so that samples taken in one
wake-up do not all get its start's time), is deserialized once for the core and its CDR
bytes are recorded as received, with the publisher's sequence number. The rate and loss of
each input topic (publisher sequence gaps, hypoid_ros/monitor/input_loss.py) go on
/diagnostics. All of that happens at arrival, on the executor; what a sample does to the
monitor core is handed in arrival order to the node's judging thread
(hypoid_ros/ros/judging_thread.py), which runs it under the node's lock.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import functools

from hypoid_ros.bagio.cdr import float64_value
from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.input_loss import InputLoss, loss_values, loss_warning
from hypoid_ros.monitor.sample_time import sample_time_ns, STAMP_SOURCE_HEADER
from hypoid_ros.params.node_config import INPUT_MODE_JOINT_STATE, INPUT_QOS_RELIABLE
from hypoid_ros.ros.graph_check import NO_SUBSCRIPTION_EVENTS
from hypoid_ros.ros.node_log import log_at
from hypoid_ros.ros.raw_take import take_raw
from rclpy.exceptions import InvalidHandle
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.time import Time
from rclpy.time_source import CLOCK_TOPIC
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

# Input samples taken per executor wake-up at most (see MonitorInputs.drain).
DRAIN_LIMIT = 200
# Queue of a reliable input subscription: a second of samples at 1 kHz.
RELIABLE_INPUT_DEPTH = 1000
# The node's own /clock subscription (with use_sim_time): the newest tick is all it needs,
# best effort as rclpy's, so that every clock publisher matches.
CLOCK_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)


def input_qos(node_config):
    """
    Return the QoS of the input subscriptions.

    Sensor data by default (best effort: matches every publisher, never blocks it); reliable
    for a stack that must not lose a sample, e.g. a bag replayed for testing.
    """
    if node_config.input_qos == INPUT_QOS_RELIABLE:
        return QoSProfile(depth=RELIABLE_INPUT_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    return qos_profile_sensor_data


class MonitorInputs:
    """The node's input subscriptions and what each sample does to the core."""

    def __init__(self, node, emit, recording, judging):
        """
        Subscribe on ``node`` to the topics of its ``input_mode``.

        ``emit(out, now, t_ns)`` takes the core's result of a sample (on the judging
        thread); ``recording`` records the bytes of each input; ``judging``: the node's
        JudgingThread, which each sample's work is handed to.
        """
        self._node = node
        self._emit = emit
        self._recording = recording
        self._judging = judging
        self.joint_missing = 0
        self.stamps_not_used = 0
        # Samples that arrived with use_sim_time before the first /clock (ROS time 0).
        self.before_clock = 0
        self.stamp_reason = ''
        self.undecodable = 0
        qos = input_qos(node.node_config)
        # Raw subscriptions: the CDR bytes as received, decoded once here and recorded as
        # they are (ros2 bag record stores the same bytes).
        if node.node_config.input_mode == INPUT_MODE_JOINT_STATE:
            on_joint_state = self._sample_handler('joint_states', JointState, self._joint_state)
            self.joint_sub = self._subscribe(JointState, 'joint_states', on_joint_state, qos)
            self.subscriptions = [('joint_states', self.joint_sub)]
            self._drain_order = ((self.joint_sub, on_joint_state),)
        else:
            on_speed = self._sample_handler('pinion_speed', Float64, functools.partial(
                judging.put_sample, self._judge_speed))
            on_torque = self._sample_handler('pinion_torque', Float64, functools.partial(
                judging.put_sample, self._judge_torque))
            self.speed_sub = self._subscribe(Float64, 'pinion_speed', on_speed, qos)
            self.torque_sub = self._subscribe(Float64, 'pinion_torque', on_torque, qos)
            self.subscriptions = [('pinion_speed', self.speed_sub),
                                  ('pinion_torque', self.torque_sub)]
            # A torque before the speed it goes with, as publishers usually send them.
            self._drain_order = ((self.torque_sub, on_torque), (self.speed_sub, on_speed))
        # The newest /clock time taken here [ns] (0: none; see _on_clock).
        self._clock_ns = 0
        if node.get_parameter('use_sim_time').value:
            # The simulated clock advances when rclpy's /clock subscription is taken, only
            # between wake-ups; a wake-up's drain may take hundreds of samples, which would
            # all get the time of its start. Taken here too, first in every round, /clock
            # keeps the samples' times up with them.
            self.clock_sub = self._subscribe(Clock, CLOCK_TOPIC, self._on_clock, CLOCK_QOS)
            self._drain_order = ((self.clock_sub, self._on_clock),) + self._drain_order
        self.input_loss = {name: InputLoss(node.node_config.input_rate_window_s)
                           for name, _ in self.subscriptions}

    def _subscribe(self, msg_type, topic, handler, qos):
        def callback(data: bytes, info) -> None:
            try:
                handler(data, info)
                self.drain()
            finally:
                # The wake-up's samples to the judging thread, as one batch.
                self._judging.hand_over()
        return self._node.create_subscription(
            msg_type, topic, callback, qos, raw=True, event_callbacks=NO_SUBSCRIPTION_EVENTS)

    def drain(self) -> None:
        """
        Take the input samples already waiting, without a round through the executor.

        rclpy's executor spends far more per wake-up (a new wait set over every entity of
        the node) than the monitor spends on a sample: at 1 kHz that overhead decides
        whether the node keeps up. Queued samples are taken here in rounds (a torque before
        a speed), at most DRAIN_LIMIT per wake-up so that the timer still runs.
        """
        try:
            for _ in range(DRAIN_LIMIT):
                took = False
                for sub, handler in self._drain_order:
                    taken = take_raw(sub)
                    if taken is not None:
                        handler(*taken)
                        took = True
                if not took:
                    return
        except InvalidHandle:
            # The node is being destroyed under the executor.
            return

    def _on_clock(self, data: bytes, info) -> None:
        """
        Take a /clock message: the samples after it are at its time at least.

        The node's clock itself is left to rclpy (whose subscription may take a tick this
        one has taken already, later): a sample's time is the later of the two, so the
        samples' times never go back while the clock goes forward, and both follow a clock
        that restarts (a replay played again).
        """
        stamp = deserialize_message(data, Clock).clock
        self._clock_ns = stamp.sec * 1_000_000_000 + stamp.nanosec

    def diagnostic_values(self, t_ns: int) -> tuple:
        """Return the inputs' key/value string pairs and warnings for the mesh dynamics status."""
        cfg = self._node.node_config
        values = (
            ('input mode', cfg.input_mode),
            ('speed unit', self._node.monitor_config.speed_unit),
        )
        if cfg.input_mode == INPUT_MODE_JOINT_STATE:
            values += (
                ('joint_states without joint', str(self.joint_missing)),
                ('sample time', cfg.stamp_source),
                ('header stamps not used', str(self.stamps_not_used)),
                ('header stamp last refused', self.stamp_reason or 'n/a'))
        if self.undecodable:
            values += (('undecodable messages', str(self.undecodable)),)
        if self.before_clock:
            values += (('samples before the clock started', str(self.before_clock)),)
        warnings = []
        for name, loss in self.input_loss.items():
            loss_report = loss.report(t_ns)
            values += loss_values(name, loss_report)
            warnings.append(loss_warning(name, loss_report, cfg.input_loss_warn_percent))
        return values, warnings

    def _decode(self, data: bytes, msg_type):
        try:
            if msg_type is Float64:
                # The per-sample path: a struct call instead of a message object.
                return float64_value(data)
            return deserialize_message(data, msg_type)
        except Exception as exc:  # noqa: B902 - a bad sample must not stop the node
            self.undecodable += 1
            log_at(self._node, Level.WARN,
                   f'undecodable {msg_type.__name__} message dropped: {exc}')
            return None

    def _arrival(self, name: str, info):
        """
        Return (now, t [ns]) of a sample arriving on input ``name``, counted for its loss.

        The node clock's time, or the newest /clock taken in the drain when that is later.

        None before the clock runs: with use_sim_time ROS time is 0 until the first
        /clock, and a sample stamped 0 would put decades between it and the next one
        (into the dwell times, the trends and the persisted damage). Such samples are
        dropped and counted (/diagnostics: samples before the clock started).
        """
        now = self._node.get_clock().now()
        t_ns = now.nanoseconds
        if self._clock_ns > t_ns:
            t_ns = self._clock_ns
            now = Time(nanoseconds=t_ns, clock_type=now.clock_type)
        if t_ns <= 0:
            self.before_clock += 1
            return None
        self.input_loss[name].add(t_ns, info['publication_sequence_number'],
                                  info['source_timestamp'])
        return now, t_ns

    def _sample_handler(self, name: str, msg_type, use):
        """
        Return the handler of raw samples on input ``name``.

        It times the sample, decodes it, passes the value to ``use(value, now, t_ns)``
        (which hands it to the judging thread) and records the bytes as received (also
        those that do not decode).
        """
        def on_sample(data: bytes, info) -> None:
            arrived = self._arrival(name, info)
            if arrived is None:
                return
            now, t_ns = arrived
            value = self._decode(data, msg_type)
            if value is not None:
                use(value, now, t_ns)
            if self._recording.active:
                self._recording.record_input(name, data, t_ns,
                                             info['publication_sequence_number'])
        return on_sample

    def _judge_speed(self, value: float, now, t_ns: int) -> None:
        # The judging thread, as every _judge_* method.
        t_s = t_ns * 1e-9
        node = self._node
        with node.lock:
            node.core.on_speed(t_s, value)
            out = node.core.step(t_s)
        self._emit(out, now, t_ns)

    def _judge_torque(self, value: float, now, t_ns: int) -> None:
        with self._node.lock:
            self._node.core.on_torque(t_ns * 1e-9, value)

    def _joint_state(self, msg: JointState, now, arrival_ns: int) -> None:
        # The measurement time where the header has a plausible one (monitor/sample_time.py):
        # a burst delivered late together keeps its sample times. At arrival, as the
        # counts of the stamps refused and of the joint missing; the core's part is judged.
        node = self._node
        cfg = node.node_config
        stamp = msg.header.stamp
        t_ns, reason = sample_time_ns(
            stamp.sec * 1_000_000_000 + stamp.nanosec, arrival_ns,
            cfg.stamp_source, cfg.max_stamp_offset_s)
        if reason is not None and cfg.stamp_source == STAMP_SOURCE_HEADER:
            self.stamps_not_used += 1
            self.stamp_reason = reason
        if t_ns != arrival_ns:
            now = Time(nanoseconds=t_ns, clock_type=now.clock_type)
        try:
            i = msg.name.index(cfg.joint_name)
        except ValueError:
            self.joint_missing += 1
            self._judging.put_sample(self._judge_joint_missing, t_ns * 1e-9, cfg.joint_name,
                                     msg.name)
            log_at(node, Level.WARN, f'joint_states without joint '
                   f'{cfg.joint_name!r} (joints: {list(msg.name)})')
            return
        velocity = msg.velocity[i] if i < len(msg.velocity) else None
        effort = msg.effort[i] if i < len(msg.effort) else None
        self._judging.put_sample(self._judge_joint_state, velocity, effort, now, t_ns)

    def _judge_joint_missing(self, t_s: float, joint: str, names) -> None:
        with self._node.lock:
            self._node.core.on_joint_missing(t_s, joint, names)

    def _judge_joint_state(self, velocity, effort, now, t_ns: int) -> None:
        t_s = t_ns * 1e-9
        node = self._node
        with node.lock:
            node.core.on_joint_state(t_s, velocity, effort)
            out = node.core.step(t_s)
        self._emit(out, now, t_ns)
