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
Every source file carries the Apache-2.0 copyright header.

ament_copyright runs where it is installed (a ROS 2 install); it is not published on PyPI, so
elsewhere the same check (a copyright line and the Apache-2.0 notice in each file's leading
comment block) is made here.
"""

from pathlib import Path
import re

import pytest

pytestmark = pytest.mark.linter

ROOT = Path(__file__).resolve().parents[1]
SOURCE_DIRS = ('hypoid_ros', 'test', 'launch')
COPYRIGHT = re.compile(r'^# Copyright (\d{4}) The hypoid_ros Authors$')
NOTICE = 'Licensed under the Apache License, Version 2.0'


def _source_files():
    files = [ROOT / 'setup.py']
    for folder in SOURCE_DIRS:
        files.extend(sorted((ROOT / folder).rglob('*.py')))
    return [f for f in files if '__pycache__' not in f.parts]


def _leading_comment(path):
    lines = []
    for line in path.read_text(encoding='utf-8').splitlines():
        if not line.startswith('#'):
            break
        lines.append(line)
    return lines


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    try:
        from ament_copyright.main import main
    except ImportError:
        main = None
    if main is not None:
        assert main(argv=[str(ROOT / d) for d in SOURCE_DIRS]) == 0, 'Found errors'
    missing = []
    for path in _source_files():
        head = _leading_comment(path)
        if not head or not COPYRIGHT.match(head[0]) or not any(NOTICE in h for h in head):
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, 'Files without the Apache-2.0 header:\n' + '\n'.join(missing)


def test_license_file_is_apache_2():
    text = (ROOT / 'LICENSE').read_text(encoding='utf-8')
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
