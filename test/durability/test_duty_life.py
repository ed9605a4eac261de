"""Life at the duty by three S-N readings: curves, sums, sensitivity, equivalent torque."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.damage import DamageModel, MODE_COLUMN, MODE_NAMES
from hypoid_ros.durability.duty_life import (
    duty_lives, equivalent_torque, reading_models, READINGS)
from hypoid_ros.durability.sn_curve import SNCurve
from hypoid_ros.rating.life import Y_NT_POINTS, Z_NT_POINTS
from hypoid_testing import durability_writer as writer
import numpy as np
import pytest
from scipy.special import logsumexp

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def models(model):
    return reading_models(model.data)


def _line_through_last_segment(points, optimum, r):
    """log10 N on the log-log line through the last sloped segment's corners, at r."""
    corners = [list(p) for p in points]
    if optimum:
        corners[-1][1] = 1.0
        corners = corners[:-1] if corners[-2][1] == 1.0 else corners
    (n0, f0), (n1, f1) = corners[-2], corners[-1]
    slope = (math.log10(n1) - math.log10(n0)) / (math.log10(f0) - math.log10(f1))
    return math.log10(n1) + slope * (math.log10(f1) - math.log10(r)), slope


@pytest.mark.parametrize('points', [Z_NT_POINTS, Y_NT_POINTS], ids=['Z_NT', 'Y_NT'])
@pytest.mark.parametrize('optimum', [False, True])
def test_the_three_readings_below_the_lowest_factor(points, optimum):
    sigma_end = 1000.0
    curves = {below: SNCurve(points, sigma_end, optimum, below)
              for below in ('none', 'elementary', 'haibach')}
    f_end = curves['none'].lowest_factor
    assert f_end == (1.0 if optimum else points[-1][1])
    for r in (0.99 * f_end, 0.8 * f_end, 0.5 * f_end):
        line, k = _line_through_last_segment(points, optimum, r)
        n_end = line - k * (math.log10(f_end) - math.log10(r))
        logs = {b: float(c.log_cycles_to_failure(r * sigma_end)[0]) for b, c in curves.items()}
        # ISO 10300's curve alone: no damage below its lowest factor (Miner's original rule).
        assert logs['none'] == math.inf
        # Elementary Miner: the sloped line continued with its exponent k.
        assert logs['elementary'] == pytest.approx(line, abs=1e-9)
        # Haibach: exponent 2k - 1 from the same corner.
        assert logs['haibach'] == pytest.approx(
            n_end + (2.0 * k - 1.0) * (math.log10(f_end) - math.log10(r)), abs=1e-9)
        assert logs['elementary'] < logs['haibach'] < logs['none']
    # On and above the curve the readings are one curve.
    for r in (f_end, 1.0, 1.3, 1.7):
        values = {float(c.log_cycles_to_failure(r * sigma_end)[0]) for c in curves.values()}
        assert len(values) == 1


def _accumulated(model, config, *arrays):
    acc = Accumulator(model, config)
    return acc, acc.update(*arrays)


def test_lives_are_the_accumulators_sums_by_each_reading(model, models):
    t, w, q, f = writer.stream(model, 0, 4000)
    hours = None
    for name, below in READINGS:
        acc, iv = _accumulated(DamageModel(model.data, below),
                               DurabilityConfig(below_endurance=below), t, w, q, f)
        hours = acc.totals['time_s'] / 3600.0
        lives = duty_lives(models, iv, 12.5, hours)[name]
        for j, mode in enumerate(MODE_NAMES):
            d = float(acc.damage_dynamic[j].sum())
            assert lives[mode]['damage'] == pytest.approx(d, rel=1e-12, abs=0.0)
            assert lives[mode]['damage_kv1'] == pytest.approx(
                float(acc.damage_static[j].sum()), rel=1e-12, abs=0.0)
            if d > 0.0:
                assert lives[mode]['km'] == pytest.approx(12.5 / d, rel=1e-12)
                assert lives[mode]['hours'] == pytest.approx(hours / d, rel=1e-12)
            else:
                assert lives[mode]['km'] is None and lives[mode]['hours'] is None
    assert hours == pytest.approx(39.99 / 3600.0, rel=1e-12)


def test_a_5_percent_stress_error_in_the_tail_is_the_power_law(model, models):
    t, w, q, f = writer.stream(model, 0, 4000)
    _, iv = _accumulated(model, DurabilityConfig(), t, w, q, f)
    lives = duty_lives(models, iv, None, 1.0)
    # Every stress of this stream lies below the curves' lowest factor, also at x1.05.
    for mode in MODE_NAMES:
        assert 0.0 < lives['haibach'][mode]['highest_stress_ratio'] < 1.0 / 1.05
        assert lives['iso_10300'][mode]['damage_at'] == {'0.95': 0.0, '1': 0.0, '1.05': 0.0}
        assert lives['iso_10300'][mode]['hours_at'] == {'0.95': None, '1': None, '1.05': None}
    for name in ('miner_elementary', 'haibach'):
        for j, mode in enumerate(MODE_NAMES):
            exponent = models[name].curves[j].tail_exponent
            life = lives[name][mode]
            assert life['km'] is None     # no distance given
            assert life['hours_at']['1'] / life['hours_at']['1.05'] == pytest.approx(
                1.05 ** exponent, rel=1e-9)
            assert life['hours_at']['0.95'] / life['hours_at']['1'] == pytest.approx(
                (1.0 / 0.95) ** exponent, rel=1e-9)
    assert models['haibach'].curves[0].tail_exponent == pytest.approx(64.2, abs=0.05)


def test_equivalent_torque_is_the_power_mean_of_the_torques(model, models):
    # Torques where K_H-alpha stays at its limit: sigma_H ~ F^0.5, sigma_F ~ F exactly, and
    # every stress below the lowest factor, so D ~ sum n sigma^p with the reading's p.
    rng = np.random.default_rng(7)
    n = 3000
    torque = rng.uniform(5.0, 55.0, n)
    t = 0.01 * np.arange(n)
    speed = np.full(n, 300.0)
    static = torque * model.tangential_per_torque / model.tangential_per_normal
    _, iv = _accumulated(model, DurabilityConfig(), t, speed, torque, static)
    lives = duty_lives(models, iv, None, 1.0)
    weights = np.log(iv.cycles[:, 0])
    for name in ('miner_elementary', 'haibach'):
        for j, mode in enumerate(MODE_NAMES):
            p = models[name].curves[j].tail_exponent / (2.0 if MODE_COLUMN[j] == 0 else 1.0)
            log_mean = (logsumexp(weights + p * np.log(torque[:-1])) - logsumexp(weights)) / p
            assert lives[name][mode]['equivalent_torque_n_m'] == pytest.approx(
                math.exp(log_mean), rel=1e-8)
    for mode in MODE_NAMES:
        assert lives['iso_10300'][mode]['equivalent_torque_n_m'] is None


def test_a_constant_torque_is_its_own_equivalent(model, models):
    for torque in (150.0, 500.0):       # below and above the pitting endurance stress
        for name, curve_model in models.items():
            for j, mode in enumerate(MODE_NAMES):
                per_cycle = float(curve_model.damage_per_cycle(
                    torque * model.tangential_per_torque)[0, j])
                found = equivalent_torque(curve_model, mode, 1e6, 1e6 * per_cycle)
                if per_cycle == 0.0:
                    assert found is None
                else:
                    assert found == pytest.approx(torque, rel=1e-9)
    # The ISO curve has no torque of a mean damage per cycle below 1 / N_end.
    assert equivalent_torque(models['iso_10300'], 'pitting_pinion', 1e6, 1e-6) is None
