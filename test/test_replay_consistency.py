# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Live and offline agree exactly: the same state changes at the same sample times, every K_v.

The resonance dwell bag, as sensor_msgs/JointState stamped with each sample's time, is
replayed at 5x through the monitor node over real DDS (``use_sim_time`` with /clock from the
bag time, reliable input, ``stamp_source: header``); the node's own MCAP log is then compared
with ``analyze`` of the same bag. The node takes each sample at its header stamp, so how late
a loaded machine delivers it changes nothing: the comparison is exact, with no tolerance for
timing (the pairing of speed with torque is exact too, both being in one message).
"""

import csv
import glob
import os
import signal
import subprocess
import sys

from hypoid_ros.ros.mcap_recorder import McapRecorder
from hypoid_testing.env import REPO_ROOT, ros_env
from mcap_ros2.reader import read_ros2_messages
import pytest
from sensor_msgs.msg import JointState

pytestmark = [pytest.mark.dds, pytest.mark.process]

BAG = str(REPO_ROOT / 'bags' / 'resonance_dwell.mcap')
RATE = 5.0
CLOCK_HZ = 250.0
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


def joint_state_bag(directory):
    """Write BAG's speed and torque as JointState stamped with their time; return its path."""
    speeds, torques = {}, {}
    for message in read_ros2_messages(BAG, topics=['/pinion_speed', '/pinion_torque']):
        target = speeds if message.channel.topic == '/pinion_speed' else torques
        target[message.log_time_ns] = message.ros_msg.data
    assert speeds.keys() == torques.keys()
    recorder = McapRecorder(str(directory), prefix='dwell_joint_states', flush_period_s=1.0)
    recorder.add_topic('/joint_states', JointState)
    for t_ns in sorted(speeds):
        msg = JointState()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 10**9)
        msg.name = ['pinion']
        msg.velocity = [speeds[t_ns]]
        msg.effort = [torques[t_ns]]
        assert recorder.write('/joint_states', msg, t_ns, t_ns)
    recorder.close()
    (path,) = recorder.stats.files
    return path, len(speeds)


def live_run(tmp_path, bag, params):
    """Replay ``bag`` through the node; return its log's state changes and K_v values."""
    mcap_dir = tmp_path / 'mcap'
    node = subprocess.Popen(
        [sys.executable, '-m', 'hypoid_ros.ros.monitor_node', '--ros-args',
         '--params-file', str(params), '-p', 'use_sim_time:=true',
         '-p', 'mcap_enabled:=true', '-p', f'mcap_directory:={mcap_dir}'],
        env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        replay = subprocess.run(
            [sys.executable, '-m', 'hypoid_ros.ros.replay_cli', bag, '--rate', str(RATE),
             '--clock', str(CLOCK_HZ), '--wait-for-subscribers', '120'],
            env=ros_env(), capture_output=True, text=True, timeout=600)
        assert replay.returncode == 0, replay.stdout + replay.stderr
        assert node.poll() is None, node.communicate()[0]
    finally:
        if node.poll() is None:
            node.send_signal(signal.SIGINT)
        out, _ = node.communicate(timeout=120)
    assert node.returncode == 0, out
    logs = glob.glob(str(mcap_dir / '*' / '*.mcap'))
    assert len(logs) == 1, logs
    changes, kv = [], []
    for message in read_ros2_messages(logs[0], topics=['/resonance_warning',
                                                       '/dynamic_load_factor']):
        if message.channel.topic == '/dynamic_load_factor':
            kv.append((message.log_time_ns, message.ros_msg.data))
            continue
        values = {v.key: v.value for v in message.ros_msg.values}
        if values['repeat'] == 'false':
            changes.append((message.log_time_ns, int(message.ros_msg.level), values['state']))
    return changes, sorted(kv), out


def offline_analysis(tmp_path, bag, params):
    """Run ``analyze`` on ``bag``; return its state changes [(t_ns, level, state)] and K_v."""
    from hypoid_ros.cli import analyze_cli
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


def test_live_replay_matches_offline_analysis(tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text(PARAMS)
    bag, samples = joint_state_bag(tmp_path / 'bag')
    live_changes, live_kv, out = live_run(tmp_path, bag, params)
    offline_changes, offline_kv = offline_analysis(tmp_path, bag, params)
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
