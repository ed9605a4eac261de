"""
The measured-vibration feature end to end on the virtual rig's bags (docs/housing_vibration.md).

bags/rig_runup.mcap (drive, +200 N*m, 4500 -> 9500 rpm) and bags/rig_coastdown.mcap
(coast, -150 N*m, 9500 -> 4500 rpm) are read and tracked as ``analyze`` does, and the
results are held against what the rig truly put in (vibration.rig_truth: the true pair's
order amplitudes, critical speeds and modal damping; the housing mode at 2000 Hz):

- mesh-order amplitudes at 20 dB SNR: every block within the half-power band of a peak of
  the true cut within 3 %; away from resonance the blocks of each 500 rpm stretch average
  to the truth within 1 % (a single block carries the sensor noise, 1-2 % of these
  amplitudes: docs/vibration.md section 3), where that noise in the stretch's mean is a
  quarter of the tolerance or less (order 30 above about 7000 rpm is at the noise floor);
- the gear-pair mesh mode identified on orders 20 and 30 of both flanks, speeds within
  0.5 % and damping within 20 % of the true pair's;
- the housing mode left to the transfer path; the calibration's stiffness scale
  1.06 +- 0.01 and every identified critical speed within 0.5 % of the calibrated model's.

A golden test: the bags are generated (make_sample_bags --only rig_runup rig_coastdown).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import pathlib

from hypoid_ros.analysis.vibration_inputs import read_vibration_inputs, SpeedSource
from hypoid_ros.vibration.calibration import STIFFNESS
from hypoid_ros.vibration.records import SOURCE_GEAR, SOURCE_PATH
from hypoid_ros.vibration.rig_setup import COAST_DOWN, RigSetup, RUN_UP
from hypoid_ros.vibration.rig_truth import rig_truth
from hypoid_testing import groups
import numpy as np
import pytest

pytestmark = [pytest.mark.golden, groups.rig_calibration]

BAGS = pathlib.Path(__file__).resolve().parents[2] / 'bags'
RUNS = {'rig_runup.mcap': RUN_UP, 'rig_coastdown.mcap': COAST_DOWN}
SPEED = SpeedSource()   # /joint_states, joint pinion, by header stamp
STRETCH_RPM = 500.0
# A stretch is checked away from resonance where the sensor noise in its mean (one block's
# in-phase noise amplitude, docs/vibration.md section 3, over the root of its blocks) is at
# most this share of the 1 % tolerance: the check resolves 1 % at four standard errors.
NOISE_SHARE = 0.25


@pytest.fixture(scope='module')
def setup():
    """Return the rig's set-up the bags were made with (make_sample_bags: the defaults)."""
    return RigSetup()


@pytest.fixture(scope='module')
def runs(setup, rig_calibration):
    """
    Return {bag name: (VibrationResult, RigTruth, noise RMS [m/s^2])} of both rig bags.

    Each VibrationResult is the library's tracking of the bag (``run_vibration`` with the
    default tracking of the bundled pair, the speed by header stamp) as the session's
    ``calibrate`` of both bags computed it (test/analysis/conftest.py checks its call).
    """
    out = {}
    for name, result in zip(RUNS, rig_calibration.found.runs):
        inputs = read_vibration_inputs(str(BAGS / name), speed=SPEED)
        samples = np.concatenate([block.samples for block in inputs.blocks])
        # The rig's noise RMS is the run's signal RMS / 10^(SNR/20); the bag holds signal
        # and noise: rms^2 = signal^2 (1 + share), share = 10^(-SNR/10).
        share = 10.0 ** (-setup.snr_db / 10.0)
        noise = math.sqrt(float(np.mean(samples ** 2)) * share / (1.0 + share))
        out[name] = (result, rig_truth(setup, RUNS[name]), noise)
    return out


@pytest.fixture(scope='module')
def calibration(rig_calibration):
    """Return the calibration of the nominal pair to both rig bags (calibrate_bags)."""
    return rig_calibration.found.calibration


def _cut(result, truth, order):
    blocks = result.amplitudes
    speed = np.abs([b.speed_rpm for b in blocks])
    column = int(np.flatnonzero(np.isclose(blocks[0].orders, order))[0])
    measured = np.array([b.amplitude[column] for b in blocks])
    return speed, measured, truth.amplitude_at(order, speed)


def _at_peak(truth, order, speed):
    """Return the blocks inside the half-power band of a peak of the true cut of ``order``."""
    mesh_zeta = truth.mesh_mode[0].damping_ratio
    inside = np.zeros(len(speed), dtype=bool)
    for peak in truth.peaks:
        if peak.order == order:
            # A peak on a sloping background has no half-power points of its own: the
            # mode's damping gives its band.
            zeta = peak.damping_ratio if math.isfinite(peak.damping_ratio) else mesh_zeta
            inside |= np.abs(speed / peak.speed_rpm - 1.0) <= zeta
    return inside


def _block_noise(setup, result, noise_rms, speed):
    """Return one block's in-phase noise amplitude: sqrt(sigma^2 / (fs / 2) x 1.5 x df)."""
    df = speed / (60.0 * result.settings.revolutions_per_block)
    return np.sqrt(noise_rms ** 2 / (setup.sample_rate_hz / 2.0) * 1.5 * df)


@pytest.mark.parametrize('name', sorted(RUNS))
@pytest.mark.parametrize('order', (10.0, 20.0, 30.0))
def test_amplitudes_at_the_peaks_are_within_3_percent(runs, name, order):
    result, truth, _ = runs[name]
    speed, measured, true = _cut(result, truth, order)
    inside = _at_peak(truth, order, speed)
    assert inside.sum() >= 30
    error = np.abs(measured[inside] / true[inside] - 1.0)
    assert error.max() <= 0.03, (name, order, float(error.max()))


@pytest.mark.parametrize('name', sorted(RUNS))
@pytest.mark.parametrize('order', (10.0, 20.0, 30.0))
def test_amplitudes_away_from_resonance_average_to_within_1_percent(
        setup, runs, name, order):
    result, truth, noise = runs[name]
    speed, measured, true = _cut(result, truth, order)
    away = ~_at_peak(truth, order, speed)
    relative_noise = _block_noise(setup, result, noise, speed) / true
    stretch = np.floor(speed / STRETCH_RPM).astype(int)
    worst, stretches = 0.0, 0
    for k in np.unique(stretch[away]):
        mine = away & (stretch == k)
        # The noise of the stretch's mean must resolve the tolerance (NOISE_SHARE of it).
        if math.sqrt(np.mean(relative_noise[mine] ** 2) / mine.sum()) > NOISE_SHARE * 0.01:
            continue
        stretches += 1
        worst = max(worst, abs(float(np.mean(measured[mine] / true[mine])) - 1.0))
    # Orders 10 and 20 everywhere, order 30 below about 7000 rpm.
    assert stretches >= (2 if order == 30.0 else 9), stretches
    assert worst <= 0.01, (name, order, worst)


@pytest.mark.parametrize('name', sorted(RUNS))
def test_the_mesh_mode_is_identified_on_its_flank(runs, name):
    result, truth, _ = runs[name]
    assert result.flanks == (truth.flank,)
    assert truth.flank == ('drive' if name == 'rig_runup.mcap' else 'coast')
    for true in truth.mesh_mode:
        order = true.harmonic * result.settings.pinion_teeth
        found = [r for r in result.resonances if r.order == order and r.source == SOURCE_GEAR
                 and r.matched.mode_index == true.mode_index]
        assert len(found) == 1, (name, order)
        item = found[0]
        assert item.flank == truth.flank
        assert abs(item.speed_rpm / true.speed_rpm - 1.0) <= 0.005, (name, order)
        assert abs(item.damping_ratio / true.damping_ratio - 1.0) <= 0.20, (name, order)
        # With the housing path taken out of the cuts (order 20 sits on its falling tail)
        # the intervals hold the truth, not only the tolerance.
        assert item.speed_ci_rpm[0] <= true.speed_rpm <= item.speed_ci_rpm[1], (name, order)
        assert item.damping_ci[0] <= true.damping_ratio <= item.damping_ci[1], (name, order)


@pytest.mark.parametrize('name', sorted(RUNS))
def test_the_housing_mode_is_left_to_the_transfer_path(runs, name):
    result, truth, _ = runs[name]
    near = [r for r in result.resonances
            if abs(r.frequency_hz / truth.housing_mode_hz - 1.0) <= 0.005]
    assert near and all(r.source == SOURCE_PATH and r.matched is None for r in near)
    assert [r.order for r in near] == [20.0]


def test_calibration_recovers_the_stiffness_and_every_critical_speed(calibration):
    scale = calibration.parameters[STIFFNESS]
    assert scale.identifiable
    assert abs(scale.value - 1.06) <= 0.01, scale
    assert scale.ci_95[0] <= 1.06 <= scale.ci_95[1], scale
    # Both flanks, the mesh mode on orders 20 and 30 among them.
    pairs = {(c.resonance.flank, c.resonance.order) for c in calibration.comparisons}
    assert {('drive', 20.0), ('drive', 30.0), ('coast', 20.0), ('coast', 30.0)} <= pairs
    for item in calibration.comparisons:
        assert abs(item.shift_after_percent) <= 0.5, item
    # The housing mode went to the transfer path, not into the gear parameters.
    assert calibration.path.resonances
    assert abs(calibration.path.mode_hz / RigSetup().housing.mode_hz - 1.0) <= 0.005
