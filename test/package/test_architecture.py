"""
The layer contract of docs/architecture.md holds: import-linter's contracts in setup.cfg.

Each folder of the package imports only the folders below it (cli on top, common at
the bottom), only ros and cli use rclpy and the ROS message packages, and no folder
has an import cycle between its modules. The contract is also shown to fail: an upward
import added to a copy of the package breaks it, naming the import.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from pathlib import Path
import shutil
import subprocess
import sys

import pytest

pytestmark = pytest.mark.linter

ROOT = Path(__file__).resolve().parents[2]
LINT = ('import sys; from importlinter.cli import lint_imports; '
        "sys.exit(lint_imports(config_filename='setup.cfg', no_cache=True, no_logo=True))")


def _lint(tree: Path):
    # import-linter puts its working directory first on sys.path: the tree given is analysed,
    # not the installed copy of the package.
    return subprocess.run([sys.executable, '-c', LINT], cwd=tree, capture_output=True,
                          text=True, timeout=300)


def test_layer_contract_holds():
    result = _lint(ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'Contracts: 3 kept, 0 broken.' in result.stdout, result.stdout


@pytest.mark.parametrize('where, upward, contract, named', [
    ('common/paths.py', 'import hypoid_ros.cli.analyze', 'Folders import only the layers',
     'hypoid_ros.common.paths -> hypoid_ros.cli.analyze'),
    ('monitor/trend.py', 'import rclpy', 'Only ros/ and cli/ use rclpy',
     'hypoid_ros.monitor.trend -> rclpy'),
    ('common/messages.py', 'import hypoid_ros.common.paths', 'No import cycles',
     'No cycles are allowed in hypoid_ros.common.'),
])
def test_layer_contract_refuses(tmp_path, where, upward, contract, named):
    shutil.copytree(ROOT / 'hypoid_ros', tmp_path / 'hypoid_ros',
                    ignore=shutil.ignore_patterns('__pycache__'))
    shutil.copy(ROOT / 'setup.cfg', tmp_path / 'setup.cfg')
    module = tmp_path / 'hypoid_ros' / where
    module.write_text(module.read_text(encoding='utf-8') + '\n' + upward + '  # noqa\n',
                      encoding='utf-8')
    if 'cycle' in contract:
        # A cycle needs the other direction too.
        paths = tmp_path / 'hypoid_ros' / 'common' / 'paths.py'
        paths.write_text(paths.read_text(encoding='utf-8') +
                         '\nimport hypoid_ros.common.messages  # noqa\n', encoding='utf-8')
    result = _lint(tmp_path)
    assert result.returncode == 1, result.stdout + result.stderr
    broken = result.stdout.split('Broken contracts', 1)[-1]
    assert contract in broken and named in broken, result.stdout
