"""JointState CDR written without rclpy: rclpy's bytes with zeroed padding."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.bagio.cdr import decode_joint_state, encode_joint_state
from hypoid_ros.ros.mcap_topics import serialize
import pytest
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState

pytestmark = pytest.mark.unit

CASES = [
    ('', ['pinion'], [], [1.5], [2.0]),
    ('base_link', ['a', 'bcde'], [1.0, 2.0], [], [3.0, -4.0]),
    ('x', [], [], [], []),
    ('frame', ['p', 'gear_joint'], [0.1, 0.2], [10.0, 20.0], [-1.0, 1e6]),
]


@pytest.mark.parametrize('frame, names, position, velocity, effort', CASES)
def test_rclpy_reads_what_is_written_and_only_padding_differs(frame, names, position,
                                                              velocity, effort):
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_767_225_600, 123_456_789
    msg.header.frame_id = frame
    msg.name, msg.position, msg.velocity, msg.effort = names, position, velocity, effort
    ours = encode_joint_state(1_767_225_600_123_456_789, frame, names, position, velocity,
                              effort)
    assert deserialize_message(ours, JointState) == msg
    theirs = serialize(msg)
    assert len(ours) == len(theirs)
    # Where the bytes differ, ours are zero: rclpy's uninitialised alignment padding.
    assert all(a == 0 for a, b in zip(ours, theirs) if a != b)
    decoded = decode_joint_state(ours)
    assert decoded.stamp_ns == 1_767_225_600_123_456_789
    assert (decoded.name, list(decoded.position), list(decoded.velocity),
            list(decoded.effort)) == (names, position, velocity, effort)
