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

"""Test harness: every ROS process the suite starts stays on loopback in a private domain."""

import os
import sys
import tempfile

# Set before any test imports rclpy: DDS discovery reads these when a context starts, and
# subprocesses inherit them through os.environ.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 90))
# The interpreter's prefix is an ament prefix (message definitions, this package's share).
_prefixes = os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep)
if sys.prefix not in _prefixes:
    os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join([sys.prefix] + [p for p in _prefixes if p])
os.environ.setdefault('MPLBACKEND', 'Agg')
# The monitor node records into $ROS_HOME by default: never into the real home from tests.
os.environ['ROS_HOME'] = tempfile.mkdtemp(prefix='hypoid_ros_test_home_')
