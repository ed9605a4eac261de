"""The node's states and logs say what is wrong with its inputs, over real DDS."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import threading

from diagnostic_msgs.msg import DiagnosticStatus
import pytest
from std_msgs.msg import Float32

pytestmark = pytest.mark.dds


class _Lines:
    """A logger that keeps the lines it is given, by level."""

    def __init__(self):
        self.lines = []
        self._lock = threading.Lock()

    def __getattr__(self, level):
        def log(text, **kwargs):
            with self._lock:
                self.lines.append((level, text))
        return log

    def snapshot(self):
        with self._lock:
            return list(self.lines)


def test_joint_missing_says_so(harness_factory):
    h = harness_factory(input_mode='joint_state', joint_name='pinion')
    for _ in range(3):
        h.send_joint_synced(['wheel', 'axle'], [1.0, 2.0], [5.0, 6.0])

    def missing():
        return [(level, state, message) for level, state, message in h.published_states()
                if state == 'joint_missing']
    got = h.wait_for(missing)
    assert got, h.published_states()
    level, _, message = got[0]
    assert level == DiagnosticStatus.STALE
    assert "joint 'pinion' missing" in message and 'wheel, axle' in message
    # From then on never reported as a stale or missing speed (before the first joint
    # state arrived the node was waiting for input, which was true).
    states = h.published_states()
    first = [s for _, s, _ in states].index('joint_missing')
    assert not any('speed' in m for _, _, m in states[first:]), states


@pytest.fixture
def other_participant():
    # A participant of its own: one participant cannot hold a topic in two types.
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    made = []

    def node(name, namespace):
        made.append(rclpy.create_node(name, namespace=namespace, context=context))
        return made[-1]
    yield node
    for n in made:
        n.destroy_node()
    context.try_shutdown()


def test_input_offered_in_another_type_is_logged_once(
        harness_factory, namespace, other_participant):
    h = harness_factory()
    lines = _Lines()
    h.node.get_logger = lambda: lines
    # The speed comes only as Float32: the probe's Float64 publisher goes.
    h.probe.destroy_publisher(h.probe.speed_pub)
    other_participant('float32_source', namespace).create_publisher(
        Float32, 'pinion_speed', 10)
    topic = h.node.inputs.speed_sub.topic_name

    def logged():
        return [text for level, text in lines.snapshot()
                if level == 'error' and text.startswith(f'{topic}:')]
    got = h.wait_for(logged)
    assert got, lines.snapshot()
    assert 'std_msgs/msg/Float64' in got[0] and 'std_msgs/msg/Float32' in got[0]
    # Once: later checks (every diagnostics period) find the same and say nothing more.
    diagnostics = len(h.probe.snapshot('diagnostics'))
    assert h.wait_for(lambda: len(h.probe.snapshot('diagnostics')) >= diagnostics + 3)
    assert len(logged()) == 1
    # The torque topic, offered in its own type, is not named.
    assert not any(h.node.inputs.torque_sub.topic_name in text for _, text in lines.snapshot()
                   if 'never matches' in text)


def test_subscriber_with_incompatible_qos_is_logged_once(
        harness_factory, namespace, other_participant):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    h = harness_factory()
    # The node's endpoints carry no default QoS event handlers (waitables at every
    # wake-up); the graph check reports instead.
    node = h.node
    for endpoint in [node.outputs.kv_pub, node.outputs.diag_pub, node.inputs.speed_sub,
                     node.inputs.torque_sub, node.damage.publisher]:
        assert endpoint is None or endpoint.event_handlers == [], endpoint.topic_name
    lines = _Lines()
    node.get_logger = lambda: lines
    # A subscriber asking for transient local durability of a volatile output never
    # matches.
    other_participant('latched_view', namespace).create_subscription(
        Float64, 'dynamic_load_factor', lambda msg: None,
        QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    topic = node.outputs.kv_pub.topic_name

    def logged():
        return [text for level, text in lines.snapshot()
                if level == 'error' and text.startswith(f'{topic}: QoS incompatible')]
    got = h.wait_for(logged)
    assert got, lines.snapshot()
    assert f'{namespace}/latched_view' in got[0] and 'transient local' in got[0], got
    # Once: the next rounds over every endpoint find the same and say nothing more.
    diagnostics = len(h.probe.snapshot('diagnostics'))
    assert h.wait_for(lambda: len(h.probe.snapshot('diagnostics')) >= diagnostics + 3)
    assert len(logged()) == 1
    # The probe's own subscribers match: no other topic of the namespace is named
    # (/diagnostics is shared with whatever else runs in the domain).
    others = [text for level, text in lines.snapshot()
              if level == 'error' and text.startswith(namespace) and not text.startswith(topic)]
    assert not others, others
