"""Fixtures of the durability tests: the bundled pair's damage model (surface: test/conftest)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_testing import durability_writer as writer
import pytest


@pytest.fixture(scope='module')
def model():
    """Return the damage model of the bundled gear pair (default reading)."""
    return writer.bundled_model()
