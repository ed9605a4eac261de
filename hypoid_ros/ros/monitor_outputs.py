"""
The monitor node's outputs: K_v, mesh forces, resonance warnings and /diagnostics.

Every output is serialized once; the same bytes are published and recorded
(:class:`~hypoid_ros.ros.node_recording.NodeRecording`) with the time of the input sample
it came from. A sample's outputs and the warnings go out from the node's judging thread
(hypoid_ros/ros/judging_thread.py); /diagnostics is built and serialized on the node's
diagnostics thread (hypoid_ros/ros/diagnostics_thread.py) and published here by the
executor.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.bagio.cdr import encode_float64, encode_vector3_stamped
from hypoid_ros.monitor.core import WarningEvent
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros.graph_check import NO_PUBLISHER_EVENTS
from hypoid_ros.ros.node_log import log_at
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

OUTPUT_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# A late subscriber (a dashboard started after the fact) still gets the current state.
WARNING_QOS = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
DIAGNOSTICS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def create_publisher(node, msg_type, topic, qos):
    """Create a publisher without rclpy's default QoS event handlers (graph_check.py)."""
    return node.create_publisher(msg_type, topic, qos, event_callbacks=NO_PUBLISHER_EVENTS)


class MonitorOutputs:
    """The node's publishers, and what goes out on them for each result of the core."""

    def __init__(self, node, recording):
        """Create the publishers on ``node``; ``recording`` records what they publish."""
        self._node = node
        self._recording = recording
        self._status_name = diag.status_name(node.get_name(), diag.TASK_MESH_DYNAMICS)
        self.kv_pub = create_publisher(node, Float64, 'dynamic_load_factor', OUTPUT_QOS)
        self.force_pub = create_publisher(node, Float64, 'dynamic_mesh_force', OUTPUT_QOS)
        self.vector_pub = create_publisher(node, Vector3Stamped, 'pinion_mesh_force',
                                           OUTPUT_QOS)
        self.warning_pub = create_publisher(node, DiagnosticStatus, 'resonance_warning',
                                            WARNING_QOS)
        self.diag_pub = create_publisher(node, DiagnosticArray, '/diagnostics',
                                         DIAGNOSTICS_QOS)

    def endpoints(self):
        """Return the (recordable name, publisher) pairs of the outputs."""
        return [('dynamic_load_factor', self.kv_pub),
                ('dynamic_mesh_force', self.force_pub),
                ('pinion_mesh_force', self.vector_pub),
                ('resonance_warning', self.warning_pub),
                ('/diagnostics', self.diag_pub)]

    def emit(self, out, now, t_ns: int) -> None:
        """Publish what a MonitorOutput of the core says is due (nothing for None)."""
        if out is None:
            return
        if out.publish:
            # K_v first: it is what latency-sensitive consumers wait for.
            # Encoded here (bagio/cdr.py): rclpy's serialization of a message object costs
            # more than the rest of the sample's path.
            due = []
            if out.kv is not None:
                due.append(('dynamic_load_factor', self.kv_pub, encode_float64(out.kv)))
            if out.peak_force_n is not None:
                due.append(('dynamic_mesh_force', self.force_pub,
                            encode_float64(out.peak_force_n)))
            if out.pinion_force_n is not None:
                x, y, z = out.pinion_force_n
                due.append(('pinion_mesh_force', self.vector_pub, encode_vector3_stamped(
                    now.nanoseconds, self._node.node_config.frame_id, x, y, z)))
            self.publish_all(due, t_ns)
        if out.warning is not None:
            self.publish_warning(out.warning, t_ns)

    def publish_warning(self, event: WarningEvent, t_ns: int) -> None:
        """Publish a state change (or a periodic repeat) on resonance_warning; log a change."""
        msg = diag.warning_status(self._status_name, self._node.node_config.hardware_id, event)
        self.publish('resonance_warning', self.warning_pub, msg, t_ns)
        if not event.periodic:
            log_at(self._node, event.level, f'{event.level.name}: {event.message}')

    def mesh_status(self, report, values=()) -> diag.CoreStatusReport:
        """
        Return the ``<node name>: mesh dynamics`` status of the core's DiagnosticNumbers.

        ``values``: key/value text pairs after the core's; the core's numbers are formatted
        by the diagnostics thread (diagnostics.CoreStatusReport).
        """
        return diag.core_numbers_status(self._status_name, self._node.node_config.hardware_id,
                                        report, values)

    def publish(self, name: str, publisher, msg, t_ns: int) -> None:
        """Publish ``msg``, serialized once (unless shut down already); record the bytes."""
        self.publish_bytes(name, publisher, serialize_message(msg), t_ns)

    def publish_bytes(self, name: str, publisher, data: bytes, t_ns: int) -> None:
        """Publish CDR ``data`` (unless shut down already) and record it as output ``name``."""
        self.publish_all(((name, publisher, data),), t_ns)

    def publish_all(self, outputs, t_ns: int) -> None:
        """
        :meth:`publish_bytes` of each (name, publisher, CDR data) of ``outputs``, in order.

        The context is asked once for all (a sample's outputs: its lock and its rcl call
        cost as much as a publish's Python side).
        """
        publishing = self._node.context.ok()
        for name, publisher, data in outputs:
            if publishing:
                publisher.publish(data)
            self._recording.record_output(name, data, t_ns)
