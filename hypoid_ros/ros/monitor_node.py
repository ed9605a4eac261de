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

The executor only takes the samples (their time, loss count, decoding and recording) and
the timer's ticks; one judging thread of the node (judging_thread.py) runs the core on
them in the order taken, and publishes and records what follows.

The node is composed of collaborators with one job each: parameters
(hypoid_ros/ros/monitor_parameters.py), inputs (monitor_inputs.py), the judging thread
(judging_thread.py), outputs
(monitor_outputs.py), its recording (node_recording.py), damage output
(damage_output.py), housing vibration (housing_vibration.py, off by default:
``vibration_orders`` and the ``housing vibration`` status) and /diagnostics
(diagnostics_thread.py: the timer's tick gathers its values, the core's as numbers, a
thread of its own formats them, builds and serializes the message, the executor publishes it;
docs/architecture.md lists the node's threads); its process is
hypoid_ros/ros/monitor_process.py.

Run: ``ros2 run hypoid_ros monitor --ros-args --params-file config/monitor.yaml``.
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
import threading

from hypoid_ros.durability.state import StateLockedError
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.params.params_file import MONITOR_NODE_NAME
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros.damage_output import DamageOutput
from hypoid_ros.ros.diagnostics_thread import DiagnosticsThread
from hypoid_ros.ros.graph_check import GraphCheck
from hypoid_ros.ros.housing_vibration import housing_vibration
from hypoid_ros.ros.judging_thread import JudgingThread
from hypoid_ros.ros.monitor_inputs import MonitorInputs
from hypoid_ros.ros.monitor_outputs import MonitorOutputs, WARNING_QOS
from hypoid_ros.ros.monitor_parameters import MonitorParameters
from hypoid_ros.ros.monitor_startup import load_surface_and_safety, StartupError
from hypoid_ros.ros.node_recording import NodeRecording
from rclpy.node import Node

__all__ = ['MonitorNode', 'NODE_NAME', 'TICK_PERIOD_S', 'WARNING_QOS']

NODE_NAME = MONITOR_NODE_NAME
# Longest period of the node's one timer: staleness and warning repeats are checked this
# often; /diagnostics goes out on the first tick of each diagnostics period.
TICK_PERIOD_S = 0.1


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
        self.recording = NodeRecording(self)
        self.damage = None
        self.vibration = None
        self.diagnostics = None
        self.judging = None
        try:
            self._setup(surface, safety)
        except BaseException:
            self.destroy_node()
            raise

    def _setup(self, surface, safety) -> None:
        self.parameters = MonitorParameters(self)
        self.monitor_config, self.node_config = self.parameters.declare()
        if surface is None:
            surface, safety = load_surface_and_safety(self.node_config, self.get_logger())
        self.surface = surface
        # A damaged surface file rebuilt at start-up: WARN on /diagnostics while the node
        # runs (the disk or the writer that damaged it may do so again).
        damaged = getattr(surface, 'metadata', {}).get('rebuilt_damaged')
        self._surface_warning = f'surface file rebuilt at start-up: {damaged}' \
            if damaged else None
        self.core = MonitorCore(surface, self.monitor_config, safety)
        # The core is judged on the judging thread; parameter updates come from the
        # executor.
        self.lock = threading.Lock()
        self._recorder_status_name = diag.status_name(self.get_name(), diag.TASK_RECORDER)

        self.outputs = MonitorOutputs(self, self.recording)
        try:
            self.damage = DamageOutput(self, self.outputs.publish_bytes)
        except StateLockedError as exc:
            raise StartupError(str(exc)) from None
        self.judging = JudgingThread(self.get_logger())
        self.inputs = MonitorInputs(self, self._emit, self.recording, self.judging)
        # The housing accelerometer (None: vibration_enabled false), housing_vibration.py.
        self.vibration = housing_vibration(self, self.recording, self.outputs.publish_bytes,
                                           self.judging)
        inputs = self.inputs.subscriptions + (
            self.vibration.subscriptions if self.vibration is not None else [])
        outputs = self.outputs.endpoints() + self.damage.endpoints() + (
            self.vibration.endpoints() if self.vibration is not None else [])
        # Peers that can never match (type, QoS), one topic per tick (graph_check.py), and
        # /diagnostics: built on a thread of their own, published by the executor.
        self.diagnostics = DiagnosticsThread(
            self, self.outputs.publish_bytes, self.outputs.diag_pub, GraphCheck(
                self, [sub for _, sub in inputs], [pub for _, pub in outputs],
                lambda line: self.get_logger().error(line)))
        if self.node_config.mcap_enabled:
            self.recording.start(inputs, outputs)

        # One timer, ticking at a whole fraction of the diagnostics period and at least
        # every TICK_PERIOD_S (STALE within ~0.1 s). /diagnostics goes out on the first tick
        # in each period of the node clock, so a sim clock that jumps ahead still gets one.
        period = self.node_config.diagnostics_period_s
        ticks_per_period = max(1, math.ceil(period / TICK_PERIOD_S - 1e-9))
        self._diagnostics_period_ns = int(round(period * 1e9))
        self._diagnostics_slot = None
        self._timer = self.create_timer(period / ticks_per_period, self._on_timer)
        # Validate before the parameters change, apply once they have.
        self.parameters.watch(self._apply_configs)
        mode = self.node_config.input_mode
        inputs = ', '.join(s.topic_name for _, s in self.inputs.subscriptions)
        self.get_logger().info(f'monitoring {inputs} ({mode}); K_v warn/error at '
                               f'{self.monitor_config.kv_warn:g}/{self.monitor_config.kv_error:g}')

    def _emit(self, out, now, t_ns: int) -> None:
        """Take a result of the core: into the damage sums, then out (the judging thread)."""
        if out is None:
            return
        self.damage.add(out)
        self.outputs.emit(out, now, t_ns)
        if self.vibration is not None:
            self.vibration.add_sample(out, t_ns)

    def _apply_configs(self, monitor_config: MonitorConfig, node_config: NodeConfig) -> None:
        with self.lock:
            self.monitor_config = monitor_config
            self.node_config = node_config
            self.core.configure(monitor_config)

    def _on_timer(self) -> None:
        # The tick's time and what only the executor writes (the inputs' counts and loss,
        # the hand-overs that waited); the rest is judged after the samples taken
        # before the tick (judging_thread.py).
        now = self.get_clock().now()
        t_ns = now.nanoseconds
        if t_ns <= 0:
            return      # use_sim_time before the first /clock: no time to judge at
        slot = t_ns // self._diagnostics_period_ns
        send = slot != self._diagnostics_slot
        self._diagnostics_slot = slot
        self.judging.put(self._judge_tick, now, t_ns,
                         self._input_report(t_ns) if send else None)

    def _input_report(self, t_ns: int) -> tuple:
        """Return the inputs' key/value pairs and warnings for /diagnostics (the executor)."""
        values, warnings = self.inputs.diagnostic_values(t_ns)
        waited, warning = self.judging.diagnostic_values()
        return values + waited, warnings + [warning]

    def _judge_tick(self, now, t_ns: int, inputs) -> None:
        # The judging thread. What must see the node's state at the tick, as plain values;
        # formatting, building and serializing /diagnostics (due when the executor gave
        # ``inputs``) is left to the diagnostics thread (diagnostics_thread.py).
        t_s = t_ns * 1e-9
        send = inputs is not None
        with self.lock:
            event = self.core.tick(t_s)
            # Numbers only: the diagnostics thread writes them as text.
            report = self.core.diagnostic_numbers(t_s) if send else None
        if event is not None:
            self.outputs.publish_warning(event, t_ns)
        self.recording.check()
        self.damage.tick(t_ns)
        # The fatigue_damage of the period goes out with /diagnostics, from the guard
        # condition's callback on the executor.
        self.diagnostics.tick(now, t_ns, self._statuses(report, inputs, t_ns) if send else None,
                              self.damage.prepared() if send else ())

    def _statuses(self, report, inputs, t_ns: int) -> list:
        """Return the /diagnostics StatusReports: mesh dynamics, recorder, vibration, damage."""
        values, warnings = inputs
        status = diag.with_warning(self.outputs.mesh_status(report, values),
                                   self._surface_warning)
        for warning in warnings:
            status = diag.with_warning(status, warning)
        statuses = [status]
        if self.node_config.mcap_enabled:
            statuses.append(self.recording.status(self._recorder_status_name,
                                                  self.node_config.hardware_id))
        if self.vibration is not None:
            statuses.append(self.vibration.status(t_ns))
        return statuses + self.damage.statuses()

    def destroy_node(self):
        """
        Judge what is queued, publish the prepared /diagnostics, save, finish the MCAP file.

        :raises JudgingFailed: the judging thread failed (raised once all that is done).
        """
        if self.judging is not None:
            self.judging.close()
        if self.diagnostics is not None:
            self.diagnostics.close()
        if self.damage is not None and not self.damage.finish():
            self.final_save_failed = True
        if self.vibration is not None:
            self.vibration.finish()
        self.recording.close()
        destroyed = super().destroy_node()
        if self.judging is not None:
            self.judging.check()
        return destroyed
