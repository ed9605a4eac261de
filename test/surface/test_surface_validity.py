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

"""Validity of surface nodes, nonlinear nodes, separation torque, band peaks (theory 12.4)."""

from hypoid_ros.dynamics import impact_timedomain as itd
from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.paths import share_path
from hypoid_ros.surface import nonlinear_nodes as nln
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def analysis():
    # The bundled gear pair, which the session's surface is built from.
    return GearPairAnalysis(share_path('config', 'gear_pair.yaml'), warn=False)


def _linear_min(analysis, flank, speed, torque):
    static = float(analysis.static_force(torque))
    harmonics = analysis.harmonics([speed], flank)
    return float(rsp.cycle_extrema(harmonics.coefficients([static]), static).minimum[0, 0])


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_separation_torque_is_where_the_linear_minimum_force_crosses_zero(
        example_surface, analysis, flank):
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    for i in (len(speeds) // 3, int(np.argmax(table.separation_torque_n_m)), len(speeds) - 1):
        t_sep = float(table.separation_torque_n_m[i])
        assert t_sep > 0.0
        assert _linear_min(analysis, flank, speeds[i], 1.001 * t_sep) >= 0.0
        assert _linear_min(analysis, flank, speeds[i], 0.999 * t_sep) < 0.0


def test_every_node_has_a_validity_and_separating_nodes_are_not_linear(example_surface):
    for table in example_surface.tables.values():
        codes = set(np.unique(table.validity).tolist())
        assert codes <= {nln.VALID_LINEAR, nln.VALID_NONLINEAR, nln.VALID_UNDEFINED}
        assert ((table.validity == nln.VALID_LINEAR) == (table.force_min_n >= 0.0)).all()
        # Zero torque (no static load, rattle) is never solved.
        zero = table.force_min_n[:, 0] < 0.0
        assert (table.validity[zero, 0] == nln.VALID_UNDEFINED).all()
        nonlinear = table.validity == nln.VALID_NONLINEAR
        assert nonlinear.any()
        linear = ~nonlinear
        assert (table.nonlinear_force_max_n[linear] == table.force_max_n[linear]).all()
        assert (table.separation_fraction[linear] == 0.0).all()


def test_a_nonlinear_node_against_time_integration(example_surface, analysis):
    """The stored nonlinear F_max of the most separated drive node, within 1 %."""
    table = example_surface.tables['drive']
    score = np.where(table.validity == nln.VALID_NONLINEAR, table.separation_fraction, -1.0)
    i, j = np.unravel_index(np.argmax(score), score.shape)
    assert table.separation_fraction[i, j] > 0.05
    speed = float(example_surface.speeds_rad_s[i])
    static = float(analysis.static_force(table.torques_n_m[j]))
    model = analysis.model('drive')
    law = nl.mesh_law(model, analysis.config.backlash_m)
    reference = itd.ImpactOscillator(model, analysis.excitation, law).periodic(speed, static)
    assert reference.residual < 1e-8
    assert table.nonlinear_force_max_n[i, j] == pytest.approx(reference.force_max_n, rel=0.01)
    assert table.separation_fraction[i, j] == pytest.approx(reference.separation_fraction,
                                                            abs=0.02)


def test_band_peaks_come_from_linear_valid_nodes_only(example_surface):
    speeds = example_surface.speeds_rad_s
    excluded_matters = False
    for c in example_surface.critical_speeds:
        # The critical's own half-power band, on its own flank's table.
        zeta = c.damping_ratio
        band = (speeds >= c.speed_rad_s * (1.0 - zeta)) & (speeds <= c.speed_rad_s * (1.0 + zeta))
        expected, with_invalid = 1.0, 1.0
        table = example_surface.tables[c.flank]
        valid, kv = table.loaded_kv()
        assert not np.isfinite(kv[~valid]).any()
        if valid[band].any():
            expected = max(expected, float(np.nanmax(kv[band])))
        static = table.static_force_per_torque * table.torques_n_m[1:]
        every = (np.maximum(table.force_max_n[band, 1:], -table.force_min_n[band, 1:])
                 / static)
        with_invalid = max(with_invalid, float(every.max()))
        assert c.kv_peak == pytest.approx(expected, rel=1e-12)
        excluded_matters |= with_invalid > c.kv_peak + 0.1
    # Separating nodes would have raised some band (the old 3.44 at 7876 rpm).
    assert excluded_matters
