"""
Suite-wide set-up: the ROS environment, one surface build per session, test categories.

Every test carries one category marker (setup.cfg lists them): a test file without one
fails collection here, so ``-m unit`` always selects exactly the pure tests.

The whole suite runs on two pytest-xdist workers with ``--dist loadgroup`` (run.sh): the
DDS and child-process tests form one group (``groups.ROS``, marked here; not the process
tests of a ``groups.no_dds`` module), so they run one after another on one worker as they
would alone, while the other worker takes the pure tests; the tests that share the most
expensive computations (the fresh surface build, the validation cases) carry
``groups.validation`` so that one worker computes them once; the linters form a group too;
the other tests of a module that share a module-scoped fixture form one group per module,
so that one worker makes the fixture (test/hypoid_testing/groups.py says why).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_testing import groups
from hypoid_testing.env import setup_process_environment
import pytest

# Before any test imports rclpy: DDS discovery reads these when a context starts, and
# subprocesses inherit them through os.environ.
setup_process_environment()

CATEGORIES = ('unit', 'dds', 'process', 'golden', 'linter', 'literature', 'benchmark')


def pytest_configure(config):
    # Registered here too: with `-p no:xdist` (--strict-markers) the marks must stay valid.
    config.addinivalue_line('markers', 'xdist_group(name): run on the same xdist worker')
    config.addinivalue_line('markers', 'no_dds: the child processes open no DDS participant '
                            '(test/hypoid_testing/groups.py)')


def pytest_collection_modifyitems(config, items):
    missing = sorted({item.nodeid.split('::')[0] for item in items
                      if not any(item.get_closest_marker(c) for c in CATEGORIES)})
    if missing:
        raise pytest.UsageError(
            'test files without a category marker (one of ' + ', '.join(CATEGORIES) +
            '): ' + ', '.join(missing))
    for item in items:
        if item.get_closest_marker('xdist_group'):
            continue
        if item.get_closest_marker('dds') or (
                item.get_closest_marker('process') and not item.get_closest_marker('no_dds')):
            item.add_marker(pytest.mark.xdist_group(groups.ROS))
        elif item.get_closest_marker('linter'):
            item.add_marker(pytest.mark.xdist_group(groups.LINTER))
        elif _uses_module_fixture(item):
            item.add_marker(pytest.mark.xdist_group(groups.module_group(item.nodeid)))


def _uses_module_fixture(item):
    """Whether ``item`` requests a fixture made once per module (or class)."""
    info = getattr(item, '_fixtureinfo', None)
    definitions = info.name2fixturedefs.values() if info is not None else ()
    return any(defs and defs[-1].scope in ('module', 'class') for defs in definitions)


@pytest.fixture(scope='session')
def real_surface(tmp_path_factory):
    """(path, Surface) of the bundled gear pair, built once per session."""
    from hypoid_testing.real_surface import build_once
    return build_once(tmp_path_factory.mktemp('surface'))


@pytest.fixture(scope='session')
def example_surface(real_surface):
    """Return the bundled gear pair's Surface (the session's one build)."""
    return real_surface[1]


@pytest.fixture(scope='session')
def surface(example_surface):
    """Return the bundled gear pair's Surface (the session's one build, as example_surface)."""
    return example_surface


@pytest.fixture(scope='session')
def analysis():
    """Return a GearPairAnalysis of the bundled gear pair (it caches its models and modes)."""
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    return GearPairAnalysis(warn=False)


@pytest.fixture(scope='session')
def safety():
    """Return the ToothSafety of the bundled gear pair's rating file."""
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.monitor.tooth_safety import ToothSafety
    return ToothSafety.from_file(share_path('config', 'rating', 'gear_pair_rating.yaml'))


@pytest.fixture(scope='session')
def coarse_surface():
    """Return a small Surface of the bundled gear pair (hypoid_testing.real_surface)."""
    from hypoid_testing.real_surface import build_coarse
    return build_coarse()


@pytest.fixture(scope='session')
def fresh_surface():
    """
    Return the bundled gear pair's surface as the code builds it now, built once per session.

    The slowest computation of the suite (a full build): the bundled-file golden and the
    validation report share it; their tests carry ``groups.validation``.
    """
    from hypoid_testing.real_surface import build_fresh
    return build_fresh()


@pytest.fixture
def ros_io():
    """Helpers: ros_env, read_with_mcap_ros2, read_with_rosbags, plain, repo_root."""
    import types
    from hypoid_testing import readers
    from hypoid_testing.env import REPO_ROOT, ros_env
    return types.SimpleNamespace(ros_env=ros_env, read_with_mcap_ros2=readers.read_with_mcap_ros2,
                                 read_with_rosbags=readers.read_with_rosbags, plain=readers.plain,
                                 repo_root=REPO_ROOT)
