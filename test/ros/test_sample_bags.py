"""The committed sample bags: what make_sample_bags writes, and what they contain."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import pathlib

from hypoid_ros.analysis import drive_cycle as dc
from hypoid_ros.analysis import sample_traces as traces
from hypoid_ros.cli import make_sample_bags as msb
from hypoid_ros.ros.sample_bags import EPOCH_NS
from hypoid_testing.readers import bag_overview
from mcap.reader import make_reader
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

BAGS = pathlib.Path(__file__).resolve().parents[2] / 'bags'
NAMES = ['wltc_class3b', 'runup', 'resonance_dwell', 'full_load_pass']
DURATION_S = {'wltc_class3b': 1800.0, 'runup': 200.0, 'resonance_dwell': 100.0,
              'full_load_pass': 70.0}


@pytest.fixture(scope='module')
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp('bags')
    # Default dwell speed: the main resonance computed by hypoid_ros.dynamics.
    assert msb.main(['--output-dir', str(out), '--drive-cycle',
                     str(BAGS / traces.DRIVE_CYCLE), '--only', *NAMES]) == 0
    return out


@pytest.mark.golden
@pytest.mark.parametrize('name', NAMES)
def test_committed_bag_is_what_the_script_writes(regenerated, name):
    committed = (BAGS / f'{name}.mcap').read_bytes()
    assert (regenerated / f'{name}.mcap').read_bytes() == committed
    assert len(committed) < 5 * 1024 * 1024


@pytest.mark.unit
@pytest.mark.parametrize('name', NAMES)
def test_bag_topics_rates_and_times(name):
    header, summary, topics, counts = bag_overview(BAGS / f'{name}.mcap')
    assert header.profile == 'ros2'
    assert topics == {'/pinion_speed': 'std_msgs/msg/Float64',
                      '/pinion_torque': 'std_msgs/msg/Float64',
                      '/clock': 'rosgraph_msgs/msg/Clock'}
    samples = int(DURATION_S[name] * 50) + 1
    assert counts == {'/pinion_speed': samples, '/pinion_torque': samples,
                      '/clock': int(DURATION_S[name] * 10) + 1}
    assert summary.statistics.message_start_time == EPOCH_NS
    assert summary.statistics.message_end_time == EPOCH_NS + int(DURATION_S[name] * 1e9)


def _series(name, end_s):
    series = {'/pinion_speed': [], '/pinion_torque': [], '/clock': []}
    with open(BAGS / f'{name}.mcap', 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages(
                end_time=EPOCH_NS + int(end_s * 1e9) + 1):
            kind = Clock if channel.topic == '/clock' else Float64
            msg = deserialize_message(message.data, kind)
            series[channel.topic].append((message.log_time, message.publish_time, msg))
    return series


@pytest.mark.unit
def test_clock_carries_the_log_time():
    clock = _series('runup', 50.0)['/clock']
    assert len(clock) == 501
    for log_time, publish_time, msg in clock:
        assert log_time == publish_time == msg.clock.sec * 10**9 + msg.clock.nanosec


@pytest.mark.unit
def test_wltc_bag_holds_the_vehicle_model_values():
    series = _series('wltc_class3b', 300.0)
    cycle = dc.load_drive_cycle(BAGS / traces.DRIVE_CYCLE, dc.WLTC_CLASS3B_SHA256)
    times = np.array([t for t, _, _ in series['/pinion_speed']])
    assert np.all(np.diff(times) == 20_000_000)
    load = dc.pinion_load(cycle, (times - EPOCH_NS) / 1e9)
    speed = np.array([m.data for *_, m in series['/pinion_speed']])
    torque = np.array([m.data for *_, m in series['/pinion_torque']])
    # Stored on the 2**-10 grid: within half a step of the model.
    assert np.max(np.abs(speed - load.pinion_speed_rad_s)) <= traces.QUANTUM / 2
    assert np.max(np.abs(torque - load.pinion_torque_n_m)) <= traces.QUANTUM / 2
    assert torque.min() < -50.0 < 50.0 < torque.max()


@pytest.mark.unit
def test_runup_is_linear_at_constant_torque():
    series = _series('runup', 200.0)
    speed = np.array([m.data for *_, m in series['/pinion_speed']])
    torque = np.array([m.data for *_, m in series['/pinion_torque']])
    assert speed[0] == 0.0
    assert speed[-1] == pytest.approx(10000 * np.pi / 30, abs=traces.QUANTUM)
    assert np.all(np.diff(speed) > 0.0)
    assert np.all(torque == 100.0)


@pytest.mark.unit
def test_dwell_holds_the_main_resonance_for_60_s():
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    series = _series('resonance_dwell', 100.0)
    speed = np.array([m.data for *_, m in series['/pinion_speed']])
    resonance = traces.main_resonance()
    hold = speed == traces.quantize([resonance.speed_rad_s])[0]
    assert hold.sum() == 60 * 50 + 1
    assert np.all(np.diff(np.flatnonzero(hold)) == 1)
    assert resonance.mode_label == 'gear-pair mesh'
    # Independent of how the critical speed was picked: the dwell sits on the K_v peak of a
    # dense sweep over the operating range.
    rpm = np.linspace(100.0, 10000.0, 1981)
    kv = GearPairAnalysis(warn=False).kv(rpm, traces.DWELL_TORQUE_N_M)
    assert resonance.speed_rpm == pytest.approx(rpm[np.argmax(kv)], rel=0.01)
    assert all(m.data == 100.0 for *_, m in series['/pinion_torque'])


@pytest.mark.unit
def test_full_load_pass_crosses_the_main_resonance_at_full_load():
    series = _series('full_load_pass', 70.0)
    speed = np.array([m.data for *_, m in series['/pinion_speed']])
    torque = np.array([m.data for *_, m in series['/pinion_torque']])
    rpm = np.pi / 30
    assert speed[0] == pytest.approx(7000 * rpm, abs=traces.QUANTUM)
    assert speed[-1] == pytest.approx(9000 * rpm, abs=traces.QUANTUM)
    assert np.all(np.diff(speed) >= 0.0)
    assert np.all(torque == traces.PASS_TORQUE_N_M)
    resonance = traces.main_resonance()
    assert speed[0] < resonance.speed_rad_s < speed[-1]
    # Full load: 0.80 of the pair's rated torque (the pitting limit, docs/rating.md).
    from hypoid_ros.rating.data import load_rating_data, rating_file
    from hypoid_ros.rating.rated_torque import rated_torque
    rated = rated_torque(load_rating_data(rating_file()))
    assert traces.PASS_TORQUE_N_M / rated.torque_n_m == pytest.approx(0.80, abs=0.01)
