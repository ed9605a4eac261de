"""Housing vibration and its speed reference read back from bags."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import pathlib

from hypoid_ros.analysis.errors import AnalyzeError
from hypoid_ros.analysis.vibration_inputs import (
    read_vibration_inputs, SpeedSource)
from hypoid_ros.bagio.cdr import encode_float64
from hypoid_ros.bagio.vibration_cdr import encode_imu, encode_laser_scan
from hypoid_ros.ros.mcap_topics import TopicInfo
from hypoid_ros.ros.ros2_mcap_writer import Ros2McapWriter
from hypoid_ros.ros.sample_bags import EPOCH_NS
from hypoid_ros.vibration.rig import rig_run
from hypoid_ros.vibration.rig_setup import COAST_DOWN, RigSetup, RUN_UP
from hypoid_testing.readers import read_with_rosbags
import numpy as np
import pytest
from sensor_msgs.msg import Imu, LaserScan
from std_msgs.msg import Float64

pytestmark = pytest.mark.unit

BAGS = pathlib.Path(__file__).resolve().parents[2] / 'bags'
RIG_BAGS = {'rig_runup': RUN_UP, 'rig_coastdown': COAST_DOWN}


@pytest.fixture(scope='module', params=sorted(RIG_BAGS))
def rig_bag(request):
    name = request.param
    return BAGS / f'{name}.mcap', rig_run(RigSetup(), RIG_BAGS[name], start_ns=EPOCH_NS)


def test_blocks_and_speeds_read_back_as_generated(rig_bag):
    path, run = rig_bag
    inputs = read_vibration_inputs(str(path))
    assert len(inputs.blocks) == len(run.blocks) == 4100
    for got, made in zip(inputs.blocks, run.blocks):
        assert got.stamp_ns == made.stamp_ns
        # time_increment is a float32: 1 / float32(5e-5).
        assert got.sample_rate_hz == pytest.approx(20000.0, rel=1e-7)
        assert np.array_equal(got.samples, made.samples)
    assert inputs.blocks[0].stamp_ns == EPOCH_NS
    assert np.array_equal(inputs.speed_t_ns, run.speed_t_ns)
    assert np.allclose(inputs.speed_rpm, run.speed_rpm, rtol=1e-13, atol=0.0)
    assert np.array_equal(inputs.torque_n_m, run.torque_n_m)


def test_an_independent_reader_sees_the_same_samples(rig_bag):
    """The rosbags library decodes the bag with its own CDR and the schemas the bag carries."""
    path, run = rig_bag
    scans, joints = [], []
    for topic, log_time, msg in read_with_rosbags(path):
        if topic == '/housing_vibration':
            scans.append((log_time, msg))
        elif topic == '/joint_states':
            joints.append((log_time, msg))
    assert len(scans) == len(run.blocks)
    for (log_time, msg), made in zip(scans, run.blocks):
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        assert stamp == made.stamp_ns and log_time == made.end_ns
        assert msg.time_increment == np.float32(5e-5)
        assert msg.scan_time == pytest.approx(0.01, rel=1e-6)
        assert msg.range_max == 100.0 and msg.range_min == -100.0
        assert msg.angle_min == msg.angle_max == msg.angle_increment == 0.0
        assert len(msg.intensities) == 0
        assert msg.header.frame_id == 'housing_accelerometer'
        assert np.array_equal(np.asarray(msg.ranges, dtype=np.float64), made.samples)
    assert [m.name for _, m in joints] == [['pinion']] * len(run.speed_rpm)
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in joints]
    assert stamps == run.speed_t_ns.tolist()
    assert [t for t, _ in joints] == run.speed_publish_ns.tolist()
    velocity = np.array([m.velocity[0] for _, m in joints])
    assert np.allclose(velocity * 30.0 / np.pi, run.speed_rpm, rtol=1e-13, atol=0.0)
    assert all(m.effort[0] == run.profile.torque_n_m for _, m in joints)


def _tiny_bag(path, with_scan=True, imu=False):
    """Write LaserScan or Imu samples and Float64 speed/torque at known log times."""
    with open(path, 'wb') as stream:
        writer = Ros2McapWriter(stream)
        speed = writer.add_topic(TopicInfo.for_type('/pinion_speed', Float64))
        torque = writer.add_topic(TopicInfo.for_type('/pinion_torque', Float64))
        if with_scan:
            scan = writer.add_topic(TopicInfo.for_type('/housing_vibration', LaserScan))
        if imu:
            acc = writer.add_topic(TopicInfo.for_type('/housing_imu', Imu))
        for k in range(5):
            t = EPOCH_NS + k * 10_000_000
            writer.add_message(torque, encode_float64(10.0 * k), t, t)
            writer.add_message(speed, encode_float64(100.0 + k), t + 1000, t + 1000)
            if with_scan:
                # 5 kHz: the lowest rate of the input contract (vibration.block_checks).
                writer.add_message(scan, encode_laser_scan(t - 5_000_000, 'f', 5000.0,
                                                           [k, k + 0.5], 50.0), t, t)
        if imu:
            for k in range(50):
                t = EPOCH_NS + k * 500_000  # 2 kHz
                writer.add_message(acc, encode_imu(t, 'imu', (0.0, 0.25 * k, 1.0)), t + 7, t)
        writer.finish()


def test_float64_speed_by_log_time_paired_with_the_latest_torque(tmp_path):
    path = tmp_path / 'tiny.mcap'
    _tiny_bag(path)
    inputs = read_vibration_inputs(str(path), speed=SpeedSource(joint_states=None))
    assert inputs.speed_t_ns.tolist() == [EPOCH_NS + k * 10_000_000 + 1000 for k in range(5)]
    assert np.allclose(inputs.speed_rpm, (100.0 + np.arange(5)) * 30.0 / np.pi)
    assert inputs.torque_n_m.tolist() == [0.0, 10.0, 20.0, 30.0, 40.0]
    assert [b.stamp_ns for b in inputs.blocks] == [EPOCH_NS + k * 10_000_000 - 5_000_000
                                                   for k in range(5)]
    assert inputs.blocks[3].samples.tolist() == [3.0, 3.5]
    rpm = read_vibration_inputs(str(path), speed=SpeedSource(joint_states=None,
                                                             speed_unit='rpm'))
    assert rpm.speed_rpm.tolist() == [100.0, 101.0, 102.0, 103.0, 104.0]


def test_imu_samples_are_one_sample_blocks_along_the_axis(tmp_path):
    path = tmp_path / 'imu.mcap'
    _tiny_bag(path, with_scan=False, imu=True)
    inputs = read_vibration_inputs(str(path), topic='/housing_imu',
                                   speed=SpeedSource(joint_states=None), imu_axis='y')
    assert len(inputs.blocks) == 50
    assert all(len(b.samples) == 1 and b.sample_rate_hz == 2000.0 for b in inputs.blocks)
    assert [b.samples[0] for b in inputs.blocks] == [0.25 * k for k in range(50)]
    assert [b.stamp_ns for b in inputs.blocks] == [EPOCH_NS + k * 500_000 for k in range(50)]
    with pytest.raises(AnalyzeError, match='axis'):
        read_vibration_inputs(str(path), topic='/housing_imu',
                              speed=SpeedSource(joint_states=None), imu_axis='w')


def test_the_declared_imu_rate_is_the_nodes_not_the_stamps(tmp_path):
    # The node takes imu_sample_rate_hz as declared; offline with the node's params the
    # same, so live and analyze track one signal at one rate.
    path = tmp_path / 'imu.mcap'
    _tiny_bag(path, with_scan=False, imu=True)
    inputs = read_vibration_inputs(str(path), topic='/housing_imu',
                                   speed=SpeedSource(joint_states=None), imu_axis='y',
                                   imu_sample_rate_hz=1999.5)
    assert {b.sample_rate_hz for b in inputs.blocks} == {1999.5}


def test_a_missing_vibration_topic_names_it_and_lists_the_bag(tmp_path):
    path = tmp_path / 'novib.mcap'
    _tiny_bag(path, with_scan=False)
    with pytest.raises(AnalyzeError) as info:
        read_vibration_inputs(str(path), speed=SpeedSource(joint_states=None))
    message = str(info.value)
    assert 'no topic /housing_vibration' in message
    assert '/pinion_speed (std_msgs/msg/Float64)' in message
    assert '/pinion_torque (std_msgs/msg/Float64)' in message


def test_a_topic_of_another_type_is_refused(tmp_path):
    path = tmp_path / 'tiny.mcap'
    _tiny_bag(path)
    with pytest.raises(AnalyzeError, match='/pinion_speed is std_msgs/msg/Float64, '
                       'expected sensor_msgs/msg/LaserScan or sensor_msgs/msg/Imu'):
        read_vibration_inputs(str(path), topic='/pinion_speed',
                              speed=SpeedSource(joint_states=None))
    with pytest.raises(AnalyzeError, match='no topic /joint_states'):
        read_vibration_inputs(str(path))


def test_the_rig_params_file_reads_the_rig_bags_in_joint_state_mode():
    """The node's defaults read Float64 topics; config/rig_monitor.yaml its joint states."""
    import argparse
    from hypoid_ros.analysis.inputs import input_topics, load_params
    from hypoid_ros.bagio.mcap_reading import read_summary
    root = pathlib.Path(__file__).resolve().parents[2]
    _, node = load_params(str(root / 'config' / 'rig_monitor.yaml'))
    assert node.input_mode == 'joint_state' and node.joint_name == 'pinion'
    args = argparse.Namespace(joint_states=None, speed_topic='/pinion_speed',
                              torque_topic='/pinion_torque')
    for name in RIG_BAGS:
        path = str(BAGS / f'{name}.mcap')
        _, summary = read_summary(path)
        assert input_topics(path, summary, args, node) == ['/joint_states']
