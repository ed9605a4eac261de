"""K_v bounds over the assumed ranges (docs/theory.md section 14)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics import config as cfg
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics import uncertainty as unc
from hypoid_ros.validation import uncertainty as checks
import numpy as np
import pytest
import yaml

pytestmark = pytest.mark.unit

# The report's table speeds (rpm) and torque (N*m); the checks add resonant speeds.
REPORT_RPM = (1000.0, 2000.0, 5000.0, 8000.0, 10000.0)
TORQUE_N_M = 100.0


def _speeds(analysis):
    critical = analysis.critical_speeds((0.0, 10000.0), flank='drive',
                                        min_mesh_energy_fraction=0.01)
    rpm = np.concatenate([REPORT_RPM, [c.speed_rpm for c in critical], [0.0]])
    return np.sort(rpm) * RPM


def _static(analysis):
    return float(analysis.static_force(1.0)) * np.linspace(0.0, 500.0, 9)


def test_collapsed_ranges_give_the_nominal(analysis):
    assert checks.collapsed_deviation(analysis, _speeds(analysis), _static(analysis)) <= 1e-12
    pair = checks.collapsed(analysis)
    kv, bounds = unc.kv_bounds(pair, np.asarray(REPORT_RPM) * RPM, TORQUE_N_M)
    np.testing.assert_allclose(bounds, np.broadcast_to(kv, bounds.shape), rtol=1e-12, atol=0.0)


def test_direct_response_equals_the_diagonalised_one(analysis):
    speeds = _speeds(analysis)
    model = analysis.model('drive')
    omega = speeds[:, None] * analysis.pinion_teeth * analysis.excitation.orders[None, :]
    direct = unc.DirectResponse(model, speeds)
    modal = rsp.frequency_response(model, speeds)
    g = modal.mesh_receptance(omega)
    np.testing.assert_allclose(direct.mesh_receptance(omega), g, rtol=1e-9,
                               atol=1e-9 * np.abs(g).max())
    b = modal.bearing_receptance(omega)
    np.testing.assert_allclose(direct.bearing_receptance(omega), b, rtol=1e-9,
                               atol=1e-9 * np.abs(b).max())


@pytest.mark.parametrize('row', [3, 29, 50])
def test_superposition_equals_a_direct_solve_of_the_sample(analysis, row):
    """A sample's harmonics from the superposition equal the sample solved on its own."""
    error, within = checks.superposition_error(analysis, _speeds(analysis), _static(analysis),
                                               row)
    assert error <= 1e-9
    # Its extremes on 32 phases are within the phase-sampling bound of the refined ones.
    assert within


def test_percentiles_are_ordered(analysis):
    speeds, static = _speeds(analysis), _static(analysis)
    nominal, extrema = checks.nominal_grid(analysis, speeds, static)
    found = unc.BoundsSolver(analysis, 64, 8, 32).bounds(
        'drive', speeds, static, nominal, extrema.peak, extrema.minimum)
    for table in (found.force_max_n, found.peak_abs_n):
        assert np.all(np.diff(table, axis=0) >= 0.0)
    assert np.all((found.separating >= 0.0) & (found.separating <= 1.0))


def test_design_covers_the_ranges(analysis):
    ranges = analysis.config.uncertainty
    design = unc.sample_design(ranges, 10, 64, 8)
    assert design.count == 64
    lo, hi = ranges.damping_ratio_range
    levels = lo + (np.arange(8) + 0.5) * (hi - lo) / 8
    # Latin hypercube: every damping stratum holds N / levels samples.
    values, counts = np.unique(design.damping_ratio, return_counts=True)
    np.testing.assert_allclose(values, levels, rtol=1e-12)
    assert set(counts.tolist()) == {8}
    assert set(design.damping_model) == set(ranges.damping_models)
    scale = np.abs(design.te_factor)
    assert np.all((scale >= ranges.te_scale_range[0]) & (scale <= ranges.te_scale_range[1]))
    # Each harmonic's phase stratified over the full turn: one sample per 1/64 of it.
    phase = np.mod(np.angle(design.te_factor), 2.0 * np.pi)
    strata = np.floor(phase / (2.0 * np.pi) * 64).astype(int)
    for n in range(10):
        assert sorted(strata[:, n].tolist()) == list(range(64))


def test_p95_of_64_samples_against_1024(analysis):
    """
    Convergence of the P95 (theory 14.4): 64 samples against 1024 with 32 damping levels.

    The 64-sample P95 must sit, in the 1024-sample distribution, at a quantile the P95 of
    64 independent draws reaches with 99 % probability (its rank follows a Beta law);
    sampling error, not a bias, separates them.
    """
    ranks, (low, high) = checks.p95_rank(analysis, _speeds(analysis)[1:],
                                         analysis.static_force(TORQUE_N_M))
    assert np.all((ranks >= low) & (ranks <= high)), ranks


@pytest.fixture(scope='module')
def raw():
    with open(cfg.default_config_path(), encoding='utf-8') as stream:
        return yaml.safe_load(stream)


@pytest.mark.parametrize('key, value, field', [
    ('damping_ratio_range', [0.06, 0.1], 'damping_ratio_range'),
    ('damping_ratio_range', [0.02], 'damping_ratio_range'),
    ('damping_models', ['modal'], 'damping_models'),
    ('damping_models', ['element', 'element'], 'damping_models'),
    ('transmission_error_scale_range', [1.1, 2.0], 'transmission_error_scale_range'),
    ('te_stiffness_phase_span_deg', 400.0, 'te_stiffness_phase_span_deg'),
    ('typo', 1.0, 'typo'),
])
def test_bad_ranges_name_the_field(raw, key, value, field):
    data = copy.deepcopy(raw)
    data['assumed']['uncertainty'][key] = value
    with pytest.raises(ConfigError, match='assumed.uncertainty.' + field):
        cfg.gear_pair_from_dict(data, source='test.yaml')
