"""
The monitor node's housing vibration: accelerometer in, tracked mesh orders and a status out.

Off unless ``vibration_enabled`` (hypoid_ros/params/vibration_config.py). Then:

- in: ``vibration_topic`` (sensor_msgs/LaserScan blocks, hypoid_ros/bagio/vibration_cdr.py)
  and/or ``imu_topic`` (sensor_msgs/Imu, one sample per message, axis ``imu_axis``), raw
  subscriptions with the reliability of the other inputs (sensor data: best effort, with
  a queue of a second of input), decoded without rclpy; a block's time
  is its header stamp, taken only within ``max_stamp_offset_s`` of the node clock
  (hypoid_ros/monitor/sample_time.py); a block off the clock, undecodable or breaking the
  input contract (hypoid_ros/vibration/block_checks.py) is counted and left out. The
  speed reference is the node's own paired speed/torque samples at their sample times
  (:meth:`HousingVibration.add_sample`), so blocks pair by stamp, not by arrival. A block
  is decoded and checked at arrival (the executor); the tracker takes it, and the refusals,
  on the node's judging thread (hypoid_ros/ros/judging_thread.py), in arrival order with
  the speed and torque samples.
- out: ``vibration_orders`` (std_msgs/Float64MultiArray, one message per revolution
  block): ``[pinion speed [rad/s], amplitude of order z, 2z, ... [m/s^2]]``, the
  unobservable orders (always the highest) left off the end, so an index always means
  the same order and no NaN is ever published; the layout's one dimension is labelled
  ``vibration_orders: speed_rad_s order_<z> ...`` (all tracked orders). Recorded with the
  revolution block's middle as log time; at shutdown the blocks the tracker still holds
  (its reorder window) are completed and go out too, as ``analyze`` completes them.
- /diagnostics: ``<node name>: housing vibration`` (hypoid_ros/vibration/live.py: level,
  message, counts, the latest amplitudes, measured vs predicted).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import concurrent.futures
import threading

from hypoid_ros.bagio.cdr import CdrError
from hypoid_ros.bagio.vibration_cdr import decode_imu, decode_laser_scan
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.sample_time import sample_time_ns, STAMP_SOURCE_HEADER
from hypoid_ros.params.node_config import INPUT_QOS_RELIABLE
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros.graph_check import NO_SUBSCRIPTION_EVENTS
from hypoid_ros.ros.monitor_inputs import DRAIN_LIMIT, input_qos
from hypoid_ros.ros.monitor_outputs import create_publisher, OUTPUT_QOS
from hypoid_ros.ros.raw_take import take_raw
from hypoid_ros.ros.vibration_setup import declare_vibration, live_vibration, pinion_teeth_of
from hypoid_ros.vibration.block_checks import (
    REASON_NO_CLOCK, REASON_STAMP, REASON_UNDECODABLE, sample_problem, scan_problem)
from hypoid_ros.vibration.records import VibrationBlock
import numpy as np
from rclpy.exceptions import InvalidHandle
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu, LaserScan
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

TASK_HOUSING_VIBRATION = 'housing vibration'
# Queue of a vibration subscription under the sensor-data QoS (best effort): a second of
# input, 10 ms blocks or 2 kHz IMU samples, so that a revolution block's computation or a
# busy core does not overwrite blocks in a queue of 5 (sensor data's) while they wait.
SCAN_QUEUE = 100
IMU_QUEUE = 2000
ORDERS_TOPIC = 'vibration_orders'
# Recordable names of the inputs and the output (NodeConfig.mcap_topics).
VIBRATION_INPUT = 'housing_vibration'
IMU_INPUT = 'housing_imu'


def vibration_qos(node_config, depth: int) -> QoSProfile:
    """Return the QoS of a vibration input: the other inputs', best effort with ``depth``."""
    if node_config.input_qos == INPUT_QOS_RELIABLE:
        return input_qos(node_config)
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.VOLATILE)


def orders_label(orders) -> str:
    """Return the layout label of ``vibration_orders`` for the tracked mesh ``orders``."""
    return 'vibration_orders: speed_rad_s ' + ' '.join(f'order_{o:g}' for o in orders)


def orders_message(label: str, values) -> Float64MultiArray:
    """Return one ``vibration_orders`` message of ``values`` (speed, observable amplitudes)."""
    n = len(values)
    layout = MultiArrayLayout(dim=[MultiArrayDimension(label=label, size=n, stride=n)],
                              data_offset=0)
    return Float64MultiArray(layout=layout, data=[float(v) for v in values])


def housing_vibration(node, recording, publish_bytes, judging):
    """
    Declare the vibration parameters; return the node's HousingVibration, None when off.

    ``judging``: the node's JudgingThread, which the tracker's work is handed to.

    :raises ConfigError: a vibration parameter is refused (the message names it).
    """
    config, settings = declare_vibration(
        node, pinion_teeth_of(node.surface, node.node_config))
    if not config.vibration_enabled:
        return None
    return HousingVibration(node, config, settings, recording, publish_bytes, judging)


class HousingVibration:
    """The node's vibration subscriptions, tracking, ``vibration_orders`` and status."""

    def __init__(self, node, config, settings, recording, publish_bytes, judging):
        """
        Subscribe and publish on ``node`` for the VibrationConfig ``config``.

        ``settings``: the TrackingSettings; ``publish_bytes(name, publisher, data, t_ns)``
        publishes and records an output (MonitorOutputs.publish_bytes); ``judging``: the
        node's JudgingThread.
        """
        self._node = node
        self._judging = judging
        self.config = config
        self._recording = recording
        self._publish_bytes = publish_bytes
        self._lock = threading.Lock()
        self.live = live_vibration(node, config, settings)
        # The resonance search (about 0.1 s of a core) runs on a thread of its own, not on
        # the executor: status() hands it a copy of the cuts taken under the lock, the
        # thread keeps its result under the lock, a later status uses it. One search at a
        # time: _search_run, the search in flight, is touched by status() (the judging
        # thread) and finish() (after it stopped) alone; a search that failed raises there.
        self.live.background_search = True
        self._searcher = concurrent.futures.ThreadPoolExecutor(
            max_workers=1, thread_name_prefix='resonance_search')
        self._search_run = None
        self.received = {}
        self._status_name = diag.status_name(node.get_name(), TASK_HOUSING_VIBRATION)
        self._label = orders_label([cut.order for cut in self.live.cuts])
        self.subscriptions = []
        if config.vibration_topic:
            self._subscribe(LaserScan, config.vibration_topic, VIBRATION_INPUT, self._scan,
                            vibration_qos(node.node_config, SCAN_QUEUE))
        if config.imu_topic:
            self._subscribe(Imu, config.imu_topic, IMU_INPUT, self._imu,
                            vibration_qos(node.node_config, IMU_QUEUE))
        self.orders_pub = create_publisher(node, Float64MultiArray, ORDERS_TOPIC, OUTPUT_QOS)

    def endpoints(self):
        """Return the (recordable name, publisher) pairs of the outputs."""
        return [(ORDERS_TOPIC, self.orders_pub)]

    def _subscribe(self, msg_type, topic, name, handler, qos):
        self.received[name] = 0

        def take(data: bytes, info) -> None:
            now_ns = self._node.get_clock().now().nanoseconds
            self.received[name] += 1
            handler(data, now_ns)
            if self._recording.active and now_ns > 0:
                self._recording.record_input(name, data, now_ns,
                                             info['publication_sequence_number'])

        def callback(data: bytes, info) -> None:
            try:
                take(data, info)
                # The messages already queued, without a round through the executor each
                # (as MonitorInputs.drain does for the speed and torque).
                for _ in range(DRAIN_LIMIT):
                    taken = take_raw(sub)
                    if taken is None:
                        return
                    take(*taken)
            except InvalidHandle:
                return      # the node is being destroyed under the executor
            finally:
                self._judging.hand_over()
        sub = self._node.create_subscription(msg_type, topic, callback, qos, raw=True,
                                             event_callbacks=NO_SUBSCRIPTION_EVENTS)
        self.subscriptions.append((name, sub))

    def _stamp(self, header_ns: int, now_ns: int):
        """Return (the block's time, its header stamp; None) or (None, why it is refused)."""
        if now_ns <= 0:
            return None, REASON_NO_CLOCK
        t_ns, reason = sample_time_ns(header_ns, now_ns, STAMP_SOURCE_HEADER,
                                      self._node.node_config.max_stamp_offset_s)
        return (None, REASON_STAMP) if reason is not None else (t_ns, None)

    def _scan(self, data: bytes, now_ns: int) -> None:
        try:
            scan = decode_laser_scan(data)
        except CdrError:
            self._refuse(REASON_UNDECODABLE)
            return
        t_ns, problem = self._stamp(scan.stamp_ns, now_ns)
        if problem is None:
            problem = scan_problem(scan.sample_rate_hz, scan.samples, scan.range_max)
        if problem is not None:
            self._refuse(problem)
            return
        self._add_block(VibrationBlock(t_ns, scan.sample_rate_hz, scan.samples))

    def _imu(self, data: bytes, now_ns: int) -> None:
        try:
            stamp_ns, value = decode_imu(data, self.config.imu_axis)
        except CdrError:
            self._refuse(REASON_UNDECODABLE)
            return
        t_ns, problem = self._stamp(stamp_ns, now_ns)
        if problem is None:
            problem = sample_problem(value)
        if problem is not None:
            self._refuse(problem)
            return
        self._add_block(VibrationBlock(t_ns, self.config.imu_sample_rate_hz,
                                       np.array([value], dtype=float)))

    def _refuse(self, reason: str) -> None:
        self._judging.put_sample(self._judge_refusal, reason)

    def _add_block(self, block: VibrationBlock) -> None:
        self._judging.put_sample(self._judge_block, block)

    def _judge_refusal(self, reason: str) -> None:
        # The judging thread, as _judge_block and add_sample.
        with self._lock:
            self.live.refuse(reason)

    def _judge_block(self, block: VibrationBlock) -> None:
        with self._lock:
            done = self.live.add_block(block)
        self._publish(done)

    def add_sample(self, out, t_ns: int) -> None:
        """Take a paired speed/torque sample of the monitor core (a MonitorOutput; judging)."""
        if out.speed_rad_s is None or out.torque_n_m is None:
            return
        with self._lock:
            done = self.live.add_speed(t_ns, out.speed_rad_s / RPM_TO_RAD_S, out.torque_n_m)
        self._publish(done)

    def _publish(self, done) -> None:
        for orders in done:
            values = (orders.speed_rpm * RPM_TO_RAD_S,) + orders.observable_prefix()
            self._publish_bytes(ORDERS_TOPIC, self.orders_pub,
                                serialize_message(orders_message(self._label, values)),
                                orders.t_ns)

    def finish(self) -> None:
        """Complete what the tracker still holds (at shutdown): published and recorded."""
        with self._lock:
            done = self.live.flush()
        self._publish(done)
        self._searcher.shutdown(wait=True, cancel_futures=True)

    def _search(self, due) -> None:
        """Search the copied cuts ``due`` (on the search thread) and keep what it found."""
        found = self.live.search(due)
        with self._lock:
            self.live.take_resonances(due, found)

    def status(self, t_ns: int) -> diag.StatusReport:
        """Return the ``housing vibration`` StatusReport at node time ``t_ns``."""
        if self._search_run is not None and self._search_run.done():
            run, self._search_run = self._search_run, None
            run.result()        # a search that failed raises here, on the judging thread
        with self._lock:
            # The band figures' thresholds as the monitor's parameters set them now.
            self.live.limits = self._node.core.limits
            verdict = self.live.verdict(t_ns, self._node.monitor_config.input_timeout_s)
            due = self.live.search_due(t_ns) if self._search_run is None else None
        if due is not None:
            self._search_run = self._searcher.submit(self._search, due)
        values = tuple((f'{name} received', str(n)) for name, n in self.received.items())
        return diag.StatusReport(self._status_name, self._node.node_config.hardware_id,
                                 verdict.level, verdict.message, values + verdict.values)
