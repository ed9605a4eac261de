"""
A Float64 replay through the node: its damage is ``durability`` over its own log, losses counted.

The full-load pass (std_msgs/Float64 speed and torque) is replayed at 10x with /clock at
500 Hz into the monitor node over real DDS (``use_sim_time``, sensor-data QoS, recording
on). The node times each sample by its clock at arrival and pairs it with the latest
torque it took, and a best-effort input may lose samples on a busy machine: its sums are
then not those of the bag, but those of the samples it received, at the times it gave
them, which its log holds. The state it saved at shutdown must equal ``durability`` over
that log, with the node's params, to 1e-9 relative; and every /diagnostics of the log must
count as lost exactly the samples missing from the publisher's sequence numbers the log
kept for the samples received up to then.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.durability.state import state_path
from hypoid_testing.env import REPO_ROOT
from hypoid_testing.live_replay import replay_through_node, state_matches_durability
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
import numpy as np
import pytest

pytestmark = [pytest.mark.dds, pytest.mark.process]

BAG = str(REPO_ROOT / 'bags' / 'full_load_pass.mcap')
INPUTS = ('pinion_speed', 'pinion_torque')
# The demo's widened pairing age and input timeout (a 10x replay on a busy machine).
PARAMS = ('/**:\n  ros__parameters:\n    max_pairing_age_s: 0.2\n'
          '    input_timeout_s: 3.0\n')
ASSET = 'test_car/rear'


@pytest.fixture(scope='module')
def replayed(tmp_path_factory):
    """Replay the bag once through the node; return its paths."""
    tmp_path = tmp_path_factory.mktemp('float64_replay')
    params = tmp_path / 'params.yaml'
    params.write_text(PARAMS)
    state_dir = tmp_path / 'state'
    log, out = replay_through_node(tmp_path, BAG, params,
                                   f'damage_state_directory:={state_dir}',
                                   f'asset_id:={ASSET}', rate=10.0, clock_hz=500.0)
    return dict(tmp_path=tmp_path, params=params, log=log, out=out,
                state_file=state_path(str(state_dir), ASSET))


def _sequences(path):
    """Return the sequence numbers of each input topic's messages, in the log's file order."""
    out = {name: [] for name in INPUTS}
    with open(path, 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages(
                topics=['/' + name for name in INPUTS], log_time_order=False):
            out[channel.topic[1:]].append(message.sequence)
    return {name: np.array(seq, dtype=np.int64) for name, seq in out.items()}


def _bag_counts():
    with open(BAG, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    return {summary.channels[cid].topic[1:]: n
            for cid, n in summary.statistics.channel_message_counts.items()}


def test_node_damage_is_durability_over_its_own_log(replayed):
    live, _ = state_matches_durability(replayed['state_file'], ASSET, replayed['log'],
                                       replayed['params'], replayed['tmp_path'] / 'durability')
    assert live.totals['samples'] == _sequences(replayed['log'])['pinion_speed'].size > 0


def test_lost_samples_are_counted_on_diagnostics(replayed):
    received = _sequences(replayed['log'])
    sent = _bag_counts()
    for name in INPUTS:
        seq = received[name]
        # The publisher's numbers 1..N of the bag's N samples, each received once at most.
        assert seq.size and seq[0] >= 1 and seq[-1] <= sent[name], (name, seq[:3], seq[-3:])
        assert np.all(np.diff(seq) > 0), name
    statuses = [s for m in read_ros2_messages(replayed['log'], topics=['/diagnostics'])
                for s in m.ros_msg.status if s.name.endswith(': mesh dynamics')]
    assert statuses
    checked = 0
    for status in statuses:
        values = {v.key: v.value for v in status.values}
        for name in INPUTS:
            # The samples the node had taken when it reported, and the gaps between them.
            count = int(values[f'{name} received'])
            seq = received[name][:count]
            assert seq.size == count, (name, count, received[name].size)
            gaps = int((np.diff(seq) - 1).sum()) if count else 0
            assert int(values[f'{name} lost']) == gaps, (name, count, values[f'{name} lost'])
            checked += count > 0
    assert checked > 0
