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
The monitor node: pinion speed and torque in, K_v, mesh forces and resonance alerts out.

A thin adapter around hypoid_ros.monitor.core.MonitorCore: it declares the parameters,
subscribes, gives each input its time (a joint state its header stamp when set and within
``max_stamp_offset_s`` of the node clock, ``stamp_source: header``; everything else the node
clock at arrival, so ``use_sim_time`` and replayed bags drive it), calls the core and
publishes what the core returns. Every output carries the time of the input sample it came
from: ``pinion_mesh_force`` in its header, and every recorded output as its log time (the
Float64 outputs have no stamp; they are published with the same sample as
``pinion_mesh_force``).

Topics (relative names, so namespaces and remapping apply):

- in, ``input_mode: float64``: ``pinion_speed``, ``pinion_torque`` (std_msgs/Float64,
  sensor-data QoS; speed in rad/s, or rpm with ``speed_unit: rpm``; torque in N*m)
- in, ``input_mode: joint_state``: ``joint_states`` (sensor_msgs/JointState; velocity and
  effort of ``joint_name``)
- out: ``dynamic_load_factor`` (std_msgs/Float64, K_v), ``dynamic_mesh_force``
  (std_msgs/Float64, peak total normal mesh force over a mesh cycle, N),
  ``pinion_mesh_force`` (geometry_msgs/Vector3Stamped, N: x tangential, y radial, z axial,
  frame ``frame_id``), ``resonance_warning`` (diagnostic_msgs/DiagnosticStatus, on every
  state change and every ``warning_period_s`` while WARN or ERROR), ``fatigue_damage``
  (std_msgs/Float64MultiArray, hypoid_ros/ros/damage_output.py), ``/diagnostics``
  (statuses ``<node name>: mesh dynamics``, ``<node name>: mcap recorder`` and
  ``<node name>: fatigue damage``, hardware_id ``hardware_id``; the first also gives each
  input's rate and loss, hypoid_ros/monitor/input_loss.py, WARN above
  ``input_loss_warn_percent``).

Inputs come from raw subscriptions: each message is deserialized once for the monitor and
its CDR bytes are recorded as received; outputs are serialized once and the same bytes are
published and recorded. Peers that never match (another type, incompatible QoS) are
logged once from the ROS graph (hypoid_ros/ros/graph_check.py) rather than by rclpy's
default event handlers, which cost every executor wake-up. Recording (on by default)
writes a rosbag2 bag folder per run under ``mcap_directory`` (empty:
``$ROS_HOME/hypoid_ros/mcap``). The first SIGINT, SIGTERM or
SIGHUP ends the node; further signals are ignored until the bag is finished (exit 0).

Run: ``ros2 run hypoid_ros monitor --ros-args --params-file config/monitor.yaml``.
"""

import gc
import math
import os
import signal
import sys
import threading
from typing import Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.bagio.cdr import encode_float64, encode_vector3_stamped, float64_value
from hypoid_ros.cli.exit_codes import fail, FAILURE, USAGE
from hypoid_ros.common.levels import Level
from hypoid_ros.durability.state import StateLockedError
from hypoid_ros.monitor.config import config_field_names, ConfigError, MonitorConfig
from hypoid_ros.monitor.core import MonitorCore, WarningEvent
from hypoid_ros.monitor.input_loss import InputLoss, loss_values, loss_warning
from hypoid_ros.monitor.sample_time import sample_time_ns, STAMP_SOURCE_HEADER
from hypoid_ros.monitor.tooth_safety import load_tooth_safety, RatingLoadError
from hypoid_ros.params.node_config import (
    hardware_id_of, INPUT_MODE_JOINT_STATE, INPUT_QOS_RELIABLE, NodeConfig)
from hypoid_ros.params.params_file import is_builtin, MONITOR_NODE_NAME
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros import ros_args
from hypoid_ros.ros.damage_output import DamageOutput
from hypoid_ros.ros.graph_check import GraphCheck, NO_PUBLISHER_EVENTS, NO_SUBSCRIPTION_EVENTS
from hypoid_ros.ros.parameters import declare_config, split_updates
from hypoid_ros.surface.location import load_configured_surface, surface_files, SurfaceLoadError
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message, serialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.time import Time
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

NODE_NAME = MONITOR_NODE_NAME
# Longest period of the node's one timer: staleness and warning repeats are checked this
# often; /diagnostics goes out on the first tick of each diagnostics period.
TICK_PERIOD_S = 0.1
# Graph look-ups for the publishers' QoS of an input topic before the subscription's is kept.
QOS_LOOKUPS = 20

# The node process's GIL switch interval (Python's default: 5 ms). The MCAP recorder's
# writer thread holds the GIL while it encodes a chunk; the executor thread, woken by an
# input sample, gets the GIL within this interval instead of up to 5 ms later.
SWITCH_INTERVAL_S = 2e-5
# Input samples taken per executor wake-up at most (see MonitorNode._drain).
DRAIN_LIMIT = 200
# Queue of a reliable input subscription: a second of samples at 1 kHz.
RELIABLE_INPUT_DEPTH = 1000
OUTPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# A late subscriber (a dashboard started after the fact) still gets the current state.
WARNING_QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
DIAGNOSTICS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class StartupError(RuntimeError):
    """Start-up cannot complete (configuration, gear pair or surface); the message says why."""


def default_mcap_directory() -> str:
    """Return ``$ROS_HOME/hypoid_ros/mcap`` (``ROS_HOME`` defaults to ``~/.ros``)."""
    ros_home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return os.path.join(ros_home, 'hypoid_ros', 'mcap')


def load_surface(config: NodeConfig, logger=None):
    """Load the response surface named by ``config`` (building it where allowed)."""
    files = surface_files(config.gear_pair_path, config.surface_path,
                          config.surface_options_path)
    try:
        return load_configured_surface(files, config.allow_build,
                                       log=logger.info if logger is not None else None,
                                       warn=logger.warning if logger is not None else None)
    except SurfaceLoadError as exc:
        raise StartupError(str(exc)) from exc


class MonitorNode(Node):
    """Hypoid mesh dynamics monitor; see the module docstring for the interface."""

    def __init__(self, *, surface=None, safety=None, node_name: str = NODE_NAME,
                 **node_kwargs):
        """
        Declare parameters, load the surface and the rating, and wire topics.

        :param surface: a Surface (or compatible object) to use instead of loading one from
            ``gear_pair_path`` / ``surface_path``.
        :param safety: the ToothSafety of a given ``surface`` (None with a given surface:
            no tooth stress or amplitude alerts); without ``surface`` it comes from
            ``rating_path``.
        :raises ConfigError: a parameter is invalid (the message names it).
        :raises StartupError: the surface cannot be loaded or built.
        """
        super().__init__(node_name, **node_kwargs)
        # Set when the damage state could not be saved at shutdown: the exit code says so.
        self.final_save_failed = False
        self._recorder = None
        self._recorder_failure: Optional[str] = None
        self._recorder_error: Optional[str] = None
        self._damage = None
        try:
            self._setup(surface, safety)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, surface, safety) -> None:
        # Before the declarations: one of them may fail, and a typo is often the reason.
        self._warn_unknown_overrides()
        self.monitor_config: MonitorConfig = declare_config(self, MonitorConfig)
        self.node_config: NodeConfig = self._with_ids(declare_config(self, NodeConfig))
        if surface is None:
            surface = load_surface(self.node_config, self.get_logger())
            try:
                safety = load_tooth_safety(self.node_config.rating_path, surface)
            except RatingLoadError as exc:
                if exc.unreadable:
                    raise ConfigError('rating_path', self.node_config.rating_path,
                                      f'a readable rating data file ({exc})') from None
                raise StartupError(str(exc)) from exc
        self.surface = surface
        # A damaged surface file rebuilt at start-up: WARN on /diagnostics while the node
        # runs (the disk or the writer that damaged it may do so again).
        damaged = getattr(surface, 'metadata', {}).get('rebuilt_damaged')
        self._surface_warning = f'surface file rebuilt at start-up: {damaged}' \
            if damaged else None
        self.core = MonitorCore(surface, self.monitor_config, safety)
        # Callbacks of one node share a mutually exclusive group under the usual executors;
        # the lock also covers parameter updates and executors with more threads.
        self._lock = threading.Lock()
        self._status_name = diag.status_name(self.get_name(), diag.TASK_MESH_DYNAMICS)
        self._recorder_status_name = diag.status_name(self.get_name(), diag.TASK_RECORDER)
        self.joint_missing = 0
        self.stamps_not_used = 0
        # Samples that arrived with use_sim_time before the first /clock (ROS time 0).
        self.before_clock = 0
        self.stamp_reason = ''
        self.undecodable = 0

        self._kv_pub = self._publisher(Float64, 'dynamic_load_factor', OUTPUT_QOS)
        self._force_pub = self._publisher(Float64, 'dynamic_mesh_force', OUTPUT_QOS)
        self._vector_pub = self._publisher(Vector3Stamped, 'pinion_mesh_force', OUTPUT_QOS)
        self._warning_pub = self._publisher(DiagnosticStatus, 'resonance_warning', WARNING_QOS)
        self._diag_pub = self._publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS_QOS)
        try:
            self._damage = DamageOutput(self)
        except StateLockedError as exc:
            raise StartupError(str(exc)) from None

        # Raw subscriptions: the CDR bytes as received, decoded once here and recorded as
        # they are (ros2 bag record stores the same bytes).
        subs = []
        if self.node_config.input_mode == INPUT_MODE_JOINT_STATE:
            self._joint_sub = self.create_subscription(
                JointState, 'joint_states', self._draining(self._on_joint_state),
                self._input_qos(), raw=True, event_callbacks=NO_SUBSCRIPTION_EVENTS)
            subs.append(('joint_states', self._joint_sub))
            self._drain_order = ((self._joint_sub, self._on_joint_state),)
        else:
            self._speed_sub = self.create_subscription(
                Float64, 'pinion_speed', self._draining(self._on_speed), self._input_qos(),
                raw=True, event_callbacks=NO_SUBSCRIPTION_EVENTS)
            self._torque_sub = self.create_subscription(
                Float64, 'pinion_torque', self._draining(self._on_torque), self._input_qos(),
                raw=True, event_callbacks=NO_SUBSCRIPTION_EVENTS)
            subs += [('pinion_speed', self._speed_sub), ('pinion_torque', self._torque_sub)]
            # A torque before the speed it goes with, as publishers usually send them.
            self._drain_order = ((self._torque_sub, self._on_torque),
                                 (self._speed_sub, self._on_speed))
        self._record = {}
        # Rate and loss per input topic (publisher sequence gaps), on /diagnostics.
        self._input_loss = {name: InputLoss(self.node_config.input_rate_window_s)
                            for name, _ in subs}
        # Peers that can never match (type, QoS), one topic per tick (graph_check.py).
        self._graph_check = GraphCheck(
            self, [sub for _, sub in subs],
            [self._kv_pub, self._force_pub, self._vector_pub, self._warning_pub,
             self._diag_pub] + [pub for _, pub in self._damage.endpoints()],
            lambda line: self.get_logger().error(line))
        # Input topic -> graph look-ups left for its publishers' offered QoS.
        self._qos_lookups = {}
        if self.node_config.mcap_enabled:
            self._start_recorder(subs)

        # One timer, ticking at a whole fraction of the diagnostics period and at least
        # every TICK_PERIOD_S (STALE within ~0.1 s). /diagnostics goes out on the first tick
        # in each period of the node clock, so a sim clock that jumps ahead still gets one.
        period = self.node_config.diagnostics_period_s
        ticks_per_period = max(1, math.ceil(period / TICK_PERIOD_S - 1e-9))
        self._diagnostics_period_ns = int(round(period * 1e9))
        self._diagnostics_slot = None
        self._timer = self.create_timer(period / ticks_per_period, self._on_timer)
        # Validate before the parameters change, apply once they have.
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        mode = self.node_config.input_mode
        inputs = ', '.join(s.topic_name for _, s in subs)
        self.get_logger().info(f'monitoring {inputs} ({mode}); K_v warn/error at '
                               f'{self.monitor_config.kv_warn:g}/{self.monitor_config.kv_error:g}')

    def _publisher(self, msg_type, topic, qos):
        # No default QoS event handlers: _graph_check reports what they would.
        return self.create_publisher(msg_type, topic, qos, event_callbacks=NO_PUBLISHER_EVENTS)

    def _warn_unknown_overrides(self) -> None:
        # A misspelt key in a params file is otherwise ignored without a word. Only a
        # warning: a `/**` params file shared by a whole stack carries other nodes' keys.
        # rclpy keeps the overrides in a private attribute; without it there is no check.
        overrides = getattr(self, '_parameter_overrides', {}) or {}
        known = set(config_field_names(MonitorConfig)) | set(config_field_names(NodeConfig))
        unknown = sorted(name for name in overrides
                         if name not in known and not self.has_parameter(name) and
                         not is_builtin(name))
        if unknown:
            self.get_logger().warning(
                f'parameters given but not used by this node: {", ".join(unknown)}')

    # -- recording -------------------------------------------------------------------------

    def _start_recorder(self, subs) -> None:
        cfg = self.node_config
        wanted = set(cfg.mcap_topics)
        endpoints = list(subs) + [
            ('dynamic_load_factor', self._kv_pub),
            ('dynamic_mesh_force', self._force_pub),
            ('pinion_mesh_force', self._vector_pub),
            ('resonance_warning', self._warning_pub),
            ('/diagnostics', self._diag_pub),
        ] + self._damage.endpoints()
        inputs = {name for name, _ in subs}
        directory = cfg.mcap_directory or default_mcap_directory()
        try:
            from hypoid_ros.ros.mcap_recorder import McapRecorder
            recorder = McapRecorder(
                directory, prefix=cfg.mcap_prefix,
                flush_period_s=cfg.mcap_flush_period_s, queue_size=cfg.mcap_queue_size,
                max_file_bytes=cfg.mcap_max_file_bytes or None,
                max_file_duration_s=cfg.mcap_max_file_duration_s or None)
            for name, endpoint in endpoints:
                if name in wanted:
                    qos = getattr(endpoint, 'qos_profile', None)
                    recorder.add_topic(endpoint.topic_name, endpoint.msg_type, qos)
                    self._record[name] = endpoint.topic_name
                    if name in inputs:
                        self._qos_lookups[endpoint.topic_name] = QOS_LOOKUPS
        except Exception as exc:  # noqa: B902 - recording must never stop the monitoring
            self._recorder_failure = f'{type(exc).__name__}: {exc}'
            self.get_logger().error(f'MCAP recording disabled: {self._recorder_failure}')
            self._record = {}
            return
        self._recorder = recorder
        stats = recorder.stats
        self._recorder_error = stats.error
        if stats.error:
            self.get_logger().error(
                f'MCAP recording cannot start: {stats.error} (retrying every '
                f'{recorder.retry_period_s:g} s; the monitoring goes on)')
        else:
            self.get_logger().info(
                f'recording {", ".join(sorted(self._record.values()))} to '
                f'{stats.bag_directory}')

    def _check_recorder(self) -> None:
        """Log a recording failure once when it starts and once when recording resumes."""
        stats = self._recorder.stats
        if stats.error == self._recorder_error:
            return
        if stats.error:
            self.get_logger().error(
                f'MCAP recording failed: {stats.error} ({stats.dropped} messages dropped so '
                f'far; retrying every {self._recorder.retry_period_s:g} s)')
        else:
            self.get_logger().info(f'MCAP recording resumed: writing {stats.current_file}')
        self._recorder_error = stats.error

    def _record_input(self, name: str, data: bytes, t_ns: int) -> None:
        topic = self._record.get(name)
        if topic is None:
            return
        lookups = self._qos_lookups.get(topic)
        if lookups:
            # The offered QoS of the publishers, as ros2 bag record stores it, so that a
            # playback reaches the same (e.g. reliable) subscribers.
            publishers = self.get_publishers_info_by_topic(topic)
            if publishers:
                self._recorder.set_offered_qos(
                    topic, [p.qos_profile for p in publishers],
                    str(publishers[0].topic_type_hash))
                lookups = 0
            else:
                lookups -= 1
            self._qos_lookups[topic] = lookups
        self._recorder.write_serialized(topic, data, t_ns, t_ns)

    def _publish(self, name: str, publisher, msg, t_ns: int) -> None:
        """Serialize ``msg`` once; publish (unless shut down already) and record the bytes."""
        self._publish_bytes(name, publisher, serialize_message(msg), t_ns)

    def _publish_bytes(self, name: str, publisher, data: bytes, t_ns: int) -> None:
        if self.context.ok():
            publisher.publish(data)
        topic = self._record.get(name)
        if topic is not None:
            self._recorder.write_serialized(topic, data, t_ns, t_ns)

    def _decode(self, data: bytes, msg_type):
        try:
            if msg_type is Float64:
                # The per-sample path: a struct call instead of a message object.
                return float64_value(data)
            return deserialize_message(data, msg_type)
        except Exception as exc:  # noqa: B902 - a bad sample must not stop the node
            self.undecodable += 1
            self._log(Level.WARN, f'undecodable {msg_type.__name__} message dropped: {exc}')
            return None

    # -- inputs ----------------------------------------------------------------------------

    def _input_qos(self):
        # Sensor data by default (best effort: matches every publisher, never blocks it);
        # reliable for a stack that must not lose a sample, e.g. a bag replayed for testing.
        if self.node_config.input_qos == INPUT_QOS_RELIABLE:
            return QoSProfile(depth=RELIABLE_INPUT_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
        return qos_profile_sensor_data

    def _now(self):
        now = self.get_clock().now()
        return now, now.nanoseconds

    def _draining(self, handler):
        def callback(data: bytes, info) -> None:
            handler(data, info)
            self._drain()
        return callback

    def _drain(self) -> None:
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
                    with sub.handle:
                        taken = sub.handle.take_message(sub.msg_type, True)
                    if taken is not None:
                        handler(*taken)
                        took = True
                if not took:
                    return
        except InvalidHandle:
            # The node is being destroyed under the executor.
            return

    def _arrival(self, name: str, info):
        """
        Return (now, t [ns]) of a sample arriving on input ``name``, counted for its loss.

        None before the clock runs: with use_sim_time ROS time is 0 until the first
        /clock, and a sample stamped 0 would put decades between it and the next one
        (into the dwell times, the trends and the persisted damage). Such samples are
        dropped and counted (/diagnostics: samples before the clock started).
        """
        now, t_ns = self._now()
        if t_ns <= 0:
            self.before_clock += 1
            return None
        self._input_loss[name].add(t_ns, info['publication_sequence_number'],
                                   info['source_timestamp'])
        return now, t_ns

    def _on_speed(self, data: bytes, info) -> None:
        arrived = self._arrival('pinion_speed', info)
        if arrived is None:
            return
        now, t_ns = arrived
        value = self._decode(data, Float64)
        if value is not None:
            t_s = t_ns * 1e-9
            with self._lock:
                self.core.on_speed(t_s, value)
                out = self.core.step(t_s)
            self._emit(out, now, t_ns)
        if self._record:
            self._record_input('pinion_speed', data, t_ns)

    def _on_torque(self, data: bytes, info) -> None:
        arrived = self._arrival('pinion_torque', info)
        if arrived is None:
            return
        _, t_ns = arrived
        value = self._decode(data, Float64)
        if value is not None:
            with self._lock:
                self.core.on_torque(t_ns * 1e-9, value)
        if self._record:
            self._record_input('pinion_torque', data, t_ns)

    def _on_joint_state(self, data: bytes, info) -> None:
        arrived = self._arrival('joint_states', info)
        if arrived is None:
            return
        now, t_ns = arrived
        msg = self._decode(data, JointState)
        if msg is not None:
            self._joint_state(msg, now, t_ns)
        if self._record:
            self._record_input('joint_states', data, t_ns)

    def _joint_state(self, msg: JointState, now, arrival_ns: int) -> None:
        # The measurement time where the header has a plausible one (monitor/sample_time.py):
        # a burst delivered late together keeps its sample times.
        stamp = msg.header.stamp
        t_ns, reason = sample_time_ns(
            stamp.sec * 1_000_000_000 + stamp.nanosec, arrival_ns,
            self.node_config.stamp_source, self.node_config.max_stamp_offset_s)
        if reason is not None and self.node_config.stamp_source == STAMP_SOURCE_HEADER:
            self.stamps_not_used += 1
            self.stamp_reason = reason
        if t_ns != arrival_ns:
            now = Time(nanoseconds=t_ns, clock_type=now.clock_type)
        t_s = t_ns * 1e-9
        try:
            i = msg.name.index(self.node_config.joint_name)
        except ValueError:
            self.joint_missing += 1
            with self._lock:
                self.core.on_joint_missing(t_s, self.node_config.joint_name, msg.name)
            self._log(Level.WARN, f'joint_states without joint '
                      f'{self.node_config.joint_name!r} (joints: {list(msg.name)})')
            return
        velocity = msg.velocity[i] if i < len(msg.velocity) else None
        effort = msg.effort[i] if i < len(msg.effort) else None
        with self._lock:
            self.core.on_joint_state(t_s, velocity, effort)
            out = self.core.step(t_s)
        self._emit(out, now, t_ns)

    # -- outputs ---------------------------------------------------------------------------

    def _emit(self, out, now, t_ns: int) -> None:
        if out is None:
            return
        self._damage.add(out)
        if out.publish:
            # K_v first: it is what latency-sensitive consumers wait for.
            # Encoded here (bagio/cdr.py): rclpy's serialization of a message object costs
            # more than the rest of the sample's path.
            if out.kv is not None:
                self._publish_bytes('dynamic_load_factor', self._kv_pub,
                                    encode_float64(out.kv), t_ns)
            if out.peak_force_n is not None:
                self._publish_bytes('dynamic_mesh_force', self._force_pub,
                                    encode_float64(out.peak_force_n), t_ns)
            if out.pinion_force_n is not None:
                x, y, z = out.pinion_force_n
                self._publish_bytes('pinion_mesh_force', self._vector_pub, encode_vector3_stamped(
                    now.nanoseconds, self.node_config.frame_id, x, y, z), t_ns)
        if out.warning is not None:
            self._publish_warning(out.warning, t_ns)

    def _publish_warning(self, event: WarningEvent, t_ns: int) -> None:
        msg = diag.warning_status(self._status_name, self.node_config.hardware_id, event)
        self._publish('resonance_warning', self._warning_pub, msg, t_ns)
        if not event.periodic:
            self._log(event.level, f'{event.level.name}: {event.message}')

    def _log(self, level: Level, text: str) -> None:
        throttle = self.node_config.log_throttle_s
        kw = {}
        if throttle > 0.0:
            kw = {'throttle_duration_sec': throttle,
                  'throttle_time_source_type': self.get_clock()}
        logger = self.get_logger()
        # One call site per level, so a throttled WARN never hides an ERROR line.
        if level == Level.ERROR:
            logger.error(text, **kw)
        elif level in (Level.WARN, Level.STALE):
            logger.warning(text, **kw)
        else:
            logger.info(text, **kw)

    def _on_timer(self) -> None:
        now, t_ns = self._now()
        if t_ns <= 0:
            return      # use_sim_time before the first /clock: no time to judge at
        t_s = t_ns * 1e-9
        slot = t_ns // self._diagnostics_period_ns
        send = slot != self._diagnostics_slot
        self._diagnostics_slot = slot
        with self._lock:
            event = self.core.tick(t_s)
            report = self.core.diagnostics(t_s) if send else None
        if event is not None:
            self._publish_warning(event, t_ns)
        if self._recorder is not None:
            self._check_recorder()
        self._damage.tick(t_ns, send)
        if send:
            self._publish_diagnostics(report, now, t_ns)
        self._graph_check.step()

    def _publish_diagnostics(self, report, now, t_ns: int) -> None:
        hardware_id = self.node_config.hardware_id
        status = diag.report_status(self._status_name, hardware_id, report)
        status.values += diag.key_values((
            ('input mode', self.node_config.input_mode),
            ('speed unit', self.monitor_config.speed_unit),
        ))
        if self.node_config.input_mode == INPUT_MODE_JOINT_STATE:
            status.values += diag.key_values((
                ('joint_states without joint', str(self.joint_missing)),
                ('sample time', self.node_config.stamp_source),
                ('header stamps not used', str(self.stamps_not_used)),
                ('header stamp last refused', self.stamp_reason or 'n/a')))
        if self.undecodable:
            status.values += diag.key_values((('undecodable messages', str(self.undecodable)),))
        if self.before_clock:
            status.values += diag.key_values((
                ('samples before the clock started', str(self.before_clock)),))
        diag.add_warning(status, self._surface_warning)
        for name, loss in self._input_loss.items():
            loss_report = loss.report(t_ns)
            status.values += diag.key_values(loss_values(name, loss_report))
            diag.add_warning(status, loss_warning(
                name, loss_report, self.node_config.input_loss_warn_percent))
        statuses = [status]
        if self.node_config.mcap_enabled:
            stats = self._recorder.stats if self._recorder is not None else None
            statuses.append(diag.recorder_status(
                self._recorder_status_name, hardware_id, stats, self._recorder_failure))
        statuses += self._damage.statuses()
        msg = diag.diagnostic_array(now.to_msg(), statuses)
        self._publish('/diagnostics', self._diag_pub, msg, t_ns)

    # -- parameters ------------------------------------------------------------------------

    def _with_ids(self, node_config):
        """Return ``node_config`` with an empty hardware_id taken from the node's name."""
        return node_config.with_values(
            hardware_id=hardware_id_of(node_config, self.get_fully_qualified_name()))

    def _configs_with(self, parameters):
        monitor_updates, node_updates = split_updates(parameters, (MonitorConfig, NodeConfig))
        return (self.monitor_config.with_values(**monitor_updates),
                self._with_ids(self.node_config.with_values(**node_updates)))

    def _validate_parameters(self, parameters) -> SetParametersResult:
        """
        Refuse a set of updates that breaks a range or a relation (nothing applied).

        A relation is judged over the whole set, so a consistent pair (kv_warn with
        kv_warn_clear) is accepted in one atomic set; set one at a time, the refusal says
        which parameter to change with it or first.
        """
        try:
            self._configs_with(parameters)
        except ConfigError as exc:
            reason = str(exc)
            names = [p.name for p in parameters]
            if exc.field not in names:
                reason += (f' (this set changes {", ".join(names)}: set {exc.field} in the '
                           'same atomic set, or first)')
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters) -> None:
        """Apply updates the validation accepted, once rclpy has stored them."""
        try:
            monitor_config, node_config = self._configs_with(parameters)
        except ConfigError as exc:  # validated before; only a concurrent change gets here
            self.get_logger().error(f'parameter update not applied: {exc}')
            return
        with self._lock:
            self.monitor_config = monitor_config
            self.node_config = node_config
            self.core.configure(monitor_config)

    # -- shutdown --------------------------------------------------------------------------

    def destroy_node(self):
        """Save the damage state, finish the MCAP file (summary, statistics), destroy the node."""
        if self._damage is not None and not self._damage.finish():
            self.final_save_failed = True
        recorder, self._recorder = self._recorder, None
        self._record = {}
        if recorder is not None:
            recorder.close()
        return super().destroy_node()


# Longest wait of the executor before it looks at the context again (s): a shutdown whose
# wake-up of the wait set is lost (a signal racing the executor) still ends the spin.
SPIN_WAIT_S = 0.5


def _spin_until_shutdown(node: Node, signals: '_ShutdownSignals') -> None:
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        # A signal's handler runs when spin_once returns (SPIN_WAIT_S at the latest).
        while node.context.ok() and not signals.received:
            executor.spin_once(timeout_sec=SPIN_WAIT_S)
    except Exception:  # noqa: B902 - re-raised unless it is the shutdown race below
        # A shutdown of the context from outside the node can come while the executor
        # builds its next wait set; rclpy then raises an RCLError ("context is not
        # valid") instead of ExternalShutdownException. After a shutdown that is the
        # normal way out.
        if node.context.ok():
            raise


SHUTDOWN_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class _ShutdownSignals:
    """
    Handlers of SIGINT, SIGTERM and SIGHUP that end the spin and leave the context alone.

    rclpy's own handlers (not installed: ``SignalHandlerOptions.NO``) shut the context down
    at once, so everything the node logs while it finishes (the saved damage state) would
    fail to reach /rosout ("publisher's context is invalid") and its final values could not
    be published; Python's default SIGINT handler would raise KeyboardInterrupt wherever
    the main thread is, for instance inside the recorder's close() when a second SIGINT
    arrives (the terminal's and ``ros2 launch``'s). These handlers never raise: they count
    the signals, the spin ends at the first, and the node finishes its damage state and
    its bag with a valid context before ``run`` shuts the context down.
    """

    def __init__(self, received=None):
        # ``received``: the signals noted before these handlers were set (the executable's
        # start, hypoid_ros.cli.monitor), kept in the same list.
        self.received = [] if received is None else received
        for signum in SHUTDOWN_SIGNALS:
            signal.signal(signum, self._handle)

    def _handle(self, signum, frame) -> None:
        self.received.append(signum)


def run(args=None, *, surface=None, received=None) -> int:
    """
    Init rclpy, spin a MonitorNode until shutdown; return the process exit code.

    :param received: a list of the shutdown signals that arrived before this call (the
        executable notes them while the modules load); one there stops the start-up.
    """
    signals = _ShutdownSignals(received)
    if signals.received:
        return _stopped_early(signals.received)
    # SIGINT, SIGTERM and SIGHUP end the spin; the damage state and the recorder's bag are
    # finished in destroy_node(), then the context is shut down.
    try:
        # Parsed first: rcl would log its own error line before rclpy.init raises.
        ros_args.split_ros_args('monitor', sys.argv[1:] if args is None else args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except (ros_args.RosArgsError, RuntimeError) as exc:
        return fail('monitor', f'--ros-args: {ros_args.describe_rcl_error(exc)}', USAGE)
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    node = None
    code = 0
    try:
        if signals.received:
            return _stopped_early(signals.received)
        node = MonitorNode(surface=surface)
        # What start-up built (surface, rating stress table, modules: some 10^5 objects)
        # lives as long as the node: out of the collector's passes, a full collection
        # takes a few milliseconds instead of 60-80 ms with the input samples waiting.
        gc.freeze()
        _spin_until_shutdown(node, signals)
    except ExternalShutdownException:
        pass
    except (ConfigError, StartupError) as exc:
        rclpy.logging.get_logger(NODE_NAME).fatal(f'start-up failed: {exc}')
        code = 2 if isinstance(exc, ConfigError) else 1
    except ros_args.node_argument_errors() as exc:
        # Refused by the node, not by rcl's parser: said like the parser's refusals.
        code = fail('monitor', f'--ros-args: {ros_args.describe_rcl_error(exc)}', USAGE)
    finally:
        if node is not None:
            node.destroy_node()
            if node.final_save_failed and code == 0:
                code = FAILURE      # recorded damage lost: the node's log line says where
        rclpy.try_shutdown()
        # The bag is finished; what is left is the interpreter's exit, which puts Python
        # handlers back to the default action (a late SIGINT would then end the process
        # with -2). Ignored signals stay ignored.
        for signum in SHUTDOWN_SIGNALS:
            signal.signal(signum, signal.SIG_IGN)
    return code


def _stopped_early(received) -> int:
    """Say in one line that a signal stopped the start-up; nothing was started or recorded."""
    print(f'monitor: {signal.Signals(received[0]).name} during start-up: stopped before the '
          'node started', file=sys.stderr, flush=True)
    return 0


def usage() -> str:
    """Return the ``monitor --help`` text: invocation and every parameter with its default."""
    from dataclasses import fields, MISSING
    lines = [
        'usage: monitor [-h] [--ros-args -p NAME:=VALUE ... | --params-file FILE]',
        '',
        'Live K_v, dynamic mesh force and resonance warnings from pinion speed and torque.',
        'Subscribes to pinion_speed, pinion_torque (std_msgs/Float64) or joint_states;',
        'publishes dynamic_load_factor, dynamic_mesh_force, pinion_mesh_force,',
        'resonance_warning, fatigue_damage and /diagnostics. Parameters (ros2 run',
        'hypoid_ros monitor --ros-args --params-file config/monitor.yaml):',
    ]
    for cls in (NodeConfig, MonitorConfig):
        for f in fields(cls):
            default = f.default if f.default is not MISSING else ''
            description = f.metadata.get('description', '')
            lines.append('  {:<28s} {!r:<14} {}'.format(f.name, default, description))
    return '\n'.join(lines)


def main(args=None, received=None) -> int:
    """Console script ``monitor`` (``received``: see :func:`run`)."""
    argv = list(sys.argv[1:] if args is None else args)
    # Before --ros-args only the help flags are ours; everything after belongs to ROS.
    ours = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    if '-h' in ours or '--help' in ours:
        print(usage())
        return 0
    return run(args, received=received)


if __name__ == '__main__':
    sys.exit(main())
