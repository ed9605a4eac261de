"""The housing path file the node reads: round trip, the rigid housing, refused fields."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.vibration.housing_path_file import (
    housing_path_path, HousingPathFileError, load_housing_path, write_housing_path)
from hypoid_ros.vibration.records import HousingPath
import pytest

pytestmark = pytest.mark.unit


@pytest.mark.parametrize('path', [HousingPath(0.1051234567, 2000.4567, 0.0302),
                                  HousingPath(0.2, math.inf, 0.0)])
def test_round_trip_at_full_precision(tmp_path, path):
    written = write_housing_path(tmp_path / 'h.yaml', path)
    assert load_housing_path(written) == path


def test_beside_the_calibrated_gear_pair():
    assert housing_path_path('/x/gear_pair.calibrated.yaml') == (
        '/x/gear_pair.calibrated.housing_path.yaml')


@pytest.mark.parametrize('text, field', [
    ('housing_path: {gain: 0.1, mode_hz: 2000.0, damping_ratio: 0.0}', 'damping_ratio'),
    ('housing_path: {gain: -1, mode_hz: 2000.0, damping_ratio: 0.03}', 'gain'),
    ('housing_path: {gain: 0.1, mode_hz: 0, damping_ratio: 0.03}', 'mode_hz'),
    ('housing_path: 3', 'housing_path'),
])
def test_a_bad_field_is_named(tmp_path, text, field):
    (tmp_path / 'h.yaml').write_text(text + '\n')
    with pytest.raises(HousingPathFileError, match=field):
        load_housing_path(tmp_path / 'h.yaml')
