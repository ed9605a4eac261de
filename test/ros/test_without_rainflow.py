"""
A broken install without the rainflow library: the node monitors, its damage off, saying why.

The child processes block the import of rainflow (as if pip never installed it). The node
still starts and judges samples; /diagnostics carries the fatigue-damage status as WARN
with the reason in one line; ``durability`` refuses in one line (exit 2), no traceback.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import subprocess
import sys

from hypoid_testing.env import REPO_ROOT, ros_env
import pytest

pytestmark = pytest.mark.process

BLOCK = "import sys; sys.modules['rainflow'] = None\n"
NODE = BLOCK + """
import rclpy
from rclpy.parameter import Parameter
from hypoid_ros.common.levels import Level
from hypoid_ros.ros.monitor_node import MonitorNode
from hypoid_testing.surface_double import SdofSurface
rclpy.init()
node = MonitorNode(surface=SdofSurface(), parameter_overrides=[
    Parameter('damage_state_directory', value=sys.argv[1])])
statuses = node.damage.statuses()
assert len(statuses) == 1 and statuses[0].level == Level.WARN, statuses
print(statuses[0].name, '|', statuses[0].message)
node.destroy_node()
rclpy.shutdown()
"""


def test_node_starts_with_its_damage_off_and_says_why(tmp_path):
    result = subprocess.run([sys.executable, '-c', NODE, str(tmp_path)], env=ros_env(),
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'fatigue damage' in result.stdout
    assert 'fatigue damage off: the Python package rainflow is not installed' in result.stdout
    assert 'Traceback' not in result.stderr
    assert not list(tmp_path.iterdir())          # nothing saved: no state without counting


def test_durability_refuses_in_one_line(tmp_path):
    code = BLOCK + 'from hypoid_ros.cli.durability import main\nsys.exit(main(sys.argv[1:]))'
    result = subprocess.run([sys.executable, '-c', code, str(REPO_ROOT / 'bags' / 'runup.mcap'),
                             '--output-dir', str(tmp_path), '--no-plot'], env=ros_env(),
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'rainflow is not installed' in lines[0], result.stderr
