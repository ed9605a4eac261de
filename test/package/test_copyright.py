"""
Every source file carries the Apache-2.0 notice where ament_copyright finds it.

ament_copyright (not on PyPI) reads the first comment block of a file, after any shebang,
coding line and blank lines (a module docstring before it is passed over), and takes a
``Copyright YEAR NAME`` line there followed by the whole Apache-2.0 file header, compared
with all whitespace collapsed. The files put their purpose first (the docstring) and the
notice after it, reflowed to the fewest lines. Where ament_copyright is installed (a ROS 2
install, or ``AMENT_COPYRIGHT_PATH`` naming a directory it was pip-installed into) it runs
itself; the same rule is checked here in any case.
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
from pathlib import Path
import re
import sys

import pytest

pytestmark = pytest.mark.linter

ROOT = Path(__file__).resolve().parents[2]
SOURCE_DIRS = ('hypoid_ros', 'test', 'launch')
COPYRIGHT = re.compile(r'^Copyright (\d{4}) The hypoid_ros Authors$')
# ament_copyright's template/apache2_header.txt after its {copyright} line.
APACHE_HEADER = (
    'Licensed under the Apache License, Version 2.0 (the "License"); you may not use this '
    'file except in compliance with the License. You may obtain a copy of the License at '
    'http://www.apache.org/licenses/LICENSE-2.0 Unless required by applicable law or agreed '
    'to in writing, software distributed under the License is distributed on an "AS IS" '
    'BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied. See '
    'the License for the specific language governing permissions and limitations under the '
    'License.')


def _source_files():
    files = [ROOT / 'setup.py']
    for folder in SOURCE_DIRS:
        files.extend(sorted((ROOT / folder).rglob('*.py')))
    return [f for f in files if '__pycache__' not in f.parts]


def first_comment_block(text):
    """Return the lines of the first ``#`` comment block, without the ``# `` (as ament's)."""
    lines = text.splitlines()
    i = 0
    while i < len(lines) and (lines[i].startswith('#!') or
                              re.match(r'#.*coding[:=]', lines[i])):
        i += 1
    while i < len(lines) and not lines[i].startswith('#'):
        i += 1
    block = []
    while i < len(lines) and lines[i].startswith('#'):
        block.append(lines[i][2:])
        i += 1
    return block


def header_problem(text):
    """Return what is wrong with a file's notice, or None."""
    block = first_comment_block(text)
    if not block or not COPYRIGHT.match(block[0]):
        return 'no "Copyright YEAR The hypoid_ros Authors" line opening its first comment block'
    if ' '.join(' '.join(block[1:]).split()) != APACHE_HEADER:
        return 'the Apache-2.0 file header does not follow the copyright line'
    return None


def _ament_copyright_main():
    where = os.environ.get('AMENT_COPYRIGHT_PATH')
    if where:
        sys.path.insert(0, where)
    try:
        from ament_copyright.main import main
    except ImportError:
        return None
    return main


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    problems = [f'{path.relative_to(ROOT)}: {problem}' for path in _source_files()
                for problem in [header_problem(path.read_text(encoding='utf-8'))] if problem]
    assert not problems, 'Files without the Apache-2.0 notice:\n' + '\n'.join(problems)


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright_by_ament_copyright():
    main = _ament_copyright_main()
    if main is None:
        pytest.skip('ament_copyright is not installed (a ROS 2 install, or set '
                    'AMENT_COPYRIGHT_PATH)')
    assert main(argv=[str(ROOT / d) for d in SOURCE_DIRS] + [str(ROOT / 'setup.py')]) == 0


def test_the_check_refuses_what_ament_copyright_refuses():
    good = '"""Purpose."""\n\n# Copyright 2026 The hypoid_ros Authors\n# ' + APACHE_HEADER
    assert header_problem(good) is None
    spdx = ('"""Purpose."""\n\n# Copyright 2026 The hypoid_ros Authors\n'
            '# SPDX-License-Identifier: Apache-2.0\n')
    assert 'Apache-2.0 file header' in header_problem(spdx)
    assert 'Copyright' in header_problem('"""Purpose."""\n\nimport os\n')
    # The notice must be in the first comment block: a comment before it hides it.
    hidden = ('"""Purpose."""\n\n# A remark.\n\n# Copyright 2026 The hypoid_ros Authors\n# ' +
              APACHE_HEADER)
    assert header_problem(hidden) is not None


def test_license_file_is_apache_2():
    text = (ROOT / 'LICENSE').read_text(encoding='utf-8')
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
