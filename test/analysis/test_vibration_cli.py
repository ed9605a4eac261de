"""
``analyze`` and ``calibrate`` on bags with housing vibration: what they print and write.

analyze of the rig's run-up prints one line per identified resonance and writes the order
amplitudes (one CSV row per revolution block, equal to the library's tracking), the
resonances and the two plots; a bag without the vibration topic gets none of them; a
vibration topic asked for and missing is one line naming it; a params file's vibration
parameters are applied; blocks outside the input contract are left out and counted as the
node leaves them out; a vibration that cannot be tracked is a warning unless asked for.
calibrate of the two rig bags writes the calibrated gear pair, its table and plot.
"""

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

from hypoid_ros.analysis.vibration_inputs import read_vibration_inputs, SpeedSource
from hypoid_ros.analysis.vibration_run import run_vibration
from hypoid_ros.analysis.vibration_writers import order_column, RESONANCE_COLUMNS
from hypoid_ros.bagio.cdr import encode_float64
from hypoid_ros.bagio.vibration_cdr import decode_laser_scan, encode_laser_scan
from hypoid_ros.cli import analyze
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.ros.mcap_topics import TopicInfo
from hypoid_ros.ros.ros2_mcap_writer import Ros2McapWriter
from hypoid_ros.ros.sample_bags import EPOCH_NS
from hypoid_ros.vibration.block_checks import REASON_SATURATED, REASON_STAMP
from hypoid_ros.vibration.housing_path_file import load_housing_path
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_testing import groups
from mcap.reader import make_reader
import numpy as np
import pytest
from sensor_msgs.msg import JointState, LaserScan
from std_msgs.msg import Float64

pytestmark = pytest.mark.unit

REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
RUNUP = str(REPO_ROOT / 'bags' / 'rig_runup.mcap')
RIG_PARAMS = str(REPO_ROOT / 'config' / 'rig_monitor.yaml')
PNG = b'\x89PNG\r\n\x1a\n'


@pytest.fixture(scope='module')
def surface_path(real_surface):
    """Return the path of a current surface file of the bundled gear pair (a private copy)."""
    return real_surface[0]


def _rows(path):
    with open(path, newline='') as stream:
        rows = list(csv.reader(stream))
    return rows[0], rows[1:]


@groups.rig_calibration
def test_analyze_writes_the_orders_resonances_and_plots(tmp_path, surface_path, capsys,
                                                        rig_calibration):
    status = analyze.main([RUNUP, '--params', RIG_PARAMS, '--surface', surface_path,
                           '--output-dir', str(tmp_path), '--no-parquet'])
    out = capsys.readouterr().out
    assert status == 0
    assert 'housing vibration on /housing_vibration: ' in out
    lines = [line for line in out.splitlines() if line.startswith('  order ')]
    assert any('transfer path' in line for line in lines)
    assert any('mode 13 gear-pair mesh' in line and 'shift +2.' in line for line in lines)
    # The per-block table is the library's tracking of the same bag, to the digit: as the
    # session's calibrate of the rig bags computed it (run_vibration with the default
    # tracking of the bundled pair, the speed by header stamp; the conftest checks so).
    expected = rig_calibration.found.runs[0]
    header, rows = _rows(tmp_path / 'rig_runup_orders.csv')
    assert len(rows) == len(expected.amplitudes)
    column = header.index(order_column(20))
    np.testing.assert_array_equal([float(row[column]) for row in rows],
                                  [item.amplitude[np.flatnonzero(item.orders == 20)[0]]
                                   for item in expected.amplitudes])
    assert {row[header.index('flank')] for row in rows} == {'drive'}
    header, rows = _rows(tmp_path / 'rig_runup_resonances.csv')
    assert tuple(header) == RESONANCE_COLUMNS
    assert len(rows) == len(lines) == len(expected.resonances)
    for name in ('order_map', 'order_cuts'):
        with open(tmp_path / f'rig_runup_{name}.png', 'rb') as stream:
            assert stream.read(8) == PNG


def test_a_bag_without_vibration_gets_no_vibration_files(tmp_path, surface_path, capsys):
    bag = str(REPO_ROOT / 'bags' / 'runup.mcap')
    assert analyze.main([bag, '--surface', surface_path, '--output-dir', str(tmp_path),
                         '--no-parquet', '--no-plot']) == 0
    assert 'housing vibration' not in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == ['runup_analysis.csv']


def test_a_missing_vibration_topic_asked_for_is_one_line(tmp_path, surface_path, capsys):
    status = analyze.main([RUNUP, '--params', RIG_PARAMS, '--surface', surface_path,
                           '--output-dir', str(tmp_path), '--no-parquet', '--no-plot',
                           '--vibration-topic', '/accelerometer'])
    err = capsys.readouterr().err.strip()
    assert status == 1
    assert len(err.splitlines()) == 1 and 'no topic /accelerometer' in err


@groups.rig_calibration
def test_calibrate_from_the_rig_bags(rig_calibration):
    # The session's one run of `calibrate RUNUP COASTDOWN --output-dir DIR`
    # (test/analysis/conftest.py).
    status, out, directory = (rig_calibration.status, rig_calibration.out,
                              rig_calibration.directory)
    assert status == 0
    assert out.count('housing vibration on /housing_vibration') == 2
    written = directory / 'gear_pair.calibrated.yaml'
    scale = load_gear_pair(str(written)).mesh_stiffness_n_per_m / (
        load_gear_pair().mesh_stiffness_n_per_m)
    assert abs(scale - 1.06) <= 0.01
    line = next(x for x in out.splitlines() if x.startswith('mesh_stiffness_scale'))
    assert float(line.split()[1]) == pytest.approx(scale, rel=1e-4)
    with open(directory / 'gear_pair.calibrated.png', 'rb') as stream:
        assert stream.read(8) == PNG
    # The housing path the node's vibration_transfer_path takes: the rig's 2000 Hz mode
    # (damping 0.03) and its gain 0.1 m/s^2 per N, the gain through the calibrated model
    # (its TE taken as the model's: 5 % here).
    path = load_housing_path(directory / 'gear_pair.calibrated.housing_path.yaml')
    assert path.mode_hz == pytest.approx(2000.0, rel=0.005)
    assert path.damping_ratio == pytest.approx(0.03, rel=0.1)
    assert path.gain == pytest.approx(0.1, rel=0.1)


def test_the_params_files_vibration_parameters_are_applied(tmp_path, surface_path, capsys):
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n    input_mode: joint_state\n'
                      '    stamp_source: header\n'
                      '    vibration_tracking.revolutions_per_block: 20\n')
    assert analyze.main([RUNUP, '--params', str(params), '--surface', surface_path,
                         '--output-dir', str(tmp_path), '--no-parquet', '--no-plot']) == 0
    assert 'revolution blocks of 20 revolutions' in capsys.readouterr().out
    analysis = GearPairAnalysis(load_gear_pair(), warn=False)
    expected = run_vibration(read_vibration_inputs(RUNUP, speed=SpeedSource()), analysis,
                             TrackingSettings(pinion_teeth=analysis.pinion_teeth,
                                              revolutions_per_block=20))
    _, rows = _rows(tmp_path / 'rig_runup_orders.csv')
    assert len(rows) == len(expected.amplitudes)
    params.write_text('/**:\n  ros__parameters:\n    input_mode: joint_state\n'
                      '    vibration_tracking.window: square\n')
    assert analyze.main([RUNUP, '--params', str(params), '--surface', surface_path,
                         '--output-dir', str(tmp_path), '--no-parquet', '--no-plot']) == 2
    assert 'vibration_tracking.window' in capsys.readouterr().err


def test_blocks_outside_the_input_contract_are_left_out_as_the_node_does(tmp_path):
    """A saturated block and one stamped 2 s off its log time: counted, never tracked."""
    path = tmp_path / 'spoilt.mcap'
    with open(RUNUP, 'rb') as source, open(path, 'wb') as stream:
        writer = Ros2McapWriter(stream)
        ids = {'/housing_vibration': writer.add_topic(
            TopicInfo.for_type('/housing_vibration', LaserScan)),
            '/joint_states': writer.add_topic(TopicInfo.for_type('/joint_states', JointState))}
        count = 0
        for _, channel, message in make_reader(source).iter_messages(topics=list(ids)):
            data = message.data
            if channel.topic == '/housing_vibration':
                count += 1
                scan = decode_laser_scan(data)
                if count == 1000:       # one sample at the range limit: saturated
                    samples = scan.samples.copy()
                    samples[7] = scan.range_max
                    data = encode_laser_scan(scan.stamp_ns, 'f', scan.sample_rate_hz, samples,
                                             scan.range_max)
                elif count == 2000:     # a stamp 2 s off the clock it arrived by
                    data = encode_laser_scan(scan.stamp_ns - 2 * 10**9, 'f',
                                             scan.sample_rate_hz, scan.samples, scan.range_max)
            writer.add_message(ids[channel.topic], data, message.log_time,
                               message.publish_time)
        writer.finish()
    inputs = read_vibration_inputs(str(path), speed=SpeedSource())
    assert inputs.refused == {REASON_SATURATED: 1, REASON_STAMP: 1}
    assert len(inputs.blocks) == 4098
    whole = read_vibration_inputs(RUNUP, speed=SpeedSource())
    assert whole.refused == {} and len(whole.blocks) == 4100


def test_a_vibration_that_cannot_be_tracked_is_a_warning_unless_asked_for(
        tmp_path, surface_path, capsys):
    """Below the tracker's minimum speed: the monitor's results stand, one warning line."""
    path = tmp_path / 'slow.mcap'
    with open(path, 'wb') as stream:
        writer = Ros2McapWriter(stream)
        speed = writer.add_topic(TopicInfo.for_type('/pinion_speed', Float64))
        torque = writer.add_topic(TopicInfo.for_type('/pinion_torque', Float64))
        scan = writer.add_topic(TopicInfo.for_type('/housing_vibration', LaserScan))
        for k in range(100):
            t = EPOCH_NS + k * 10_000_000
            writer.add_message(torque, encode_float64(100.0), t, t)
            writer.add_message(speed, encode_float64(20.0), t + 1000, t + 1000)  # 191 rpm
            writer.add_message(scan, encode_laser_scan(t - 10_000_000, 'f', 20000.0,
                                                       np.zeros(200), 50.0), t, t)
        writer.finish()
    args = [str(path), '--surface', surface_path, '--output-dir', str(tmp_path / 'out'),
            '--no-parquet', '--no-plot']
    assert analyze.main(args) == 0
    captured = capsys.readouterr()
    assert 'maximum K_v' in captured.out and 'housing vibration on' not in captured.out
    warning = [line for line in captured.err.splitlines() if 'not tracked' in line]
    assert len(warning) == 1 and 'no revolution block could be tracked' in warning[0]
    assert analyze.main(args + ['--vibration-topic', '/housing_vibration']) == 1
    assert 'no revolution block could be tracked' in capsys.readouterr().err
