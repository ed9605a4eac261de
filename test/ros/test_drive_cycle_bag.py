"""make_sample_bags takes any drive-cycle CSV in the documented format; inputs are installed."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

from ament_index_python.packages import get_package_share_directory
from hypoid_ros.analysis import drive_cycle as dc
from hypoid_ros.analysis import sample_traces as traces
from hypoid_ros.cli import make_sample_bags as msb
from hypoid_ros.ros.sample_bags import EPOCH_NS
from mcap_ros2.reader import read_ros2_messages
import pytest

pytestmark = pytest.mark.unit

# A steady 72 km/h (20 m/s) between 20 s and 40 s, from standstill and back to it.
CYCLE = 'time_s,speed_kmh\n' + ''.join(
    f'{t},{min(72.0, 3.6 * t, 3.6 * (60 - t)) if 0 < t < 60 else 0.0}\n' for t in range(61))


def test_custom_drive_cycle_bag_matches_the_road_load_formula(tmp_path, capsys):
    csv_path = tmp_path / 'steady_72.csv'
    csv_path.write_text(CYCLE)
    assert msb.main(['--output-dir', str(tmp_path), '--drive-cycle', str(csv_path),
                     '--only', 'drive_cycle']) == 0
    bag = tmp_path / 'steady_72.mcap'
    assert bag.is_file() and not (tmp_path / 'wltc_class3b.mcap').exists()
    values = {'/pinion_speed': {}, '/pinion_torque': {}}
    for item in read_ros2_messages(str(bag), topics=list(values)):
        values[item.channel.topic][item.log_time_ns] = item.ros_msg.data
    assert len(values['/pinion_speed']) == 60 * traces.RATE_HZ + 1
    # At 30 s (mid-plateau), independent of the spline: kinematics and the road-load law.
    t30 = EPOCH_NS + 30 * 10**9
    model = dc.VehicleModel()
    v = 20.0
    speed = model.axle_ratio * v / model.rolling_radius_m
    road = model.f0_n + model.f1_n_per_m_s * v + model.f2_n_per_m2_s2 * v * v
    torque = road * model.rolling_radius_m / (model.axle_ratio * model.axle_efficiency)
    assert values['/pinion_speed'][t30] == pytest.approx(speed, abs=traces.QUANTUM)
    assert values['/pinion_torque'][t30] == pytest.approx(torque, abs=traces.QUANTUM)


@pytest.mark.parametrize('content,fragment', [
    ('time_s,speed_kmh\n0,0\n1,nan\n', 'non-finite'),
    ('time_s,speed_kmh\n0\n1\n', 'line 2: expected two numbers'),
    ('time_s,speed_kmh\n0,0,1\n1,2,3\n', 'line 2'),
    ('time,speed\n0,0\n', 'expected header'),
    (b'time_s,speed_kmh\n0,\xff\n', 'not a UTF-8 text file'),
])
def test_bad_drive_cycle_one_line(tmp_path, capsys, content, fragment):
    csv_path = tmp_path / 'bad.csv'
    if isinstance(content, bytes):
        csv_path.write_bytes(content)
    else:
        csv_path.write_text(content)
    assert msb.main(['--output-dir', str(tmp_path), '--drive-cycle', str(csv_path),
                     '--only', 'drive_cycle']) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and fragment in err and str(csv_path) in err


def test_bundled_drive_cycle_is_installed_and_checked(tmp_path):
    installed = os.path.join(get_package_share_directory('hypoid_ros'), 'bags',
                             traces.DRIVE_CYCLE)
    assert os.path.isfile(installed)
    assert traces.bundled_drive_cycle() == installed
    dc.load_drive_cycle(installed, dc.WLTC_CLASS3B_SHA256)
