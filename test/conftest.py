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
Suite-wide set-up: the ROS environment, one surface build per session, test categories.

Every test carries one category marker (setup.cfg lists them): a test file without one
fails collection here, so ``-m unit`` always selects exactly the pure tests.
"""

from hypoid_testing.env import setup_process_environment
import pytest

# Before any test imports rclpy: DDS discovery reads these when a context starts, and
# subprocesses inherit them through os.environ.
setup_process_environment()

CATEGORIES = ('unit', 'dds', 'process', 'golden', 'linter', 'literature', 'benchmark')


def pytest_collection_modifyitems(config, items):
    missing = sorted({item.nodeid.split('::')[0] for item in items
                      if not any(item.get_closest_marker(c) for c in CATEGORIES)})
    if missing:
        raise pytest.UsageError(
            'test files without a category marker (one of ' + ', '.join(CATEGORIES) +
            '): ' + ', '.join(missing))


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
def coarse_surface():
    """Return a small Surface of the bundled gear pair (hypoid_testing.real_surface)."""
    from hypoid_testing.real_surface import build_coarse
    return build_coarse()
