"""
Write a sample bag: a pinion speed and torque trace as a rosbag2-style MCAP file.

Each bag holds ``/pinion_speed`` and ``/pinion_torque`` (std_msgs/msg/Float64, rad/s and
N*m, REP-103) and ``/clock`` (rosgraph_msgs/msg/Clock) carrying the same time as the log
times, so a node with ``use_sim_time`` follows the replay. Times start at a fixed epoch and
the files are written in one pass with fixed chunking, so a rerun gives the same bytes.
The traces are :mod:`hypoid_ros.analysis.sample_traces`.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

from hypoid_ros.analysis.sample_traces import quantize, RATE_HZ, Trace
from hypoid_ros.ros.mcap_topics import TopicInfo
from hypoid_ros.ros.ros2_mcap_writer import Ros2McapWriter
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

#: 2026-01-01T00:00:00Z: the bag time of the first sample (ns).
EPOCH_NS = 1_767_225_600 * 10**9
# /clock at 10 Hz: at 50 Hz its message-index entries alone would push the 30 min WLTC bag
# past 5 MB. ``replay --clock HZ`` publishes a finer clock from the bag time when needed.
CLOCK_RATE_HZ = 10
CHUNK_SIZE = 1024 * 1024


def write_bag(path: str, trace: Trace) -> int:
    """Write ``trace`` (quantized) as a rosbag2-style MCAP file; return the message count."""
    period_ns = 10**9 // RATE_HZ
    clock_every = RATE_HZ // CLOCK_RATE_HZ
    speed_info = TopicInfo.for_type('/pinion_speed', Float64)
    torque_info = TopicInfo.for_type('/pinion_torque', Float64)
    clock_info = TopicInfo.for_type('/clock', Clock)
    tmp = path + '.part'
    with open(tmp, 'wb') as stream:
        writer = Ros2McapWriter(stream, chunk_size=CHUNK_SIZE)
        clock_id = writer.add_topic(clock_info)
        speed_id = writer.add_topic(speed_info)
        torque_id = writer.add_topic(torque_info)
        clock = Clock()
        value = Float64()
        speeds = quantize(trace.speed_rad_s).tolist()
        torques = quantize(trace.torque_n_m).tolist()
        for k, (speed, torque) in enumerate(zip(speeds, torques)):
            stamp = EPOCH_NS + k * period_ns
            if k % clock_every == 0:
                clock.clock.sec, clock.clock.nanosec = divmod(stamp, 10**9)
                writer.add_message(clock_id, serialize_message(clock), stamp, stamp)
            value.data = speed
            writer.add_message(speed_id, serialize_message(value), stamp, stamp)
            value.data = torque
            writer.add_message(torque_id, serialize_message(value), stamp, stamp)
        writer.finish()
    os.replace(tmp, path)
    return writer.message_count
