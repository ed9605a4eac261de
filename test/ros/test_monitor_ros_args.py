"""monitor: ROS arguments or a params file that rcl refuses give one line and exit 2."""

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

import pytest

pytestmark = pytest.mark.process

ALIAS_BOMB = '\n'.join(
    ['/**:', '  ros__parameters:', '    a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]'] +
    ['    a{}: &a{} [{}]'.format(k, k, ', '.join(['*a{}'.format(k - 1)] * 9))
     for k in range(1, 9)] + ['    kv_warn: *a8']) + '\n'


@pytest.mark.parametrize('name,content,ros_args', [
    ('remap', None, ['-r', 'nonsense']),
    ('param', None, ['-p', 'kv_warn']),
    ('sim_time', None, ['-p', 'use_sim_time:=abc']),
    ('missing', None, ['--params-file', '/nonexistent/monitor.yaml']),
    ('broken', '/**:\n  ros__parameters:\n    kv_warn: [\n', None),
    ('bomb', ALIAS_BOMB, None),
])
def test_refused_ros_args_one_line_exit_2(tmp_path, name, content, ros_args):
    if content is not None:
        params = tmp_path / f'{name}.yaml'
        params.write_text(content)
        ros_args = ['--params-file', str(params)]
    result = subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
                             *ros_args], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('monitor: --ros-args: '), result.stderr
    assert 'Traceback' not in result.stderr and len(lines[0]) < 400
    if content is not None:
        assert str(params) in lines[0]
