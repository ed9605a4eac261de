"""Load spectrum, rainflow and Miner sums against independent references."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.common.paths import share_path
from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.config import DurabilityConfig, DurabilityConfigError
from hypoid_ros.durability.damage import MODE_NAMES, MODES, STRESS_KEYS
from hypoid_ros.durability.sn_curve import SNCurve
from hypoid_ros.rating.data import load_rating_data
from hypoid_ros.rating.life import y_nt, Y_NT_POINTS, z_nt, Z_NT_POINTS
from hypoid_ros.rating.rate import rate, stresses
import numpy as np
import pytest
from scipy.optimize import brentq

pytestmark = pytest.mark.unit

TWO_PI = 2.0 * math.pi


@pytest.fixture(scope='module')
def data():
    return load_rating_data(share_path('config', 'rating', 'gear_pair_rating.yaml'))


def _reference_cycles(data, mode, force_n):
    """N_f by root-finding sigma_end * factor(N) = sigma on the rating's own functions."""
    summary, _ = rate(data)
    name, key, member = MODES[mode]
    n_l = (data.pinion, data.wheel)[member].N_L_cycles
    if name.startswith('pitting'):
        factor = z_nt
        end = summary['sigma_HP{}_MPa'.format(member + 1)] / z_nt(n_l, data.life_optimum)
    else:
        factor = y_nt
        end = summary['sigma_FP{}_MPa'.format(member + 1)] / y_nt(n_l, data.life_optimum)
    sigma = stresses(data, force_n, K_v=1.0)[key]
    lowest = end * factor(1e10, data.life_optimum)
    if sigma < lowest:
        # Haibach beyond the last corner: slope 2k - 1 of the segment knee -> 1e10 cycles
        # (knees of the standard's tables: 5e7 pitting, 3e6 root).
        knee = 5e7 if factor is z_nt else 3e6
        k = math.log(1e10 / knee) / math.log(end / lowest)
        return 1e10 * (lowest / sigma) ** (2.0 * k - 1.0)
    log_n = brentq(lambda x: end * factor(10.0 ** x, data.life_optimum) - sigma, 3.0, 10.0,
                   xtol=1e-14, rtol=1e-14)
    return 10.0 ** log_n


def _constant(model, torque, rpm, revolutions, dt=0.01):
    speed = rpm / 30.0 * math.pi
    n = int(round(revolutions * TWO_PI / (speed * dt))) + 1
    t = np.arange(n) * dt
    static = torque * model.tangential_per_torque / model.tangential_per_normal
    return t, np.full(n, speed), np.full(n, torque), np.full(n, static)


def test_sn_inverse_round_trips_the_life_factors():
    for points, factor in ((Z_NT_POINTS, z_nt), (Y_NT_POINTS, y_nt)):
        for optimum in (False, True):
            curve = SNCurve(points, 1000.0, optimum, 'none')
            lo = 1.0 if optimum else points[-1][1]
            r = np.linspace(lo + 1e-6, points[0][1] - 1e-6, 57)
            n_f = curve.cycles_to_failure(1000.0 * r)
            np.testing.assert_allclose(factor(n_f, optimum), r, rtol=1e-12)
            assert curve.cycles_to_failure(1000.0 * (lo - 1e-3)) == math.inf


def test_haibach_tail_continues_from_the_endurance_corner():
    curve = SNCurve(Z_NT_POINTS, 1000.0, False, 'haibach')
    # Last segment 5e7 -> 1e10 cycles, factor 1.0 -> 0.85: k = log(200) / log(1 / 0.85).
    k = math.log(200.0) / math.log(1.0 / 0.85)
    assert curve.haibach_exponent == pytest.approx(2.0 * k - 1.0, rel=1e-12)
    assert curve.cycles_to_failure(850.0) == pytest.approx(1e10, rel=1e-12)
    assert curve.cycles_to_failure(800.0) == pytest.approx(
        1e10 * (0.85 / 0.8) ** (2.0 * k - 1.0), rel=1e-12)
    assert curve.cycles_to_failure(0.0) == math.inf


def test_stress_table_matches_the_rating(data, model):
    # Beyond the table's 1 N .. 1e6 N the end segments' power laws continue. Around
    # 2139.7 N = 100 N/mm * 25.5 mm * cos 50 / cos 40 the line load reaches 100 N/mm and
    # C_F reaches 1, a kink inside K_H-alpha's transition for the bundled pair.
    forces = np.concatenate([np.geomspace(1e-3, 1e7, 41), np.geomspace(800.0, 2e4, 41),
                             np.geomspace(2100.0, 2180.0, 41)])
    table = model.table.stress(forces)
    direct = np.array([[stresses(data, f, K_v=1.0)[key] for key in STRESS_KEYS]
                       for f in forces])
    # Exact power laws outside the K_H-alpha transition, a cubic spline inside it.
    np.testing.assert_allclose(table, direct, rtol=1e-9)


def test_held_forces_are_evaluated_once_per_run(model):
    """Runs of equal forces (held signals) give what evaluating each value gives."""
    rng = np.random.default_rng(11)
    held = np.repeat(rng.uniform(-5e3, 4e4, 300), rng.integers(1, 30, 300))
    held[rng.random(held.size) < 0.02] = np.nan
    held[:40] = 0.0
    varying = rng.uniform(1e2, 4e4, held.size)
    assert model.damage_per_cycle(held)[:40].max() == 0.0
    for forces in (held, np.concatenate([varying, held]), varying, held[:50]):
        # The evaluation of every value as it is, without looking for runs.
        np.testing.assert_array_equal(model.damage_per_cycle(forces),
                                      model._per_cycle(forces))


@pytest.mark.parametrize('torque', [300.0, 600.0])
def test_constant_torque_gives_n_over_n_f(data, model, torque):
    revolutions = 2000.0
    acc = Accumulator(model, DurabilityConfig())
    t, w, q, f = _constant(model, torque, 3000.0, revolutions)
    acc.update(t, w, q, f)
    assert acc.totals['revolutions'] == pytest.approx(revolutions, rel=1e-12)
    force = torque * model.tangential_per_torque
    got = acc.damage(dynamic=False)
    for mode, name in enumerate(MODE_NAMES):
        n_f = _reference_cycles(data, mode, force)
        cycles = revolutions * (1.0 if MODES[mode][2] == 0 else data.z_1 / data.z_2)
        assert got[name] == pytest.approx(cycles / n_f, rel=1e-9), name


def test_two_block_spectrum_is_the_sum_of_its_blocks(model):
    config = DurabilityConfig()
    blocks = []
    for torque, rpm in ((250.0, 2000.0), (-150.0, 4500.0)):
        acc = Accumulator(model, config)
        acc.update(*_constant(model, torque, rpm, 500.0))
        blocks.append(acc)
    both = Accumulator(model, config)
    t1, w1, q1, f1 = _constant(model, 250.0, 2000.0, 500.0)
    t2, w2, q2, f2 = _constant(model, -150.0, 4500.0, 500.0)
    # The blocks joined with a gap longer than max_gap_s between them.
    both.update(np.concatenate([t1, t1[-1] + 10.0 + t2]), np.concatenate([w1, w2]),
                np.concatenate([q1, q2]), np.abs(np.concatenate([f1, f2])))
    for dyn in (True, False):
        want = {k: blocks[0].damage(dyn)[k] + blocks[1].damage(dyn)[k] for k in MODE_NAMES}
        assert both.damage(dyn) == pytest.approx(want, rel=1e-12)
    np.testing.assert_allclose(both.ldd_revolutions,
                               blocks[0].ldd_revolutions + blocks[1].ldd_revolutions,
                               rtol=1e-12)
    assert both.totals['gap_s'] == pytest.approx(10.0)
    # Drive block on flank 0, coast block on flank 1.
    assert both.damage_static[:, 0] == pytest.approx(blocks[0].damage_static[:, 0])
    assert both.damage_static[:, 1] == pytest.approx(blocks[1].damage_static[:, 1])


def _random_stream(model, n, seed):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.005, 0.02, n))
    speed = 300.0 + 100.0 * np.sin(t / 3.0) + rng.normal(0.0, 5.0, n)
    torque = 150.0 * np.sin(t / 2.0) + rng.normal(0.0, 20.0, n)
    static = np.abs(torque) * model.tangential_per_torque / model.tangential_per_normal
    peak = static * rng.uniform(1.0, 1.6, n)
    band = rng.integers(-1, 3, n)
    speed[rng.integers(0, n, 5)] = np.nan
    peak[rng.integers(0, n, 5)] = np.nan
    t[n // 2:] += 5.0   # one gap
    return t, speed, torque, peak, band


def test_chunked_equals_whole_and_dynamics_never_lower(model):
    stream = _random_stream(model, 3000, 7)
    whole = Accumulator(model, DurabilityConfig())
    whole.update(*stream)
    chunked = Accumulator(model, DurabilityConfig())
    rng = np.random.default_rng(3)
    cuts = np.sort(rng.choice(np.arange(1, 3000), 300, replace=False))
    pieces = [np.split(a, cuts) for a in stream]
    for i in range(len(cuts) + 1):
        chunked.update(*(p[i] for p in pieces))
    for name in ('ldd_time_s', 'ldd_revolutions', 'damage_dynamic', 'damage_static'):
        np.testing.assert_allclose(getattr(chunked, name), getattr(whole, name), rtol=1e-12)
    np.testing.assert_allclose(chunked.rainflow.cycles(), whole.rainflow.cycles(), atol=1e-12)
    assert chunked.totals == pytest.approx(whole.totals, rel=1e-12)
    assert whole.totals['gap_s'] > 5.0 and whole.totals['invalid_s'] > 0.0
    assert whole.totals['uncovered_s'] > 0.0
    assert np.all(whole.damage_dynamic >= whole.damage_static)
    assert np.all(whole.damage_dynamic.sum(axis=1) > whole.damage_static.sum(axis=1))
    for band, dyn in whole.band_damage_dynamic.items():
        assert np.all(dyn >= whole.band_damage_static[band])
    total = sum(whole.band_damage_dynamic.values())
    np.testing.assert_allclose(total, whole.damage_dynamic.sum(axis=1), rtol=1e-12)


def test_config_errors_name_the_field():
    with pytest.raises(DurabilityConfigError, match='speed_edges_rpm'):
        DurabilityConfig(speed_edges_rpm=(0.0, 100.0, 50.0))
    with pytest.raises(DurabilityConfigError, match='max_gap_s.*-1'):
        DurabilityConfig(max_gap_s=-1.0)
    with pytest.raises(DurabilityConfigError, match='below_endurance'):
        DurabilityConfig(below_endurance='linear')
    with pytest.raises(DurabilityConfigError, match='bins'):
        DurabilityConfig.from_mapping({'bins': 3})
