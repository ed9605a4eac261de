"""Peers that can never match: QoS judged as rcl judges it, types named, each logged once."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from types import SimpleNamespace

from hypoid_ros.ros.graph_check import GraphCheck, qos_mismatch
from hypoid_ros.ros.topic_types import subscriber_type_mismatch
import pytest
from rclpy.qos import (DurabilityPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)
from std_msgs.msg import Float64

pytestmark = pytest.mark.unit

F64 = 'std_msgs/msg/Float64'
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def test_reliable_request_of_a_best_effort_offer_is_incompatible():
    # We subscribe reliably; a best-effort publisher never delivers to us.
    text = qos_mismatch('/a/pinion_speed', RELIABLE, [('/car/can', qos_profile_sensor_data)],
                        own_is_publisher=False)
    assert text.startswith('/a/pinion_speed: QoS incompatible with publisher /car/can (')
    assert 'best effort' in text.lower() and text.endswith('): never matched'), text
    # The other way round (we offer reliably, a best-effort subscriber takes it) matches.
    assert qos_mismatch('/t', RELIABLE, [('/x', qos_profile_sensor_data)], True) is None


def test_transient_local_request_of_a_volatile_offer_is_incompatible():
    text = qos_mismatch('/t', RELIABLE, [('/b', LATCHED), ('/a', LATCHED), ('/c', RELIABLE)],
                        own_is_publisher=True)
    # Both bad subscribers named, in order, the good one not.
    assert text.startswith('/t: QoS incompatible with subscribers /a (')
    assert '; /b (' in text and '/c' not in text
    assert '/a (Volatile publisher and transient local subscription); /b (' in text


def test_infinite_durations_the_graph_reports_are_no_bound():
    # DDS lists an unbounded deadline and lease as 2^31 - 1 s (and 2^32 - 1 ns).
    from rclpy.duration import Duration
    listed = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    listed.deadline = Duration(seconds=2147483647, nanoseconds=4294967295)
    listed.liveliness_lease_duration = Duration(seconds=2147483647, nanoseconds=4294967295)
    assert qos_mismatch('/t', RELIABLE, [('/x', listed)], own_is_publisher=True) is None
    assert listed.deadline.nanoseconds > 2147483647 * 10**9      # the peer's left as it was
    # A real deadline requested of a publisher that offers none is incompatible.
    listed.deadline = Duration(seconds=1)
    text = qos_mismatch('/t', RELIABLE, [('/x', listed)], own_is_publisher=True)
    assert text == ('/t: QoS incompatible with subscriber /x (Subscription has a deadline, '
                    'but publisher does not): never matched')


def test_subscribers_of_another_type_are_named():
    text = subscriber_type_mismatch('/t', F64, [F64, 'std_msgs/msg/Float32'] * 2)
    assert text == ('/t: subscribed to as std_msgs/msg/Float32, which never matches (this '
                    'node publishes std_msgs/msg/Float64)')
    assert subscriber_type_mismatch('/t', F64, [F64]) is None
    assert subscriber_type_mismatch('/t', F64, []) is None


class _Graph:
    """A node with a scripted ROS graph."""

    def __init__(self):
        self.publishers = {}
        self.subscriptions = {}

    def get_publishers_info_by_topic(self, topic):
        return self.publishers.get(topic, [])

    def get_subscriptions_info_by_topic(self, topic):
        return self.subscriptions.get(topic, [])


def _info(node, topic_type, qos):
    return SimpleNamespace(node_name=node, node_namespace='/', topic_type=topic_type,
                           qos_profile=qos)


def test_round_robin_logs_each_finding_once_and_again_when_it_comes_back():
    graph, lines = _Graph(), []
    sub = SimpleNamespace(topic_name='/in', msg_type=Float64, qos_profile=RELIABLE)
    pub = SimpleNamespace(topic_name='/out', msg_type=Float64, qos_profile=RELIABLE)
    check = GraphCheck(graph, [sub], [pub], lines.append)
    graph.publishers['/in'] = [_info('can', F64, qos_profile_sensor_data)]
    graph.subscriptions['/out'] = [_info('viz', 'std_msgs/msg/Float32', RELIABLE),
                                   _info('late', F64, LATCHED)]
    check.step()                       # /in
    assert len(lines) == 1 and lines[0].startswith('/in: QoS incompatible with publisher /can')
    check.step()                       # /out: a type and a QoS finding
    assert len(lines) == 3
    assert lines[1].startswith('/out: subscribed to as std_msgs/msg/Float32')
    assert lines[2].startswith('/out: QoS incompatible with subscriber /late (')
    for _ in range(6):
        check.step()
    assert len(lines) == 3             # nothing new
    graph.publishers['/in'] = []       # the offending publisher went
    check.step()
    check.step()
    assert check.findings['/in'] == ()
    graph.publishers['/in'] = [_info('can', F64, qos_profile_sensor_data)]
    check.step()                       # it is back: logged again
    assert len(lines) == 4 and lines[3] == lines[0]
