"""
package.xml declares what the code imports, with rosdep keys that exist.

Always: every third-party and ROS import of the package (and its launch files) is an
``exec_depend`` and every import of the tests is a ``test_depend`` (or already an
``exec_depend``), found by scanning the sources with ``ast``. With a rosdistro snapshot
(``ROSDISTRO_DIR``: a checkout or a bare clone of github.com/ros/rosdistro), every key must
also resolve for ROS 2 Jazzy on Ubuntu Noble, the way ``rosdep install`` resolves it: a
package released in ``jazzy/distribution.yaml``, or a key of ``rosdep/base.yaml`` /
``rosdep/python.yaml`` with an Ubuntu (Noble) entry.
"""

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
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

import pytest
import yaml

pytestmark = pytest.mark.linter

ROOT = Path(__file__).resolve().parents[2]
UBUNTU_RELEASE = 'noble'
ROS_DISTRO = 'jazzy'

# Python module -> rosdep key, for modules whose key is not the module name.
ROSDEP_KEY_OF_MODULE = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'numba': 'python3-numba',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'pytest': 'python3-pytest',
    'rosbags': 'python3-rosbags-pip',
    'mcap_ros2': 'mcap-ros2-support',
    'tqdm': 'python3-tqdm',
}
# Modules without a rosdep key, installed by pip as README's "With a ROS 2 Jazzy install"
# says: mcap, and zstandard and lz4, which pip installs with it; rainflow and pyarrow
# (durability, Parquet outputs); distributed and the dask it installs (fleet analysis);
# zlib_ng (the bulk MCAP reader's chunk CRCs); importlinter (the layer contract's test).
PIP_ONLY = {'mcap': 'mcap', 'zstandard': 'mcap', 'lz4': 'mcap', 'rainflow': 'rainflow',
            'pyarrow': 'pyarrow', 'distributed': 'distributed', 'dask': 'distributed',
            'zlib_ng': 'zlib-ng', 'importlinter': 'import-linter'}


def declared():
    """Map of dependency kind (exec_depend, test_depend, ...) to its set of keys."""
    root = ElementTree.parse(ROOT / 'package.xml').getroot()
    kinds = {}
    for element in root:
        if element.tag.endswith('depend'):
            kinds.setdefault(element.tag, set()).add(element.text.strip())
    for key in kinds.pop('depend', set()):
        for kind in ('build_depend', 'exec_depend'):
            kinds.setdefault(kind, set()).add(key)
    return kinds


def imported_modules(files, local=()):
    """Top-level modules imported by ``files``, without the standard library and ``local``."""
    modules = {}
    for path in files:
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module]
            else:
                continue
            for name in names:
                top = name.split('.')[0]
                if top not in sys.stdlib_module_names and top not in local:
                    modules.setdefault(top, path.relative_to(ROOT))
    return modules


def runtime_imports():
    files = list((ROOT / 'hypoid_ros').rglob('*.py')) + list((ROOT / 'launch').glob('*.py'))
    return imported_modules(files, local={'hypoid_ros'})


def imports_of_tests():
    files = list((ROOT / 'test').rglob('*.py'))
    helpers = {f.parent.name for f in files if f.name == '__init__.py'}
    return imported_modules(files, local={'hypoid_ros'} | helpers | {f.stem for f in files})


def _missing(modules, allowed):
    return sorted('{} (imported by {}) needs {}'.format(m, where, ROSDEP_KEY_OF_MODULE.get(m, m))
                  for m, where in modules.items()
                  if m not in PIP_ONLY and ROSDEP_KEY_OF_MODULE.get(m, m) not in allowed)


def test_every_runtime_import_is_an_exec_depend():
    kinds = declared()
    modules = runtime_imports()
    assert {'rclpy', 'numpy', 'rcl_interfaces', 'mcap'} <= set(modules)  # the scan works
    assert _missing(modules, kinds.get('exec_depend', set())) == []


def test_every_test_import_is_a_test_or_exec_depend():
    kinds = declared()
    modules = imports_of_tests()
    assert {'pytest', 'rosbags', 'mcap_ros2', 'builtin_interfaces'} <= set(modules)
    allowed = kinds.get('test_depend', set()) | kinds.get('exec_depend', set())
    assert _missing(modules, allowed) == []


def test_pip_only_modules_are_in_the_readme_and_requirements():
    readme = (ROOT / 'README.md').read_text(encoding='utf-8')
    requirements = (ROOT / 'requirements.txt').read_text(encoding='utf-8').split()
    for package in set(PIP_ONLY.values()):
        pins = [line for line in requirements if line.startswith(package + '==')]
        assert len(pins) == 1
        assert 'pip install ' + pins[0] in readme


def _snapshot_reader():
    """Callable(relative path) -> text of the rosdistro snapshot, or None without one."""
    where = os.environ.get('ROSDISTRO_DIR')
    if not where:
        return None
    where = Path(where)
    if (where / 'rosdep' / 'base.yaml').is_file():
        return lambda relative: (where / relative).read_text(encoding='utf-8')
    if (where / 'HEAD').is_file():  # a bare clone
        return lambda relative: subprocess.run(
            ['git', '--git-dir', str(where), 'show', 'HEAD:' + relative], check=True,
            capture_output=True, text=True).stdout
    pytest.fail(f'ROSDISTRO_DIR={where} is neither a rosdistro checkout nor a bare clone')


def _released_packages(distribution):
    packages = set()
    for name, repository in distribution['repositories'].items():
        release = repository.get('release')
        if release:
            packages.update(release.get('packages', [name]))
    return packages


def _resolves_on_ubuntu(rule):
    """Whether a rosdep rule yields something to install on Ubuntu Noble."""
    if not isinstance(rule, dict) or 'ubuntu' not in rule:
        return False
    ubuntu = rule['ubuntu']
    if isinstance(ubuntu, dict) and not ({'pip', 'apt', 'packages'} & set(ubuntu)):
        ubuntu = ubuntu.get(UBUNTU_RELEASE, ubuntu.get('*'))
    if isinstance(ubuntu, dict):
        ubuntu = ubuntu.get('packages') or ubuntu.get('pip', {}).get('packages') or \
            ubuntu.get('apt', {}).get('packages')
    return bool(ubuntu)


def test_every_key_resolves_in_a_rosdistro_snapshot():
    read = _snapshot_reader()
    if read is None:
        pytest.skip('set ROSDISTRO_DIR to a rosdistro checkout or bare clone to run this')
    released = _released_packages(yaml.safe_load(read(f'{ROS_DISTRO}/distribution.yaml')))
    rules = {}
    for name in ('rosdep/base.yaml', 'rosdep/python.yaml'):
        rules.update(yaml.safe_load(read(name)))
    keys = set().union(*declared().values())
    unresolved = sorted(key for key in keys
                        if key not in released and not _resolves_on_ubuntu(rules.get(key)))
    assert unresolved == []
    # The check can fail: a key that rosdep does not know is caught.
    assert 'python3-mcap' not in released and not _resolves_on_ubuntu(rules.get('python3-mcap'))
