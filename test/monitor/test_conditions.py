"""
Each condition's array form equals its scalar form, element for element.

Inputs are random, concentrated on the thresholds (values exactly at them included), with
NaN for unknown values; the scalar form gets None for those. The speed trend's array form
is compared with SpeedTrend added one sample at a time, bit for bit.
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

from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.trend import speed_trend_array, SpeedTrend
from hypoid_ros.surface.sample import CriticalSpeed
import numpy as np
import pytest

pytestmark = pytest.mark.unit

N = 4000


def _none(x):
    return None if math.isnan(x) else float(x)


def _near(rng, centre, spread, n=N):
    """Values around ``centre``: a third exactly on it, the rest within +/- spread."""
    x = centre + rng.uniform(-spread, spread, n)
    x[rng.random(n) < 0.3] = centre
    return x


def test_value_valid():
    rng = np.random.default_rng(1)
    limit = 50.0
    values = _near(rng, limit, 5.0) * rng.choice([-1.0, 1.0], N)
    values[rng.random(N) < 0.05] = np.nan
    values[rng.random(N) < 0.05] = np.inf
    missing = rng.random(N) < 0.05
    got = cond.value_valid_array(values, limit, missing)
    want = [cond.value_valid(None if m else float(v), limit) for v, m in zip(values, missing)]
    assert got.tolist() == want
    assert 0 < sum(want) < N


def test_pair_status_and_blocking():
    rng = np.random.default_rng(2)
    timeout, max_age = 0.5, 0.05
    t = np.sort(rng.uniform(0.0, 100.0, N))
    speed_t = t - np.where(rng.random(N) < 0.1, _near(rng, timeout, 0.01), 0.0)
    torque_t = t - rng.choice([0.0, max_age, timeout, 0.02, 0.07, 0.6], N)
    torque_t[rng.random(N) < 0.05] = np.nan
    speed_t[rng.random(N) < 0.02] = np.nan
    speed_valid = rng.random(N) > 0.1
    torque_valid = rng.random(N) > 0.1
    got = cond.pair_status_array(t, speed_t, torque_t, speed_valid, torque_valid, timeout,
                                 max_age)
    want = [cond.pair_status(a, _none(b), _none(c), bool(d), bool(e), timeout, max_age)
            for a, b, c, d, e in zip(t, speed_t, torque_t, speed_valid, torque_valid)]
    assert [cond.PAIR_CODES[g] for g in got] == want
    assert set(want) == set(cond.PAIR_CODES)
    last = t - rng.choice([0.0, 0.2, timeout, 0.8], N)
    last[rng.random(N) < 0.1] = np.nan
    got = cond.blocking_array(got, t, last, timeout)
    want = [cond.blocking(s, a, _none(b), timeout) for s, a, b in zip(want, t, last)]
    assert got.tolist() == want
    assert len(set(want)) == 4


def test_load_and_kv_conditions():
    # The rules against their statement, sample by sample in plain Python.
    rng = np.random.default_rng(3)
    judged = rng.random(N) > 0.2
    surface_light = rng.random(N) < 0.2
    torque = _near(rng, 2.0, 1.0) * rng.choice([-1.0, 1.0], N)
    light = cond.light_load(judged, surface_light, torque, 2.0)
    assert light.tolist() == [bool(j) and (bool(s) or abs(float(q)) < 2.0)
                              for j, s, q in zip(judged, surface_light, torque)]
    kv = _near(rng, 1.5, 0.2)
    kv[rng.random(N) < 0.2] = np.nan
    with np.errstate(invalid='ignore'):
        for threshold in (1.4, 1.5):
            assert cond.kv_reached(kv, threshold).tolist() == [
                _none(x) is not None and x >= threshold for x in kv]
            assert cond.kv_below(kv, threshold).tolist() == [
                _none(x) is None or x < threshold for x in kv]
            assert not cond.kv_reached(kv, threshold, on=False).any()
            assert cond.kv_below(kv, threshold, on=False).all()
    rate = _near(rng, 5.0, 2.0) * rng.choice([-1.0, 1.0], N)
    rate[rng.random(N) < 0.2] = np.nan
    for horizon in (0.0, 3.0):
        assert cond.trend_usable_array(rate, horizon, 5.0).tolist() == [
            cond.trend_usable(_none(r), horizon, 5.0) for r in rate]


def _criticals(rng, n):
    return [CriticalSpeed(float(s), float(s) / 10.0, i % 3, f'mode {i}', 1 + i % 2,
                          kv_peak=float(p))
            for i, (s, p) in enumerate(zip(rng.uniform(50.0, 1000.0, n),
                                           rng.uniform(1.0, 3.0, n)))]


def _predictions(rng, index, speed_abs):
    """Make up a breach per (critical, sample); return both forms of its lookup."""
    table = {c.speed_rad_s: rng.random(speed_abs.size) < 0.6 for c in index.criticals}
    asked = []

    def array_form(criticals, samples, bounds):
        asked.append(len(criticals))
        assert len(bounds) == len(criticals) + 1 and bounds[-1] == samples.size
        return np.concatenate([table[c.speed_rad_s][samples[a:b]]
                               for c, a, b in zip(criticals, bounds, bounds[1:])])

    def scalar_form(k):
        return lambda c: bool(table[c.speed_rad_s][k])
    return array_form, scalar_form, asked


@pytest.mark.parametrize('multiple', [1.0, 1.5, 4.0])
def test_nearest_and_in_band(multiple):
    rng = np.random.default_rng(5)
    index = cond.CriticalIndex(_criticals(rng, 30), 0.05)
    speeds = np.concatenate([rng.uniform(0.0, 1100.0, N // 2),
                             np.array(index.speeds), np.array(index.speeds) * 1.05,
                             rng.choice(index.speeds, N // 4) * (1.0 + 0.05 * multiple)])
    nearest = index.nearest_array(speeds)
    assert [index.criticals[i] for i in nearest] == [index.nearest(float(s)) for s in speeds]
    judged = rng.random(speeds.size) > 0.3
    array_form, scalar_form, asked = _predictions(rng, index, speeds)
    for kv_warn in (cond.Limits(kv_warn=1.5), cond.Limits(kv_warn=2.2)):
        got = index.in_band_array(speeds, kv_warn, multiple, judged, array_form)
        want = [index.in_band(float(s), kv_warn, multiple,
                              scalar_form(k) if judged[k] else None) is not None
                for k, s in enumerate(speeds)]
        assert got.tolist() == want
        assert 0 < sum(want) < speeds.size
    # All predictions of one call are asked for at once.
    assert asked == [len(index.dangerous(cond.Limits(kv_warn=1.5))),
                     len(index.dangerous(cond.Limits(kv_warn=2.2)))]


def test_nearest_without_criticals():
    index = cond.CriticalIndex([], 0.05)
    assert index.nearest(10.0) is None
    assert index.nearest_array(np.array([10.0])).tolist() == [-1]


def test_approach():
    rng = np.random.default_rng(6)
    index = cond.CriticalIndex(_criticals(rng, 12), 0.05)
    speeds = rng.uniform(0.0, 1100.0, N)
    rate = rng.uniform(-200.0, 200.0, N)
    rate[rng.random(N) < 0.1] = np.nan
    rate[rng.random(N) < 0.05] = 0.0
    judged = rng.random(N) > 0.3
    array_form, scalar_form, _ = _predictions(rng, index, speeds)
    for horizon in (0.5, 3.0, math.inf):
        limits = cond.Limits(kv_warn=1.5)
        got = index.approach_array(speeds, rate, limits, 1.0, judged, array_form, horizon)
        want = [index.approach(float(s), _none(r), limits, 1.0,
                               scalar_form(k) if judged[k] else None, horizon) is not None
                for k, (s, r) in enumerate(zip(speeds, rate))]
        assert got.tolist() == want
        assert 0 < sum(want) < N


def _first_band_ahead(index, speed_abs, rate, limits, multiple, predicted, horizon):
    """Return the approach by its definition: of every dangerous band, the first reached."""
    if rate is None or rate == 0.0:
        return None
    direction = math.copysign(1.0, rate)
    found = []
    for k, c in enumerate(index.dangerous(limits)):
        edge = c.speed_rad_s - direction * cond.band_half_width(c, index.zeta, multiple)
        t, ahead = cond.band_ahead(edge, speed_abs, rate, horizon)
        if ahead and predicted(c):
            found.append((t, c.speed_rad_s, k, c))
    return min(found, key=lambda item: item[:3]) if found else None


def test_approach_searches_the_bands_ahead_alone():
    """The bands beyond the speed in the direction of travel give what a scan of all gives."""
    rng = np.random.default_rng(9)
    criticals = _criticals(rng, 30)
    # Twins of some (the same band): of equal times and speeds the first one counts.
    criticals += [CriticalSpeed(c.speed_rad_s, c.frequency_hz, c.mode_index, 'twin',
                                c.harmonic, kv_peak=c.kv_peak) for c in criticals[:6]]
    index = cond.CriticalIndex(criticals, 0.05)
    limits, multiple = cond.Limits(kv_warn=1.5), 1.0
    edges = [c.speed_rad_s + sign * cond.band_half_width(c, index.zeta, multiple)
             for c in index.dangerous(limits) for sign in (-1.0, 1.0)]
    # On the edges exactly, next to them, and anywhere.
    speeds = np.concatenate([edges, np.nextafter(edges, 0.0), np.nextafter(edges, 2e3),
                             rng.uniform(0.0, 1100.0, N)])
    rates = rng.choice([-1.0, 1.0], speeds.size) * 10.0 ** rng.uniform(-3.0, 4.0, speeds.size)
    rates[rng.random(speeds.size) < 0.05] = np.nan
    breach = rng.random((len(index.criticals), speeds.size)) < 0.7
    position = {id(c): i for i, c in enumerate(index.criticals)}
    found = 0
    for horizon in (0.5, 3.0, math.inf):
        for k, (s, r) in enumerate(zip(speeds.tolist(), rates.tolist())):
            def predicted(c):
                return bool(breach[position[id(c)], k])
            got = index.approach(s, r, limits, multiple, predicted, horizon)
            want = _first_band_ahead(index, s, r, limits, multiple, predicted, horizon)
            if want is None:
                assert got is None
            else:
                assert got.critical is want[3] and got.time_s == want[0]
                found += 1
    assert 0 < found < 3 * speeds.size


@pytest.mark.parametrize('case', ['even', 'bursts'])
def test_speed_trend_array_is_speed_trend(case):
    rng = np.random.default_rng(7)
    n = 20000
    if case == 'even':
        dt = np.full(n, 0.01)
    else:
        # Stretches of 1 kHz among 20 Hz: the rebuilds of the sums fall unevenly.
        dt = np.where((np.arange(n) // 2000) % 3 == 0, 0.001, 0.05)
    dt[rng.random(n) < 0.01] = 0.0
    times = np.cumsum(dt)
    speeds = np.abs(300.0 + np.cumsum(rng.normal(0.0, 1.0, n)))
    run_id = np.cumsum(rng.random(n) < 0.0005)
    window = 0.5
    got = speed_trend_array(times, speeds, run_id, window)
    trend = SpeedTrend(window)
    want = []
    for k in range(n):
        if k and run_id[k] != run_id[k - 1]:
            trend.reset()
        trend.add(float(times[k]), float(speeds[k]))
        r = trend.rate()
        want.append(math.nan if r is None else r)
    np.testing.assert_array_equal(got, np.array(want))
    assert np.isfinite(got).sum() > n // 2


def test_the_separation_margin_is_one_rule_for_the_sample_and_the_bands():
    """F_bar / (F_bar - F_min): 1 at F_min = 0, below 1 apart, to 0 as the load vanishes."""
    static = np.array([100.0, 100.0, 100.0, 1e-12, 100.0, 100.0])
    minimum = np.array([0.0, -50.0, 20.0, -51.6, 100.0, np.nan])
    got = cond.separation_margin(minimum, static)
    np.testing.assert_allclose(got[:4], [1.0, 2.0 / 3.0, 1.25, 1e-12 / (1e-12 + 51.6)],
                               rtol=1e-15)
    assert np.isinf(got[4:]).all()
    for f_min, f_bar, want in zip(minimum, static, got):
        assert cond.separation_margin(float(f_min), float(f_bar)) == want
        assert cond.governing(None, 0.0, 0.0, None, 0.0, float(f_min), float(f_bar)) == (
            'separation', want)
