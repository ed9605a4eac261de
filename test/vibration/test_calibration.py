"""
Calibration against a synthetic truth: the pair with mesh stiffness x1.06 and damping 0.04.

The truth's own critical speeds and modal dampings (the mesh mode, mesh harmonics 2 and 3,
both flanks) are the identified resonances; calibrating the nominal pair to them must give
the truth back, leave a housing-path peak out of the gear parameters, say what is not
identifiable, and narrow the damping range around the truth (docs/calibration.md).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.vibration.calibration import calibrate, DAMPING, STIFFNESS, TE_SCALE
from hypoid_ros.vibration.damping_update import MIN_EFFECTIVE_SAMPLES, update_damping
from hypoid_testing.calibration_truth import (
    housing_resonance, nominal_config, TORQUES, TRUE_DAMPING, TRUE_PATH, TRUE_SCALE,
    TRUE_TE_SCALE, truth_config, truth_resonances, with_peak_amplitudes)
import numpy as np
import pytest

pytestmark = pytest.mark.unit

# Identified values off the truth by up to 1.5 standard deviations (fixed draws).
OFFSETS = [(0.8, -1.2), (-1.5, 0.6), (0.4, 1.1), (-0.7, -0.9)]


@pytest.fixture(scope='module')
def config():
    return nominal_config()


@pytest.fixture(scope='module')
def exact(config):
    return truth_resonances(config)


@pytest.fixture(scope='module')
def noisy(config):
    return truth_resonances(config, offsets=OFFSETS)


@pytest.fixture(scope='module')
def fitted(config, noisy):
    return calibrate(config, noisy)


def test_the_truth_has_four_mesh_mode_resonances(config, exact):
    # Mesh mode (13), harmonics 2 and 3, each flank: the resonances the rig shows.
    assert [(r.flank, r.matched.harmonic, r.matched.mode_index) for r in exact] == [
        ('drive', 3, 12), ('drive', 2, 12), ('coast', 3, 12), ('coast', 2, 12)]
    # sqrt of the mesh mode's stiffness share: 1.06 ** (0.93 / 2) = +2.7 %.
    assert all(2.6 < 100 * (r.speed_rpm / r.matched.speed_rpm - 1) < 2.9 for r in exact)


def test_exact_truth_is_recovered(config, exact):
    found = calibrate(config, exact)
    assert found.parameters[STIFFNESS].value == pytest.approx(TRUE_SCALE, rel=1e-6)
    assert found.parameters[DAMPING].value == pytest.approx(TRUE_DAMPING, rel=1e-6)
    assert found.chi_square < 1e-10 and found.degrees_of_freedom == 6


def test_noisy_identification_gives_the_scale_within_its_interval(fitted):
    scale = fitted.parameters[STIFFNESS]
    assert scale.value == pytest.approx(TRUE_SCALE, abs=0.01)
    assert scale.ci_95[0] < TRUE_SCALE < scale.ci_95[1]
    assert 0.001 < scale.ci_95[1] - scale.value < 0.01
    zeta = fitted.parameters[DAMPING]
    assert zeta.ci_95[0] < TRUE_DAMPING < zeta.ci_95[1]
    assert scale.identifiable and zeta.identifiable


def test_every_identified_critical_speed_is_within_half_a_percent_after(fitted):
    assert len(fitted.comparisons) == 4
    for item in fitted.comparisons:
        assert abs(item.shift_before_percent) > 2.5
        assert abs(item.shift_after_percent) < 0.5
        # The calibrated model's damping of the mode meets the identified one to its CI.
        low, high = item.resonance.damping_ci
        assert low < item.after.damping_ratio < high


def test_the_calibrated_model_is_the_truth(config, fitted):
    # An independent check: the calibrated pair's critical speeds against the truth's.
    truth = GearPairAnalysis(truth_config(config), warn=False)
    calibrated = GearPairAnalysis(fitted.config, warn=False)
    for flank in ('drive', 'coast'):
        want = truth.critical_speeds((0, 10000), (2, 3), flank, 0.5)
        got = calibrated.critical_speeds((0, 10000), (2, 3), flank, 0.5)
        assert [c.speed_rpm for c in got] == pytest.approx([c.speed_rpm for c in want],
                                                           rel=0.002)


def test_a_housing_path_peak_leaves_the_gear_parameters_alone(config, noisy, fitted):
    with_path = calibrate(config, noisy + [housing_resonance()])
    for name in (STIFFNESS, DAMPING):
        assert with_path.parameters[name].value == pytest.approx(
            fitted.parameters[name].value, rel=1e-12)
    assert len(with_path.comparisons) == 4
    path = with_path.path
    assert path.mode_hz == pytest.approx(2000.0, rel=1e-12)
    assert path.mode_ci_hz[0] < 2000.0 < path.mode_ci_hz[1]
    assert path.damping_ratio == pytest.approx(0.03, rel=1e-12)
    assert path.gain is None
    assert fitted.path.resonances == () and fitted.path.mode_hz == float('inf')


def test_te_scale_is_reported_unidentifiable(fitted):
    te = fitted.parameters[TE_SCALE]
    assert not te.identifiable and te.value == 1.0
    assert 'housing transfer gain' in te.note
    assert fitted.config.excitation == nominal_config().excitation


def test_one_resonance_still_separates_stiffness_and_damping(config, noisy):
    one = calibrate(config, noisy[1:2])
    assert one.degrees_of_freedom == 0
    ident = one.identifiability
    # Speed sees the stiffness, the width sees the damping: nearly orthogonal columns.
    assert abs(ident.correlation[0, 1]) < 0.1
    assert ident.condition_number < 100.0
    assert one.parameters[STIFFNESS].identifiable and one.parameters[DAMPING].identifiable
    assert one.parameters[STIFFNESS].value == pytest.approx(TRUE_SCALE, abs=0.01)
    assert abs(one.comparisons[0].shift_after_percent) < 1e-6


def test_damping_range_narrows_around_the_truth(fitted):
    update = fitted.damping_update
    lo, hi = fitted.config.uncertainty.damping_ratio_range
    assert (lo, hi) == update.posterior_range
    assert 0.02 <= lo < TRUE_DAMPING < hi <= 0.10
    assert hi - lo < 0.25 * (0.10 - 0.02)
    assert lo <= fitted.config.damping_ratio <= hi
    # The element reading's posterior mean (the nominal reading) sits at the truth.
    element = np.array([m == 'element' for m in update.damping_model])
    mean = (update.weight[element] @ update.damping_ratio[element]) / update.weight[
        element].sum()
    assert mean == pytest.approx(TRUE_DAMPING, abs=0.003)
    assert update.effective_samples > 5
    # What the dampings cannot see keeps its range.
    prior = nominal_config().uncertainty
    ranges = fitted.config.uncertainty
    assert ranges.te_scale_range == prior.te_scale_range
    assert ranges.te_phase_span_rad == prior.te_phase_span_rad
    assert ranges.damping_models == prior.damping_models


def test_a_posterior_the_samples_cannot_resolve_keeps_the_fitted_interval(fitted, exact):
    # Dampings identified to 0.1 %: their likelihood is narrower than one stratum of the
    # 256 samples, so one sample carries the weight; the range then holds the fit's own
    # interval rather than one stratum.
    sharp = [dataclasses.replace(r, damping_ci=(r.damping_ratio * 0.999,
                                                r.damping_ratio * 1.001)) for r in exact]
    interval = (0.0395, 0.0405)
    alone = update_damping(fitted.config, sharp)
    widened = update_damping(fitted.config, sharp, fitted_interval=interval)
    assert alone.effective_samples < MIN_EFFECTIVE_SAMPLES
    assert alone.posterior_range[1] - alone.posterior_range[0] < 0.001
    assert widened.posterior_range[0] <= interval[0] and widened.posterior_range[1] >= (
        interval[1])
    # With enough effective samples the posterior stands as it is.
    broad = update_damping(fitted.config, exact, fitted_interval=(0.0399, 0.0401))
    assert broad.effective_samples >= MIN_EFFECTIVE_SAMPLES
    assert broad.posterior_range == update_damping(fitted.config, exact).posterior_range


def test_a_resonance_calibration_cannot_use_is_refused_by_its_field(config, exact):
    bad = dataclasses.replace(exact[0], damping_ci=(0.05, 0.04))
    with pytest.raises(ConfigError, match=r'resonances\[1\]\.damping_ci'):
        calibrate(config, [exact[1], bad])
    with pytest.raises(ConfigError, match=r'resonances\[0\]\.matched'):
        calibrate(config, [dataclasses.replace(exact[0], matched=None)])
    with pytest.raises(ConfigError, match=r'resonances\[0\]\.speed_rpm'):
        calibrate(config, [dataclasses.replace(exact[0], speed_rpm=float('nan'))])


def test_only_path_peaks_leave_the_pair_as_it_was(config):
    found = calibrate(config, [housing_resonance()])
    assert not found.parameters[STIFFNESS].identifiable
    assert found.config.mesh_stiffness_n_per_m == config.mesh_stiffness_n_per_m
    assert found.config.uncertainty == config.uncertainty
    assert found.path.mode_hz == pytest.approx(2000.0)


def test_a_known_housing_gain_makes_the_te_scale_identifiable(config, noisy, fitted):
    resonances = with_peak_amplitudes(config, noisy) + [housing_resonance()]
    found = calibrate(config, resonances, transfer_gain=TRUE_PATH.gain, torques_n_m=TORQUES)
    te = found.parameters[TE_SCALE]
    assert te.identifiable
    # The peak of the cut against the model's amplitude at its critical speed: within 2 %.
    assert te.value == pytest.approx(TRUE_TE_SCALE, rel=0.02)
    assert te.ci_95[0] < TRUE_TE_SCALE < te.ci_95[1]
    # The amplitudes hardly move the speed-and-width parameters.
    assert found.parameters[STIFFNESS].value == pytest.approx(
        fitted.parameters[STIFFNESS].value, abs=1e-3)
    assert found.config.excitation.te_amplitude_m == pytest.approx(
        [te.value * v for v in config.excitation.te_amplitude_m], rel=1e-12)
    assert found.identifiability.names == (STIFFNESS, DAMPING, TE_SCALE)
    with pytest.raises(ConfigError, match='torques_n_m'):
        calibrate(config, resonances, transfer_gain=0.02, torques_n_m={'drive': 200.0})
    with pytest.raises(ConfigError, match=r'resonances\[0\]\.peak_amplitude'):
        calibrate(config, [dataclasses.replace(resonances[0], peak_amplitude=float('nan'))],
                  transfer_gain=0.02, torques_n_m=TORQUES)
