"""
Launch the hypoid_ros monitor node with its parameters file.

ros2 launch hypoid_ros monitor.launch.py [params_file:=<yaml>] [namespace:=<ns>]
    [use_sim_time:=true] [log_level:=info] [mcap:=false]
    [publish_mesh_frame:=true mesh_frame_parent:=<frame> mesh_frame_x:=<m> ...]

``mcap`` turns MCAP recording on or off (parameter ``mcap_enabled``); it overrides the value
in the params file, and is on unless given, like the shipped config/monitor.yaml.

``pinion_mesh_force`` is expressed in the node's ``frame_id`` (default ``pinion_mesh``):
origin at the mean mesh point, x tangential, y radial, z along the pinion axis. Where a TF
tree exists, ``publish_mesh_frame:=true`` adds a tf2_ros static_transform_publisher from
``mesh_frame_parent`` to ``mesh_frame_id`` (translation in m, rotation in rad, REP-103);
``mesh_frame_id`` must then equal the node's ``frame_id``.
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

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

# Static transform of the mesh frame: launch argument, default, description.
MESH_FRAME_ARGUMENTS = (
    ('mesh_frame_parent', 'pinion_link', 'Parent frame of the mesh frame (e.g. the pinion '
     'carrier or the axle housing)'),
    ('mesh_frame_id', 'pinion_mesh', 'Child frame: the frame_id of pinion_mesh_force'),
    ('mesh_frame_x', '0.0', 'Mesh point in the parent frame, x [m]'),
    ('mesh_frame_y', '0.0', 'Mesh point in the parent frame, y [m]'),
    ('mesh_frame_z', '0.0', 'Mesh point in the parent frame, z [m]'),
    ('mesh_frame_roll', '0.0', 'Rotation of the mesh frame, roll [rad]'),
    ('mesh_frame_pitch', '0.0', 'Rotation of the mesh frame, pitch [rad]'),
    ('mesh_frame_yaw', '0.0', 'Rotation of the mesh frame, yaw [rad]'),
)


def _static_mesh_frame():
    arguments = []
    for option, name in (('--x', 'mesh_frame_x'), ('--y', 'mesh_frame_y'),
                         ('--z', 'mesh_frame_z'), ('--roll', 'mesh_frame_roll'),
                         ('--pitch', 'mesh_frame_pitch'), ('--yaw', 'mesh_frame_yaw'),
                         ('--frame-id', 'mesh_frame_parent'),
                         ('--child-frame-id', 'mesh_frame_id')):
        arguments += [option, LaunchConfiguration(name)]
    return Node(
        package='tf2_ros',
        executable='static_transform_publisher',
        name='hypoid_mesh_frame',
        namespace=LaunchConfiguration('namespace'),
        arguments=arguments,
        condition=IfCondition(LaunchConfiguration('publish_mesh_frame')),
        output='screen',
    )


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('hypoid_ros'), 'config', 'monitor.yaml')
    mesh_frame_arguments = [
        DeclareLaunchArgument(name, default_value=default, description=description)
        for name, default, description in MESH_FRAME_ARGUMENTS]
    return LaunchDescription([
        DeclareLaunchArgument(
            'params_file', default_value=default_params,
            description='Parameters file of the monitor node'),
        DeclareLaunchArgument(
            'namespace', default_value='',
            description='Namespace of the node and of its (relative) topics'),
        DeclareLaunchArgument(
            'use_sim_time', default_value='false',
            description='Follow /clock (replayed bags) instead of the system clock'),
        DeclareLaunchArgument(
            'log_level', default_value='info', description='Logger level of the node'),
        DeclareLaunchArgument(
            'mcap', default_value='true', choices=['true', 'false'],
            description='Record the monitor topics to MCAP (overrides mcap_enabled)'),
        DeclareLaunchArgument(
            'publish_mesh_frame', default_value='false',
            description='Publish a static transform mesh_frame_parent -> mesh_frame_id'),
        *mesh_frame_arguments,
        Node(
            package='hypoid_ros',
            executable='monitor',
            name='hypoid_monitor',
            namespace=LaunchConfiguration('namespace'),
            parameters=[
                LaunchConfiguration('params_file'),
                {'use_sim_time': ParameterValue(
                    LaunchConfiguration('use_sim_time'), value_type=bool),
                 'mcap_enabled': ParameterValue(LaunchConfiguration('mcap'), value_type=bool)},
            ],
            arguments=['--ros-args', '--log-level', LaunchConfiguration('log_level')],
            output='screen',
            emulate_tty=True,
        ),
        _static_mesh_frame(),
    ])
