"""
A synthetic node log for the reader benchmark: the monitor node's seven topics, interleaved.

Per input sample (``rate_hz``, default 1 kHz) the node's log holds, in this order, the
speed and torque it received and the K_v, mesh force (std_msgs/Float64) and the mesh force
vector (geometry_msgs/Vector3Stamped) it published; /diagnostics (DiagnosticArray) once a
second and /resonance_warning (DiagnosticStatus) once a minute. Chunks end every second of
log time, as the recorder's ``flush_period_s`` makes them, zstd-compressed; topics are
registered as the recorder registers them (hypoid_ros.ros.mcap_recorder.Ros2McapWriter).
Payloads are plain CDR built with struct; the first of each type is checked against
rclpy's serializer.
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
import struct

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.bagio.cdr import CDR_LE_HEADER
from hypoid_ros.ros.mcap_recorder import Ros2McapWriter, TopicInfo
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

START_NS = 1_767_225_600 * 10**9
FRAME = 'pinion'


def _vector_payload(sec: int, nanosec: int, x: float, y: float, z: float) -> bytes:
    # Header stamp (int32, uint32), frame_id (uint32 length with NUL, bytes), padding to
    # the 8-byte alignment of the doubles (counted after the encapsulation header).
    name = FRAME.encode() + b'\0'
    head = CDR_LE_HEADER + struct.pack('<iiI', sec, nanosec, len(name)) + name
    head += bytes((-(len(head) - 4)) % 8)
    return head + struct.pack('<3d', x, y, z)


def _check_payloads() -> None:
    msg = Vector3Stamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 345
    msg.header.frame_id = FRAME
    msg.vector.x, msg.vector.y, msg.vector.z = 1.5, -2.0, 3.25
    ours, reference = _vector_payload(12, 345, 1.5, -2.0, 3.25), serialize_message(msg)
    # The padding before the doubles is whatever the serializer's buffer held: not compared.
    assert len(ours) == len(reference) and ours[:23] == reference[:23]
    assert ours[28:] == reference[28:]
    assert serialize_message(Float64(data=2.5)) == CDR_LE_HEADER + struct.pack('<d', 2.5)


def write_node_log(path: str, duration_s: float = 3600.0, rate_hz: int = 1000) -> int:
    """Write the log; return its message count."""
    _check_payloads()
    diag = DiagnosticArray(status=[DiagnosticStatus(
        level=b'\x00', name='hypoid_monitor: resonance', message='OK',
        hardware_id='pinion', values=[KeyValue(key='kv', value='1.02')])])
    diag_payload = serialize_message(diag)
    warning_payload = serialize_message(diag.status[0])
    pack = struct.Struct('<d').pack
    period_ns = 10**9 // rate_hz
    count = int(round(duration_s * rate_hz))
    tmp = path + '.part'
    with open(tmp, 'wb') as stream:
        writer = Ros2McapWriter(stream, chunk_size=64 * 1024 * 1024)
        ids = [writer.add_topic(TopicInfo.for_type(t, m)) for t, m in (
            ('/pinion_speed', Float64), ('/pinion_torque', Float64),
            ('/dynamic_load_factor', Float64), ('/dynamic_mesh_force', Float64),
            ('/pinion_mesh_force', Vector3Stamped))]
        diag_id = writer.add_topic(TopicInfo.for_type('/diagnostics', DiagnosticArray))
        warning_id = writer.add_topic(TopicInfo.for_type('/resonance_warning',
                                                         DiagnosticStatus))
        add = writer._writer.add_message   # the recorder's own mcap Writer, minus counting
        speed_id, torque_id, kv_id, force_id, vector_id = ids
        for k in range(count):
            t = START_NS + k * period_ns
            phase = 2.0 * math.pi * k / (600.0 * rate_hz)
            speed = 500.0 + 400.0 * math.sin(phase)
            torque = 150.0 + 100.0 * math.cos(3.0 * phase)
            add(speed_id, t, CDR_LE_HEADER + pack(speed), t, k)
            add(torque_id, t, CDR_LE_HEADER + pack(torque), t, k)
            add(kv_id, t, CDR_LE_HEADER + pack(1.0 + 1e-4 * speed), t, k)
            add(force_id, t, CDR_LE_HEADER + pack(20.0 * torque), t, k)
            sec, nanosec = divmod(t, 10**9)
            add(vector_id, t, _vector_payload(sec, nanosec, 20.0 * torque, 7.0 * torque,
                                              3.0 * torque), t, k)
            if k % rate_hz == rate_hz - 1:
                add(diag_id, t, diag_payload, t, k // rate_hz)
                if k % (60 * rate_hz) == rate_hz - 1:
                    add(warning_id, t, warning_payload, t, k // rate_hz)
                writer.flush()   # one chunk per second of log time
        writer.finish()
    os.replace(tmp, path)
    return count * 5 + count // rate_hz + (count + 59 * rate_hz) // (60 * rate_hz)
