"""
recover, replay, make_sample_bags and monitor refuse a bad command line in one line (exit 2).

The installed console scripts, as ``ros2 run`` starts them: a refused command line is one
line ``prog: error: ...`` on stderr with exit status 2 and nothing started; ``--help``
prints the usage on stdout and exits 0.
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
import subprocess
import sys

from hypoid_testing.env import ros_env
import pytest

pytestmark = pytest.mark.process

REFUSED = {
    'recover': (['--bogus', 'in.mcap'], 'unrecognized arguments: --bogus'),
    'replay': (['bag.mcap', '--rate', '0'], '--rate must be > 0'),
    'make_sample_bags': (['--only', 'nope'], "invalid choice: 'nope'"),
    'monitor': (['junk', '--ros-args', '-p', 'mcap_enabled:=false'],
                'unrecognized arguments: junk'),
}
HELP = {
    'recover': 'usage: recover',
    'replay': 'usage: replay',
    'make_sample_bags': 'usage: make_sample_bags',
    # The node's usage lists every parameter with its default.
    'monitor': 'mcap_enabled',
}


def _run(tool, args, cwd):
    script = os.path.join(os.path.dirname(sys.executable), tool)
    return subprocess.run([script, *args], capture_output=True, text=True, timeout=120,
                          cwd=cwd, env=ros_env())


@pytest.mark.parametrize('tool', sorted(REFUSED))
def test_a_refused_command_line_is_one_line_and_exit_2(tmp_path, tool):
    args, reason = REFUSED[tool]
    result = _run(tool, args, tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f'{tool}: error: '), result.stderr
    assert reason in lines[0] and 'Traceback' not in result.stderr
    assert result.stdout == '' and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize('tool', sorted(HELP))
def test_help_prints_the_usage_and_exits_0(tmp_path, tool):
    result = _run(tool, ['--help'], tmp_path)
    assert result.returncode == 0, result.stderr
    assert HELP[tool] in result.stdout and result.stderr == ''
    assert list(tmp_path.iterdir()) == []
