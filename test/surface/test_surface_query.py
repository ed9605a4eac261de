"""Surface queries: scalar and array agree, edge cases have defined answers, NaN only as K_v."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.surface.sample import (
    FLANK_COAST, FLANK_DRIVE, FLANK_NONE, STATUS_BEYOND_RANGE, STATUS_INVALID, STATUS_OK,
    STATUS_OUT_OF_RANGE)
from hypoid_ros.surface.sample import (
    VALIDITY_LINEAR, VALIDITY_NONLINEAR, VALIDITY_UNDEFINED)
from hypoid_ros.surface.table import FLANK_OF_CODE, STATUS_OF_CODE, VALIDITY_NAMES
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _numbers(sample):
    return (sample.kv, sample.peak_force_n, sample.min_force_n, sample.static_force_n,
            sample.mesh_frequency_hz) + tuple(sample.pinion_force_n)


def test_scalar_query_equals_array_query(example_surface):
    rng = np.random.default_rng(7)
    speeds = rng.uniform(-1100.0, 1100.0, 2000)
    torques = rng.uniform(-900.0, 1100.0, 2000)
    # Around the mesh mode's second harmonic, at torques where the teeth separate.
    speeds[5:400] = rng.uniform(780.0, 880.0, 395)
    torques[5:400] = rng.uniform(-25.0, 35.0, 395)
    speeds[:5] = [0.0, 0.0, 0.0, 500.0, -500.0]
    torques[:5] = [0.0, 10.0, -10.0, 0.0, 0.0]
    result = example_surface.query_arrays(speeds, torques)
    # Samples on nodes with two steady motions among them (theory 12.4).
    assert result.two_motions.sum() > 20
    for k in range(len(speeds)):
        sample = example_surface.query(speeds[k], torques[k])
        assert sample.status == STATUS_OF_CODE[result.status[k]]
        assert sample.flank == FLANK_OF_CODE[result.flank[k]]
        assert sample.kv == pytest.approx(result.kv[k], rel=1e-12, abs=1e-12, nan_ok=True)
        assert sample.kv_p95 == pytest.approx(result.kv_p95[k], rel=1e-12, abs=1e-12,
                                              nan_ok=True)
        assert sample.peak_force_p95_n == pytest.approx(result.peak_force_p95_n[k],
                                                        rel=1e-12, abs=1e-9)
        assert sample.validity == VALIDITY_NAMES[result.validity[k]]
        assert sample.separation_fraction == pytest.approx(result.separation_fraction[k],
                                                           abs=1e-12)
        assert sample.impact == result.impact[k]
        assert sample.two_motions == bool(result.two_motions[k])
        assert sample.min_force_n == pytest.approx(result.min_force_n[k], rel=1e-12,
                                                   abs=1e-9)
        assert sample.light_load == bool(result.light_load[k])
        assert sample.contact_loss == bool(result.contact_loss[k])
        nearest = sample.nearest_critical
        index = result.nearest_critical[k]
        assert nearest == (example_surface.critical_speeds[index] if index >= 0 else None)


def test_array_query_without_its_optional_parts(example_surface):
    """Leaving out the nearest critical and the P95 figures changes no other field."""
    rng = np.random.default_rng(8)
    speeds = rng.uniform(-1100.0, 1100.0, 3000)
    # Beyond the torque range too (the bound of theory 12.5 sets the P95 figures there).
    torques = rng.uniform(-1500.0, 2500.0, 3000)
    speeds[:600] = rng.uniform(780.0, 880.0, 600)
    torques[:600] = rng.uniform(-25.0, 35.0, 600)
    whole = example_surface.query_arrays(speeds, torques)
    part = example_surface.query_arrays(speeds, torques, nearest=False, bounds=False)
    assert part.nearest_critical is None
    assert part.kv_p95 is None and part.peak_force_p95_n is None
    assert (whole.status == STATUS_OF_CODE.index(STATUS_BEYOND_RANGE)).any()
    for name in whole.__dataclass_fields__:
        if name not in ('nearest_critical', 'kv_p95', 'peak_force_p95_n'):
            np.testing.assert_array_equal(getattr(part, name), getattr(whole, name),
                                          err_msg=name)


def test_p95_at_the_nodes_and_where_the_teeth_separate(example_surface):
    """The P95 at a node is its table value over the reference; nonlinear: the nominal."""
    table = example_surface.tables['drive']
    speeds, torques = example_surface.speeds_rad_s, table.torques_n_m
    valid, kv_p95 = table.loaded_kv(2)
    for i, j in zip(*np.nonzero(valid)):
        if i % 97 or j == len(torques) - 1 or i == len(speeds) - 1:
            continue
        sample = example_surface.query(speeds[i], torques[j])
        if sample.validity != 'linear':
            continue
        assert sample.kv_p95 == pytest.approx(kv_p95[i, j], rel=1e-12)
        assert sample.peak_force_p95_n == table.peak_abs_bounds_n[2, i, j]
    rng = np.random.default_rng(11)
    result = example_surface.query_arrays(rng.uniform(780.0, 880.0, 400),
                                          rng.uniform(1.0, 35.0, 400))
    nonlinear = result.validity == VALIDITY_NAMES.index('nonlinear')
    assert nonlinear.any()
    assert np.array_equal(result.kv_p95[nonlinear], result.kv[nonlinear])


def test_critical_speeds_of_both_flanks_with_their_own_damping(example_surface):
    criticals = example_surface.critical_speeds
    assert {c.flank for c in criticals} == {FLANK_DRIVE, FLANK_COAST}
    assert all(0.0 < c.damping_ratio < 0.2 for c in criticals)
    # Each mode its own band: the mesh mode is damped about three times the pinion support.
    ratios = [c.damping_ratio for c in criticals]
    assert max(ratios) > 2.5 * min(ratios)
    assert example_surface.zeta == pytest.approx(min(ratios), rel=0.05)
    # The nearest critical of a query belongs to the loaded flank (zero torque: drive).
    rng = np.random.default_rng(3)
    for speed, torque in zip(rng.uniform(-1000.0, 1000.0, 300), rng.uniform(-300, 300, 300)):
        for t in (torque, 0.0):
            sample = example_surface.query(speed, t)
            loaded = FLANK_DRIVE if sample.flank == FLANK_NONE else sample.flank
            assert sample.nearest_critical.flank == loaded
            same = [c for c in criticals if c.flank == loaded]
            best = min(same, key=lambda c: abs(c.speed_rad_s - abs(speed)))
            assert abs(sample.nearest_critical.speed_rad_s - abs(speed)) == abs(
                best.speed_rad_s - abs(speed))


def test_flank_follows_sign_of_torque_relative_to_speed(example_surface):
    assert example_surface.query(300.0, 100.0).flank == FLANK_DRIVE
    assert example_surface.query(-300.0, -100.0).flank == FLANK_DRIVE
    assert example_surface.query(300.0, -100.0).flank == FLANK_COAST
    assert example_surface.query(-300.0, 100.0).flank == FLANK_COAST
    assert example_surface.query(0.0, -100.0).flank == FLANK_COAST
    assert example_surface.query(300.0, 0.0).flank == FLANK_NONE
    # Reverse running on the drive flank is the same physics as forward running.
    assert example_surface.query(-300.0, -100.0).kv == example_surface.query(300.0, 100.0).kv


def test_the_pinion_force_thrust_changes_sign_with_the_flank(example_surface):
    # pinion_mesh_force: (tangential, radial, axial away from the pinion's apex). The
    # bundled pair's drive flank thrusts the pinion away from its apex, the coast flank
    # towards it (docs/theory.md 3.5); tangential and radial keep their sense.
    for torque in (100.0, 400.0):
        drive = example_surface.query(300.0, torque)
        coast = example_surface.query(300.0, -torque)
        for sample in (drive, coast):
            split = np.array(sample.pinion_force_n) / sample.peak_force_n
            assert split[:2] == pytest.approx([0.593858, 0.382683], abs=1e-6)
        assert drive.pinion_force_n[2] / drive.peak_force_n == pytest.approx(0.707733, abs=1e-6)
        assert coast.pinion_force_n[2] / coast.peak_force_n == pytest.approx(
            -0.707733, abs=1e-6)


def test_invalid_and_out_of_range_inputs(example_surface):
    top = example_surface.speed_range_rad_s[1]
    lo, hi = example_surface.torque_range_n_m
    for speed, torque in ((math.nan, 1.0), (1.0, math.nan), (math.inf, 1.0),
                          (1.0, -math.inf)):
        sample = example_surface.query(speed, torque)
        assert sample.status == STATUS_INVALID and not sample.ok
        assert all(v == 0.0 for v in _numbers(sample))
    for speed, torque in ((top * 1.001, 100.0), (-top * 1.001, 100.0),
                          (top * 1.001, hi + 1.0)):
        sample = example_surface.query(speed, torque)
        assert sample.status == STATUS_OUT_OF_RANGE
        assert all(v == 0.0 for v in _numbers(sample))
        assert sample.nearest_critical is not None
    # A torque beyond the range at a speed inside it: a bound, flagged (theory 12.5).
    for torque in (hi + 1.0, lo - 1.0):
        sample = example_surface.query(100.0, torque)
        assert sample.status == STATUS_BEYOND_RANGE and sample.usable and not sample.ok
        assert sample.kv >= 1.0 and sample.peak_force_n > sample.static_force_n > 0.0
        assert sample.nearest_critical is not None
    assert example_surface.query(top, hi).status == STATUS_OK
    assert example_surface.query(-top, lo).status == STATUS_OK


def test_light_load_is_below_the_separation_torque_of_that_speed(example_surface):
    table = example_surface.tables['drive']
    speeds = example_surface.speeds_rad_s
    i = int(np.argmax(table.separation_torque_n_m))
    speed, t_sep = float(speeds[i]), float(table.separation_torque_n_m[i])
    # The separation torque is where the contact solution's deflection reaches zero
    # (theory 12.4); the contact force there is a few newtons below zero, the mesh dashpot
    # pulling as the teeth begin to part (theory 13.1).
    f_min = float(np.interp(t_sep, table.torques_n_m, table.force_min_n[i]))
    assert t_sep > 1.0
    assert -0.01 * table.static_force_per_torque * t_sep < f_min < 0.0
    above = example_surface.query(speed, 1.05 * t_sep)
    assert above.ok and not above.light_load and not above.contact_loss
    assert above.validity == VALIDITY_LINEAR
    assert above.kv == pytest.approx(above.peak_force_n / above.static_force_n)
    below = example_surface.query(speed, 0.95 * t_sep)
    assert below.light_load and below.contact_loss
    assert below.validity in (VALIDITY_NONLINEAR, VALIDITY_UNDEFINED)
    if below.validity == VALIDITY_NONLINEAR:
        # Referenced to F_bar as everywhere: the peak over the static force of the query.
        assert below.kv == pytest.approx(below.peak_force_n / below.static_force_n, rel=1e-12)
        assert below.kv >= 1.0
    # Far from resonance (1000 rpm) the teeth separate only at a small fraction of that
    # torque; twice the local separation torque is linear-valid.
    slow_speed = 1000.0 * math.pi / 30.0
    t_sep_slow = float(np.interp(slow_speed, speeds, table.separation_torque_n_m))
    assert 0.0 < t_sep_slow < 0.1 * t_sep
    slow = example_surface.query(slow_speed, 2.0 * t_sep_slow)
    assert not slow.light_load and slow.validity == VALIDITY_LINEAR


def test_zero_torque_is_the_force_free_orbit_and_its_kv_nan(example_surface):
    """Zero torque: the teeth float in the backlash, no force (theory 13.7); no K_v."""
    sample = example_surface.query(550.0, 0.0)
    # Light load (rattle risk); no contact to lose.
    assert sample.ok and sample.light_load and not sample.contact_loss
    assert sample.validity == VALIDITY_NONLINEAR and math.isnan(sample.kv)
    assert (sample.peak_force_n, sample.min_force_n) == (0.0, 0.0)
    assert sample.separation_fraction == 1.0
    loaded = example_surface.query(550.0, 100.0)
    assert not loaded.light_load and loaded.validity == VALIDITY_LINEAR
    assert loaded.kv == pytest.approx(loaded.peak_force_n / loaded.static_force_n)


def test_low_speed_limit_and_mesh_frequency(example_surface):
    sample = example_surface.query(0.0, 100.0)
    assert sample.kv == pytest.approx(1.0, abs=1e-9)
    assert sample.peak_force_n == pytest.approx(sample.static_force_n, rel=1e-9)
    sample = example_surface.query(100.0, 100.0)
    assert sample.mesh_frequency_hz == pytest.approx(10 * 100.0 / (2 * math.pi))


def test_nan_only_as_kv_where_undefined(example_surface):
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.normal(0, 1e3, 4000), rng.normal(0, 1e6, 1000),
                             [0.0, -0.0, 1e308, -1e308, 5e-324, math.nan, math.inf]])
    # And a light load at 48 rpm, each flank: undefined (no level marched so slowly, theory
    # 12.4).
    speeds = np.concatenate([rng.permutation(np.resize(values, 5000)), [5.0, 5.0]])
    torques = np.concatenate([rng.permutation(np.resize(values, 5000)), [1e-4, -1e-4]])
    result = example_surface.query_arrays(speeds, torques)
    for name in ('peak_force_n', 'min_force_n', 'static_force_n', 'mesh_frequency_hz',
                 'separation_fraction'):
        assert np.isfinite(getattr(result, name)).all(), name
    undefined = result.validity == VALIDITY_NAMES.index(VALIDITY_UNDEFINED)
    assert undefined.any() and not undefined.all()
    # K_v is a ratio to the static force: NaN also without load (theory 13.7).
    ok = result.status == STATUS_OF_CODE.index('ok')
    no_kv = undefined | ((result.static_force_n == 0.0) & ok)
    assert np.isnan(result.kv[no_kv]).all()
    assert np.isfinite(result.kv[~no_kv]).all()
    for speed, torque in zip(speeds[:500], torques[:500]):
        sample = example_surface.query(speed, torque)
        assert all(math.isfinite(v) for v in _numbers(sample)[1:])
        assert math.isfinite(sample.kv) == (sample.validity != VALIDITY_UNDEFINED and (
            sample.static_force_n > 0.0 or not sample.ok))


def test_critical_speeds_carry_band_peaks(example_surface):
    crit = example_surface.critical_speeds
    assert crit and all(a.speed_rad_s <= b.speed_rad_s for a, b in zip(crit, crit[1:]))
    for c in crit:
        assert 1 <= c.harmonic <= 10 and c.kv_peak >= 1.0 and c.mode_label
        s = example_surface.query(c.speed_rad_s, 100.0)
        assert s.kv <= c.kv_peak + 1e-9


@pytest.mark.parametrize('flank', ['drive', 'coast'])
def test_kv_never_below_the_static_ratio_where_the_teeth_separate(example_surface, flank):
    """
    K_v = max |F| / F_bar >= 1 below the separation torque (theory 12.4, point 4).

    The cycle maximum is at least the cycle mean, and the mean mesh force of a periodic
    solution is F_bar exactly (theory 13.2); bilinear interpolation keeps F_max >= F_bar
    because F_bar is linear in torque. The former reference max(F_bar, g T_sep) gave 0.959
    at 8098 rpm, -7.9 N*m.
    """
    table = example_surface.tables[flank]
    speeds = example_surface.speeds_rad_s
    rng = np.random.default_rng(20261223)
    speed = rng.uniform(0.0, speeds[-1], 4000)
    t_sep = np.interp(speed, speeds, table.separation_torque_n_m)
    torque = rng.uniform(0.0, 1.0, speed.size) * t_sep
    if flank == 'coast':
        torque = -torque
    result = example_surface.query_arrays(speed, torque)
    nonlinear = result.validity == VALIDITY_NAMES.index('nonlinear')
    assert nonlinear.sum() > 50
    assert result.contact_loss[nonlinear].all()
    kv = result.kv[nonlinear]
    assert (kv >= 1.0 - 1e-12).all()
    np.testing.assert_allclose(kv, result.peak_force_n[nonlinear]
                               / result.static_force_n[nonlinear], rtol=1e-12)
    np.testing.assert_array_equal(result.kv_p95[nonlinear], kv)
    for k in np.flatnonzero(nonlinear)[:40]:
        sample = example_surface.query(speed[k], torque[k])
        assert sample.kv == pytest.approx(result.kv[k], rel=1e-12)


def test_kv_of_the_former_case_below_one(example_surface):
    """
    8098 rpm, -7.9 N*m (coast, teeth apart) and next to it: K_v the peak over F_bar, above 1.

    At -7.9 N*m (s = 0.35 of T_sep) no periodic solution is found: the nodes around it hold
    the marched motion's statistics (theory 13.9); at -12 N*m the harmonic balance's nodes.
    Either way the peak over the static force, at least 1.
    """
    speed = 8098.0 * math.pi / 30.0
    for torque in (-7.9, -12.0):
        sample = example_surface.query(speed, torque)
        assert sample.contact_loss and sample.validity == VALIDITY_NONLINEAR
        assert sample.kv == pytest.approx(sample.peak_force_n / sample.static_force_n,
                                          rel=1e-12)
        assert sample.kv > 1.0
