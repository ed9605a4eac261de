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


"""The ``ros_io`` fixture: the shared test helpers under the names the ros_io tests use."""

import types

from hypoid_testing import readers
from hypoid_testing.env import REPO_ROOT, ros_env
import pytest


@pytest.fixture
def ros_io():
    """Helpers: ros_env, read_with_mcap_ros2, read_with_rosbags, plain, repo_root."""
    return types.SimpleNamespace(ros_env=ros_env, read_with_mcap_ros2=readers.read_with_mcap_ros2,
                                 read_with_rosbags=readers.read_with_rosbags, plain=readers.plain,
                                 repo_root=REPO_ROOT)
