"""
Housing vibration in bags: a synthetic run to replay, and its mesh orders live and offline.

``write_vibration_bag`` writes a run-up as the virtual rig's bags carry it (LaserScan blocks
on ``/housing_vibration``, stamped ``/joint_states``); ``offline_vibration_orders`` reads a
bag as ``analyze`` does, tracks it with ``track_orders`` and gives the rows the node
publishes on ``vibration_orders`` (``[speed rad/s, observable mesh orders...]`` at the
revolution block's middle); ``node_vibration_orders`` reads those rows from the node's own
recording. Equal rows are live == offline on the same bag.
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

from hypoid_ros.analysis.vibration_inputs import read_vibration_inputs, SpeedSource
from hypoid_ros.bagio.vibration_cdr import encode_laser_scan
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.ros.mcap_recorder import McapRecorder
from hypoid_ros.vibration.live import mesh_orders
from hypoid_ros.vibration.tracking import track_orders
from mcap_ros2.reader import read_ros2_messages
import numpy as np
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState, LaserScan

VIBRATION_TOPIC = '/housing_vibration'
JOINT_TOPIC = '/joint_states'
RATE_HZ = 20_000.0
BLOCK = 200
RANGE = 100.0


def write_vibration_bag(directory, start_ns, seconds=3.0, speed_rpm=(3000.0, 3600.0),
                        torque_n_m=150.0, tones=None, joint_rate_hz=200.0, lead_in_s=1.0,
                        seed=5):
    """
    Write a linear run-up of mesh-order tones and noise; return the MCAP file's path.

    A block is logged once its last sample is taken (its end), a joint state at its stamp.
    The joint states begin ``lead_in_s`` before the first block (on the same speed line),
    so that a replay's /clock runs before the first block arrives.
    """
    tones = tones or {10: 1.0, 20: 2.0, 30: 0.5}
    f0 = speed_rpm[0] / 60.0
    accel = (speed_rpm[1] - speed_rpm[0]) / 60.0 / seconds
    count = int(round(seconds * RATE_HZ))
    t = np.arange(count) / RATE_HZ
    revolutions = f0 * t + 0.5 * accel * t ** 2
    signal = sum(a * np.sin(2.0 * math.pi * order * revolutions) for order, a in tones.items())
    signal = signal + 0.05 * np.random.default_rng(seed).standard_normal(count)
    messages = []
    for k in range(0, count, BLOCK):
        stamp = start_ns + int(round(k * 1e9 / RATE_HZ))
        end = start_ns + int(round((k + BLOCK) * 1e9 / RATE_HZ))
        messages.append((end, VIBRATION_TOPIC, encode_laser_scan(
            stamp, 'housing', RATE_HZ, signal[k:k + BLOCK], RANGE)))
    first = -int(round(lead_in_s * joint_rate_hz))
    for ts in np.arange(first, int(round(seconds * joint_rate_hz))) / joint_rate_hz:
        stamp = start_ns + int(round(ts * 1e9))
        msg = JointState()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10**9)
        msg.name = ['pinion']
        msg.velocity = [60.0 * (f0 + accel * ts) * RPM_TO_RAD_S]
        msg.effort = [float(torque_n_m)]
        messages.append((stamp, JOINT_TOPIC, serialize_message(msg)))
    recorder = McapRecorder(str(directory), prefix='vibration_run', flush_period_s=1.0)
    recorder.add_topic(VIBRATION_TOPIC, LaserScan)
    recorder.add_topic(JOINT_TOPIC, JointState)
    for log_time, topic, data in sorted(messages, key=lambda m: m[0]):
        assert recorder.write_serialized(topic, data, log_time, log_time)
    recorder.close()
    (path,) = recorder.stats.files
    return path


def offline_vibration_orders(path, settings, speed=SpeedSource()):
    """
    Return [(t_ns, [speed rad/s, amplitudes...])] as vibration_orders would carry them.

    The bag is read as ``analyze`` reads it (hypoid_ros.analysis.vibration_inputs) and
    tracked by ``track_orders``.
    """
    inputs = read_vibration_inputs(path, speed=speed)
    rows = []
    for block in track_orders(inputs.blocks, inputs.speed_t_ns, inputs.speed_rpm,
                              inputs.torque_n_m, settings):
        orders = mesh_orders(block, settings.pinion_teeth, settings.mesh_harmonics)
        rows.append((orders.t_ns, [orders.speed_rpm * RPM_TO_RAD_S] +
                     list(orders.observable_prefix())))
    return rows


def node_vibration_orders(log):
    """Return [(log time, data)] of the vibration_orders the node recorded, in log order."""
    return [(m.log_time_ns, list(m.ros_msg.data))
            for m in read_ros2_messages(log, topics=['/vibration_orders'])]
