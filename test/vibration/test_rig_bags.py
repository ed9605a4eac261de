"""The virtual rig's committed bags: what make_sample_bags writes, byte for byte."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import pathlib

from hypoid_ros.cli import make_sample_bags as msb
from hypoid_ros.ros.sample_bags import EPOCH_NS
from hypoid_testing.readers import bag_overview
import pytest

pytestmark = pytest.mark.golden

BAGS = pathlib.Path(__file__).resolve().parents[2] / 'bags'
NAMES = ['rig_runup', 'rig_coastdown']


@pytest.fixture(scope='module')
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp('rig_bags')
    assert msb.main(['--output-dir', str(out), '--only', *NAMES]) == 0
    return out


@pytest.mark.parametrize('name', NAMES)
def test_committed_rig_bag_is_what_the_script_writes(regenerated, name):
    committed = (BAGS / f'{name}.mcap').read_bytes()
    assert (regenerated / f'{name}.mcap').read_bytes() == committed
    assert len(committed) < 4 * 1024 * 1024


@pytest.mark.parametrize('name', NAMES)
def test_rig_bag_topics_counts_and_times(name):
    header, summary, topics, counts = bag_overview(BAGS / f'{name}.mcap')
    assert header.profile == 'ros2'
    assert topics == {'/joint_states': 'sensor_msgs/msg/JointState',
                      '/housing_vibration': 'sensor_msgs/msg/LaserScan',
                      '/clock': 'rosgraph_msgs/msg/Clock'}
    # 41 s: 100 Hz speeds and 10 ms blocks, /clock at 10 Hz from the first sample.
    assert counts == {'/joint_states': 4100, '/housing_vibration': 4100, '/clock': 411}
    assert summary.statistics.message_start_time == EPOCH_NS
    assert summary.statistics.message_end_time == EPOCH_NS + 41 * 10**9
