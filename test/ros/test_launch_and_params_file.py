"""
The shipped params file and launch file.

launch / launch_ros are not installable here, so the launch file is compiled, its imports
checked against the launch_ros conventions, and generate_launch_description() run against
minimal stand-ins of the launch classes that record what they are given.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import ast
from dataclasses import fields
import os
import sys
import types

from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.params.vibration_config import VibrationConfig
import pytest
import yaml

pytestmark = pytest.mark.unit

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PARAMS = os.path.join(ROOT, 'config', 'monitor.yaml')
LAUNCH = os.path.join(ROOT, 'launch', 'monitor.launch.py')


def _params():
    with open(PARAMS) as f:
        doc = yaml.safe_load(f)
    assert list(doc) == ['/**']
    assert list(doc['/**']) == ['ros__parameters']
    return doc['/**']['ros__parameters']


def test_params_file_lists_every_parameter_with_its_type_and_default():
    params = _params()
    declared = {f.name: f for cls in (MonitorConfig, NodeConfig, VibrationConfig)
                for f in fields(cls)}
    assert set(params) == set(declared)
    for name, value in params.items():
        default = declared[name].default
        # rclpy types parameters strictly: a double written as 2 would be refused.
        assert type(value) is (list if isinstance(default, tuple) else type(default)), name
        assert (tuple(value) if isinstance(value, list) else value) == default, name
    monitor = MonitorConfig.from_mapping(
        {k: v for k, v in params.items() if k in {f.name for f in fields(MonitorConfig)}})
    assert monitor == MonitorConfig()


class _Recorder:
    """Stand-in for a launch action or substitution: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args = args
        self.kwargs = kwargs


@pytest.fixture
def launch_stubs(monkeypatch, tmp_path):
    made = {}
    for module, names in {
        'launch': ['LaunchDescription'],
        'launch.actions': ['DeclareLaunchArgument'],
        'launch.conditions': ['IfCondition'],
        'launch.substitutions': ['LaunchConfiguration'],
        'launch_ros': [],
        'launch_ros.actions': ['Node'],
        'launch_ros.parameter_descriptions': ['ParameterValue'],
    }.items():
        mod = types.ModuleType(module)
        for name in names:
            cls = type(name, (_Recorder,), {})
            setattr(mod, name, cls)
            made[name] = cls
        monkeypatch.setitem(sys.modules, module, mod)
    share = tmp_path / 'share' / 'hypoid_ros'
    packages = types.ModuleType('ament_index_python.packages')

    def get_package_share_directory(package):
        if package != 'hypoid_ros':
            raise LookupError(package)
        return str(share)
    packages.get_package_share_directory = get_package_share_directory
    monkeypatch.setitem(sys.modules, 'ament_index_python.packages', packages)
    return made, share


def test_launch_file_compiles_and_uses_launch_ros_conventions():
    with open(LAUNCH) as f:
        source = f.read()
    tree = ast.parse(source, LAUNCH)
    compile(tree, LAUNCH, 'exec')
    imports = {(n.module, a.name) for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
               for a in n.names}
    assert ('launch', 'LaunchDescription') in imports
    assert ('launch_ros.actions', 'Node') in imports
    assert ('ament_index_python.packages', 'get_package_share_directory') in imports
    funcs = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert 'generate_launch_description' in funcs


def test_launch_description_starts_the_monitor_with_the_shared_params(launch_stubs):
    made, share = launch_stubs
    namespace = {'__file__': LAUNCH, '__name__': 'monitor_launch'}
    with open(LAUNCH) as f:
        exec(compile(f.read(), LAUNCH, 'exec'), namespace)
    ld = namespace['generate_launch_description']()
    assert isinstance(ld, made['LaunchDescription'])
    (entities,) = ld.args
    args = {e.args[0] if e.args else e.kwargs['name']: e for e in entities
            if isinstance(e, made['DeclareLaunchArgument'])}
    assert args['params_file'].kwargs['default_value'] == str(share / 'config' / 'monitor.yaml')
    assert args['use_sim_time'].kwargs['default_value'] == 'false'
    (node,) = [e for e in entities if isinstance(e, made['Node']) and
               e.kwargs['package'] == 'hypoid_ros']
    kw = node.kwargs
    assert kw['package'] == 'hypoid_ros' and kw['executable'] == 'monitor'
    params = kw['parameters']
    assert isinstance(params[0], made['LaunchConfiguration'])
    assert params[0].args == ('params_file',)
    sim = params[1]['use_sim_time']
    assert isinstance(sim, made['ParameterValue']) and sim.kwargs['value_type'] is bool
    # The mcap argument switches recording, on unless given (as in the shipped params).
    assert args['mcap'].kwargs['default_value'] == 'true'
    assert args['mcap'].kwargs['choices'] == ['true', 'false']
    assert str(_params()['mcap_enabled']).lower() == args['mcap'].kwargs['default_value']
    recording = params[1]['mcap_enabled']
    assert isinstance(recording, made['ParameterValue'])
    assert recording.args[0].args == ('mcap',) and recording.kwargs['value_type'] is bool
    assert kw['namespace'].args == ('namespace',)


def test_launch_can_publish_the_mesh_frame_as_a_static_transform(launch_stubs):
    made, _ = launch_stubs
    namespace = {'__file__': LAUNCH, '__name__': 'monitor_launch'}
    with open(LAUNCH) as f:
        exec(compile(f.read(), LAUNCH, 'exec'), namespace)
    (entities,) = namespace['generate_launch_description']().args
    args = {e.args[0] if e.args else e.kwargs['name']: e for e in entities
            if isinstance(e, made['DeclareLaunchArgument'])}
    assert args['publish_mesh_frame'].kwargs['default_value'] == 'false'
    # The child frame defaults to the frame the node stamps pinion_mesh_force with.
    assert args['mesh_frame_id'].kwargs['default_value'] == NodeConfig().frame_id
    (tf,) = [e for e in entities if isinstance(e, made['Node']) and
             e.kwargs['package'] == 'tf2_ros']
    assert tf.kwargs['executable'] == 'static_transform_publisher'
    condition = tf.kwargs['condition']
    assert isinstance(condition, made['IfCondition'])
    assert condition.args[0].args == ('publish_mesh_frame',)
    options = tf.kwargs['arguments']
    pairs = dict(zip(options[::2], (a.args[0] for a in options[1::2])))
    assert pairs == {
        '--x': 'mesh_frame_x', '--y': 'mesh_frame_y', '--z': 'mesh_frame_z',
        '--roll': 'mesh_frame_roll', '--pitch': 'mesh_frame_pitch', '--yaw': 'mesh_frame_yaw',
        '--frame-id': 'mesh_frame_parent', '--child-frame-id': 'mesh_frame_id'}
    assert all(name in args for name in pairs.values())
