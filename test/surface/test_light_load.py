"""
The separating regime down to zero torque (docs/theory.md section 13.7).

At zero torque the only periodic state is the force-free orbit in the backlash; the
harmonic balance and the time integration (independent of each other, 13.5) show the
loaded solutions tending to it as T -> 0 at the main resonance.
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

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics import impact_timedomain as itd
from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.surface import nonlinear_nodes as nln, store
import numpy as np
import pytest

pytestmark = pytest.mark.unit

# The drive flank's main resonance: the mesh mode's second harmonic (theory 13.6).
RESONANCE_RAD_S = 8000.0 * math.pi / 30.0


@pytest.fixture(scope='module')
def analysis():
    return GearPairAnalysis(share_path('config', 'gear_pair.yaml'), warn=False)


def _oscillator(analysis, flank='drive'):
    model = analysis.model(flank)
    return itd.ImpactOscillator(model, analysis.excitation,
                                nl.mesh_law(model, analysis.config.backlash_m))


def test_the_teeth_can_float_in_the_backlash(analysis):
    # Peak-to-peak TE 2.4 um against 150 um of backlash.
    assert nl.unloaded_orbit_fits(analysis.excitation, analysis.config.backlash_m)
    assert not nl.unloaded_orbit_fits(analysis.excitation, 2.0e-6)


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_zero_torque_nodes_hold_the_force_free_orbit(example_surface, flank):
    table = example_surface.tables[flank]
    assert table.torques_n_m[0] == 0.0
    apart = table.force_min_n[:, 0] < 0.0
    # The linear solution separates at every turning speed without load.
    assert apart[1:].all()
    assert (table.validity[apart, 0] == nln.VALID_NONLINEAR).all()
    assert (table.solver[apart, 0] == nln.SOLVER_FREE_ORBIT).all()
    assert (table.nonlinear_force_max_n[apart, 0] == 0.0).all()
    assert (table.nonlinear_force_min_n[apart, 0] == 0.0).all()
    assert (table.separation_fraction[apart, 0] == 1.0).all()
    assert (table.impact[apart, 0] == nl.IMPACT_NONE).all()


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_force_free_orbit_against_time_integration(analysis, flank):
    """Shooting from rest without load settles on the orbit with no contact at all."""
    found = _oscillator(analysis, flank).periodic(RESONANCE_RAD_S, 0.0, rtol=1e-8, tol=1e-8)
    assert found.residual < 1e-8
    assert found.separation_fraction == 1.0
    assert found.impact == nl.IMPACT_SINGLE  # apart throughout: no drive-side contact
    assert np.abs(found.force_n).max() == 0.0


def test_light_load_harmonic_balance_against_time_integration(analysis):
    """
    At 0.1 and 0.3 N*m at the main resonance both methods find the same orbit.

    128 harmonics: the contacts last a few percent of the cycle. Tolerances: 1 % of F_max
    (the 13.6 case 4 limit) and 0.01 of the cycle apart (the time samples are 1/4096).
    The forces tend to the force-free orbit (F = 0) as T -> 0, while K_v = F_max / F_bar
    grows.
    """
    model = analysis.model('drive')
    law = nl.mesh_law(model, analysis.config.backlash_m)
    balance = nl.HarmonicBalance(model, analysis.excitation, law, harmonics=128,
                                 response=analysis.response('drive'))
    oscillator = itd.ImpactOscillator(model, analysis.excitation, law)
    peaks, kv = [], []
    # Continuation in torque from the force-free orbit, up.
    start = balance.free_orbit()
    for torque in (0.02, 0.05):
        start = balance.solve(RESONANCE_RAD_S, analysis.static_force(torque),
                              start=start).coefficients
    for torque in (0.1, 0.3):
        static = float(analysis.static_force(torque))
        hb = balance.solve(RESONANCE_RAD_S, static, start=start)
        start = hb.coefficients
        td = oscillator.periodic(RESONANCE_RAD_S, static, rtol=1e-8, tol=1e-8)
        assert hb.converged and td.residual < 1e-8
        assert hb.force_max_n == pytest.approx(td.force_max_n, rel=0.01)
        assert hb.separation_fraction == pytest.approx(td.separation_fraction, abs=0.01)
        assert hb.force_min_n < 0.0 and td.force_min_n < 0.0  # the dashpot pulls
        peaks.append(td.force_max_n)
        kv.append(td.force_max_n / static)
    assert peaks[0] < 0.5 * peaks[1]
    assert kv[0] > kv[1] > 1.0


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_queries_at_and_next_to_zero_torque(example_surface, flank):
    """
    Zero torque is the force-free orbit; under the lowest level its values, thinning out.

    At half the lowest level s_1 of both speed rows around the resonance: the peak and the
    minimum force of the level (the rows blended in speed), and half its part in contact.
    """
    table = example_surface.tables[flank]
    sign = 1.0 if flank == 'drive' else -1.0
    zero = example_surface.query(RESONANCE_RAD_S, 0.0)
    assert zero.validity == 'nonlinear'
    assert (zero.peak_force_n, zero.min_force_n, zero.separation_fraction) == (0.0, 0.0, 1.0)
    assert math.isnan(zero.kv)
    speeds = example_surface.speeds_rad_s
    i = int(np.searchsorted(speeds, RESONANCE_RAD_S)) - 1
    ws = (RESONANCE_RAD_S - speeds[i]) / (speeds[i + 1] - speeds[i])
    rows = slice(i, i + 2)
    s_1 = table.separating_levels[0]
    under = 0.5 * s_1 * table.separation_torque_n_m[rows].min()
    assert (table.level_validity[rows, 0] == nln.VALID_NONLINEAR).all()

    def blended(values):
        return (1.0 - ws) * values[i] + ws * values[i + 1]
    s = under / table.separation_torque_n_m[rows]
    contact = 1.0 - table.level_separation_fraction[rows, 0]
    light = example_surface.query(RESONANCE_RAD_S, sign * under)
    assert light.validity == 'nonlinear' and light.light_load
    assert light.peak_force_n == pytest.approx(blended(table.level_force_max_n[:, 0]), rel=1e-12)
    assert light.min_force_n == pytest.approx(blended(table.level_force_min_n[:, 0]), rel=1e-12,
                                              abs=1e-12)
    assert 1.0 - light.separation_fraction == pytest.approx(
        (1.0 - ws) * contact[0] * s[0] / s_1 + ws * contact[1] * s[1] / s_1, rel=1e-9)
    assert light.kv == pytest.approx(light.peak_force_n / light.static_force_n, rel=1e-12)
    arrays = example_surface.query_arrays([RESONANCE_RAD_S] * 2, [0.0, sign * under])
    assert arrays.validity.tolist() == [nln.VALID_NONLINEAR, nln.VALID_NONLINEAR]
    assert arrays.peak_force_n.tolist() == [0.0, light.peak_force_n]
    assert arrays.separation_fraction[1] == light.separation_fraction
    assert np.isnan(arrays.kv[0]) and arrays.kv[1] == light.kv


# Points of the light-load plateau (flank, rpm): at the main resonance and below it.
_PLATEAU_POINTS = (('drive', 8000.0), ('drive', 2000.0), ('coast', 8000.0), ('coast', 3500.0))


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_under_the_lowest_level_the_impacts_keep_their_peak_and_thin_out(
        analysis, example_surface, flank):
    """
    Under the lowest level the surface holds the marched motion's peak (theory 12.4).

    The motion from the contact start, marched 600 mesh periods (the statistics over the
    last 500: four to five times the build's window, so that the rattle's peak is the
    largest of many impacts), at a half and a quarter of the lowest level s_1. The peak:
    within max(35 %, 22 N) of the surface's (measured over s_1 .. s_1 / 8 at 2000-9000 rpm
    in windows of this length: the peak falls by up to 30 % - the held value is then
    above it - and scatters by 10-15 % from one window to the next; theory 12.4 gives the
    longer windows down to s_1 / 128); the part of the cycle in contact: within 0.02 of
    the cycle (the impacts carry F_bar, so for impacts of one shape their rate, and the
    time in contact, go as T; measured within 0.018 here, at 8000 rpm coast, where the
    contact thins out slower than that). The
    periodic orbit there tends to the force-free one (test above): the motion from contact
    is the larger, the one an alert is judged on.
    """
    table = example_surface.tables[flank]
    sign = 1.0 if flank == 'drive' else -1.0
    rpm = np.array([r for f, r in _PLATEAU_POINTS if f == flank])
    speeds = np.repeat(rpm * RPM_TO_RAD_S, 2)
    t_sep = np.interp(speeds, example_surface.speeds_rad_s, table.separation_torque_n_m)
    torques = t_sep * table.separating_levels[0] * np.tile([0.5, 0.25], rpm.size)
    run = nln.march_of(analysis, flank).run(speeds, analysis.static_force(torques), 600, 500)
    got = example_surface.query_arrays(speeds, sign * torques)
    assert run.finite.all() and (got.validity == nln.VALID_NONLINEAR).all()
    assert (np.abs(got.peak_force_n - run.force_max_n)
            <= np.maximum(0.35 * run.force_max_n, 22.0)).all(), (got.peak_force_n,
                                                                 run.force_max_n)
    np.testing.assert_allclose(got.separation_fraction, run.separation_fraction, atol=0.02)


def test_a_file_of_the_former_version_is_refused_as_stale(parts, write_parts, tmp_path):
    """
    Versions 7 and 8 are refused in one line by their version.

    Version 7 held no separating levels, version 8 no solver of record per level node (its
    nodes without a periodic solution were undefined, theory 13.9), version 9 no second
    steady motion (theory 12.4).
    """
    header, arrays = parts
    formers = {
        7: {k: v for k, v in arrays.items() if 'level' not in k},
        8: {k: v for k, v in arrays.items() if not k.endswith('level_solver')},
        9: {k: v for k, v in arrays.items()
            if 'two_motions' not in k and 'level_lower' not in k}}
    for version, former in formers.items():
        path = write_parts(tmp_path / 'former{}.npz'.format(version),
                           dict(header, format_version=version), former, fix_checksum=False)
        with pytest.raises(store.StaleSurfaceError) as error:
            store.load_surface(path)
        message = str(error.value)
        assert 'format version {}'.format(version) in message and '\n' not in message
