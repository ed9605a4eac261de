"""
The alert criteria of what harms the gear: tooth stress, separation, force amplitude.

Each criterion raises and clears alone on inputs built for it (the others stay quiet), at
the shipped defaults, on a real Surface over analytic force tables
(hypoid_testing.criteria_surface) with the bundled pair's rating; the scalar and array forms
of every condition agree; offline analysis equals stepping the core sample by sample; the
safety factors equal the rating module's own evaluation.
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

from hypoid_ros.analysis.offline import analyze_samples, step_samples
from hypoid_ros.common.levels import Level
from hypoid_ros.common.paths import share_path
from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.band_figures import surface_criticals
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import (
    MonitorCore, STATE_AMPLITUDE, STATE_APPROACHING, STATE_CONTACT_LOSS, STATE_CRITICAL_BAND,
    STATE_OK, STATE_STRESS_ERROR, STATE_STRESS_WARN)
from hypoid_ros.rating.life import z_nt
from hypoid_ros.rating.rate import stresses
from hypoid_testing.criteria_surface import criteria_surface, STATIC_PER_TORQUE
from hypoid_testing.readers import bag_inputs
from hypoid_testing.surface_double import SdofSurface
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RATE_HZ = 200.0


def test_safety_factors_are_the_ratings_own(safety):
    forces = np.geomspace(10.0, 1.0e5, 400)
    array = safety.safety_array(forces)
    scalar = np.array([safety.safety(float(f)) for f in forces])
    np.testing.assert_allclose(scalar, array, rtol=1e-12)
    # Against the rating module evaluated directly (no table), at K_v = 1 and the force.
    for force in (50.0, 4361.1, 4771.0, 2.0e4, 8.0e4):
        direct = stresses(safety.data, force * safety.tangential_per_normal, K_v=1.0)
        np.testing.assert_allclose(safety.safety(force),
                                   (direct['S_H'], direct['S_F1'], direct['S_F2']), rtol=1e-9)
    # docs/rating.md section 11: at K_v 1.123 times the static force of 100 N*m, S_H 2.42,
    # S_F1 9.11, S_F2 9.40; the rated force is that static force, 4361.1 N.
    assert safety.rated_normal_force_n == pytest.approx(4361.1, abs=0.1)
    s = safety.safety(1.1226 * safety.rated_normal_force_n)
    assert s == pytest.approx((2.425, 9.110, 9.398), abs=0.006)
    assert safety.safety(0.0) == (math.inf, math.inf, math.inf)


def test_criteria_rules():
    # The rules against their statement, sample by sample in plain Python.
    rng = np.random.default_rng(11)
    n = 3000
    safety = rng.uniform(0.5, 2.5, (n, 3))
    safety[rng.random(n) < 0.1] = np.nan
    amplitude = rng.uniform(0.0, 4000.0, n)
    amplitude[rng.random(n) < 0.1] = np.nan
    with np.errstate(invalid='ignore'):
        for s_h, s_f, cf in ((1.1, 1.56, 0.05), (1.0, 1.3, 0.0), (0.0, 1.3, 0.1),
                             (0.0, 0.0, 0.05)):
            rows = [None if np.isnan(r[0]) else tuple(r) for r in safety]
            assert cond.safety_below(safety, s_h, s_f).tolist() == [
                r is not None and (r[0] < s_h or min(r[1], r[2]) < s_f) for r in rows]
            k = 1.0 + cf
            assert cond.safety_clear(safety, s_h, s_f, cf).tolist() == [
                r is None or (r[0] >= s_h * k and min(r[1], r[2]) >= s_f * k) for r in rows]
        for limit, cf in ((2180.0, 0.05), (0.0, 0.05), (1000.0, 0.0)):
            values = [None if np.isnan(a) else float(a) for a in amplitude]
            assert cond.amplitude_above(amplitude, limit).tolist() == [
                limit > 0.0 and a is not None and a > limit for a in values]
            assert cond.amplitude_clear(amplitude, limit, cf).tolist() == [
                not limit > 0.0 or a is None or a <= limit * (1.0 - cf) for a in values]
    flags = rng.random((4, n)) < 0.5
    speed = rng.uniform(0.0, 30.0, n)
    sep = cond.separating(flags[0], flags[1], flags[2])
    assert sep.tolist() == [cond.separating(bool(a), bool(b), bool(c))
                            for a, b, c in flags[:3].T]
    for on in (True, False):
        assert cond.separation(flags[3], sep, speed, on, 10.0).tolist() == [
            on and bool(j) and bool(p) and w >= 10.0 for j, p, w in zip(flags[3], sep, speed)]
        # One form for bools and arrays.
        assert bool(cond.separation(True, True, 12.0, on, 10.0)) == on


def test_breach_rule(safety):
    rng = np.random.default_rng(12)
    n = 2000
    critical = surface_criticals(criteria_surface(), safety)[0]
    kv = rng.uniform(1.0, 2.5, n)
    kv[rng.random(n) < 0.1] = np.nan
    s = rng.uniform(0.8, 2.0, (n, 3))
    amplitude = rng.uniform(0.0, 4000.0, n)
    sep = rng.random(n) < 0.2
    defined = np.isfinite(kv)
    for limits in (cond.Limits.of(MonitorConfig(), safety.rated_normal_force_n),
                   cond.Limits(kv_warn=1.5), cond.Limits(s_h_warn=1.1, separation=True)):
        with np.errstate(invalid='ignore'):
            got = cond.breach(critical, limits, defined, kv, s, amplitude, sep)
        dangerous = cond.is_dangerous(critical, limits)
        want = [(limits.kv_warn > 0.0 and k >= limits.kv_warn) or r[0] < limits.s_h_warn or
                min(r[1], r[2]) < limits.s_f_warn or
                (limits.amplitude_warn_n > 0.0 and a > limits.amplitude_warn_n) or
                (limits.separation and p and
                 critical.speed_rad_s >= limits.separation_min_speed_rad_s)
                if d else dangerous for d, k, r, a, p in zip(defined, kv, s, amplitude, sep)]
        assert got.tolist() == want
        assert 0 < sum(want) < n


def _below(s, s_h_min, s_f_min):
    """Whether one sample's (S_H, S_F1, S_F2) breaches the minima (conditions.safety_below)."""
    return bool(cond.safety_below(np.array([s]), s_h_min, s_f_min)[0])


def _hold(core, t0, seconds, speed, torque):
    """Feed a constant speed and torque at RATE_HZ; return the outputs."""
    outs = []
    for k in range(int(round(seconds * RATE_HZ))):
        t = t0 + k / RATE_HZ
        core.on_torque(t, torque)
        core.on_speed(t, speed)
        outs.append(core.step(t))
    return outs


# A hold of a second at 100 rad/s runs 16 load cycles: the stress alerts judge it by the
# static strength (life factors at no cycles run, docs/rating.md section 14), so the torques
# that breach it lie above the table's usual 600 N*m.
SPEED = 100.0
TORQUE_MAX = 2600.0


def _static(safety, force_n):
    """Safety factors of a short hold at SPEED: the static strength."""
    return safety.safety(force_n, SPEED, 0.0, 0.0)


def _torque_where(safety, predicate, low=50.0, high=TORQUE_MAX, base_n=100.0):
    """Smallest torque on a 1 N*m grid whose peak force (F_bar + base) meets ``predicate``."""
    for torque in np.arange(low, high, 1.0):
        if predicate(_static(safety, STATIC_PER_TORQUE * torque + base_n)):
            return float(torque)
    raise AssertionError('no torque meets the predicate')


def _run_case(core, speed, raise_torque, clear_torque, seconds=1.0):
    """Raise with ``raise_torque`` then clear with ``clear_torque``; the two last outputs."""
    raised = _hold(core, 0.0, seconds, speed, raise_torque)[-1]
    cleared = _hold(core, seconds, 2.0, speed, clear_torque)[-1]
    return raised, cleared


def test_stress_warn_raises_and_clears_alone(safety):
    cfg = MonitorConfig()
    torque = _torque_where(safety, lambda s: _below(s, cfg.s_h_warn, cfg.s_f_warn))
    s = _static(safety, STATIC_PER_TORQUE * torque + 100.0)
    assert not _below(s, cfg.s_h_error, cfg.s_f_error)
    core = MonitorCore(criteria_surface(resonances=((550.0, 3000.0),), torque_max=TORQUE_MAX),
                       cfg, safety)
    raised = _hold(core, 0.0, 1.0, SPEED, torque)[-1]
    assert raised.state == (STATE_STRESS_WARN,) and raised.level == Level.WARN
    assert core.message.startswith('tooth stress at the dynamic mesh force (P95) for the '
                                   'load cycles run (')
    assert ': S_H 1.' in core.message
    assert core.message.endswith('WARN below S_H 1.1 or S_F 1.56')
    cleared = _hold(core, 1.0, 2.0, 100.0, 100.0)[-1]
    assert cleared.state == (STATE_OK,) and cleared.level == Level.OK


def test_stress_error_raises_and_clears_alone(safety):
    cfg = MonitorConfig()
    torque = _torque_where(safety, lambda s: _below(s, cfg.s_h_error, cfg.s_f_error))
    core = MonitorCore(criteria_surface(resonances=((550.0, 3000.0),), torque_max=TORQUE_MAX),
                       cfg, safety)
    raised = _hold(core, 0.0, 1.0, SPEED, torque)[-1]
    # The ERROR minima lie below the WARN minima: the WARN of the same criterion holds too.
    assert raised.state == (STATE_STRESS_ERROR, STATE_STRESS_WARN)
    assert raised.level == Level.ERROR
    values = dict(core.values(1.0))
    assert values['governing criterion'] in ('S_H', 'S_F1', 'S_F2')
    assert float(values['governing margin [-]']) < 1.0
    # 16 cycles run: still the static strength (Z_NT is flat up to 1e5 cycles).
    assert float(values['contact load cycles run [-]']) == pytest.approx(
        SPEED / (2.0 * math.pi) * (1.0 - 1.0 / RATE_HZ), rel=1e-5)
    assert float(values['S_H [-]']) == pytest.approx(
        _static(safety, STATIC_PER_TORQUE * torque + 100.0)[0], rel=1e-3)
    cleared = _hold(core, 1.0, 2.0, 100.0, 100.0)[-1]
    assert cleared.state == (STATE_OK,)


def test_amplitude_raises_and_clears_alone(safety):
    cfg = MonitorConfig()
    limit = cfg.amplitude_warn_fraction * safety.rated_normal_force_n
    # Everywhere the TE-driven amplitude exceeds the limit; no resonance, loaded teeth.
    core = MonitorCore(criteria_surface(base_n=1.2 * limit, resonances=((550.0, 100.0),)),
                       cfg, safety)
    raised = _hold(core, 0.0, 1.0, 100.0, 100.0)[-1]
    assert raised.state == (STATE_AMPLITUDE,) and raised.level == Level.WARN
    assert dict(core.values(1.0))['governing criterion'] == 'amplitude'
    # Same amplitude, but the K_v threshold is off: no K_v alert although K_v is 1.6.
    # (the 550 rad/s resonance's tail adds a little).
    assert raised.kv == pytest.approx(1.0 + 1.2 * limit / (STATIC_PER_TORQUE * 100.0), rel=1e-3)
    core_low = MonitorCore(criteria_surface(base_n=0.9 * limit, resonances=((550.0, 100.0),)),
                           cfg, safety)
    assert _hold(core_low, 0.0, 1.0, 100.0, 100.0)[-1].state == (STATE_OK,)
    # Clearing: the amplitude does not depend on torque here, so turn the criterion off.
    core.configure(cfg.with_values(amplitude_warn_fraction=0.0))
    assert _hold(core, 1.0, 2.0, 100.0, 100.0)[-1].state == (STATE_OK,)


def test_separation_raises_and_clears_alone(safety):
    cfg = MonitorConfig()
    surface = criteria_surface(base_n=500.0, resonances=((550.0, 100.0),))
    # 5 N*m: F_bar 218 N < the 500 N amplitude; the nonlinear nodes separate.
    assert surface.query(100.0, 5.0).validity == 'nonlinear'
    core = MonitorCore(surface, cfg, safety)
    # 1 s is shorter than the light-load dwell: the rattle WARN stays quiet.
    raised, cleared = _run_case(core, 100.0, 5.0, 100.0)
    assert raised.state == (STATE_CONTACT_LOSS,) and raised.level == Level.ERROR
    assert cleared.state == (STATE_OK,)
    # Below the minimum speed, or with the alert off: nothing.
    slow = MonitorCore(surface, cfg, safety)
    assert _hold(slow, 0.0, 1.0, 5.0, 5.0)[-1].state == (STATE_OK,)
    off = MonitorCore(surface, cfg.with_values(separation_alert=False), safety)
    assert _hold(off, 0.0, 1.0, 100.0, 5.0)[-1].state == (STATE_OK,)


def test_kv_alone_is_off_by_default():
    # K_v reaches 1.8 at 100 rad/s on this double (contact holds up to 2.2); without K_v
    # thresholds nothing is raised (no rating given: no stress and no amplitude either).
    core = MonitorCore(SdofSurface(), MonitorConfig())
    out = _hold(core, 0.0, 1.0, 100.0, 10.0)[-1]
    assert out.kv > 1.7 and out.state == (STATE_OK,)


def test_band_dangerous_by_amplitude_warns_ahead_and_inside(safety):
    cfg = MonitorConfig()
    surface = criteria_surface(resonances=((300.0, 3000.0),))
    core = MonitorCore(surface, cfg, safety)
    (critical,) = core.index.criticals
    assert critical.amplitude_max_n == pytest.approx(3100.0)
    assert cond.is_dangerous(critical, core.limits)
    # Ramp at 10 rad/s^2 from 250 rad/s at 100 N*m: the approach warning comes first.
    states = []
    for k in range(int(6.0 * RATE_HZ)):
        t = k / RATE_HZ
        core.on_torque(t, 100.0)
        core.on_speed(t, 250.0 + 10.0 * t)
        states.append(core.step(t).state)
    first = next(i for i, s in enumerate(states) if s != (STATE_OK,))
    assert states[first] == (STATE_APPROACHING,)
    assert any(STATE_CRITICAL_BAND in s for s in states)
    assert any(STATE_AMPLITUDE in s for s in states)
    # At a torque that lowers no criterion below its limit the same band is not dangerous:
    # amplitude is torque-independent here, so with the criterion off it stays quiet.
    quiet = MonitorCore(surface, cfg.with_values(amplitude_warn_fraction=0.0), safety)
    assert _hold(quiet, 0.0, 1.0, 300.0, 100.0)[-1].state == (STATE_OK,)


def _synthetic(seed, n=10000):
    """Speed sweeps through both bands while the torque steps through every criterion."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.002, 0.008, n))
    speed = np.clip(295.0 + 290.0 * np.sin(2.0 * np.pi * t / 20.0) + rng.normal(0.0, 2.0, n),
                    0.0, 590.0)
    # Above 1300 N*m the static strength is breached (a step lasts 1.3 s: a few hundred
    # load cycles at most).
    levels = np.array([4.0, 100.0, 470.0, 1500.0, -100.0, 10.0, 250.0, 2400.0])
    torque = levels[(t / 1.3).astype(int) % levels.size] + rng.normal(0.0, 3.0, n)
    return t, speed, np.clip(torque, -TORQUE_MAX + 20.0, TORQUE_MAX - 20.0)


@pytest.mark.parametrize('seed', [1, 2])
def test_offline_equals_stepping_with_the_criteria(safety, seed):
    surface = criteria_surface(base_n=300.0, resonances=((200.0, 4000.0), (420.0, 5000.0)),
                               torque_max=TORQUE_MAX)
    config = MonitorConfig().with_values(light_load_dwell_s=0.2)
    t, speed, torque = _synthetic(seed)
    fast = analyze_samples(surface, config, t, speed, t, torque, safety=safety)
    slow = step_samples(surface, config, t, speed, t, torque, safety=safety)
    assert fast.level.tolist() == slow.level.tolist()
    assert [fast.state(k) for k in range(len(fast))] == [slow.state(k) for k in range(len(slow))]
    assert fast.warnings == slow.warnings
    np.testing.assert_array_equal(fast.kv, slow.kv)
    np.testing.assert_allclose(fast.safety, slow.safety, rtol=1e-12)
    seen = set().union(*fast.states)
    assert {STATE_STRESS_WARN, STATE_STRESS_ERROR, STATE_AMPLITUDE, STATE_CONTACT_LOSS,
            STATE_CRITICAL_BAND} <= seen
    assert fast.stepped < len(fast)


def _bag_inputs(name):
    return bag_inputs(share_path('bags', name + '.mcap'))


def test_runup_bag_at_the_shipped_defaults(example_surface, safety):
    """
    The run-up at 100 N*m through the main resonance raises nothing at the shipped defaults.

    No criterion says so: at the fatigue strength (design life) and the P95 force the
    smallest S_H is 2.106 and S_F1 6.486 (at 8037 rpm, next to the model's K_v maximum
    1.21), above their WARN minima 1.1 and 1.56, so no stress run starts and every sample
    is judged by the static strength (S_H 3.436 = 2.106 x Z_NT(0) / Z_NT(N_L)); the largest
    force amplitude is 853 N against the 2181 N limit; the teeth never separate. The README
    states these numbers.
    """
    from hypoid_ros.analysis.summary import summarize
    config = MonitorConfig()
    inputs = _bag_inputs('runup')
    result = analyze_samples(example_surface, config, safety=safety, **inputs)
    summary = summarize(result, example_surface, config, safety)
    assert summary.warnings == [] and summary.contact_loss == []
    assert int(result.level.max()) == int(Level.STALE)   # only before the first sample
    minima = dict(summary.safety_min)
    s_h, t_h, w_h, q_h = minima['S_H']
    assert s_h == pytest.approx(3.436, abs=0.002)
    assert w_h * 30.0 / math.pi == pytest.approx(8037.0, abs=1.0) and q_h == 100.0
    assert minima['S_F1'][0] == pytest.approx(17.34, abs=0.01)
    assert minima['S_F2'][0] == pytest.approx(17.40, abs=0.01)
    # The fatigue strength at the P95 force and the operating speed (the run level).
    paired = np.isfinite(result.peak_force_n)
    speed = result.speed_rad_s[paired]
    q = example_surface.query_arrays(speed, result.torque_n_m[paired])
    fatigue = safety.safety_array(q.peak_force_p95_n, speed)
    assert fatigue.min(axis=0) == pytest.approx((2.106, 6.486, 6.690), abs=0.002)
    assert speed[np.argmin(fatigue[:, 0])] == w_h
    assert s_h == pytest.approx(
        fatigue[:, 0].min() * 1.6 / z_nt(safety.design_life[0], safety.data.life_optimum),
        rel=1e-9)
    kv, _, w_kv, _ = summary.kv_max
    assert kv == pytest.approx(1.208, abs=0.001) and abs(w_kv - w_h) < 2.0
    # The amplitude stays below its limit: the largest over the bag.
    q = example_surface.query_arrays(result.speed_rad_s[1:], result.torque_n_m[1:])
    amplitude = cond.force_amplitude(q.peak_force_n, q.min_force_n)
    limit = config.amplitude_warn_fraction * safety.rated_normal_force_n
    assert amplitude.max() == pytest.approx(853.0, abs=1.0)
    assert limit == pytest.approx(2180.6, abs=0.1)
    # ISO 10300-1 Method B beside the model: 1.33 at 8038 rpm and 100 N*m (docs/rating.md
    # section 11 lists the 8000 rpm value), from 1.00 at rest to 1.41 at the top speed.
    at, lo, hi, torque = summary.iso_kv
    assert at == pytest.approx(1.3284, abs=5e-4) and torque == 100.0
    assert lo == pytest.approx(1.0, abs=1e-3) and hi == pytest.approx(1.4086, abs=5e-4)


@pytest.mark.parametrize('name', ['runup', 'wltc_class3b', 'resonance_dwell'])
def test_bundled_bags_offline_equals_stepping_with_the_rating(example_surface, safety, name):
    inputs = _bag_inputs(name)
    config = MonitorConfig()
    fast = analyze_samples(example_surface, config, safety=safety, **inputs)
    slow = step_samples(example_surface, config, safety=safety, **inputs)
    assert fast.level.tolist() == slow.level.tolist()
    assert [fast.state(k) for k in range(len(fast))] == [slow.state(k) for k in range(len(slow))]
    assert fast.warnings == slow.warnings
    np.testing.assert_allclose(fast.safety, slow.safety, rtol=1e-12)
    assert fast.stepped < len(fast) // 10
