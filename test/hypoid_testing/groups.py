"""
The pytest-xdist groups of the suite (test/conftest.py explains how the suite is spread).

``ROS``: every DDS test and every child-process test whose children may open a DDS
participant (test/conftest.py marks them): one worker runs them in turn. A module whose
child processes are command-line tools that never start rclpy (analyze, build_surface,
fleet, the durability tools, ...) carries ``no_dds``: its process tests are spread over the
workers like the pure tests. ``VALIDATION``: the tests that read the session's fresh
surface build or the validation cases (computed once per process by
``validation.linear.computed_once``), so that one worker computes them once; mark such a
test or module with ``validation``. ``RIG_CALIBRATION``: the tests that share the
session's one ``calibrate`` of the rig bags (test/analysis/conftest.py). ``module_group``:
the tests of a module that request one of its module-scoped fixtures (test/conftest.py
groups them): handed out one by one, each worker would make the fixture again. ``LINTER``:
the linters (test/conftest.py marks them); they read the whole tree, flake8 is the longest
single test: as a group they are handed out before the single tests instead of last, where
they would be the run's tail (xdist hands out larger groups first, single tests in
collection order).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import pytest

ROS = 'ros'
LINTER = 'linter'
no_dds = pytest.mark.no_dds
VALIDATION = 'validation'
validation = pytest.mark.xdist_group(VALIDATION)
RIG_CALIBRATION = 'rig_calibration'
rig_calibration = pytest.mark.xdist_group(RIG_CALIBRATION)


def module_group(nodeid: str) -> str:
    """Return the group of the tests of ``nodeid``'s module that share its module fixtures."""
    return 'module:' + nodeid.split('::', 1)[0]
