"""
Static against fatigue strength, and one statistic (docs/rating.md section 14).

A stress is judged with the life factors at the load cycles run at its level: a short
overload at 1.2 times the rated torque on the main resonance meets the static strength
and raises no ERROR, the same torque held raises WARN and then ERROR at the times the
ISO 10300 life-factor curves give. The samples are judged at the configured statistic
(P95 by default) and /diagnostics shows the nominal and P95 values side by side.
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
import math

from hypoid_ros.analysis.drive_cycle import load_drive_cycle, pinion_load, sample_times
from hypoid_ros.analysis.offline import analyze_samples, step_samples
from hypoid_ros.common.paths import share_path
from hypoid_ros.durability.damage import DamageModel
from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore, STATE_STRESS_ERROR, STATE_STRESS_WARN
from hypoid_ros.monitor.judging import judge, JudgeState
from hypoid_ros.rating.life import y_nt, z_nt
from hypoid_ros.rating.rated_torque import rated_torque
from hypoid_testing.readers import bag_inputs
import numpy as np
import pytest
from scipy.optimize import brentq

pytestmark = pytest.mark.unit

# SHA-256 of bags/drive_cycles/us06.csv (source and checks: bags/README.md).
US06_SHA256 = 'c8f0beb1fadace09a8fdfc176848e55ddd15ee1d8bd087523a7b6f7f8117a32e'
OVERLOAD = 1.2


@pytest.fixture(scope='module')
def rated(safety):
    """Return the drive flank's rated torque (hypoid_ros.rating.rated_torque) [N*m]."""
    return rated_torque(safety.data).torque_n_m


@pytest.fixture(scope='module')
def resonance(surface):
    """Speed [rad/s] of the main resonance: the drive critical of the dwell bag's hold."""
    held = float(np.max(bag_inputs(share_path('bags', 'resonance_dwell.mcap'))['speeds']))
    drive = [c for c in surface.critical_speeds if c.flank in (None, 'drive')]
    critical = min(drive, key=lambda c: abs(c.speed_rad_s - held))
    assert critical.speed_rad_s == pytest.approx(held, rel=1e-4)
    return critical.speed_rad_s


def test_life_factors_at_the_cycles_run(safety):
    """ToothSafety.with_life against the life-factor curves written out by hand."""
    optimum = safety.data.life_optimum
    n_l1, n_l2 = safety.design_life
    assert (n_l1, n_l2) == (safety.data.pinion.N_L_cycles, safety.data.wheel.N_L_cycles)
    r = safety.ratios(30000.0, 800.0)
    # ISO 10300-2/-3 case-hardened steel: Z_NT 1.6 up to 1e5, 1.0 at 5e7; Y_NT 2.5 up to
    # 1e3, 1.0 at 3e6; log-linear between.
    n = 2.0e5
    z_hand = 1.6 - 0.6 * math.log10(n / 1.0e5) / math.log10(5.0e7 / 1.0e5)
    y_hand = 2.5 - 1.5 * math.log10(n / 1.0e3) / math.log10(3.0e6 / 1.0e3)
    y_hand2 = 2.5 - 1.5 * math.log10(n / safety.ratio / 1.0e3) / math.log10(3.0e6 / 1.0e3)
    got = safety.with_life(r, n, n)
    z2 = 1.6 - 0.6 * math.log10(max(n / safety.ratio, 1.0e5) / 1.0e5) / math.log10(500.0)
    assert got[0] == pytest.approx(min(r[0] * z_hand, r[1] * z2), rel=1e-12)
    assert got[1] == pytest.approx(r[2] * y_hand, rel=1e-12)
    assert got[2] == pytest.approx(r[3] * y_hand2, rel=1e-12)
    # No cycles: the static strength; none given: the design life (the rating's own).
    static = safety.with_life(r, 0.0, 0.0)
    assert static == pytest.approx((min(r[0], r[1]) * 1.6, r[2] * 2.5, r[3] * 2.5), rel=1e-12)
    design = safety.with_life(r)
    assert design == pytest.approx((
        min(r[0] * z_nt(n_l1, optimum), r[1] * z_nt(n_l2, optimum)),
        r[2] * y_nt(n_l1, optimum), r[3] * y_nt(n_l2, optimum)), rel=1e-12)
    # Beyond the design life the factor stays the design life's.
    assert safety.with_life(r, 1e3 * n_l1, 1e3 * n_l1) == pytest.approx(design, rel=1e-12)
    # Array and scalar forms agree, cycles per sample.
    forces = np.geomspace(1e3, 1e5, 50)
    speeds = np.linspace(0.0, 1000.0, 50)
    cycles = np.geomspace(1.0, 1e10, 50)
    array = safety.safety_array(forces, speeds, cycles, cycles[::-1])
    scalar = [safety.safety(float(f), float(w), float(c), float(d))
              for f, w, c, d in zip(forces, speeds, cycles, cycles[::-1])]
    np.testing.assert_allclose(array, scalar, rtol=1e-12)


def _same_numbers(mine, theirs):
    """
    Equal arrays, floats to rounding (1e-12 relative), NaN equal to NaN.

    A block of one sample takes the scalar arithmetic, longer blocks numpy's: the same
    formulas, but numpy's vector kernels (pow, log) round otherwise than the C library on
    some CPUs (1e-15 relative seen on an AMD EPYC).
    """
    mine, theirs = np.asarray(mine), np.asarray(theirs)
    if mine.dtype.kind != 'f':
        return mine.dtype == theirs.dtype and np.array_equal(mine, theirs)
    return mine.shape == theirs.shape and np.allclose(mine, theirs, rtol=1e-12, atol=0.0,
                                                      equal_nan=True)


def test_judging_in_blocks_equals_one_call_and_the_sequential_count(
        surface, safety, rated, resonance):
    # The live core judges one sample at a time, the offline pass a whole bag at once: with
    # the state carried the blocks give the same numbers to rounding, and the revolutions
    # and run cycles are those of counting sample by sample.
    rng = np.random.default_rng(5)
    n = 400
    t = np.cumsum(rng.uniform(0.0, 0.3, n))
    speed = resonance * rng.uniform(0.7, 1.1, n) * rng.choice([-1.0, 1.0], n)
    torque = rated * rng.uniform(0.2, 1.4, n)
    torque[rng.random(n) < 0.05] = 0.0
    cfg = MonitorConfig()
    limits = cond.Limits.of(cfg, safety.rated_normal_force_n)
    q = surface.query_arrays(speed, torque)
    pinion = [q.peak_force_n * d for d in np.ones(3)]
    whole, _ = judge(q, pinion, t, speed, torque, cfg, limits, safety, JudgeState())
    state, at = JudgeState(), 0
    while at < n:
        size = int(rng.integers(1, 8))
        part = slice(at, min(at + size, n))
        sub = dataclasses.replace(q, **{f.name: getattr(q, f.name)[part] for f in
                                        dataclasses.fields(q) if getattr(q, f.name) is not None})
        block, state = judge(sub, [p[part] for p in pinion], t[part], speed[part],
                             torque[part], cfg, limits, safety, state)
        for name, mine, theirs in zip(whole._fields, block, whole):
            if name != 'conditions':
                assert _same_numbers(mine, theirs[part]), name
        for name, (up, down, _) in block.conditions.items():
            assert np.array_equal(up, whole.conditions[name][0][part]), name
            assert np.array_equal(down, whole.conditions[name][1][part]), name
        at = part.stop
    total, start, prev = 0.0, [None, None], None
    runs = cond.in_stress_run(
        np.where(whole.solved[:, None], safety.safety_array(q.peak_force_p95_n, speed),
                 np.nan), *cond.run_levels(cfg))
    for k in range(n):
        if prev is not None:
            total += abs(speed[k]) * min(max(t[k] - prev, 0.0), cfg.input_timeout_s) / (
                2.0 * math.pi)
        prev = float(t[k])
        assert whole.revolutions[k] == total
        for m in range(2):
            running = bool(runs[m][k])
            start[m] = (start[m] if start[m] is not None else total) if running else None
            assert whole.cycles[k, m] == (total - start[m] if running else 0.0)
    assert 0 < runs[0].sum() < n and (whole.cycles > 0.0).any()


def _hold_case(resonance, torques, rate_hz):
    """Joint states at the main resonance with the given torque per sample."""
    t = np.arange(torques.size) / rate_hz
    return t, np.full(t.size, resonance), torques


def _onset_cycles(safety, force, speed, s_h_min, s_f_min):
    """Pinion cycles at which the judged safety at ``force`` reaches the minima."""
    r = safety.ratios(force, speed)

    def margin(log_n):
        s = safety.with_life(r, 10.0 ** log_n, 10.0 ** log_n)
        return min(s[0] / s_h_min, s[1] / s_f_min, s[2] / s_f_min) - 1.0

    assert margin(0.0) > 0.0 > margin(math.log10(safety.design_life[0]))
    return 10.0 ** brentq(margin, 0.0, math.log10(safety.design_life[0]), xtol=1e-12)


def test_short_overload_on_the_resonance_raises_no_error(surface, safety, rated, resonance):
    cfg = MonitorConfig()
    rate_hz = 100.0
    torques = np.full(int(8.0 * rate_hz), 0.5 * rated)
    overload = slice(int(3.0 * rate_hz), int(4.2 * rate_hz))
    torques[overload] = OVERLOAD * rated
    t, speed, torque = _hold_case(resonance, torques, rate_hz)
    # At the fatigue strength (the former rule) the overload breaches the ERROR minima ...
    q = surface.query(resonance, OVERLOAD * rated)
    fatigue = safety.safety(q.peak_force_p95_n, resonance)
    assert cond.safety_below(np.array([fatigue]), cfg.s_h_error, cfg.s_f_error)[0]
    # ... but 1.2 s are 160 load cycles: the static strength holds with margin.
    result = analyze_samples(surface, cfg, t, speed, t, torque, joint_state=True,
                             safety=safety)
    assert not result.has_state(STATE_STRESS_ERROR).any()
    assert not result.has_state(STATE_STRESS_WARN).any()
    cycles = 1.2 * resonance / (2.0 * math.pi)
    assert cycles == pytest.approx(160.4, abs=0.1)
    judged = result.safety[overload]
    static = safety.safety(q.peak_force_p95_n, resonance, 0.0, 0.0)
    np.testing.assert_allclose(judged[-1], static, rtol=1e-12)
    # Its share of the life, by the damage model at the P95 force: negligible.
    model = DamageModel(safety.data)
    per_cycle = model.damage_per_cycle(q.peak_force_p95_n * safety.tangential_per_normal)
    assert float(per_cycle.max()) * cycles < 1e-4
    slow = step_samples(surface, cfg, t, speed, t, torque, joint_state=True, safety=safety)
    assert result.warnings == slow.warnings
    np.testing.assert_allclose(result.safety, slow.safety, rtol=1e-12)


def test_held_overload_raises_warn_then_error_at_the_life_curve(
        surface, safety, rated, resonance):
    cfg = MonitorConfig()
    q = surface.query(resonance, OVERLOAD * rated)
    force = q.peak_force_p95_n
    per_s = resonance / (2.0 * math.pi)
    warn_s = _onset_cycles(safety, force, resonance, cfg.s_h_warn, cfg.s_f_warn) / per_s
    error_s = _onset_cycles(safety, force, resonance, cfg.s_h_error, cfg.s_f_error) / per_s
    # The fatigue-strength safety is below both levels: one run from the first sample.
    assert [bool(r[0]) for r in cond.in_stress_run(
        np.array([safety.safety(force, resonance)]), *cond.run_levels(cfg))] == [True, True]
    rate_hz = 4.0
    torques = np.full(int((1.1 * error_s) * rate_hz), OVERLOAD * rated)
    t, speed, torque = _hold_case(resonance, torques, rate_hz)
    result = analyze_samples(surface, cfg, t, speed, t, torque, joint_state=True,
                             safety=safety)
    dt = 1.0 / rate_hz
    for state, onset in ((STATE_STRESS_WARN, warn_s), (STATE_STRESS_ERROR, error_s)):
        raised = t[np.argmax(result.has_state(state))]
        assert result.has_state(state).any()
        # Raised once the life factor at the cycles run lets the safety fall below its
        # minimum and the raise dwell has passed (within the sample spacing).
        assert onset + cfg.raise_dwell_s - dt <= raised <= onset + cfg.raise_dwell_s + 2 * dt
    # Minutes, not seconds: the WARN after tens of minutes, the ERROR after hours.
    assert 600.0 < warn_s < error_s
    slow = step_samples(surface, cfg, t, speed, t, torque, joint_state=True, safety=safety)
    assert result.level.tolist() == slow.level.tolist()
    assert result.warnings == slow.warnings
    np.testing.assert_allclose(result.safety, slow.safety, rtol=1e-12)


@pytest.mark.parametrize('peak_per_rated', [None, OVERLOAD])
def test_us06_overload_meets_the_static_strength(surface, safety, rated, peak_per_rated):
    """US06 as driven (peak 573 N*m), and scaled so that its peak is 1.2 x the rated torque."""
    cycle = load_drive_cycle(share_path('bags', 'drive_cycles', 'us06.csv'), US06_SHA256)
    load = pinion_load(cycle, sample_times(float(cycle.time_s[-1]), 100))
    speed, torque = load.pinion_speed_rad_s, load.pinion_torque_n_m
    if peak_per_rated is not None:
        torque = torque * (peak_per_rated * rated / torque.max())
    cfg = MonitorConfig()
    result = analyze_samples(surface, cfg, load.time_s, speed, load.time_s, torque,
                             joint_state=True, safety=safety)
    assert not result.has_state(STATE_STRESS_ERROR).any()
    q = surface.query_arrays(speed, torque)
    fatigue = safety.safety_array(q.peak_force_p95_n, speed)
    below = cond.safety_below(fatigue, cfg.s_h_error, cfg.s_f_error)
    if peak_per_rated is None:
        # As driven the peak (573 N*m, 0.90 of the rated torque) stays above the ERROR
        # minima even at the fatigue strength and the P95 force.
        assert not below.any() and fatigue[:, 0].min() > cfg.s_h_error
        return
    # At the fatigue strength (the former rule) the peak breaches the ERROR minima for
    # longer than the raise dwell (at low speed, pulling away).
    assert below.sum() / 100.0 > cfg.raise_dwell_s
    # A few pinion revolutions, far inside the life factors' static range, and a negligible
    # share of the life by the damage model.
    revolutions = speed[below] / 100.0 / (2.0 * math.pi)
    assert revolutions.sum() < 100.0
    damage = DamageModel(safety.data).damage_per_cycle(
        q.peak_force_p95_n[below] * safety.tangential_per_normal)
    assert float((damage * revolutions[:, None]).sum(axis=0).max()) < 1e-6


def test_dwell_at_rated_torque_is_judged_at_p95(surface, safety, rated, resonance):
    values = {}
    for statistic in ('p95', 'nominal'):
        core = MonitorCore(surface, MonitorConfig().with_values(band_statistic=statistic),
                           safety)
        for k in range(101):
            core.on_joint_state(k / 100.0, resonance, rated)
            core.step(k / 100.0)
        values[statistic] = dict(core.values(1.0))
    q = surface.query(resonance, rated)
    nominal = safety.safety(q.peak_force_n, resonance)
    p95 = safety.safety(q.peak_force_p95_n, resonance)
    # The P95 force is the larger: its safety factors the smaller.
    assert all(a < b for a, b in zip(p95, nominal))
    for v in values.values():
        for name, k in (('S_H', 0), ('S_F1', 1), ('S_F2', 2)):
            assert float(v[f'{name} nominal at design life [-]']) == pytest.approx(
                nominal[k], rel=1e-5)
            assert float(v[f'{name} P95 at design life [-]']) == pytest.approx(
                p95[k], rel=1e-5)
        assert float(v['contact load cycles run [-]']) == pytest.approx(
            resonance / (2.0 * math.pi), rel=1e-5)
    assert values['p95']['stress statistic'] == 'P95'
    assert values['nominal']['stress statistic'] == 'nominal'
    for statistic, force in (('p95', q.peak_force_p95_n), ('nominal', q.peak_force_n)):
        cycles = float(values[statistic]['contact load cycles run [-]'])
        judged = safety.safety(force, resonance, cycles, cycles)
        assert float(values[statistic]['S_H [-]']) == pytest.approx(judged[0], rel=1e-5)
        assert float(values[statistic]['S_F1 [-]']) == pytest.approx(judged[1], rel=1e-5)
