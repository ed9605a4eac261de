"""Offline durability report: files read back, and live (sample by sample) = offline."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv
import math
import pathlib

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.bagio import fast_mcap
from hypoid_ros.cli.durability import main
from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.bands import band_per_sample
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.report import durability_report
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_testing import durability_writer as writer
import numpy as np
import pyarrow.parquet as pq
import pytest

pytestmark = pytest.mark.unit

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]


def _rows(path):
    with open(path, newline='', encoding='utf-8') as stream:
        return list(csv.DictReader(stream))


def test_report_tables_agree_with_the_accumulator(model, tmp_path):
    t, w, q, f = writer.stream(model, 0, 4000)
    band = np.where(np.arange(4000) % 7 == 0, 1, -1)
    out = durability_report(str(tmp_path), 's', model, DurabilityConfig(), t, w, q, f, band,
                            ['b0', 'b1'], km_per_revolution=1e-3, plots=True)
    acc = out['accumulator']
    for name in ('ldd', 'rainflow', 'damage', 'damage_by_band'):
        for ext in ('csv', 'parquet'):
            assert (tmp_path / f's_{name}.{ext}').is_file()
    for name in ('ldd', 'damage_bands', 'damage_time'):
        assert (tmp_path / f's_{name}.png').stat().st_size > 1000
    ldd = _rows(tmp_path / 's_ldd.csv')
    assert sum(float(r['time_s']) for r in ldd) == pytest.approx(acc.totals['time_s'])
    assert sum(float(r['revolutions']) for r in ldd) == pytest.approx(acc.totals['revolutions'])
    # A revolution at |omega| over dt: the stream is 40 s at 250..350 rad/s.
    assert acc.totals['time_s'] == pytest.approx(39.99, rel=1e-12)
    revs = np.sum(np.abs(w[:-1]) * np.diff(t)) / (2.0 * math.pi)
    assert acc.totals['revolutions'] == pytest.approx(revs, rel=1e-12)
    rain = _rows(tmp_path / 's_rainflow.csv')
    assert sum(float(r['cycles']) for r in rain) == pytest.approx(acc.rainflow.cycles().sum())
    damage = {(r['mode'], r['flank']): r for r in _rows(tmp_path / 's_damage.csv')}
    for mode in MODE_NAMES:
        both = float(damage[mode, 'both']['damage_dynamic'])
        assert both == out['damage'][mode]
        assert both == pytest.approx(float(damage[mode, 'drive']['damage_dynamic'])
                                     + float(damage[mode, 'coast']['damage_dynamic']))
        assert out['damage_per_km'][mode] == pytest.approx(both / (revs * 1e-3), rel=1e-12)
    bands = _rows(tmp_path / 's_damage_by_band.csv')
    assert {r['band'] for r in bands} == {'none', 'b1'}
    for mode in MODE_NAMES:
        total = sum(float(r['damage_dynamic']) for r in bands if r['mode'] == mode)
        assert total == pytest.approx(out['damage'][mode], rel=1e-12)
    table = pq.read_table(tmp_path / 's_damage.parquet').to_pylist()
    assert [(r['mode'], r['flank'], r['damage_dynamic']) for r in table] == [
        (r['mode'], r['flank'], float(r['damage_dynamic'])) for r in damage.values()]


def _bag_samples(surface, name):
    messages = fast_mcap.read_channels(str(REPO_ROOT / 'bags' / f'{name}.mcap'),
                                       ['/pinion_speed', '/pinion_torque'])
    s, q = messages['/pinion_speed'], messages['/pinion_torque']
    kinds = np.concatenate([np.zeros(s.rank.size, np.int8), np.ones(q.rank.size, np.int8)])
    return analyze_samples(
        surface, MonitorConfig(), speed_times=s.log_time_ns.astype(np.float64) * 1e-9,
        speeds=fast_mcap.decode_float64(s),
        torque_times=q.log_time_ns.astype(np.float64) * 1e-9,
        torques=fast_mcap.decode_float64(q),
        order=kinds[np.argsort(np.concatenate([s.rank, q.rank]), kind='stable')])


def test_live_sample_by_sample_equals_offline_on_a_bag(model, surface, tmp_path):
    result = _bag_samples(surface, 'resonance_dwell')
    band, names = band_per_sample(surface, result.speed_rad_s)
    assert np.any(band >= 0), 'the dwell bag runs inside a critical band'
    # The band index is the surface's nearest critical speed, inside its half-power band.
    finite = np.flatnonzero(np.isfinite(result.speed_rad_s))
    assert np.all(band[np.isnan(result.speed_rad_s)] == -1)
    for k in finite[::97]:
        c = surface.nearest_critical(abs(result.speed_rad_s[k]))
        inside = abs(abs(result.speed_rad_s[k]) - c.speed_rad_s) <= surface.zeta * c.speed_rad_s
        assert band[k] == (surface.critical_speeds.index(c) if inside else -1)
    config = DurabilityConfig()
    offline = durability_report(str(tmp_path), 'bag', model, config, result.t_s,
                                result.speed_rad_s, result.torque_n_m, result.peak_force_n,
                                band, names, plots=False)['accumulator']
    live = Accumulator(model, config)
    arrays = (result.t_s, result.speed_rad_s, result.torque_n_m, result.peak_force_n, band)
    for k in range(len(result)):
        live.update(*(a[k:k + 1] for a in arrays))
    assert live.damage() == pytest.approx(offline.damage(), rel=1e-9)
    assert live.damage(False) == pytest.approx(offline.damage(False), rel=1e-9)
    for b, dyn in offline.band_damage_dynamic.items():
        np.testing.assert_allclose(live.band_damage_dynamic[b], dyn, rtol=1e-9)
    np.testing.assert_allclose(live.ldd_revolutions, offline.ldd_revolutions, rtol=1e-9)
    np.testing.assert_allclose(live.rainflow.cycles(), offline.rainflow.cycles(), atol=1e-9)
    assert all(offline.damage()[m] >= offline.damage(False)[m] for m in MODE_NAMES)
    in_band = sum(v for b, v in offline.band_damage_dynamic.items() if b >= 0)
    assert np.all(in_band > 0.0)


def test_cli_on_a_bag(tmp_path, capsys):
    assert main([str(REPO_ROOT / 'bags' / 'runup.mcap'), '--output-dir', str(tmp_path),
                 '--no-plot']) == 0
    printed = capsys.readouterr().out
    assert 'pitting_pinion' in printed and 'km' in printed
    assert (tmp_path / 'runup_damage.csv').is_file()
    bad = tmp_path / 'bad.yaml'
    bad.write_text('max_gap_s: -2\n')
    assert main([str(REPO_ROOT / 'bags' / 'runup.mcap'), '--durability', str(bad)]) == 2
    assert 'max_gap_s: -2' in capsys.readouterr().err
    missing = str(tmp_path / 'missing.mcap')
    assert main([missing, '--output-dir', str(tmp_path)]) == 1
    assert 'missing.mcap' in capsys.readouterr().err
