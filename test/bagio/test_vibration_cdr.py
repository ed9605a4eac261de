"""LaserScan blocks and Imu samples: the numpy CDR against rclpy's and rosbags' own."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.bagio.cdr import CdrError
from hypoid_ros.bagio.vibration_cdr import (
    decode_imu, decode_laser_scan, encode_imu, encode_laser_scan)
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import get_typestore, Stores
from sensor_msgs.msg import Imu, LaserScan

pytestmark = pytest.mark.unit

STAMP_NS = 1_767_225_600_123_456_789
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.parametrize('frame_id', ['', 'h', 'housing', 'housing_accel'])
def test_laser_scan_block_reads_back_through_rclpy_and_rosbags(frame_id):
    # Frame names of every length mod 4 exercise the padding before the floats.
    samples = np.random.default_rng(3).normal(0.0, 5.0, 200)
    payload = encode_laser_scan(STAMP_NS, frame_id, 20000.0, samples, 490.0)
    msg = deserialize_message(payload, LaserScan)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1_767_225_600, 123_456_789)
    assert msg.header.frame_id == frame_id
    assert msg.time_increment == pytest.approx(5e-5, rel=1e-7)
    assert msg.scan_time == pytest.approx(0.01, rel=1e-7)
    assert (msg.range_min, msg.range_max) == (-490.0, 490.0)
    np.testing.assert_array_equal(np.asarray(msg.ranges), samples.astype(np.float32))
    assert len(msg.intensities) == 0
    other = TYPESTORE.deserialize_cdr(payload, 'sensor_msgs/msg/LaserScan')
    np.testing.assert_array_equal(other.ranges, samples.astype(np.float32))


def test_laser_scan_written_by_rclpy_decodes_to_its_stamp_rate_and_samples():
    msg = LaserScan()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500
    msg.header.frame_id = 'imu_link'
    msg.time_increment = 1.0 / 25600.0
    msg.ranges = [0.5, -1.25, 3.0]
    block = decode_laser_scan(serialize_message(msg))
    assert block.stamp_ns == 12_000_000_500
    assert block.sample_rate_hz == pytest.approx(25600.0, rel=1e-7)
    np.testing.assert_array_equal(block.samples, [0.5, -1.25, 3.0])
    assert block.samples.dtype == np.float64


def test_round_trip_is_exact_for_float32_samples():
    samples = np.linspace(-100.0, 100.0, 512).astype(np.float32)
    block = decode_laser_scan(encode_laser_scan(STAMP_NS, 'x', 50000.0, samples, 500.0))
    assert block.stamp_ns == STAMP_NS
    np.testing.assert_array_equal(block.samples, samples)


@pytest.mark.parametrize('interval', [0.0, -1e-4, float('nan'), float('inf')])
def test_a_block_without_a_sample_interval_is_refused(interval):
    msg = LaserScan()
    msg.time_increment = interval
    msg.ranges = [1.0]
    with pytest.raises(CdrError, match='time_increment'):
        decode_laser_scan(serialize_message(msg))


def test_a_cut_block_is_refused():
    payload = encode_laser_scan(STAMP_NS, 'x', 20000.0, np.ones(100), 10.0)
    with pytest.raises(CdrError):
        decode_laser_scan(payload[:-40])


@pytest.mark.parametrize('axis, index', [('x', 0), ('y', 1), ('z', 2)])
def test_imu_sample_against_rclpy(axis, index):
    payload = encode_imu(STAMP_NS, 'housing', (1.5, -2.5, 9.81))
    msg = deserialize_message(payload, Imu)
    assert (msg.linear_acceleration.x, msg.linear_acceleration.y,
            msg.linear_acceleration.z) == (1.5, -2.5, 9.81)
    assert msg.orientation_covariance[0] == -1.0
    built = Imu()
    built.header.stamp.sec, built.header.stamp.nanosec = 7, 9
    built.linear_acceleration.x, built.linear_acceleration.y = 0.25, -4.0
    built.linear_acceleration.z = 8.0
    assert decode_imu(serialize_message(built), axis) == (7_000_000_009, (0.25, -4.0, 8.0)[index])
    assert decode_imu(payload, axis)[0] == STAMP_NS


def test_imu_axis_must_be_named():
    with pytest.raises(ValueError, match='axis'):
        decode_imu(encode_imu(0, '', (0.0, 0.0, 0.0)), 'w')
