"""The marched nonlinear mesh against its references (docs/theory.md 13.9)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics.impact_timedomain import ImpactOscillator
from hypoid_ros.dynamics.marching import MeshMarch
from hypoid_ros.dynamics.response import cycle_extrema
from hypoid_ros.surface import nonlinear_nodes as nln
from hypoid_testing import groups
import numpy as np
import pytest

pytestmark = [pytest.mark.unit, groups.validation]

RPM = math.pi / 30.0
# The surface's tolerance of the separating nodes (options separating_tolerance_*): the
# marched nodes sit in the same tables as the harmonic balance's.
FRACTION, FORCE_N = 0.005, 22.0


def _separation_static(analysis, flank, speeds):
    """F_bar at the separation torque of each speed (theory 12.4)."""
    per_torque = float(analysis.static_force(1.0))
    harmonics = analysis.contact_harmonics(speeds, flank)
    return per_torque * nln.separation_torque(harmonics, per_torque)


def _march(analysis, flank, steps=64):
    return nln.march_of(analysis, flank) if steps == 64 else MeshMarch(
        analysis.model(flank), analysis.excitation,
        nl.mesh_law(analysis.model(flank), analysis.config.backlash_m), steps=steps)


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_march_keeps_the_contact_solution_where_contact_holds(analysis, flank):
    # Above T_sep the steady state is the contact solution of the physical law (13.8),
    # exact by Hill's method; the march starts on the linear orbit, not on it.
    speeds = np.array([3000.0, 8000.0, 9500.0]) * RPM
    static = 2.0 * _separation_static(analysis, flank, speeds)
    run = _march(analysis, flank).run(speeds, static, periods=150, window=50)
    harmonics = analysis.contact_harmonics(speeds, flank)
    exact = cycle_extrema(harmonics.te + static[:, None] * harmonics.stiffness, static)
    # 64 samples per cycle, the extremes refined by parabolas: 0.1 % of the force.
    np.testing.assert_allclose(run.force_max_n, exact.peak, rtol=2e-3)
    np.testing.assert_allclose(run.force_min_n, exact.minimum, rtol=2e-3)
    assert (run.separation_fraction == 0.0).all() and (run.impact == nl.IMPACT_NONE).all()
    assert run.periodic.all()


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_march_matches_the_harmonic_balance_where_the_teeth_separate(analysis, flank):
    speeds = np.array([8000.0, 8000.0, 8000.0, 3000.0, 9500.0]) * RPM
    fractions = np.array([0.3, 0.6, 0.9, 0.5, 0.5])
    static = fractions * _separation_static(analysis, flank, speeds)
    run = _march(analysis, flank).run(speeds, static, periods=300, window=50)
    balance = nln.balance_of(analysis, flank)
    for k, (speed, force) in enumerate(zip(speeds, static)):
        hb = balance.solve(speed, force)
        assert hb.converged and hb.separation_fraction > 0.05
        tolerance = max(FRACTION * hb.force_max_n, FORCE_N)
        assert abs(run.force_max_n[k] - hb.force_max_n) <= tolerance
        assert abs(run.force_min_n[k] - hb.force_min_n) <= tolerance
        assert run.separation_fraction[k] == pytest.approx(hb.separation_fraction, abs=0.01)
        assert run.impact[k] == hb.impact


def test_march_matches_the_event_resolved_shooting(analysis):
    # The independent assembly (13.5), every contact change located: 7999 rpm, 0.6 T_sep.
    speed, force = 7999.0 * RPM, 591.0
    model = analysis.model('drive')
    law = nl.mesh_law(model, analysis.config.backlash_m)
    shot = ImpactOscillator(model, analysis.excitation, law).periodic(speed, force)
    assert shot.residual < 1e-8
    coarse, fine = (_march(analysis, 'drive', steps).run(np.array([speed]), np.array([force]),
                                                         periods=300, window=50)
                    for steps in (64, 128))
    for run, relative in ((coarse, 0.003), (fine, 0.002)):
        assert run.force_max_n[0] == pytest.approx(shot.force_max_n, rel=relative)
        assert run.force_min_n[0] == pytest.approx(shot.force_min_n, abs=2.0)
        assert run.separation_fraction[0] == pytest.approx(shot.separation_fraction, abs=0.005)
        assert run.periodic[0]


def test_march_started_on_a_stable_orbit_stays_on_it(analysis):
    # 7999 rpm, 591 N (drive): the harmonic balance's orbit, the one the event-resolved
    # shooting finds (above). Started on it (each mode's steady response to the orbit's R),
    # the march is on the orbit from its first period on: ten periods periodic, at the
    # orbit's extremes; from the contact start the same ten periods are a transient.
    speed, force = np.array([7999.0 * RPM]), np.array([591.0])
    balance = nln.balance_of(analysis, 'drive')
    orbit = balance.solve(float(speed[0]), float(force[0]))
    assert orbit.converged and orbit.separation_fraction > 0.2
    harmonics = balance.remainder_harmonics(speed, force, orbit.coefficients[None])
    march = _march(analysis, 'drive')
    on = march.run(speed, force, periods=10, window=10, orbits=harmonics)
    off = march.run(speed, force, periods=10, window=10)
    assert on.periodic[0] and not off.periodic[0]
    tolerance = max(FRACTION * orbit.force_max_n, FORCE_N)
    assert abs(on.force_max_n[0] - orbit.force_max_n) <= tolerance
    assert abs(on.force_min_n[0] - orbit.force_min_n) <= tolerance
    assert on.separation_fraction[0] == pytest.approx(orbit.separation_fraction, abs=0.01)


def test_two_steady_motions_coexist_at_low_speed(analysis):
    # Drive, 600 rpm, 0.3 T_sep: the harmonic balance's orbit (45.8 N) is stable - the march
    # started on it settles periodic at it - and the motion from the contact start rattles
    # far above it (63.5 N). Measured with the event-resolved integration (13.5): started
    # on the shooting's orbit it keeps 45.0 N in each of 80 periods; from rest it rattles
    # with per-period peaks of 63 to 74 N.
    speed = np.array([600.0 * RPM])
    static = 0.3 * _separation_static(analysis, 'drive', speed)
    balance = nln.balance_of(analysis, 'drive')
    orbit = balance.solve(float(speed[0]), float(static[0]))
    assert orbit.converged
    harmonics = balance.remainder_harmonics(speed, static, orbit.coefficients[None])
    march = _march(analysis, 'drive')
    on = march.run(speed, static, periods=150, window=100, orbits=harmonics)
    rattle = march.run(speed, static, periods=150, window=100)
    assert on.periodic[0] and not rattle.periodic[0]
    assert on.force_max_n[0] == pytest.approx(orbit.force_max_n, rel=0.05)
    assert rattle.force_max_n[0] > 1.3 * on.force_max_n[0]


def test_long_run_statistics_where_no_periodic_solution_is_found(analysis):
    # Drive, 8000 rpm, 0.1 T_sep: the harmonic balance does not settle; the motion rattles
    # (runs of cycles apart, impacts). The window's extremes are statistics: 100 periods
    # against ten times as many, the part apart and the peak.
    speed = np.array([8000.0 * RPM])
    static = 0.1 * _separation_static(analysis, 'drive', speed)
    balance = nln.balance_of(analysis, 'drive')
    assert not balance.solve(float(speed[0]), float(static[0]), max_iterations=40).converged
    march = _march(analysis, 'drive')
    short = march.run(speed, static, periods=150, window=100)
    long = march.run(speed, static, periods=1050, window=1000)
    assert not long.periodic[0]
    assert long.separation_fraction[0] > 0.5
    assert short.force_max_n[0] == pytest.approx(long.force_max_n[0], rel=0.05)
    assert short.separation_fraction[0] == pytest.approx(long.separation_fraction[0], abs=0.03)
    # Rattle: impacts far above the static force, and a longer run can only see more.
    assert long.force_max_n[0] >= short.force_max_n[0] > 5.0 * static[0]


def _event_resolved_peaks(analysis, speed, static, settle, sampled, samples=256):
    """Per-period peaks of the event-resolved integration from rest (13.5, own assembly)."""
    model = analysis.model('drive')
    oscillator = ImpactOscillator(model, analysis.excitation,
                                  nl.mesh_law(model, analysis.config.backlash_m))
    rate = oscillator.z_p * speed
    times = 2.0 * math.pi / rate * np.arange(samples) / samples
    y = np.zeros(2 * oscillator.n)
    peaks = []
    for period in range(settle + sampled):
        dense = period >= settle
        y, _, pieces = oscillator.period(y, speed, static, 1e-8, False, dense=dense)
        for start, end, contact, solution in pieces:
            for t in times[(times >= start) & (times <= end)]:
                delta, velocity, s = oscillator._mesh(t, solution(t), rate, static)
                force = oscillator._state_force(contact, delta, velocity, s, static)
                peaks.append((period, force))
    by_period = {}
    for period, force in peaks:
        by_period[period] = max(force, by_period.get(period, -math.inf))
    return np.array(list(by_period.values()))


def test_march_at_low_speed_against_the_event_resolved_integration(analysis):
    # Drive, 3000 rpm, 0.3 T_sep: the harmonic balance and the shooting find a periodic
    # orbit of 283.8 N, but the motion does not settle on it. The integration from rest with
    # every contact change located (13.5) rattles with peaks of 229 to 307 N over its last
    # 30 periods; the march (256 steps per period here, the fastest mode's 24 per cycle)
    # gives the same motion's peak within 5 %.
    speed = np.array([3000.0 * RPM])
    static = 0.3 * _separation_static(analysis, 'drive', speed)
    march = _march(analysis, 'drive')
    assert march.steps_per_period(speed, march._poles(speed)[0])[0] == 256
    run = march.run(speed, static, periods=150, window=100)
    assert not run.periodic[0]
    peaks = _event_resolved_peaks(analysis, float(speed[0]), float(static[0]), 130, 30)
    assert peaks.max() > 1.05 * peaks.min()  # not periodic there either
    assert run.force_max_n[0] == pytest.approx(peaks.max(), rel=0.05)
    periodic = nln.balance_of(analysis, 'drive').solve(float(speed[0]), float(static[0]))
    assert periodic.converged and periodic.force_max_n < 0.95 * run.force_max_n[0]


def test_points_too_slow_for_the_mesh_mode_are_not_marched(analysis):
    # Below about 95 rpm the fastest mode would take more than 4096 steps per period.
    speeds = np.array([60.0, 150.0]) * RPM
    march = _march(analysis, 'drive')
    assert march.steps_per_period(speeds, march._poles(speeds)[0]).tolist() == [0, 4096]
    run = march.run(speeds, np.array([5.0, 5.0]), periods=150, window=100)
    assert run.finite.tolist() == [False, True]
    assert np.isnan(run.force_max_n[0]) and np.isfinite(run.force_max_n[1])


def test_a_window_without_the_steady_motion_gives_no_statistic(analysis):
    # Drive, 8000 rpm, 0.001 T_sep: started on the contact orbit, the teeth float in the
    # backlash for the whole window (the peak would be 0 < F_bar, while the steady motion's
    # mean force is F_bar): no statistic. At 0.0025 T_sep they touch again within it.
    speed = np.full(2, 8000.0 * RPM)
    static = np.array([0.001, 0.0025]) * _separation_static(analysis, 'drive', speed)
    run = _march(analysis, 'drive').run(speed, static, periods=150, window=100)
    assert run.finite.tolist() == [False, True]
    assert run.force_max_n[1] >= static[1]


def test_a_march_that_leaves_the_numbers_gives_no_statistic(analysis):
    # A point whose march meets a NaN (here in its static force) gives no statistic, so
    # that none can pass silently; the point beside it in the stack keeps its own.
    speed = np.full(2, 8000.0 * RPM)
    static = np.array([math.nan, 0.5]) * _separation_static(analysis, 'drive', speed)
    run = _march(analysis, 'drive').run(speed, static, periods=150, window=100)
    assert run.finite.tolist() == [False, True]
    assert run.force_max_n[1] >= static[1]
