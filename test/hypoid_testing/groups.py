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
The pytest-xdist groups of the suite (test/conftest.py explains how the suite is spread).

``ROS``: every DDS and child-process test (test/conftest.py marks them): one worker runs
them in turn. ``VALIDATION``: the tests that read the session's fresh surface build or the
validation cases (computed once per process by ``validation.linear.computed_once``), so
that one worker computes them once; mark such a test or module with ``validation``.
"""

import pytest

ROS = 'ros'
VALIDATION = 'validation'
validation = pytest.mark.xdist_group(VALIDATION)
