"""
Write a sample bag: a pinion speed and torque trace as a rosbag2-style MCAP file.

Each bag holds ``/pinion_speed`` and ``/pinion_torque`` (std_msgs/msg/Float64, rad/s and
N*m, REP-103) and ``/clock`` (rosgraph_msgs/msg/Clock) carrying the same time as the log
times, so a node with ``use_sim_time`` follows the replay. Times start at a fixed epoch and
the files are written in one pass with fixed chunking, so a rerun gives the same bytes.
The traces are :mod:`hypoid_ros.analysis.sample_traces`. The virtual rig's bags
(:func:`write_rig_bag`) hold ``/joint_states`` (the tacho speed and the torque, header
stamp = measurement time), ``/housing_vibration`` (sensor_msgs/msg/LaserScan blocks) and
``/clock``.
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
from hypoid_ros.bagio.cdr import encode_joint_state
from hypoid_ros.bagio.vibration_cdr import encode_laser_scan
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.ros.mcap_topics import TopicInfo
from hypoid_ros.ros.ros2_mcap_writer import Ros2McapWriter
from hypoid_ros.vibration.rig import RigRun
from hypoid_ros.vibration.rig_setup import RigSetup
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, LaserScan
from std_msgs.msg import Float64

#: 2026-01-01T00:00:00Z: the bag time of the first sample (ns).
EPOCH_NS = 1_767_225_600 * 10**9
# /clock at 10 Hz: at 50 Hz its message-index entries alone would push the 30 min WLTC bag
# past 5 MB. ``replay --clock HZ`` publishes a finer clock from the bag time when needed.
CLOCK_RATE_HZ = 10
CHUNK_SIZE = 1024 * 1024
JOINT_STATES_TOPIC = '/joint_states'
VIBRATION_TOPIC = '/housing_vibration'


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


def write_rig_bag(path: str, run: RigRun, setup: RigSetup, joint_name: str) -> int:
    """
    Write a run of the virtual rig as a rosbag2-style MCAP file; return the message count.

    Each message is logged when it would arrive: a speed at its report time (its header
    stamp is the measurement time), a vibration block when its last sample is taken (its
    header stamp is the first sample's time); ``/clock`` at 10 Hz from the first sample.
    Ties in log time are written clock, joint states, vibration.
    """
    clock_info = TopicInfo.for_type('/clock', Clock)
    joint_info = TopicInfo.for_type(JOINT_STATES_TOPIC, JointState)
    scan_info = TopicInfo.for_type(VIBRATION_TOPIC, LaserScan)
    end_ns = max(int(run.speed_publish_ns[-1]), run.blocks[-1].end_ns)
    clock_period = 10**9 // CLOCK_RATE_HZ
    events = [(t, 0, k) for k, t in enumerate(range(run.start_ns, end_ns + 1, clock_period))]
    events += [(int(t), 1, k) for k, t in enumerate(run.speed_publish_ns)]
    events += [(b.end_ns, 2, k) for k, b in enumerate(run.blocks)]
    events.sort()
    tmp = path + '.part'
    with open(tmp, 'wb') as stream:
        writer = Ros2McapWriter(stream, chunk_size=CHUNK_SIZE)
        ids = [writer.add_topic(info) for info in (clock_info, joint_info, scan_info)]
        clock = Clock()
        for log_ns, kind, k in events:
            if kind == 0:
                clock.clock.sec, clock.clock.nanosec = divmod(log_ns, 10**9)
                data = serialize_message(clock)
            elif kind == 1:
                data = encode_joint_state(
                    int(run.speed_t_ns[k]), '', [joint_name],
                    velocity=[float(run.speed_rpm[k]) * RPM_TO_RAD_S],
                    effort=[float(run.torque_n_m[k])])
            else:
                block = run.blocks[k]
                data = encode_laser_scan(block.stamp_ns, setup.frame_id, block.sample_rate_hz,
                                         block.samples, setup.range_m_s2)
            writer.add_message(ids[kind], data, log_ns, log_ns)
        writer.finish()
    os.replace(tmp, path)
    return writer.message_count
