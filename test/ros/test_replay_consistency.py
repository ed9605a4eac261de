"""
Live and offline agree exactly: the same state changes at the same sample times, every K_v.

The resonance dwell bag, as sensor_msgs/JointState stamped with each sample's time, is
replayed at 5x through the monitor node over real DDS (``use_sim_time`` with /clock from the
bag time, reliable input, ``stamp_source: header``); the node's own MCAP log is then compared
with ``analyze`` of the same bag. The node takes each sample at its header stamp, so how late
a loaded machine delivers it changes nothing: the comparison is exact, with no tolerance for
timing (the pairing of speed with torque is exact too, both being in one message).

The same replay checks the live fatigue damage: the state the node saved at shutdown and its
last ``fatigue_damage`` message equal ``durability`` on the same bag (1e-9 relative).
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
import os

from hypoid_ros.durability.state import state_path
from hypoid_testing.env import REPO_ROOT
from hypoid_testing.live_replay import (
    joint_state_bag, replay_through_node, state_matches_durability)
from mcap_ros2.reader import read_ros2_messages
import numpy as np
import pytest

pytestmark = [pytest.mark.dds, pytest.mark.process]

BAG = str(REPO_ROOT / 'bags' / 'resonance_dwell.mcap')
# The shipped kv_warn (1.5) is above every K_v of the example pair at the bag's 100 N*m:
# with these the dwell raises K_v and band warnings, for the node and the analysis alike.
# The node's ticks read the clock, which may run ahead of samples still queued on a loaded
# machine: the input timeout and the stamp offset accepted are far above any such lag, so
# no tick sees the inputs as stale and every header stamp is used.
PARAMS = ('/**:\n  ros__parameters:\n    kv_warn: 1.1\n    kv_warn_clear: 1.08\n'
          '    input_mode: joint_state\n    input_qos: reliable\n    stamp_source: header\n'
          '    max_stamp_offset_s: 600.0\n    input_timeout_s: 60.0\n'
          '    max_pairing_age_s: 0.2\n')
LEVELS = {'OK': 0, 'WARN': 1, 'ERROR': 2, 'STALE': 3}
ASSET = 'test_truck/rear'


@pytest.fixture(scope='module')
def replayed(tmp_path_factory):
    """Replay the dwell bag as joint states once through the node, for the tests here."""
    tmp_path = tmp_path_factory.mktemp('replay')
    params = tmp_path / 'params.yaml'
    params.write_text(PARAMS)
    bag, samples = joint_state_bag(BAG, tmp_path / 'bag')
    state_dir = tmp_path / 'state'
    log, out = replay_through_node(tmp_path, bag, params,
                                   f'damage_state_directory:={state_dir}',
                                   f'asset_id:={ASSET}')
    return dict(tmp_path=tmp_path, params=params, bag=bag, samples=samples, log=log,
                out=out, state_file=state_path(str(state_dir), ASSET))


def live_run(log):
    """Return the node log's state changes and K_v values."""
    changes, kv = [], []
    for message in read_ros2_messages(log, topics=['/resonance_warning',
                                                   '/dynamic_load_factor']):
        if message.channel.topic == '/dynamic_load_factor':
            kv.append((message.log_time_ns, message.ros_msg.data))
            continue
        values = {v.key: v.value for v in message.ros_msg.values}
        if values['repeat'] == 'false':
            changes.append((message.log_time_ns, int(message.ros_msg.level), values['state']))
    return changes, sorted(kv)


def offline_analysis(tmp_path, bag, params):
    """Run ``analyze`` on ``bag``; return its state changes [(t_ns, level, state)] and K_v."""
    from hypoid_ros.cli import analyze as analyze_cli
    out_dir = tmp_path / 'analysis'
    assert analyze_cli.main([bag, '--output-dir', str(out_dir), '--params', str(params),
                             '--no-plot']) == 0
    stem = os.path.splitext(os.path.basename(bag))[0]
    changes, kv = [], []
    with open(out_dir / f'{stem}_analysis.csv', newline='') as f:
        for row in csv.DictReader(f):
            t_ns = int(round(float(row['time_s']) * 1e9))
            if row['kv']:
                kv.append((t_ns, float(row['kv'])))
            change = (LEVELS[row['level']], row['state'])
            if not changes or changes[-1][1:] != change:
                changes.append((t_ns,) + change)
    return changes, kv


def test_live_replay_matches_offline_analysis(replayed):
    samples = replayed['samples']
    live_changes, live_kv = live_run(replayed['log'])
    offline_changes, offline_kv = offline_analysis(replayed['tmp_path'], replayed['bag'],
                                                   replayed['params'])
    # Both raise and clear warnings in the dwell.
    assert any(level == LEVELS['WARN'] for _, level, _ in offline_changes), offline_changes
    # The node's state before its first sample ('no_input', STALE) comes from a tick and is
    # logged at the clock's time, which may already be past the first sample's stamp; with
    # the long input timeout no tick changes the state after that. Every other change is a
    # sample's: the same changes at the same sample times (to the nanosecond, within the
    # float round trip of the analysis' CSV).
    live = [(t, level, state) for t, level, state in live_changes if state != 'no_input']
    assert [c[1:] for c in live] == [c[1:] for c in offline_changes], (live, offline_changes)
    assert all(abs(a[0] - b[0]) <= 1000 for a, b in zip(live, offline_changes))
    # Every sample reached the node (reliable input) and gave the offline K_v.
    assert len(live_kv) == len(offline_kv) == samples, (len(live_kv), len(offline_kv))
    assert all(abs(a[0] - b[0]) <= 1000 and a[1] == pytest.approx(b[1], rel=1e-12)
               for a, b in zip(live_kv, offline_kv))


def test_live_damage_matches_durability(replayed):
    """The node's saved state and last fatigue_damage equal ``durability`` on the bag."""
    from hypoid_ros.durability.damage import MODE_NAMES
    from hypoid_ros.durability.live import QUANTITIES
    live, damage = state_matches_durability(replayed['state_file'], ASSET, replayed['bag'],
                                            replayed['params'],
                                            replayed['tmp_path'] / 'durability')
    assert live.totals['samples'] == replayed['samples']
    # The last fatigue_damage of the log is published at shutdown, after the last sample.
    vectors = [(m.log_time_ns, list(m.ros_msg.data)) for m in read_ros2_messages(
        replayed['log'], topics=['/fatigue_damage'])]
    assert len(vectors) > 2
    final = np.reshape(vectors[-1][1], (len(QUANTITIES), len(MODE_NAMES)))
    both = {(r['mode']): r for r in damage if r['flank'] == 'both'}
    np.testing.assert_allclose(final[0], [float(both[m]['damage_dynamic']) for m in MODE_NAMES],
                               rtol=1e-9)
    np.testing.assert_allclose(final[1], [float(both[m]['damage_kv1']) for m in MODE_NAMES],
                               rtol=1e-9)
    # Cumulative: never decreasing from one message to the next.
    sums = np.array([v[:2 * len(MODE_NAMES)] for _, v in vectors])
    assert np.all(np.diff(sums, axis=0) >= 0.0)
    # /diagnostics carries the same sums as text, and the asset's state file.
    statuses = [s for m in read_ros2_messages(replayed['log'], topics=['/diagnostics'])
                for s in m.ros_msg.status if s.name.endswith(': fatigue damage')]
    assert statuses and all(s.level == 0 for s in statuses)
    values = {v.key: v.value for v in statuses[-1].values}
    assert values['asset id'] == ASSET and values['state file'] == replayed['state_file']
    assert values['state at start'] == 'new'
    last = float(values['damage pitting pinion (dynamic) [-]'])
    assert 0.0 < last <= final[0][0]
