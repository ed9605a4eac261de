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

"""Shared fixtures: one surface of the example gear pair, built once per session."""

from pathlib import Path

from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.surface import store
from hypoid_ros.surface.options import load_surface_options
import pytest

ROOT = Path(__file__).resolve().parents[2]
GEAR_PAIR = ROOT / 'config' / 'gear_pair.yaml'
OPTIONS = ROOT / 'config' / 'surface.yaml'


@pytest.fixture(scope='session')
def surface_options():
    return load_surface_options(OPTIONS)


@pytest.fixture(scope='session')
def example_surface(surface_options):
    return store.build_for(load_gear_pair(GEAR_PAIR), surface_options)
