"""
The monitor node's topics and message types, as a real node shows them in the ROS graph.

With test/package/test_public_interface.py (executables, options, parameters, file formats) this
lists the public interface: a reorganisation may move code, never drop a topic or change
a type. Names are relative to the node's namespace except /diagnostics; fatigue_damage is
there with damage_enabled (its default), the housing vibration's with vibration_enabled.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_testing.waiting import wait_for
import pytest

pytestmark = pytest.mark.dds

PUBLISHED = {
    'dynamic_load_factor': 'std_msgs/msg/Float64',
    'dynamic_mesh_force': 'std_msgs/msg/Float64',
    'pinion_mesh_force': 'geometry_msgs/msg/Vector3Stamped',
    'resonance_warning': 'diagnostic_msgs/msg/DiagnosticStatus',
    'fatigue_damage': 'std_msgs/msg/Float64MultiArray',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}
SUBSCRIBED = {
    'pinion_speed': 'std_msgs/msg/Float64',
    'pinion_torque': 'std_msgs/msg/Float64',
}
JOINT_SUBSCRIBED = {'joint_states': 'sensor_msgs/msg/JointState'}
# With vibration_enabled (off by default) and an imu_topic.
VIBRATION_PUBLISHED = {'vibration_orders': 'std_msgs/msg/Float64MultiArray'}
VIBRATION_SUBSCRIBED = {'housing_vibration': 'sensor_msgs/msg/LaserScan',
                        'housing_imu': 'sensor_msgs/msg/Imu'}


def _graph(h, listing, expected, namespace):
    """Return ({name: types} the probe sees for the expected names, {name: [type]})."""
    node, ns = h.node.get_name(), h.node.get_namespace()
    wanted = {(k if k.startswith('/') else f'{namespace}/{k}'): [v]
              for k, v in expected.items()}

    def now():
        return dict(getattr(h.probe, listing)(node, ns))
    # Discovery over DDS takes its time: wait until every expected name is there.
    wait_for(lambda: all(now().get(name) == kind for name, kind in wanted.items()))
    found = now()
    return {name: found.get(name) for name in wanted}, wanted


def test_topics_and_types(harness_factory, namespace, tmp_path):
    h = harness_factory(damage_state_directory=str(tmp_path))
    published, wanted = _graph(h, 'get_publisher_names_and_types_by_node', PUBLISHED,
                               namespace)
    assert published == wanted
    subscribed, wanted = _graph(h, 'get_subscriber_names_and_types_by_node', SUBSCRIBED,
                                namespace)
    assert subscribed == wanted


def test_joint_state_input(harness_factory, namespace, tmp_path):
    h = harness_factory(input_mode='joint_state', damage_state_directory=str(tmp_path))
    subscribed, wanted = _graph(h, 'get_subscriber_names_and_types_by_node',
                                JOINT_SUBSCRIBED, namespace)
    assert subscribed == wanted


def test_housing_vibration_topics(harness_factory, namespace, tmp_path):
    h = harness_factory(vibration_enabled=True, imu_topic='housing_imu',
                        damage_state_directory=str(tmp_path))
    published, wanted = _graph(h, 'get_publisher_names_and_types_by_node',
                               VIBRATION_PUBLISHED, namespace)
    assert published == wanted
    subscribed, wanted = _graph(h, 'get_subscriber_names_and_types_by_node',
                                VIBRATION_SUBSCRIBED, namespace)
    assert subscribed == wanted
