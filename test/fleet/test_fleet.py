"""Fleet analysis on an in-process Dask cluster: the same results as serial analyze."""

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
import os
import pathlib

from hypoid_ros.analysis import job as job_module
from hypoid_ros.bagio import fast_mcap
from hypoid_ros.cli import analyze as analyze_cli
from hypoid_ros.common.paths import share_path
from hypoid_ros.fleet import inputs, rows, runner, synthetic
from hypoid_testing import groups
import numpy as np
import pyarrow.parquet as pq
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
TIMING = ('read_s', 'core_s', 'task_s', 'task_cpu_s')


@pytest.fixture(scope='module')
def surface_path(tmp_path_factory):
    """Return a current surface file of the bundled gear pair (private copy)."""
    from hypoid_testing.real_surface import bundled_copy
    return bundled_copy(tmp_path_factory.mktemp('surface'))


@pytest.fixture(scope='module')
def fleet_dir(tmp_path_factory):
    """Four synthetic assets (run-up and dwell), a corrupt bag and a foreign one."""
    root = tmp_path_factory.mktemp('fleet')
    bags = root / 'bags'
    paths = synthetic.write_fleet(str(bags), 4, seed=3, cycles=('runup', 'resonance_dwell'))
    (bags / 'asset_0001' / 'broken.mcap').write_bytes(
        pathlib.Path(paths[1]).read_bytes()[:5000] + b'\0' * 100
        + pathlib.Path(paths[1]).read_bytes()[-200:])
    foreign = bags / 'lab' / 'other.mcap'
    foreign.parent.mkdir()
    from mcap.writer import Writer
    with open(foreign, 'wb') as stream:
        writer = Writer(stream)
        writer.start('ros2', 'test')
        schema = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        channel = writer.register_channel('/wheel_speed', 'cdr', schema)
        writer.add_message(channel, 1, bytes(12), 1)
        writer.finish()
    return bags, paths


def _args(argv):
    return analyze_cli._parse(argv)


@pytest.mark.unit
def test_expand_inputs(fleet_dir, tmp_path):
    bags, paths = fleet_dir
    found = inputs.expand_inputs([str(bags)])
    assert len(found) == 6 and set(paths) <= set(found)
    assert inputs.expand_inputs([str(bags / 'asset_000*' / '*.mcap'), paths[0]]) == \
        sorted(paths[:1] + paths[1:] + [str(bags / 'asset_0001' / 'broken.mcap')])
    assert inputs.expand_inputs([str(tmp_path / 'missing.mcap')]) == [
        str(tmp_path / 'missing.mcap')]
    with pytest.raises(inputs.InputError, match='empty.*without .mcap'):
        (tmp_path / 'empty').mkdir()
        inputs.expand_inputs([str(tmp_path / 'empty')])
    with pytest.raises(inputs.InputError, match='no file matches'):
        inputs.expand_inputs([str(tmp_path / '*.mcap')])


@pytest.mark.unit
def test_synthetic_fleet_scales_the_bundled_cycles(fleet_dir):
    bags, paths = fleet_dir
    assert [os.path.relpath(p, bags) for p in paths] == [
        'asset_0000/asset_0000_runup.mcap', 'asset_0001/asset_0001_resonance_dwell.mcap',
        'asset_0002/asset_0002_runup.mcap', 'asset_0003/asset_0003_resonance_dwell.mcap']
    from mcap.reader import make_reader
    with open(paths[2], 'rb') as stream:
        meta = next(iter(make_reader(stream).iter_metadata())).metadata
    assert meta['asset_id'] == 'asset_0002' and meta['cycle'] == 'runup'
    speed_scale, torque_scale = float(meta['speed_scale']), float(meta['torque_scale'])
    assert 0.85 <= speed_scale <= 1.15 and 0.6 <= torque_scale <= 1.6
    topics = ['/pinion_speed', '/pinion_torque']
    ours = fast_mcap.read_channels(paths[2], topics)
    bundled = fast_mcap.read_channels(share_path('bags', 'runup.mcap'), topics)
    for topic, scale in zip(topics, (speed_scale, torque_scale)):
        np.testing.assert_array_equal(fast_mcap.decode_float64(ours[topic]),
                                      fast_mcap.decode_float64(bundled[topic]) * scale)
        np.testing.assert_array_equal(ours[topic].log_time_ns - bundled[topic].log_time_ns,
                                      2 * synthetic.ASSET_SPACING_NS)


def _serial(path, out_dir, surface_path):
    """Analyse one file as serial ``analyze`` does (its outputs in ``out_dir``); its row."""
    job = analyze_cli.job_from_args(_args([path, '--output-dir', str(out_dir),
                                           '--surface', surface_path, '--no-plot']))
    report = job_module.analyze_file(path, job,
                                     lambda: job_module.load_surface_for(job.node_config))
    return rows.fleet_row(report, job.monitor_config)


def _same_row(a, b):
    assert set(a) - set(TIMING) == set(b) - set(TIMING)
    for key in a:
        if key in TIMING:
            continue
        x, y = a[key], b[key]
        assert x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)), key


@pytest.mark.unit
def test_fleet_equals_serial_analyze(fleet_dir, surface_path, tmp_path):
    from distributed import Client
    bags, paths = fleet_dir
    found = inputs.expand_inputs([str(bags)])
    job = analyze_cli.job_from_args(_args([str(bags), '--output-dir', str(tmp_path / 'fleet'),
                                           '--surface', surface_path, '--no-plot']))
    with runner.local_cluster(2, processes=False) as cluster, Client(cluster) as client:
        run = runner.run_fleet(found, job, client, progress=False)
    assert run.workers == 2
    by_file = {r['file']: r for r in run.rows}
    assert [r['file'] for r in run.rows] == found
    broken = by_file[str(bags / 'asset_0001' / 'broken.mcap')]
    assert broken['status'] == 'failed' and 'broken.mcap' in broken['error']
    assert broken['asset_id'] == 'asset_0001' and broken['asset_source'] == 'directory'
    foreign = by_file[str(bags / 'lab' / 'other.mcap')]
    assert foreign['status'] == 'failed' and 'no topic /pinion_speed' in foreign['error']
    assert foreign['asset_id'] == 'lab'
    for path in paths:
        fleet_csv = (tmp_path / 'fleet' / 'files' / os.path.relpath(os.path.dirname(path), bags)
                     / (pathlib.Path(path).stem + '_analysis.csv'))
        serial_dir = tmp_path / 'serial' / pathlib.Path(path).stem
        serial_row = _serial(path, serial_dir, surface_path)
        assert fleet_csv.read_bytes() == (
            serial_dir / (pathlib.Path(path).stem + '_analysis.csv')).read_bytes()
        _same_row(by_file[path], serial_row)
        assert by_file[path]['asset_source'] == 'metadata'
        # The Parquet per-sample table holds the CSV's values.
        table = pq.read_table(str(fleet_csv).replace('.csv', '.parquet')).to_pylist()
        with open(fleet_csv, newline='') as stream:
            csv_rows = list(csv.DictReader(stream))
        assert len(table) == len(csv_rows) > 5000
        for k in (0, len(table) // 2, len(table) - 1):
            # The shortest text that reads back as the same double.
            assert float(csv_rows[k]['time_s']) == table[k]['time_s']
            assert table[k]['level'] == csv_rows[k]['level']
            kv = table[k]['kv']
            assert (csv_rows[k]['kv'] == '') if math.isnan(kv) else (
                repr(kv) == csv_rows[k]['kv'])


@pytest.mark.unit
def test_bag_read_in_parts_equals_serial_analyze(surface_path, tmp_path):
    from distributed import Client
    paths = [share_path('bags', 'wltc_class3b.mcap'), share_path('bags', 'runup.mcap')]
    # Parts of one byte: every chunk of the WLTC bag is a task of its own; the run-up bag
    # (one chunk) stays one task.
    job = analyze_cli.job_from_args(_args(
        paths + ['--output-dir', str(tmp_path / 'fleet'), '--surface', surface_path,
                 '--no-plot', '--part-mb', '1e-6']))
    assert job.part_bytes == 1
    plan = runner.plan_parts(paths[0], job)
    assert plan is not None and len(plan[2]) == 9
    assert runner.plan_parts(paths[1], job) is None
    with runner.local_cluster(2, processes=False) as cluster, Client(cluster) as client:
        run = runner.run_fleet(paths, job, client, progress=False)
    assert not run.failed
    for path, row in zip(paths, run.rows):
        stem = pathlib.Path(path).stem
        serial_dir = tmp_path / 'serial' / stem
        _same_row(row, _serial(path, serial_dir, surface_path))
        assert (tmp_path / 'fleet' / 'files' / '.' / f'{stem}_analysis.csv').read_bytes() == (
            serial_dir / f'{stem}_analysis.csv').read_bytes()


def _damage_csv(path):
    """Return {(mode, flank): (dynamic, K_v = 1)} of a durability damage table."""
    with open(path, newline='') as stream:
        return {(r['mode'], r['flank']): (float(r['damage_dynamic']), float(r['damage_kv1']))
                for r in csv.DictReader(stream)}


@pytest.mark.unit
def test_fleet_damage_columns_equal_durability(fleet_dir, surface_path, tmp_path, capsys):
    from distributed import Client
    from hypoid_ros.cli import durability as durability_cli
    from hypoid_ros.durability.damage import MODE_NAMES
    bags, paths = fleet_dir
    job = analyze_cli.job_from_args(_args(
        [str(bags), '--output-dir', str(tmp_path / 'fleet'), '--surface', surface_path,
         '--no-plot', '--durability']))
    with runner.local_cluster(2, processes=False) as cluster, Client(cluster) as client:
        run = runner.run_fleet(paths[:2], job, client, progress=False)
    assert not run.failed
    params = tmp_path / 'params.yaml'
    params.write_text(f'hypoid_monitor:\n  ros__parameters:\n    surface_path: {surface_path}\n')
    for path, row in zip(paths[:2], run.rows):
        stem = pathlib.Path(path).stem
        out = tmp_path / 'durability' / stem
        capsys.readouterr()
        assert durability_cli.main([path, '--output-dir', str(out), '--no-plot',
                                    '--params', str(params)]) == 0
        printed = capsys.readouterr().out
        reference = _damage_csv(out / f'{stem}_damage.csv')
        # The fleet's per-bag durability tables are the command's, byte for byte.
        relative = os.path.relpath(os.path.dirname(path), bags)
        fleet_files = tmp_path / 'fleet' / 'files' / relative
        assert (fleet_files / f'{stem}_damage.csv').read_bytes() == (
            out / f'{stem}_damage.csv').read_bytes()
        km = float(printed.split(' km;')[0].rsplit(', ', 1)[1])
        assert row['durability_km'] == pytest.approx(km, abs=5e-4)
        for mode in MODE_NAMES:
            dynamic, kv1 = reference[(mode, 'both')]
            assert row[f'damage_{mode}'] == dynamic > 0.0
            assert row[f'damage_kv1_{mode}'] == kv1 > 0.0
            assert row[f'damage_per_km_{mode}'] == pytest.approx(dynamic / km, rel=1e-3)
            assert row[f'damage_kv1_per_km_{mode}'] == pytest.approx(kv1 / km, rel=1e-3)
            # The dynamics add damage: K_v > 1 over the run-up and the dwell.
            assert dynamic > kv1
    runner.write_fleet_outputs(run, str(tmp_path / 'table'), plot=False)
    table = pq.read_table(str(tmp_path / 'table' / 'fleet.parquet')).to_pylist()
    assert [r['damage_bending_wheel'] for r in table] == [
        r['damage_bending_wheel'] for r in run.rows]


@pytest.mark.unit
def test_runup_distance_and_row(fleet_dir, surface_path, tmp_path):
    row = _serial(share_path('bags', 'runup.mcap'), tmp_path, surface_path)
    # 0 -> 10,000 rpm linearly in 200 s: 200 s * 523.6 rad/s mean * r / i, less half a
    # sample step at the top speed (the summary's durations are left Riemann sums).
    model = rows.VehicleModel()
    top = 10000.0 * math.pi / 30.0
    exact = 0.5 * top * 200.0 * model.rolling_radius_m / model.axle_ratio
    riemann = exact - 0.5 * top * 0.02 * model.rolling_radius_m / model.axle_ratio
    assert row['distance_m'] == pytest.approx(riemann, rel=2e-5)
    assert row['duration_s'] == pytest.approx(200.0)
    assert row['start_time'] == '2026-01-01T00:00:00.000+00:00'
    assert row['separation_events'] == 0
    # The surface's highest K_v over the run-up's speeds at its 100 N*m, queried directly.
    from hypoid_ros.surface.store import load_surface
    surface = load_surface(surface_path)
    speeds = np.linspace(0.0, top, 10001)
    query = surface.query_arrays(speeds, np.full_like(speeds, 100.0))
    kv = query.kv
    # At 100 N*m the nominal K_v stays below 1.5 all the way, its P95 does not (the mesh
    # mode's band near 8000 rpm, docs/theory.md section 14); K_v judges nothing by default,
    # and the tooth stresses stay far from their minima even at the P95 (README, Alerts):
    # at the shipped thresholds the run-up raises no warning.
    assert np.nanmax(kv) < 1.5 <= np.nanmax(query.kv_p95)
    assert row['warnings'] == 0
    assert row['kv_max'] == pytest.approx(float(np.nanmax(kv)), rel=2e-3)
    assert sum(v for k, v in row.items() if k.startswith('band_')) > 30.0


# Worker processes of a LocalCluster on 127.0.0.1.
@pytest.mark.process
def test_cli_fleet_outputs_and_exit_status(fleet_dir, surface_path, tmp_path, capsys):
    bags, paths = fleet_dir
    out = tmp_path / 'out'
    status = analyze_cli.main([str(bags / 'asset_000*'), paths[0], '--output-dir', str(out),
                               '--surface', surface_path, '--no-plot', '--workers', '1',
                               '--no-progress'])
    captured = capsys.readouterr()
    assert status == 1, captured.err
    assert 'fleet: 5 bags, 4 analysed, 1 failed' in captured.out
    table = pq.read_table(str(out / 'fleet.parquet')).to_pylist()
    assert [r['status'] for r in table].count('failed') == 1
    with open(out / 'fleet.csv', newline='') as stream:
        assert len(list(csv.DictReader(stream))) == 5
    assert (out / 'fleet_summary.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    status = analyze_cli.main([paths[0], paths[2], '--output-dir', str(out / 'ok'),
                               '--surface', surface_path, '--no-plot', '--workers', '1',
                               '--no-progress'])
    assert status == 0


@pytest.mark.unit
def test_bad_fleet_arguments(capsys):
    assert analyze_cli.main(['a.mcap', '--workers', '0']) == 2
    assert '--workers 0' in capsys.readouterr().err
    status = analyze_cli.main(['nothing-here/*.mcap'])
    assert status == 1
    assert 'no file matches' in capsys.readouterr().err
    assert analyze_cli.main(['a.mcap', '--rating', 'r.yaml']) == 2
    assert '--rating needs --durability' in capsys.readouterr().err
    # A rating file that cannot be read is a usage error before any bag is read.
    status = analyze_cli.main(['a.mcap', 'b.mcap', '--durability', '--rating', 'no.yaml'])
    assert status == 2
    assert 'no.yaml' in capsys.readouterr().err
