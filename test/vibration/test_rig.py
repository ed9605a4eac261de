"""The virtual rig: its synthesis against time integration, its truth, noise and tacho."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import math

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics import timedomain as td
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.vibration import tacho
from hypoid_ros.vibration.rig import coefficient_grid, rig_analysis, rig_run
from hypoid_ros.vibration.rig_setup import COAST_DOWN, RigSetup, RUN_UP
from hypoid_ros.vibration.rig_truth import rig_truth
import numpy as np
import pytest

pytestmark = pytest.mark.unit

SETUP = RigSetup()


@pytest.fixture(scope='module')
def runup():
    return rig_run(SETUP, RUN_UP)


@pytest.mark.parametrize('flank, torque, rpm', [('drive', 200.0, 8240.84),
                                                ('drive', 200.0, 6000.0),
                                                ('coast', -150.0, 8193.72)])
def test_bearing_force_synthesis_matches_time_integration(flank, torque, rpm):
    """Shooting in physical coordinates (own assembly) against the harmonic synthesis."""
    analysis = rig_analysis(SETUP)
    model = analysis.model(flank)
    force = float(analysis.static_force(torque))
    phase, forces, residual = td.periodic_bearing_forces(
        model, analysis.excitation, rpm * RPM_TO_RAD_S, force, samples=256)
    assert residual < 1e-8
    # All ten harmonics: the model's full bearing force, direction by direction.
    h = analysis.harmonics([rpm * RPM_TO_RAD_S], flank)
    total = h.bearing_te[0] + force * h.bearing_stiffness[0]
    n = np.arange(1, total.shape[0] + 1)
    synthesis = (total[..., None] * np.exp(1j * n[:, None, None, None] * phase)).real.sum(0)
    swing = np.ptp(forces, axis=-1)
    assert swing.min() > 1.0
    # The shooting solve at rtol 1e-10 agrees to ~1e-9 of the swing.
    assert np.abs(forces - synthesis).max(axis=-1) == pytest.approx(0.0, abs=1e-6 * swing.max())
    # The rig's sensed force: its harmonics, interpolated from the 2 rpm grid of a run.
    grid = coefficient_grid(SETUP, flank, torque, (4500.0, 9500.0))
    sensed = grid.at(rpm)
    order = np.arange(1, SETUP.mesh_harmonics + 1)
    bearing = sensed / SETUP.housing.response(rpm / 60.0 * grid.orders)
    rig = (bearing[:, None] * np.exp(1j * order[:, None] * phase)).real.sum(0)
    reference = (total[:SETUP.mesh_harmonics, 0, :] @ np.array(SETUP.sensor_weights))
    exact = (reference[:, None] * np.exp(1j * order[:, None] * phase)).real.sum(0)
    assert np.abs(rig - exact).max() <= 1e-4 * np.ptp(exact)
    measured = forces[0].T @ np.array(SETUP.sensor_weights)
    assert np.ptp(measured - exact) < 0.05 * np.ptp(measured)  # harmonics 6-10 are small


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_mesh_mode_moves_with_the_square_root_of_its_stiffness_share(flank):
    """
    Check the mesh mode's shift against Rayleigh's quotient.

    w^2 = (k_mesh e + rest) / m, so scaling the mesh stiffness by s multiplies
    the mesh mode's frequency by sqrt(1 + (s - 1) e), e its share of strain energy in the
    mesh (first order in s - 1; the second-order term, (s-1)^2 e (1-e) / 8, is 2e-5 here).
    """
    nominal = GearPairAnalysis(warn=False)
    before = nominal.critical_speeds((0, 10000), harmonics=(1, 2, 3), flank=flank)
    mode = max(before, key=lambda c: c.mesh_energy_fraction)
    truth = rig_truth(SETUP, RUN_UP if flank == 'drive' else COAST_DOWN)
    assert [c.harmonic for c in truth.mesh_mode] == [3, 2]
    for after in truth.mesh_mode:
        old = next(c for c in before if c.mode_index == mode.mode_index
                   and c.harmonic == after.harmonic)
        share = old.mesh_energy_fraction
        assert share > 0.9
        expected = math.sqrt(1.0 + (SETUP.mesh_stiffness_scale - 1.0) * share)
        assert after.speed_rpm / old.speed_rpm == pytest.approx(expected, rel=2e-4)
        # Not the trivial sqrt(1.06): the other springs hold 7 % of the energy.
        assert abs(after.speed_rpm / old.speed_rpm - math.sqrt(1.06)) > 1e-3
        # Damping: element dashpots scale with the damping ratio 0.04 / 0.05.
        assert after.damping_ratio == pytest.approx(old.damping_ratio * 0.8, rel=0.01)


def _lead_in_fit(run, profile, orders):
    """Least-squares sinusoids at given pinion orders over the steady lead-in."""
    rate = SETUP.sample_rate_hz
    count = int(profile.lead_in_s * rate)
    y = np.concatenate([b.samples for b in run.blocks])[:count]
    theta = profile.angle_rad(np.arange(count) / rate)
    design = np.column_stack([f(o * theta) for o in orders for f in (np.cos, np.sin)])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    residual = y - design @ coef
    amplitude = np.hypot(coef[0::2], coef[1::2])
    return amplitude, residual.std() * math.sqrt(count / (count - design.shape[1])), count


def test_snr_of_a_run_is_20_db(runup):
    """Noise from the residual of a fit over the steady lead-in; signal = total - noise."""
    orders = [o + d for o in (10, 20, 30, 40, 50) for d in (-1, 0, 1)]
    _, noise, _ = _lead_in_fit(runup, RUN_UP, orders)
    y = np.concatenate([b.samples for b in runup.blocks])
    snr = 10.0 * math.log10((np.mean(y ** 2) - noise ** 2) / noise ** 2)
    assert snr == pytest.approx(20.0, abs=0.2)
    assert runup.saturated == 0
    assert noise == pytest.approx(runup.noise_rms, rel=0.03)


def test_lead_in_holds_the_true_orders_and_sidebands(runup):
    truth = rig_truth(SETUP, RUN_UP)
    orders = [o + d for o in truth.orders for d in (-1, 0, 1)]
    amplitude, noise, count = _lead_in_fit(runup, RUN_UP, orders)
    # One amplitude's standard error from white noise: noise sqrt(2 / count).
    tolerance = 5.0 * noise * math.sqrt(2.0 / count)
    for k, order in enumerate(truth.orders):
        main = float(truth.amplitude_at(order, RUN_UP.start_rpm))
        assert amplitude[3 * k + 1] == pytest.approx(main, abs=tolerance + 1e-5 * main)
        side = 0.5 * SETUP.runout_modulation * main
        assert amplitude[3 * k] == pytest.approx(side, abs=tolerance)
        assert amplitude[3 * k + 2] == pytest.approx(side, abs=tolerance)


@pytest.mark.parametrize('profile', [RUN_UP, COAST_DOWN])
def test_tacho_speed_error_is_the_edge_jitter_over_the_window(profile):
    rng = np.random.default_rng(7)
    speed = tacho.tacho_speed(profile, 60, 1e-6, 100.0, rng)
    assert np.allclose(np.diff(speed.publish_s), 0.01)
    assert np.all(np.abs(speed.window_s - 0.01) < 60.0 / (60 * 4000.0))
    error = speed.speed_rpm - profile.speed_rpm(speed.stamp_s)
    sigma = math.sqrt(2.0) * 1e-6 / speed.window_s * speed.speed_rpm
    normalised = error / sigma
    # ~4000 samples, neighbours correlated by -1/2 (they share an edge): the std's own
    # spread is ~1.3 %; 8 % is six of it.
    assert normalised.std() == pytest.approx(1.0, abs=0.08)
    assert abs(normalised.mean()) < 0.05
    assert np.corrcoef(normalised[:-1], normalised[1:])[0, 1] == pytest.approx(-0.5, abs=0.06)
    # No edge lost: the speeds integrate to the counted angle.
    revolutions = np.sum(speed.speed_rpm / 60.0 * speed.window_s)
    assert revolutions == pytest.approx(round(revolutions * 60) / 60, abs=1e-9)


def test_run_is_deterministic_and_runs_differ(runup):
    again = rig_run(SETUP, RUN_UP)
    assert all(np.array_equal(a.samples, b.samples) for a, b in zip(runup.blocks, again.blocks))
    assert np.array_equal(runup.speed_rpm, again.speed_rpm)
    other = rig_run(dataclasses.replace(SETUP, seed=SETUP.seed + 1), RUN_UP)
    assert not np.array_equal(runup.blocks[0].samples, other.blocks[0].samples)
    stamps = [b.stamp_ns for b in runup.blocks]
    assert stamps[0] == 0 and np.all(np.diff(stamps) == 10_000_000)
    assert all(len(b.samples) == 200 and b.sample_rate_hz == 20000.0 for b in runup.blocks)
    assert all(np.array_equal(b.samples, b.samples.astype(np.float32)) for b in runup.blocks)
    assert np.all(runup.torque_n_m == 200.0)


@pytest.mark.parametrize('field, value', [('mesh_stiffness_scale', 0.0),
                                          ('damping_ratio', -0.1),
                                          ('sensor_weights', (1.0, 1.0, 0.0)),
                                          ('mesh_harmonics', 11),
                                          ('snr_db', float('nan')),
                                          ('tacho_pulses_per_rev', 0)])
def test_setup_refuses_a_bad_value_naming_the_field(field, value):
    with pytest.raises(ConfigError, match=field):
        dataclasses.replace(SETUP, **{field: value})


def test_harmonics_above_the_anti_alias_limit_are_refused():
    with pytest.raises(ConfigError, match='mesh_harmonics'):
        rig_run(dataclasses.replace(SETUP, mesh_harmonics=6), RUN_UP)


def test_the_docs_state_the_truth():
    """Check that docs/virtual_rig.md and bags/README.md carry the truth the rig computes."""
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[2]
    texts = [(root / name).read_text(encoding='utf-8')
             for name in ('docs/virtual_rig.md', 'bags/README.md')]
    for profile in (RUN_UP, COAST_DOWN):
        truth = rig_truth(SETUP, profile)
        for mode in truth.mesh_mode:
            for text in texts:
                assert f'{mode.speed_rpm:.2f} rpm' in text
                assert f'{mode.damping_ratio:.4f}' in text
        for text in texts:
            assert f'{truth.mesh_mode[0].frequency_hz:.1f} Hz' in text or \
                f'{truth.mesh_mode[1].frequency_hz:.1f} Hz' in text


@pytest.mark.parametrize('profile', [RUN_UP, COAST_DOWN])
def test_time_at_angle_inverts_the_angle(profile):
    t = np.linspace(0.0, profile.duration_s + 2.0, 2001)
    assert np.allclose(profile.time_at_angle(profile.angle_rad(t)), t, rtol=0, atol=1e-9)
    # The angle is the speed's integral (trapezoids on a fine grid).
    fine = np.linspace(0.0, profile.duration_s, 400001)
    integral = np.trapezoid(profile.speed_rpm(fine), fine) / 60.0 * 2.0 * math.pi
    assert float(profile.angle_rad(profile.duration_s)) == pytest.approx(integral, rel=1e-9)


def test_truth_is_not_extrapolated():
    truth = rig_truth(SETUP, RUN_UP)
    assert np.isnan(truth.amplitude_at(20, 4000.0))
    assert truth.amplitude_at(20, 6000.0) > 1.0
    with pytest.raises(ValueError, match='order 25'):
        truth.amplitude_at(25, 6000.0)
