"""Beyond the surface: the envelope force above the speed range, the LDD's overflow row."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv

from hypoid_ros.analysis.drive_cycle import load_drive_cycle, pinion_load, sample_times
from hypoid_ros.analysis.durability_run import file_durability
from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.common.paths import share_path
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.live import LiveDamage
from hypoid_ros.durability.report import durability_report
from hypoid_ros.durability.speed_bound import envelope_peak_force, with_speed_bound
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.surface.nonlinear_nodes import VALID_LINEAR
import numpy as np
import pytest

pytestmark = pytest.mark.unit

# SHA-256 of bags/drive_cycles/us06.csv (bags/README.md).
US06_SHA256 = 'c8f0beb1fadace09a8fdfc176848e55ddd15ee1d8bd087523a7b6f7f8117a32e'


def test_the_envelope_bounds_every_query_of_the_speed_range(surface):
    rng = np.random.default_rng(3)
    top = surface.speed_range_rad_s[1]
    lo, hi = surface.torque_range_n_m
    for flank, sign, edge in (('drive', 1.0, hi), ('coast', -1.0, -lo)):
        speed = rng.uniform(0.0, top, 20000)
        # Torques inside the range and up to twice beyond it.
        torque = rng.uniform(0.0, 2.0 * edge, speed.size)
        answer = surface.query_arrays(speed, sign * torque, nearest=False, bounds=False)
        usable = np.isfinite(answer.peak_force_n) & (answer.peak_force_n > 0.0)
        assert usable.mean() > 0.99
        bound = envelope_peak_force(surface, flank, torque)
        assert np.all(bound[usable] >= answer.peak_force_n[usable] * (1.0 - 1e-12))
        # Never below the static force, and it is the worst of the range, not far above it:
        # the query at its speed nodes reaches it at the torque nodes.
        static = surface.tables[flank].static_force_per_torque * torque
        assert np.all(bound >= static)
        nodes = surface.tables[flank].torques_n_m
        # The speed nodes themselves among the dense speeds: a node solved alone (the time
        # integration where no harmonic balance converged) may peak above its neighbours.
        dense = np.union1d(np.linspace(0.0, top, 40001), surface.speeds_rad_s)
        validity = surface.tables[flank].validity
        for j in np.flatnonzero(nodes > 0.0)[::9]:
            t = nodes[j]
            worst = surface.query_arrays(dense, np.full(dense.size, sign * t), nearest=False,
                                         bounds=False).peak_force_n.max()
            assert worst <= envelope_peak_force(surface, flank, [t])[0] * (1.0 + 1e-12)
            # Where every speed node is linear the query reaches the envelope; where the
            # teeth separate at some speed the envelope keeps the linear extreme there too,
            # above the nonlinear answer (a bound, not the answer).
            if np.all(validity[:, j] == VALID_LINEAR):
                assert worst >= 0.95 * envelope_peak_force(surface, flank, [t])[0]


def test_only_the_samples_above_the_speed_range_get_the_bound(surface):
    top = surface.speed_range_rad_s[1]
    speed = np.array([100.0, top * 1.01, -top * 1.2, np.nan, top * 1.5, top])
    torque = np.array([50.0, 200.0, 200.0, 100.0, np.nan, -80.0])
    peak = np.array([1e4, np.nan, np.nan, np.nan, np.nan, 7e3])
    force, above = with_speed_bound(surface, speed, torque, peak)
    assert above.tolist() == [False, True, True, False, False, False]
    assert force[0] == 1e4 and force[5] == 7e3 and np.isnan(force[3:5]).all()
    # +speed +torque is drive, -speed +torque coast (the surface's flanks).
    assert force[1] == envelope_peak_force(surface, 'drive', [200.0])[0]
    assert force[2] == envelope_peak_force(surface, 'coast', [200.0])[0]


def _fast_stream(surface, model):
    """Ten seconds at 200 N*m, the middle four above the surface's speed range."""
    t = 0.01 * np.arange(1001)
    top = surface.speed_range_rad_s[1]
    speed = np.where((t >= 3.0) & (t < 7.0), 1.1 * top, 0.5 * top)
    torque = np.full(t.size, 200.0)
    return analyze_samples(surface, MonitorConfig(), t, speed, t, torque, joint_state=True)


def test_a_speed_above_the_range_adds_bounded_flagged_damage(surface, model, tmp_path):
    result = _fast_stream(surface, model)
    above = np.abs(result.speed_rad_s) > surface.speed_range_rad_s[1]
    # The analysis gives no force there: without the bound the damage would be 0.
    assert np.isnan(result.peak_force_n[above]).all() and above.sum() == 400
    out = file_durability(str(tmp_path), 'fast', result, surface, model, DurabilityConfig(),
                          plots=False)
    flagged = out['above_speed_range']
    assert flagged['samples'] == 400
    assert flagged['time_s'] == pytest.approx(4.0, abs=0.011)
    acc = out['accumulator']
    assert acc.totals['uncovered_s'] == 0.0
    # Charged with the envelope: at least the K_v = 1 damage of the same cycles, and the
    # K_v = 1 sums now count the time above the range too.
    cycles_above = flagged['time_s'] * 1.1 * surface.speed_range_rad_s[1] / (2 * np.pi)
    per_cycle_static = model.damage_per_cycle(200.0 * model.tangential_per_torque)[0]
    for j, mode in enumerate(acc.damage()):
        static = cycles_above * model.cycles_per_revolution[j] * per_cycle_static[j]
        assert flagged['damage'][mode] >= static * (1.0 - 1e-9)
        assert 0.0 < flagged['damage'][mode] < out['damage'][mode]
    # Live (the node's flush) charges the same.
    live = LiveDamage(model, DurabilityConfig(), surface, str(tmp_path / 'state.json'),
                      'asset', 1e9, 10.0)
    for k in range(len(result)):
        live.add(result.t_s[k], result.speed_rad_s[k], result.torque_n_m[k],
                 result.peak_force_n[k])
    live.flush()
    assert live.accumulator.damage() == pytest.approx(acc.damage(), rel=1e-12)


@pytest.fixture(scope='module')
def us06():
    cycle = load_drive_cycle(share_path('bags', 'drive_cycles', 'us06.csv'), US06_SHA256)
    return pinion_load(cycle, sample_times(float(cycle.time_s[-1]), 50))


def _ldd(path):
    with open(path, newline='', encoding='utf-8') as stream:
        return list(csv.DictReader(stream))


def test_the_ldd_covers_the_us06_torques(surface, model, us06, tmp_path):
    t, w, q = us06.time_s, us06.pinion_speed_rad_s, us06.pinion_torque_n_m
    f = np.abs(q) * model.tangential_per_torque / model.tangential_per_normal
    largest = float(np.abs(q[:-1]).max())
    config = DurabilityConfig()
    # The default bins reach the surface's torque range on both flanks.
    assert config.torque_edges_n_m[-1] >= max(abs(x) for x in surface.torque_range_n_m)
    out = durability_report(str(tmp_path), 'us06', model, config, t, w, q, f, plots=False)
    rows = _ldd(tmp_path / 'us06_ldd.csv')
    assert not any(r['overflow'] == 'True' for r in rows)
    top = max((r for r in rows if float(r['time_s']) > 0.0),
              key=lambda r: float(r['torque_hi_n_m']))
    assert float(top['torque_lo_n_m']) <= largest < float(top['torque_hi_n_m'])
    assert out['torque_overflow']['time_s'] == 0.0
    # Bins that stop short of the torques: an overflow row per cell, flagged, up to the
    # largest torque seen there; the LDD still sums to the totals.
    short = DurabilityConfig(torque_edges_n_m=tuple(range(0, 401, 20)))
    out = durability_report(str(tmp_path), 'short', model, short, t, w, q, f, plots=False)
    acc = out['accumulator']
    rows = _ldd(tmp_path / 'short_ldd.csv')
    over = [r for r in rows if r['overflow'] == 'True']
    assert over and all(float(r['torque_lo_n_m']) == 400.0 for r in over)
    assert max(float(r['torque_hi_n_m']) for r in over) == largest
    held = np.abs(q[:-1]) > 400.0
    assert sum(float(r['time_s']) for r in over) == pytest.approx(
        float(np.diff(t)[held].sum()), rel=1e-12)
    assert out['torque_overflow']['largest_n_m'] == largest
    assert sum(float(r['time_s']) for r in rows) == pytest.approx(acc.totals['time_s'])
    assert sum(float(r['revolutions']) for r in rows) == pytest.approx(
        acc.totals['revolutions'])
    assert all(float(r['time_s']) >= -1e-9 for r in rows)
    # Per cell, the top bin and its overflow row are the accumulator's open top bin.
    for r in over:
        flank = ('drive', 'coast').index(r['flank'])
        i = short.speed_edges_rpm.index(float(r['speed_lo_rpm']))
        top_row = [x for x in rows if x['flank'] == r['flank'] and x['speed_lo_rpm'] ==
                   r['speed_lo_rpm'] and float(x['torque_lo_n_m']) == 380.0][0]
        assert float(top_row['time_s']) + float(r['time_s']) == pytest.approx(
            acc.ldd_time_s[flank, i, -1], rel=1e-12)
