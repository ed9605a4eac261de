"""
The rclpy-free params file reader takes what rclpy takes, and gives the node's verdict.

References: the parameter overrides of a real rclpy node started with ``--params-file``
(rcl's parser: node names, namespaces, wildcards, value types), rclpy's own
``parameter_dict_from_yaml_file`` on the files it reads alike, and the node's own
declaration of the monitor parameters (hypoid_ros.ros.parameters.declare_config).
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

from hypoid_ros.monitor.config import ConfigError, MonitorConfig
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.params.params_file import load_node_configs, node_parameters, ParamsFileError
from hypoid_ros.ros.parameters import declare_config
import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import parameter_dict_from_yaml_file, parameter_value_to_python

# rclpy nodes (DDS participants) are the reference.
pytestmark = pytest.mark.dds

NAME = 'hypoid_monitor'

# Node selection: exact names, namespaces written nested or in the name, wildcards, order.
SELECTION = {
    'plain': 'hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'slash': '/hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'all': '/**:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'all_then_node': ('/**:\n  ros__parameters:\n    kv_warn: 1.6\n    kv_error: 3.0\n'
                      'hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.7\n'),
    'node_then_all': ('hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.7\n'
                      '/**:\n  ros__parameters:\n    kv_warn: 1.6\n'),
    'nested_namespace': '/ns:\n  hypoid_monitor:\n    ros__parameters:\n      kv_warn: 1.6\n',
    'namespace_in_name': '/ns/hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'one_token': '/*/hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'root_token': '/*:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'any_namespace': '/**/hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'other_node': 'other:\n  ros__parameters:\n    kv_warn: 1.6\n',
    'stack': ('/**:\n  ros__parameters:\n    use_sim_time: true\n'
              'planner:\n  ros__parameters:\n    horizon: 4\n'
              '/ns:\n  hypoid_monitor:\n    ros__parameters:\n      decimation: 3\n'
              '  other:\n    ros__parameters:\n      decimation: 5\n'),
}

# Value types as rcl gives them (YAML 1.1 would read 1.0e4 as text, for one).
VALUES = ['1.0e4', '1e4', '1.0e+4', '2', '-2', '+3', '0x10', '010', '1_000', 'yes', 'on',
          'True', 'TRUE', 'tRue', 'No', 'off', '.inf', '-.inf', 'nan', '~', 'null', '2.',
          '.5', "'2'", '"true"', '!!str 3', '[1, 2]', '[a, b]', '[true, false]',
          '[1.5, 2.5]', 'abc', '12abc', '1e400', '99999999999999999999', '2026-01-01',
          '1,5', '|\n      block', '{x: 1, y: [2.5]}']


def _node_overrides(path, namespace):
    """Parameter overrides (name: value) of an rclpy node started with the params file."""
    context = Context()
    rclpy.init(args=['node', '--ros-args', '--params-file', str(path)], context=context)
    try:
        node = Node(NAME, namespace=namespace, context=context)
        try:
            return {name: parameter_value_to_python(p.to_parameter_msg().value)
                    for name, p in node._parameter_overrides.items()}
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def _same(a, b):
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def _assert_same(mine, theirs):
    assert sorted(mine) == sorted(theirs)
    for name, value in theirs.items():
        assert _same(mine[name], list(value) if not isinstance(value, str) and hasattr(
            value, '__len__') else value), (name, mine[name], value)


@pytest.mark.parametrize('namespace', ['/', '/ns'])
@pytest.mark.parametrize('case', sorted(SELECTION))
def test_selection_matches_an_rclpy_node(tmp_path, case, namespace):
    path = tmp_path / f'{case}.yaml'
    path.write_text(SELECTION[case])
    _assert_same(node_parameters(str(path), NAME, namespace),
                 _node_overrides(path, namespace))


def test_value_types_match_an_rclpy_node(tmp_path):
    text = 'hypoid_monitor:\n  ros__parameters:\n' + ''.join(
        f'    p{i}: {v}\n' for i, v in enumerate(VALUES))
    path = tmp_path / 'values.yaml'
    path.write_text(text)
    mine = node_parameters(str(path), NAME)
    _assert_same(mine, _node_overrides(path, '/'))
    assert mine['p0'] == 10000.0 and mine['p3'] == 2


@pytest.mark.parametrize('text', [
    'hypoid_monitor:\n  ros__parameters:\n    kv_warn: 1.6\n    decimation: 2\n',
    '/**:\n  ros__parameters:\n    kv_warn: 1.6\n    frame_id: gear\n    flag: true\n'
    'hypoid_monitor:\n  ros__parameters:\n    decimation: 4\n    mcap_topics: [a, b]\n',
    'hypoid_monitor:\n  ros__parameters:\n    group:\n      x: 2.5\n      y: on\n',
])
def test_matches_rclpy_parameter_dict_from_yaml_file(tmp_path, text):
    path = tmp_path / 'p.yaml'
    path.write_text(text)
    reference = parameter_dict_from_yaml_file(str(path), use_wildcard=True,
                                              target_nodes=[NAME])
    _assert_same(node_parameters(str(path), NAME),
                 {name: parameter_value_to_python(msg.value) for name, msg in
                  reference.items()})


def _node_verdict(path):
    """Return MonitorConfig and NodeConfig as the node declares them, or the refused field."""
    context = Context()
    rclpy.init(args=['node', '--ros-args', '--params-file', str(path)], context=context)
    try:
        node = Node(NAME, context=context)
        try:
            return declare_config(node, MonitorConfig), declare_config(node, NodeConfig)
        except ConfigError as exc:
            return exc.field_name
        finally:
            node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def _reader_verdict(path):
    try:
        monitor, node, _ = load_node_configs(str(path), NAME)
        return monitor, node
    except ConfigError as exc:
        return exc.field_name


@pytest.mark.parametrize('values,refused', [
    ('kv_warn: 1.6\n    speed_limit_rad_s: 1.0e4\n    decimation: 2\n', None),
    ('kv_warn: 2\n', 'kv_warn'),                     # an integer is no double
    ('speed_limit_rad_s: 10000\n', 'speed_limit_rad_s'),
    ('kv_warn: 1.0e4\n', 'kv_warn'),                 # a double, outside the range
    ('decimation: 2.0\n', 'decimation'),
    ('kv_warn: high\n', 'kv_warn'),
    ('speed_unit: 3\n', 'speed_unit'),
    ('allow_build: yes\n    mcap_topics: [pinion_speed]\n', None),
    ('kv_warn: 3.0\n    kv_error: 2.0\n', 'kv_error'),   # relation between fields
    ('unknown_key: 1\n    kv_error: 2.5\n', None),
])
def test_same_verdict_as_the_node(tmp_path, values, refused):
    path = tmp_path / 'verdict.yaml'
    path.write_text('/**:\n  ros__parameters:\n    ' + values)
    node, reader = _node_verdict(path), _reader_verdict(path)
    assert reader == node
    if refused is None:
        assert isinstance(reader, tuple)
    else:
        assert reader == refused


def test_unknown_keys_are_listed_not_refused(tmp_path):
    path = tmp_path / 'stack.yaml'
    path.write_text('/**:\n  ros__parameters:\n    use_sim_time: true\n    horizon: 4\n'
                    '    qos_overrides./diagnostics.publisher.depth: 5\n'
                    'hypoid_monitor:\n  ros__parameters:\n    kv_wran: 1.5\n')
    monitor, _, unknown = load_node_configs(str(path), NAME)
    assert unknown == ['horizon', 'kv_wran']
    assert monitor == MonitorConfig()


@pytest.mark.parametrize('text,fragment', [
    ('- 1\n- 2\n', 'mapping'),
    ('/**:\n  ros__parameters: [1, 2\n', 'not valid YAML'),
    ('/**:\n  ros__parameters: 3\n', 'no ros__parameters mapping'),
    ('/**:\n  ros__parameters:\n    p: [1.0, 2]\n', 'different types'),
])
def test_not_a_params_file(tmp_path, text, fragment):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ParamsFileError, match=fragment):
        node_parameters(str(path), NAME)
