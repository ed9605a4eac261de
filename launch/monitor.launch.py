# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Launch the hypoid_ros monitor node with its parameters file.

ros2 launch hypoid_ros monitor.launch.py [params_file:=<yaml>] [namespace:=<ns>]
    [use_sim_time:=true] [log_level:=info] [mcap:=true]

``mcap`` turns MCAP recording on or off (parameter ``mcap_enabled``); it overrides the value
in the params file, and is off unless given, like the shipped config/monitor.yaml.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def generate_launch_description():
    default_params = os.path.join(
        get_package_share_directory('hypoid_ros'), 'config', 'monitor.yaml')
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
            'mcap', default_value='false', choices=['true', 'false'],
            description='Record the monitor topics to MCAP (overrides mcap_enabled)'),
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
    ])
