"""
Offline analysis equals stepping MonitorCore sample by sample, as the node does.

The reference here is a plain loop over MonitorCore (on_torque for each torque, on_speed and
step for each speed, in arrival order). Compared: every output sample (time, speed,
torque, K_v, peak force, level, state), every warning (time, level, message, state,
values, periodic) and the core's counters at the end. Inputs: the three bundled bags, read
with the mcap library's own reader, and synthetic signals built to sit on the edges (noise
around the band edges, K_v and light-load thresholds, NaN and inf, stale gaps, out-of-range
and beyond-limit values, sign changes, uneven and coinciding times, sparse torque).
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
import os

from hypoid_ros.analysis.offline import analyze_samples, KIND_TORQUE
from hypoid_ros.monitor.conditions import band_kv_peak
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
from hypoid_testing.readers import bag_inputs
import numpy as np
import pytest

pytestmark = pytest.mark.unit

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _arg(values, missing, i):
    return None if missing is not None and missing[i] else float(values[i])


def reference(surface, config, st, sv, tt, tv, order=None, joint_state=False,
              speed_missing=None, torque_missing=None, safety=None):
    """Step a MonitorCore per sample; return (outputs, warnings, core)."""
    core = MonitorCore(surface, config, safety)
    outs = []
    if joint_state:
        for k in range(len(st)):
            core.on_joint_state(float(st[k]), _arg(sv, speed_missing, k),
                                _arg(tv, torque_missing, k))
            outs.append(core.step(float(st[k])))
    else:
        if order is None:
            times = np.concatenate([st, tt])
            kinds = np.concatenate([np.zeros(len(st)), np.ones(len(tt))])
            order = kinds[np.argsort(times, kind='stable')]
        i = j = 0
        for kind in order:
            if kind == KIND_TORQUE:
                core.on_torque(float(tt[j]), float(tv[j]))
                j += 1
            else:
                core.on_speed(float(st[i]), float(sv[i]))
                outs.append(core.step(float(st[i])))
                i += 1
    warnings = [o.warning for o in outs if o.warning is not None]
    return outs, warnings, core


def _same(a, b):
    if a is None or b is None:
        return a is None and b is None
    return a == b


def assert_identical(result, ref):
    outs, warnings, core = ref
    assert len(result) == len(outs)
    for k, out in enumerate(outs):
        got = (result.t_s[k], result.level[k], result.state(k))
        assert got == (out.t_s, int(out.level), out.state), f'sample {k}'
        for name, value in (('speed_rad_s', out.speed_rad_s), ('torque_n_m', out.torque_n_m),
                            ('kv', out.kv), ('peak_force_n', out.peak_force_n)):
            mine = getattr(result, name)[k]
            mine = None if math.isnan(mine) else float(mine)
            assert _same(mine, value), f'{name} at sample {k}: {mine!r} != {value!r}'
    assert len(result.warnings) == len(warnings)
    for mine, theirs in zip(result.warnings, warnings):
        assert mine == theirs
    fast = result.core
    assert (fast.samples, fast.paired, fast.unpaired) == (core.samples, core.paired,
                                                          core.unpaired)
    for name in ('speed', 'torque'):
        a, b = getattr(fast.pairing, name), getattr(core.pairing, name)
        assert (a.count, a.invalid_count, a.t_s, a.raw, a.valid) == (
            b.count, b.invalid_count, b.t_s, b.raw, b.valid)


# Without a rating (K_v and separation only). The WLTC bag is stepped through once, with
# the rating's stress criteria (test_gear_criteria.py): a second whole-cycle reference run
# here would add seconds and no path the short bags do not take.
@pytest.mark.parametrize('name', ['runup', 'resonance_dwell', 'full_load_pass'])
def test_bundled_bags(real_surface, name):
    _, surface = real_surface
    bag = bag_inputs(os.path.join(REPO, 'bags', name + '.mcap'))
    st, sv, tt, tv, order = (bag[k] for k in ('speed_times', 'speeds', 'torque_times',
                                              'torques', 'order'))
    config = MonitorConfig()
    result = analyze_samples(surface, config, st, sv, tt, tv, order=order)
    assert_identical(result, reference(surface, config, st, sv, tt, tv, order))
    # The shortcut is in use: most samples are carried over, not stepped.
    assert result.stepped < len(result) // 10


def test_full_load_pass_with_the_rating(real_surface):
    # The demo's alert: the contact-stress band WARN at the main resonance, raised and
    # cleared alike by the node's per-sample stepping and the offline pass.
    from hypoid_ros.monitor.tooth_safety import load_tooth_safety
    _, surface = real_surface
    safety = load_tooth_safety('', surface)
    bag = bag_inputs(os.path.join(REPO, 'bags', 'full_load_pass.mcap'))
    st, sv, tt, tv, order = (bag[k] for k in ('speed_times', 'speeds', 'torque_times',
                                              'torques', 'order'))
    config = MonitorConfig()
    result = analyze_samples(surface, config, st, sv, tt, tv, order=order, safety=safety)
    assert_identical(result, reference(surface, config, st, sv, tt, tv, order,
                                       safety=safety))
    raised = [w for w in result.warnings if not w.periodic and int(w.level) == 1]
    assert raised and 'S_H' in raised[0].message and 'margin' in raised[0].message


def _dangerous(surface, config):
    return [c for c in surface.critical_speeds
            if band_kv_peak(c, config.band_statistic) >= config.kv_warn]


def _synthetic(surface, config, seed, n=6000):
    """Speed and torque that keep crossing every threshold the alerts look at."""
    rng = np.random.default_rng(seed)
    dt = 0.02
    st = 100.0 + np.cumsum(rng.uniform(0.2, 1.8, n) * dt)
    # Coinciding times now and then (speed and torque stamped alike, or a repeated stamp).
    st[rng.random(n) < 0.02] = np.nan
    st = np.fmax.accumulate(np.where(np.isnan(st), -np.inf, st))
    crit = _dangerous(surface, config)
    zeta = surface.zeta
    pieces = []
    for c in crit:
        for mult in (config.band_set_zeta_multiple, config.band_clear_zeta_multiple):
            edge = c.speed_rad_s * (1.0 + mult * zeta)
            pieces.append(edge + rng.normal(0.0, 0.3, 300))
            pieces.append(2.0 * c.speed_rad_s - edge + rng.normal(0.0, 0.3, 300))
        # Ramps through the band: the trend and the approach warning.
        pieces.append(np.linspace(c.speed_rad_s * 0.85, c.speed_rad_s * 1.15, 400))
        pieces.append(np.linspace(c.speed_rad_s * 1.15, c.speed_rad_s * 0.85, 250))
    speed = np.concatenate(pieces)
    speed = np.resize(speed, n) * np.where(rng.random(n) < 0.1, -1.0, 1.0)
    torque = np.where(rng.random(n) < 0.5, 100.0, 40.0) + rng.normal(0.0, 30.0, n)
    # Near the main resonance at low torque the surface predicts contact loss.
    a = int(rng.integers(0, n - 400))
    speed[a:a + 300] = rng.uniform(800.0, 830.0, 300)
    torque[a:a + 300] = rng.uniform(3.0, 16.0, 300) * rng.choice([-1.0, 1.0], 300, p=[0.8, 0.2])
    # Light load, sign changes, out of range and beyond the sensor limits.
    torque[rng.random(n) < 0.1] = rng.normal(0.0, config.light_load_torque_n_m * 1.5)
    speed[rng.random(n) < 0.01] = 1500.0
    speed[rng.random(n) < 0.005] = 2500.0
    torque[rng.random(n) < 0.01] = -400.0
    torque[rng.random(n) < 0.005] = 3.0e4
    speed[rng.random(n) < 0.005] = np.nan
    speed[rng.random(n) < 0.003] = np.inf
    torque[rng.random(n) < 0.005] = -np.inf
    torque[rng.random(n) < 0.005] = np.nan
    # A sensor flapping between valid and invalid, and one that stays invalid for a while:
    # the invalid-input alert's raise and clear dwells (drawn apart from the rest, which
    # keeps the signals the other alerts are reached with).
    flaps = np.random.default_rng(seed + 1000)
    for i, a in enumerate(flaps.integers(0, n - 200, 4)):
        length = int(flaps.integers(20, 80))
        if i % 2:
            speed[a:a + length:2] = np.nan
        else:
            torque[a:a + length] = np.inf
    # Stretches of constant conditions (dwell completions, warning repeats).
    for i, a in enumerate(rng.integers(0, n - 200, 8)):
        speed[a:a + 150] = abs(speed[a]) if math.isfinite(speed[a]) else 300.0
        # Half of them lightly loaded: a WARN that lasts, so its warning repeats.
        torque[a:a + 150] = 0.5 if i % 2 else torque[a]
    # Gaps: both inputs, then only the torque.
    keep_s = np.ones(n, dtype=bool)
    keep_t = np.ones(n, dtype=bool)
    for a in rng.integers(0, n - 100, 4):
        keep_s[a:a + int(rng.integers(10, 60))] = False
        keep_t[a:a + int(rng.integers(10, 60))] = False
    for a in rng.integers(0, n - 100, 4):
        keep_t[a:a + int(rng.integers(2, 40))] = False
    tt = st + rng.choice([0.0, -0.004, 0.006, 0.03, -0.07], n, p=[0.5, 0.2, 0.2, 0.05, 0.05])
    tt = np.maximum.accumulate(tt)
    return st[keep_s], speed[keep_s], tt[keep_t], torque[keep_t]


CONFIGS = (
    {},
    {'raise_dwell_s': 0.0, 'clear_dwell_s': 0.3, 'trend_window_s': 0.2,
     'trend_min_rate_rad_s2': 1.0, 'warning_period_s': 0.25, 'light_load_torque_n_m': 5.0},
    {'raise_dwell_s': 0.5, 'clear_dwell_s': 0.06, 'trend_horizon_s': 0.0,
     'kv_warn': 1.2, 'kv_warn_clear': 1.15, 'kv_error': 1.35, 'kv_error_clear': 1.3,
     'band_clear_zeta_multiple': 3.0},
    {'max_pairing_age_s': 0.005, 'input_timeout_s': 0.1, 'trend_window_s': 2.0,
     'speed_limit_rad_s': 900.0},
)


@pytest.mark.parametrize('seed', range(4))
@pytest.mark.parametrize('overrides', CONFIGS, ids=lambda o: ','.join(o) or 'defaults')
def test_synthetic_signals(real_surface, seed, overrides):
    _, surface = real_surface
    config = MonitorConfig().with_values(**overrides)
    st, sv, tt, tv = _synthetic(surface, config, seed)
    result = analyze_samples(surface, config, st, sv, tt, tv)
    assert_identical(result, reference(surface, config, st, sv, tt, tv))


@pytest.mark.parametrize('overrides', CONFIGS[:3], ids=lambda o: ','.join(o) or 'defaults')
def test_synthetic_signals_reach_what_they_are_built_for(real_surface, overrides):
    # Else the comparison above would prove little.
    _, surface = real_surface
    config = MonitorConfig().with_values(**overrides)
    levels, states, periodic = set(), set(), False
    for seed in range(4):
        st, sv, tt, tv = _synthetic(surface, config, seed)
        outs, warnings, _ = reference(surface, config, st, sv, tt, tv)
        levels |= {int(o.level) for o in outs}
        states |= {code for o in outs for code in o.state}
        periodic |= any(w.periodic for w in warnings)
    assert levels == {0, 1, 2, 3}
    assert {'invalid_input', 'stale', 'no_input', 'light_load', 'out_of_range'} <= states
    assert periodic


def test_synthetic_signals_reach_every_alert(real_surface):
    _, surface = real_surface
    config = MonitorConfig().with_values(
        kv_warn=1.2, kv_warn_clear=1.15, kv_error=1.35, kv_error_clear=1.3)
    seen = set()
    for seed in range(4):
        st, sv, tt, tv = _synthetic(surface, config, seed)
        ref = reference(surface, config, st, sv, tt, tv)
        seen |= {code for o in ref[0] for code in o.state}
        assert_identical(analyze_samples(surface, config, st, sv, tt, tv), ref)
    assert {'critical_band', 'approaching_critical', 'kv_warn', 'kv_error',
            'contact_loss'} <= seen


def test_rpm_input_and_explicit_order(real_surface):
    _, surface = real_surface
    config = MonitorConfig().with_values(speed_unit='rpm')
    st, sv, tt, tv = _synthetic(surface, MonitorConfig(), 7, n=3000)
    sv = sv * 60.0 / (2.0 * math.pi)
    rng = np.random.default_rng(1)
    times = np.concatenate([st, tt])
    kinds = np.concatenate([np.zeros(st.size, np.int8), np.ones(tt.size, np.int8)])
    # Ties broken at random (torque first or speed first): any arrival order is honoured.
    perm = np.lexsort((rng.random(times.size), times))
    order = kinds[perm]
    result = analyze_samples(surface, config, st, sv, tt, tv, order=order)
    assert_identical(result, reference(surface, config, st, sv, tt, tv, order))


def test_joint_states_with_missing_values(real_surface):
    _, surface = real_surface
    config = MonitorConfig()
    st, sv, _, _ = _synthetic(surface, config, 3, n=3000)
    rng = np.random.default_rng(3)
    tv = rng.normal(60.0, 70.0, st.size)
    v_missing = rng.random(st.size) < 0.01
    e_missing = rng.random(st.size) < 0.01
    # Scattered gaps stay inside the raise dwell; a lasting one raises (and clears).
    v_missing[1000:1400] = True
    result = analyze_samples(surface, config, st, sv, st, tv, joint_state=True,
                             speed_missing=v_missing, torque_missing=e_missing)
    ref = reference(surface, config, st, sv, st, tv, joint_state=True,
                    speed_missing=v_missing, torque_missing=e_missing)
    assert_identical(result, ref)
    assert any('missing' in w.message for w in ref[1])


def test_time_going_back_steps_every_sample(real_surface):
    _, surface = real_surface
    config = MonitorConfig()
    st = np.concatenate([np.arange(0.0, 4.0, 0.02), np.arange(1.0, 3.0, 0.02)])
    sv = np.full(st.size, 300.0)
    tv = np.full(st.size, 80.0)
    result = analyze_samples(surface, config, st, sv, st, tv)
    assert result.stepped == len(result)
    assert_identical(result, reference(surface, config, st, sv, st, tv))
    assert result.core.resets == 1
