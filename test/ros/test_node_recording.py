"""What the node records: a rosbag2 bag folder of the bytes it received and published."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import pathlib
import threading
import time

import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader
from std_msgs.msg import Float64

pytestmark = pytest.mark.dds

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def _feed(h, count=20):
    h.probe.prime(150.0)
    for k in range(count):
        h.probe.send(100.0 + k, 150.0)
        time.sleep(0.01)
    assert h.wait_for(lambda: len(h.probe.snapshot('kv')) >= count, timeout=5.0)


def _bag_of(h):
    """Stop the node's recorder (as shutdown does) and return its bag folder."""
    stats = h.node.recording.recorder.stats
    h.node.recording.recorder.close()
    return pathlib.Path(stats.bag_directory)


def test_records_by_default_into_the_ros_home(harness_factory):
    h = harness_factory()
    stats = h.node.recording.recorder.stats
    expected = pathlib.Path(os.environ['ROS_HOME'], 'hypoid_ros', 'mcap')
    assert pathlib.Path(stats.bag_directory).parent == expected
    assert stats.error is None and stats.current_file is not None


def test_mcap_enabled_false_records_nothing(harness_factory):
    h = harness_factory(mcap_enabled=False)
    assert h.node.recording.recorder is None
    recorder = f'{h.node.get_name()}: mcap recorder'
    assert h.wait_for(lambda: h.probe.statuses(f'{h.node.get_name()}: mesh dynamics'))
    assert not h.probe.statuses(recorder)


def test_bag_holds_publisher_qos_and_the_bytes_on_the_wire(harness_factory, tmp_path):
    h = harness_factory(mcap_directory=str(tmp_path), hardware_id='axle_3')
    wire = []
    lock = threading.Lock()

    def on_raw(data):
        with lock:
            wire.append(data)
    h.probe.create_subscription(Float64, 'dynamic_load_factor', on_raw, RELIABLE, raw=True)
    deadline = time.monotonic() + 5.0
    while h.node.outputs.kv_pub.get_subscription_count() < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    _feed(h)
    assert h.wait_for(lambda: len(wire) >= 20)
    assert h.wait_for(lambda: h.probe.statuses(f'{h.node.get_name()}: mesh dynamics'))
    statuses = h.probe.statuses(f'{h.node.get_name()}: mesh dynamics')
    assert {s.hardware_id for _, s in statuses} == {'axle_3'}
    bag = _bag_of(h)
    ns = h.node.get_namespace()
    with Reader(bag) as reader:
        connections = {c.topic: c for c in reader.connections}
        speed = connections[f'{ns}/pinion_speed']
        # The probe's reliable publisher, not the node's best-effort sensor-data
        # subscription: a playback of the bag reaches reliable subscribers. (History depth
        # is not part of DDS discovery: the graph, and so rosbag2, report 0.)
        (offered,) = speed.ext.offered_qos_profiles
        assert offered.reliability.name == 'RELIABLE'
        (own,) = connections[f'{ns}/dynamic_load_factor'].ext.offered_qos_profiles
        assert (own.reliability.name, own.depth) == ('RELIABLE', 10)
        assert speed.digest.startswith('RIHS01_') and len(speed.digest) == 7 + 64
        kv = connections[f'{ns}/dynamic_load_factor']
        # The node's own topics carry the hash the rmw reports for its publisher.
        (graph,) = h.probe.get_publishers_info_by_topic(f'{ns}/dynamic_load_factor')
        assert kv.digest == str(graph.topic_type_hash)
        recorded = [bytes(raw) for c, _, raw in reader.messages(connections=[kv])]
        speeds = [c for c, _, _ in reader.messages(connections=[speed])]
    with lock:
        assert recorded == wire
    assert len(speeds) == 20
    # Every recorded message decodes with an independent reader (rosbags' strict CDR).
    with AnyReader([bag]) as reader:
        decoded = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert len(decoded) == sum(c.msgcount for c in connections.values())
    assert {type(m).__name__ for m in decoded} >= {
        'std_msgs__msg__Float64', 'geometry_msgs__msg__Vector3Stamped',
        'diagnostic_msgs__msg__DiagnosticArray', 'diagnostic_msgs__msg__DiagnosticStatus'}
