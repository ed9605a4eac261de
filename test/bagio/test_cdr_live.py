"""The live node's CDR encoders and scalar decoder against rclpy's serialization."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import struct

from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.bagio.cdr import (
    CdrError, encode_float64, encode_vector3_stamped, float64_value)
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64

pytestmark = pytest.mark.unit

VALUES = (0.0, -0.0, 1.5, -123.456e7, 5e-324, math.inf, -math.inf, 1.7976931348623157e308)


@pytest.mark.parametrize('value', VALUES)
def test_float64_bytes_are_rclpys(value):
    reference = serialize_message(Float64(data=value))
    assert encode_float64(value) == reference
    assert float64_value(reference) == value or math.isnan(value)


def test_float64_nan_and_big_endian():
    assert math.isnan(float64_value(encode_float64(math.nan)))
    big = bytes((0, 0, 0, 0)) + struct.pack('>d', 2.25)
    assert float64_value(big) == 2.25
    for bad in (b'', b'\x00\x01\x00\x00\x00', b'\x07\x01\x00\x00' + bytes(8)):
        with pytest.raises(CdrError):
            float64_value(bad)


@pytest.mark.parametrize('frame_id', ('', 'a', 'pinion_mesh', 'mesh_1234567', 'ünïcode'))
def test_vector3_stamped_decodes_as_rclpys(frame_id):
    stamp_ns = 1_797_443_143_232_842_253
    ours = encode_vector3_stamped(stamp_ns, frame_id, 1.5, -2.0, 3.25e4)
    msg = Vector3Stamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
    msg.header.frame_id = frame_id
    msg.vector.x, msg.vector.y, msg.vector.z = 1.5, -2.0, 3.25e4
    reference = serialize_message(msg)
    assert len(ours) == len(reference)
    # The padding before the doubles is whatever rclpy's buffer held: compared by decoding.
    back = deserialize_message(ours, Vector3Stamped)
    assert back == msg
    assert ours[-24:] == reference[-24:] and ours[:16] == reference[:16]
