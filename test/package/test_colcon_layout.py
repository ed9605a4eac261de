"""colcon builds the package into the layout `ros2 run` and `ros2 launch` rely on."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import ast
import os
from pathlib import Path
import shutil
import subprocess
import sys
import sysconfig

import pytest

pytestmark = pytest.mark.process

ROOT = Path(__file__).resolve().parents[2]
PKG = 'hypoid_ros'
COPY_IGNORE = shutil.ignore_patterns(
    '.git', '.venv', 'build', 'install', 'log', '__pycache__', '*.egg-info', '.pytest_cache')


def console_scripts():
    """Read the executable names from setup.py without running it."""
    tree = ast.parse((ROOT / 'setup.py').read_text(encoding='utf-8'))
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == 'CONSOLE_SCRIPTS' for t in node.targets):
            return sorted(ast.literal_eval(node.value))
    raise AssertionError('setup.py has no CONSOLE_SCRIPTS')


@pytest.fixture(scope='module')
def colcon_install(tmp_path_factory):
    workspace = tmp_path_factory.mktemp('ws')
    shutil.copytree(ROOT, workspace / 'src' / PKG, ignore=COPY_IGNORE)
    colcon = Path(sys.executable).with_name('colcon')
    result = subprocess.run(
        [str(colcon), '--log-base', 'log', 'build', '--base-paths', 'src',
         '--build-base', 'build', '--install-base', 'install',
         '--event-handlers', 'console_direct-'],
        cwd=workspace, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return workspace / 'install'


def test_install_layout(colcon_install):
    prefix = colcon_install / PKG
    assert (prefix / 'share/ament_index/resource_index/packages' / PKG).is_file()
    share = prefix / 'share' / PKG
    assert (share / 'package.xml').is_file()
    assert any((share / 'config').glob('*.yaml'))
    assert (share / 'launch').is_dir()
    for name in console_scripts():
        exe = prefix / 'lib' / PKG / name
        assert exe.is_file() and os.access(exe, os.X_OK), f'missing executable {exe}'


def test_installed_executables_answer_help(colcon_install):
    prefix = colcon_install / PKG
    site = Path(sysconfig.get_path('purelib', vars={'base': str(prefix)}))
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(site), env.get('PYTHONPATH', '')])
    env['AMENT_PREFIX_PATH'] = os.pathsep.join([str(prefix), sys.prefix])
    for name in console_scripts():
        result = subprocess.run([str(prefix / 'lib' / PKG / name), '--help'], env=env,
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, f'{name} --help: {result.stdout}{result.stderr}'
        assert 'usage' in result.stdout.lower(), f'{name} --help printed no usage'
