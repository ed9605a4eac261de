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


"""Surface test fixtures; the surface itself is the session's one build (test/conftest.py)."""

from hypoid_ros.paths import share_path
from hypoid_ros.surface.options import load_surface_options
import pytest


@pytest.fixture(scope='session')
def surface_options():
    return load_surface_options(share_path('config', 'surface.yaml'))
