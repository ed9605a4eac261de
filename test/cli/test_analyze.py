"""The analyze command and its fast MCAP reader: results, outputs and error handling."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv
import pathlib
import shutil
import subprocess
import sys

from hypoid_ros.analysis import writers
from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.bagio import fast_mcap
from hypoid_ros.cli import analyze as analyze_cli
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_testing import groups
from hypoid_testing.readers import fast_messages, mcap_reader_messages
from mcap.writer import CompressionType, Writer
import numpy as np
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds

BAGS = ('wltc_class3b', 'runup', 'resonance_dwell')
REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def surface_path(tmp_path_factory):
    """Return a current surface file of the bundled gear pair (private copy)."""
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import load_or_build
    path = tmp_path_factory.mktemp('surface') / 'gear_pair_surface.npz'
    bundled = REPO_ROOT / 'config' / 'gear_pair_surface.npz'
    if bundled.exists():
        shutil.copy(bundled, path)
    load_or_build(load_gear_pair(share_path('config', 'gear_pair.yaml')), str(path), True,
                  load_surface_options(share_path('config', 'surface.yaml')))
    return str(path)


def _bag(ros_io, name):
    return str(ros_io.repo_root / 'bags' / (name + '.mcap'))


@pytest.mark.unit
@pytest.mark.parametrize('name', BAGS)
def test_fast_reader_matches_mcap_reader(ros_io, name):
    path = _bag(ros_io, name)
    topics = ['/pinion_speed', '/pinion_torque', '/clock']
    assert fast_messages(path, topics) == mcap_reader_messages(path, topics)


def _write_mixed_bag(path, compression, chunk_size):
    """Float64 and JointState messages, log times out of order, chunks of varied size."""
    rng = np.random.default_rng(5)
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=compression)
        writer.start('ros2', 'test')
        f64 = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        js = writer.register_schema('sensor_msgs/msg/JointState', 'ros2msg', b'')
        speed = writer.register_channel('/pinion_speed', 'cdr', f64)
        torque = writer.register_channel('/pinion_torque', 'cdr', f64)
        joints = writer.register_channel('/joint_states', 'cdr', js)
        other = writer.register_channel('/other', 'cdr', f64)
        base = 1_000_000_000_000
        for k in range(3000):
            t = base + k * 20_000_000 + int(rng.integers(-45_000_000, 45_000_000))
            if k % 7 == 0:
                t = base + (k // 3) * 20_000_000
            for channel, value in ((speed, rng.normal(300.0, 50.0)),
                                   (torque, rng.normal(80.0, 40.0))):
                writer.add_message(channel, t, serialize_message(Float64(data=value)), t, k)
            if k % 3 == 0:
                names = ['pinion'] + ['j%d' % i for i in range(int(rng.integers(0, 4)))]
                msg = JointState(name=names, velocity=[float(k)] * len(names),
                                 effort=[1.0] * int(rng.integers(0, len(names) + 1)))
                writer.add_message(joints, t, serialize_message(msg), t + 5, k)
            if k % 11 == 0:
                writer.add_message(other, t, serialize_message(Float64(data=1.0)), t, k)
        writer.finish()


@pytest.mark.parametrize('compression,chunk_size', [
    (CompressionType.ZSTD, 4000), (CompressionType.LZ4, 25000), (CompressionType.NONE, 1500)])
@pytest.mark.unit
def test_fast_reader_mixed_sizes_and_order(tmp_path, compression, chunk_size):
    path = str(tmp_path / 'mixed.mcap')
    _write_mixed_bag(path, compression, chunk_size)
    topics = ['/pinion_speed', '/pinion_torque', '/joint_states']
    assert fast_messages(path, topics) == mcap_reader_messages(path, topics)


@pytest.mark.unit
def test_decode_float64_both_paths(ros_io):
    read = fast_mcap.read_channels(_bag(ros_io, 'runup'), ['/pinion_speed'])['/pinion_speed']
    fast = fast_mcap.decode_float64(read)
    assert isinstance(read.payloads, np.ndarray)
    # The same payloads as a list of bytes take rclpy's deserializer.
    general = fast_mcap.decode_float64(read._replace(
        payloads=[read.payload(i) for i in range(len(read.log_time_ns))]))
    np.testing.assert_array_equal(fast, general)
    assert np.ptp(fast) > 1000.0


def _run(argv, capsys):
    status = analyze_cli.main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def _read_csv(path):
    with open(path, newline='') as stream:
        rows = list(csv.reader(stream))
    return rows[0], rows[1:]


def _num(text):
    return float(text) if text else float('nan')


@pytest.mark.unit
def test_cli_runup(ros_io, tmp_path, surface_path, capsys):
    bag = _bag(ros_io, 'runup')
    status, out, err = _run([bag, '--output-dir', str(tmp_path), '--surface', surface_path],
                            capsys)
    assert status == 0, err
    for text in ('time in resonance bands', 'maximum K_v', 'warnings:', 'contact-loss events',
                 'light load', 'out of range', 'x real time'):
        assert text in out
    header, rows = _read_csv(tmp_path / 'runup_analysis.csv')
    assert tuple(header) == writers.CSV_COLUMNS
    with open(tmp_path / 'runup_analysis.png', 'rb') as stream:
        assert stream.read(8) == b'\x89PNG\r\n\x1a\n'
    # The CSV holds what analyze_samples gives for the bag's samples.
    from hypoid_ros.surface.store import load_surface
    surface = load_surface(surface_path)
    read = fast_mcap.read_channels(bag, ['/pinion_speed', '/pinion_torque'])
    s, q = read['/pinion_speed'], read['/pinion_torque']
    kinds = np.concatenate([np.zeros(s.rank.size), np.ones(q.rank.size)])
    result = analyze_samples(
        surface, MonitorConfig(), s.log_time_ns.astype(float) * 1e-9,
        fast_mcap.decode_float64(s), q.log_time_ns.astype(float) * 1e-9,
        fast_mcap.decode_float64(q), order=kinds[np.argsort(np.concatenate([s.rank, q.rank]))])
    assert len(rows) == len(result) == 10001
    columns = list(zip(*rows))
    np.testing.assert_array_equal([float(x) for x in columns[0]], result.t_s)
    for i, name in ((1, 'speed_rad_s'), (2, 'torque_n_m'), (3, 'kv'), (4, 'peak_force_n')):
        np.testing.assert_array_equal([_num(x) for x in columns[i]], getattr(result, name))
    assert [r[6] for r in rows] == [','.join(result.state(k)) for k in range(len(result))]
    assert {r[5] for r in rows} <= {'OK', 'WARN', 'ERROR', 'STALE'}
    # The first speed comes before any torque: nothing is defined; mid-ramp K_v is.
    assert rows[0][3] == '' and rows[5000][3] != ''
    _check_judged_columns(header, columns, result, surface, s, q, kinds)


def _check_judged_columns(header, columns, result, surface, s, q, kinds):
    # What the monitor judged by, beside what it published: the surface's answer at the
    # sample, the safety factors of the tooth-stress judging, the flank and the band.
    from hypoid_ros.durability.bands import band_per_sample
    from hypoid_ros.monitor.tooth_safety import load_tooth_safety
    from hypoid_ros.rating.data import rating_file
    col = {name: columns[i] for i, name in enumerate(header)}
    judged = analyze_samples(
        surface, MonitorConfig(), s.log_time_ns.astype(float) * 1e-9,
        fast_mcap.decode_float64(s), q.log_time_ns.astype(float) * 1e-9,
        fast_mcap.decode_float64(q), order=kinds[np.argsort(np.concatenate([s.rank, q.rank]))],
        safety=load_tooth_safety(rating_file(), surface))
    for i, name in enumerate(('s_h', 's_f1', 's_f2')):
        np.testing.assert_array_equal([_num(x) for x in col[name]], judged.safety[:, i])
    answer = surface.query_arrays(result.speed_rad_s, result.torque_n_m, nearest=False,
                                  bounds=False)
    defined = np.isfinite(result.peak_force_n)
    np.testing.assert_array_equal([_num(x) for x in col['min_force_n']],
                                  np.where(defined, answer.min_force_n, np.nan))
    np.testing.assert_allclose([_num(x) for x in col['force_amplitude_n']],
                               0.5 * (result.peak_force_n - answer.min_force_n), rtol=1e-12)
    # The run-up at 100 N*m: the drive flank, linear throughout, once unpaired at the start.
    assert col['validity'][0] == 'invalid' and set(col['validity'][1:]) == {'linear'}
    assert col['flank'][0] == 'none' and set(col['flank'][1:]) == {'drive'}
    band, names = band_per_sample(surface, result.speed_rad_s)
    assert list(col['band']) == [names[b] if b >= 0 else '' for b in band]
    # The run-up passes the critical bands below 10000 rpm: many, each for a while.
    assert len(set(col['band']) - {''}) >= 10


@pytest.mark.unit
def test_cli_params_file_is_applied(ros_io, tmp_path, surface_path, capsys):
    params = tmp_path / 'monitor.yaml'
    params.write_text('/**:\n  ros__parameters:\n    light_load_torque_n_m: 150.0\n')
    status, out, err = _run([_bag(ros_io, 'resonance_dwell'), '--output-dir', str(tmp_path),
                             '--surface', surface_path, '--params', str(params), '--no-plot'],
                            capsys)
    assert status == 0, err
    header, rows = _read_csv(tmp_path / 'resonance_dwell_analysis.csv')
    # 100 N*m is below the light-load torque now: K_v is never defined.
    assert all(r[3] == '' for r in rows)
    assert 'maximum K_v (mesh loaded): none defined' in out


@pytest.mark.unit
def test_cli_params_file_of_a_stack(ros_io, tmp_path, surface_path, capsys):
    # Other nodes' sections are not applied; keys the monitor does not know are warned of.
    params = tmp_path / 'stack.yaml'
    params.write_text('/**:\n  ros__parameters:\n    kv_wran: 1.5\n'
                      'other:\n  ros__parameters:\n    light_load_torque_n_m: 150.0\n'
                      'hypoid_monitor:\n  ros__parameters:\n    light_load_torque_n_m: 1.0e+3\n')
    status, out, err = _run([_bag(ros_io, 'resonance_dwell'), '--output-dir', str(tmp_path),
                             '--surface', surface_path, '--params', str(params), '--no-plot'],
                            capsys)
    assert status == 0, err
    assert 'warning' in err and 'kv_wran' in err and 'light_load_torque_n_m' not in err
    _, rows = _read_csv(tmp_path / 'resonance_dwell_analysis.csv')
    assert all(r[3] == '' for r in rows)


@pytest.mark.unit
def test_cli_joint_states(tmp_path, surface_path, capsys):
    path = str(tmp_path / 'joints.mcap')
    _write_mixed_bag(path, CompressionType.ZSTD, 4000)
    status, out, err = _run([path, '--output-dir', str(tmp_path), '--surface', surface_path,
                             '--joint-states', '/joint_states', '--joint-name', 'pinion',
                             '--no-plot'], capsys)
    assert status == 0, err
    _, rows = _read_csv(tmp_path / 'joints_analysis.csv')
    assert len(rows) == 1000
    assert 'speed missing' not in out


def _expect_error(argv, capsys, *fragments, code=1):
    status, out, err = _run(argv, capsys)
    assert status == code
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('analyze: error: '), err
    for fragment in fragments:
        assert fragment in lines[0]
    assert 'Traceback' not in err


@pytest.mark.unit
def test_error_missing_file(tmp_path, capsys):
    _expect_error([str(tmp_path / 'nope.mcap')], capsys, 'nope.mcap', 'No such file')


@pytest.mark.unit
def test_error_not_mcap(tmp_path, capsys):
    path = tmp_path / 'notes.mcap'
    path.write_text('not a bag at all\n' * 10)
    _expect_error([str(path)], capsys, 'not an MCAP file')


@pytest.mark.unit
def test_error_truncated(ros_io, tmp_path, capsys):
    data = open(_bag(ros_io, 'runup'), 'rb').read()
    path = tmp_path / 'cut.mcap'
    path.write_bytes(data[:len(data) * 2 // 3])
    _expect_error([str(path)], capsys, 'unfinished')


@pytest.mark.unit
def test_error_corrupt_chunk(ros_io, tmp_path, capsys):
    from hypoid_ros.bagio.mcap_reading import read_summary
    source = _bag(ros_io, 'runup')
    _, summary = read_summary(source)
    chunk = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)[-1]
    data = bytearray(open(source, 'rb').read())
    at = chunk.chunk_start_offset + chunk.chunk_length // 2
    data[at:at + 4] = bytes(b ^ 0x5A for b in data[at:at + 4])
    path = tmp_path / 'corrupt.mcap'
    path.write_bytes(bytes(data))
    _expect_error([str(path)], capsys, 'corrupt MCAP file')


@pytest.mark.process
def test_error_corrupt_chunk_process(ros_io, tmp_path):
    source = _bag(ros_io, 'resonance_dwell')
    from hypoid_ros.bagio.mcap_reading import read_summary
    _, summary = read_summary(source)
    chunk = summary.chunk_indexes[0]
    data = bytearray(open(source, 'rb').read())
    at = chunk.chunk_start_offset + chunk.chunk_length // 3
    data[at] ^= 0xFF
    path = tmp_path / 'corrupt.mcap'
    path.write_bytes(bytes(data))
    proc = subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.analyze', str(path)],
                          capture_output=True, text=True, env=ros_io.ros_env(83),
                          cwd=str(tmp_path), timeout=120)
    assert proc.returncode == 1
    assert proc.stderr.startswith('analyze: error: ') and 'Traceback' not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.unit
def test_error_topics_missing(tmp_path, capsys):
    path = tmp_path / 'other.mcap'
    with open(path, 'wb') as stream:
        writer = Writer(stream)
        writer.start('ros2', 'test')
        schema = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        channel = writer.register_channel('/wheel_speed', 'cdr', schema)
        writer.add_message(channel, 1, serialize_message(Float64(data=1.0)), 1)
        writer.finish()
    _expect_error([str(path)], capsys, '/pinion_speed', '/pinion_torque', '/wheel_speed')


@pytest.mark.unit
def test_error_wrong_topic_type(ros_io, capsys):
    _expect_error([_bag(ros_io, 'runup'), '--speed-topic', '/clock'], capsys,
                  '/clock is rosgraph_msgs/msg/Clock', 'std_msgs/msg/Float64')


@pytest.mark.parametrize('text,fragments', [
    ('/**:\n  ros__parameters:\n    kv_warn: high\n', ('kv_warn', 'float')),
    ('/**:\n  ros__parameters:\n    kv_warn: 3.0\n    kv_error: 2.0\n', ('kv_error',)),
    ('/**:\n  ros__parameters:\n    kv_warn: 2\n', ('kv_warn', 'double', 'integer')),
    ('/**:\n  ros__parameters:\n    input_mode: can_bus\n', ('input_mode',)),
    ('/**:\n  ros__parameters: [1, 2\n', ('not valid YAML',)),
    ('- 1\n- 2\n', ('mapping',)),
])
@pytest.mark.unit
def test_error_bad_params(ros_io, tmp_path, capsys, text, fragments):
    params = tmp_path / 'bad.yaml'
    params.write_text(text)
    # An invalid params file is a configuration error (README, "Exit codes").
    _expect_error([_bag(ros_io, 'runup'), '--params', str(params)], capsys, 'bad.yaml',
                  *fragments, code=2)


@pytest.mark.unit
def test_bad_arguments_exit_2(capsys):
    assert analyze_cli.main(['bag.mcap', '--joint-name', 'pinion']) == 2
    assert capsys.readouterr().err == 'analyze: error: --joint-name needs --joint-states\n'
    assert analyze_cli.main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith('analyze: error:') and err.count('\n') == 1


@pytest.mark.unit
@pytest.mark.parametrize('cut', [2, 6, 11])
def test_error_short_float64_payload(tmp_path, capsys, cut):
    path = tmp_path / 'short.mcap'
    with open(path, 'wb') as stream:
        writer = Writer(stream)
        writer.start('ros2', 'test')
        schema = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        speed = writer.register_channel('/pinion_speed', 'cdr', schema)
        torque = writer.register_channel('/pinion_torque', 'cdr', schema)
        for k in range(5):
            payload = serialize_message(Float64(data=100.0 + k))
            writer.add_message(speed, k * 10**7, payload[:cut] if k == 3 else payload, k)
            writer.add_message(torque, k * 10**7, serialize_message(Float64(data=50.0)), k)
        writer.finish()
    _expect_error([str(path)], capsys, 'short.mcap', '/pinion_speed', 'not valid CDR',
                  'std_msgs/msg/Float64')


@pytest.mark.process
def test_analyze_from_an_activated_venv_without_the_ament_prefix(ros_io, tmp_path):
    # `source .venv/bin/activate; analyze BAG` sets no AMENT_PREFIX_PATH: the share
    # directory (configuration, surface, rating) is found beside the installed package.
    import os
    script = os.path.join(os.path.dirname(sys.executable), 'analyze')
    env = ros_io.ros_env(84)
    env.pop('AMENT_PREFIX_PATH', None)
    env.pop('PYTHONPATH', None)
    env['PATH'] = os.path.dirname(sys.executable) + os.pathsep + env.get('PATH', '')
    # The shortest bundled bag: where the share files are found does not depend on it.
    proc = subprocess.run([script, _bag(ros_io, 'full_load_pass'), '--output-dir',
                           str(tmp_path)],
                          capture_output=True, text=True, env=env, cwd='/', timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert 'surface_options_path' not in proc.stderr
    assert (tmp_path / 'full_load_pass_analysis.csv').exists()


@pytest.mark.unit
def test_the_default_output_is_a_folder_per_bag_below_analysis(
        ros_io, tmp_path, monkeypatch, surface_path, capsys):
    monkeypatch.chdir(tmp_path)
    # The shortest bundled bag: the folder layout does not depend on it.
    bag = _bag(ros_io, 'full_load_pass')
    assert analyze_cli.main([bag, '--surface', surface_path]) == 0
    # Nothing loose in the current directory.
    assert sorted(p.name for p in tmp_path.iterdir()) == ['analysis']
    assert sorted(p.name for p in (tmp_path / 'analysis' / 'full_load_pass').iterdir()) == [
        'full_load_pass_analysis.csv', 'full_load_pass_analysis.parquet',
        'full_load_pass_analysis.png', 'full_load_pass_analysis_risk_map.png']
    assert 'analysis/full_load_pass/full_load_pass_analysis.csv' in capsys.readouterr().out
