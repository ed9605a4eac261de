"""
README's workspace route, followed with this machine's system Python.

Debian's and Ubuntu's system Python are externally managed (PEP 668): ``pip install`` outside
a virtual environment is refused. The route: a venv with ``--system-site-packages`` in the
workspace, the pip-only dependencies into it, ``python -m colcon build`` from it. Here the
ROS install that ``source /opt/ros/jazzy/setup.bash`` puts on PYTHONPATH is played by the
test environment's site-packages (ROS 2 Jazzy's wheels); the system Python and its venv are
the real ones. The built ``analyze`` must run from its own shebang.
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
import shutil
import subprocess
import sys
import sysconfig

import pytest

pytestmark = pytest.mark.process

ROOT = Path(__file__).resolve().parents[2]
SYSTEM_PYTHON = Path('/usr/bin/python3')
# What README's route installs with pip (the dependencies without a rosdep key).
PIP_ONLY = ('mcap', 'rainflow', 'pyarrow', 'distributed', 'zlib-ng')
# Left out of the workspace's copy of the repository: top-level folders of local runs.
LOCAL = ('.git', '.venv', 'build', 'install', 'log', 'analysis', 'out')


def _copy_ignore(folder, names):
    top = Path(folder) == ROOT
    return [n for n in names if (top and n in LOCAL) or n == '__pycache__' or
            n.endswith('.egg-info')]


def _externally_managed():
    marker = sysconfig.get_path('stdlib', vars={'installed_base': '/usr', 'base': '/usr'})
    return SYSTEM_PYTHON.exists() and (Path(marker) / 'EXTERNALLY-MANAGED').exists()


def _pins():
    wanted = {}
    for line in (ROOT / 'requirements.txt').read_text(encoding='utf-8').splitlines():
        name = line.split('==')[0].split('[')[0].strip()
        if name in PIP_ONLY:
            wanted[name] = line.strip()
    assert sorted(wanted) == sorted(PIP_ONLY)
    return list(wanted.values())


def _run(args, **kwargs):
    result = subprocess.run(args, capture_output=True, text=True, timeout=600, **kwargs)
    return result, result.stdout + result.stderr


@pytest.fixture(scope='module')
def ros_environment():
    """Return the environment of a shell that sourced the (wheel-installed) ROS 2 Jazzy."""
    env = dict(os.environ)
    env['PYTHONPATH'] = sysconfig.get_path('purelib')
    for name in ('VIRTUAL_ENV', 'PYTHONHOME'):
        env.pop(name, None)
    env['PATH'] = os.pathsep.join(p for p in env['PATH'].split(os.pathsep)
                                  if not p.startswith(sys.prefix))
    return env


def test_workspace_route_with_the_system_python(tmp_path, ros_environment):
    if not _externally_managed():
        pytest.fail(f'{SYSTEM_PYTHON} is not an externally managed Python: this test '
                    'follows the route of one')
    env = ros_environment
    # 1. The bare pip of the old route is refused.
    result, text = _run([str(SYSTEM_PYTHON), '-m', 'pip', 'install', '--dry-run',
                         '--no-deps', _pins()[1]], env=env)
    assert result.returncode != 0 and 'externally-managed-environment' in text, text
    # 2. The workspace venv, seeing the system's and ROS's packages, takes the pip-only ones.
    workspace = tmp_path / 'ws'
    shutil.copytree(ROOT, workspace / 'src' / 'hypoid_ros', ignore=_copy_ignore)
    venv = workspace / '.venv'
    result, text = _run([str(SYSTEM_PYTHON), '-m', 'venv', '--system-site-packages',
                         str(venv)], env=env)
    assert result.returncode == 0, text
    (venv / 'COLCON_IGNORE').touch()
    env = dict(env, VIRTUAL_ENV=str(venv), PATH=f'{venv / "bin"}{os.pathsep}{env["PATH"]}')
    python = venv / 'bin' / 'python'
    result, text = _run([str(python), '-m', 'pip', 'install', '--disable-pip-version-check',
                         *_pins()], env=env)
    assert result.returncode == 0, text
    # 3. colcon run by the venv's Python builds the package for that Python.
    result, text = _run([str(python), '-m', 'colcon', '--log-base', 'log', 'build',
                         '--packages-select', 'hypoid_ros', '--event-handlers',
                         'console_direct-'], cwd=workspace, env=env)
    assert result.returncode == 0, text
    prefix = workspace / 'install' / 'hypoid_ros'
    analyze = prefix / 'lib' / 'hypoid_ros' / 'analyze'
    shebang = analyze.read_text(encoding='utf-8').splitlines()[0]
    assert shebang.startswith(f'#!{venv}'), shebang
    # 4. A new shell: ROS and the workspace sourced, the venv not activated.
    site = sysconfig.get_path('purelib', vars={'base': str(prefix)})
    shell = dict(ros_environment, AMENT_PREFIX_PATH=str(prefix),
                 PYTHONPATH=os.pathsep.join([site, ros_environment['PYTHONPATH']]))
    out = tmp_path / 'out'
    result, text = _run([str(analyze), str(ROOT / 'bags' / 'runup.mcap'), '--output-dir',
                         str(out), '--no-plot', '--no-parquet'], env=shell, cwd=tmp_path)
    assert result.returncode == 0, text
    assert (out / 'runup_analysis.csv').is_file() and 'maximum K_v' in result.stdout
