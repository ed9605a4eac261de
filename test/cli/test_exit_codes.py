"""Bad gear pair files give one line naming the file and exit 2 (README, "Exit codes")."""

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

from hypoid_testing import groups
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = [pytest.mark.process, groups.no_dds]

BOMB = '\n'.join(['a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]'] +
                 ['a{}: &a{} [{}]'.format(k, k, ', '.join(['*a{}'.format(k - 1)] * 9))
                  for k in range(1, 9)] + ['pinion: *a8']) + '\n'
FILES = {
    'latin1.yaml': 'pinion:\n  label: Z\xfcrich\n'.encode('latin-1'),
    'image.yaml': b'\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR',
    'bomb.yaml': BOMB.encode(),
}
TOOLS = {
    'report': ['hypoid_ros.cli.report'],
    'build_surface': ['hypoid_ros.cli.build_surface', '-o', 'unused.npz'],
}


@pytest.mark.parametrize('tool', sorted(TOOLS))
@pytest.mark.parametrize('name', sorted(FILES))
def test_unreadable_gear_pair_file(tmp_path, tool, name):
    path = tmp_path / name
    path.write_bytes(FILES[name])
    module, *extra = TOOLS[tool]
    result = subprocess.run([sys.executable, '-m', module, str(path), *extra],
                            capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(tool + ': error: '), result.stderr
    assert str(path) in lines[0] and 'Traceback' not in result.stderr
    expected = 'refused' if name == 'bomb.yaml' else 'not a UTF-8 text file'
    assert expected in lines[0] and len(lines[0]) < 400
    assert not (tmp_path / 'unused.npz').exists()
