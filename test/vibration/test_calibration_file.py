"""The calibrated gear pair file: the original line for line but the fitted values."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import shutil

from hypoid_ros.dynamics.config import default_config_path, load_gear_pair
from hypoid_ros.vibration.calibrated_file import calibrated_path, write_calibrated
from hypoid_ros.vibration.calibration import calibrate, DAMPING, STIFFNESS
from hypoid_testing.calibration_truth import housing_resonance, nominal_config
from hypoid_testing.calibration_truth import truth_resonances
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def calibration():
    config = nominal_config()
    return calibrate(config, truth_resonances(config, flanks=('drive',), harmonics=(2,))
                     + [housing_resonance()])


def test_the_calibrated_file_round_trips(tmp_path, calibration):
    original = tmp_path / 'gear_pair.yaml'
    shutil.copy(default_config_path(), original)
    written = write_calibrated(calibration, original)
    assert written == calibrated_path(original) == str(tmp_path / 'gear_pair.calibrated.yaml')
    loaded = load_gear_pair(written)
    scale = calibration.parameters[STIFFNESS].value
    assert loaded.mesh_stiffness_n_per_m == pytest.approx(5.0e8 * scale, rel=1e-7)
    assert loaded.damping_ratio == pytest.approx(calibration.parameters[DAMPING].value,
                                                 rel=1e-5)
    assert loaded.uncertainty.damping_ratio_range == pytest.approx(
        calibration.damping_update.posterior_range, rel=1e-5)
    # Everything else as it was: the same pair but the three values.
    before = load_gear_pair(original)
    assert loaded.pinion == before.pinion and loaded.excitation == before.excitation
    assert loaded.uncertainty.te_scale_range == before.uncertainty.te_scale_range
    # The original's lines (comments too) are kept; the header says what was fitted.
    text = open(written, encoding='utf-8').read()
    body = open(original, encoding='utf-8').read().splitlines()
    lines = text.splitlines()
    changed = [line for line in body if line not in lines]
    assert [line.split(':')[0].strip() for line in changed] == [
        'mesh_stiffness_N_per_m', 'damping_ratio', 'damping_ratio_range']
    assert '# ASSUMPTIONS' in text and lines[0].startswith('# Calibrated gear pair')
    assert 'drive order 20' in text and '2000.0 Hz' in text
    assert 'transmission_error_um (factor): unchanged' in text
