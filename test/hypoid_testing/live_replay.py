"""
A bundled bag replayed through the monitor node over real DDS, for live-vs-offline checks.

``joint_state_bag`` rewrites a bag's speed and torque as sensor_msgs/JointState stamped with
each sample's time; ``replay_through_node`` starts the node (``use_sim_time``, MCAP on),
replays the bag into it with /clock from the bag time, stops it with SIGINT and returns its
log. With reliable input and ``stamp_source: header`` the node takes every sample at its
stamp, however late a loaded machine delivers it.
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
import glob
import os
import signal
import subprocess
import sys

from hypoid_ros.ros.mcap_recorder import McapRecorder
from hypoid_testing.env import ros_env
from mcap_ros2.reader import read_ros2_messages
import numpy as np
import pytest
from sensor_msgs.msg import JointState

RATE = 5.0
CLOCK_HZ = 250.0


def joint_state_bag(source, directory):
    """Write ``source``'s speed and torque as stamped JointState; return (path, samples)."""
    speeds, torques = {}, {}
    for message in read_ros2_messages(source, topics=['/pinion_speed', '/pinion_torque']):
        target = speeds if message.channel.topic == '/pinion_speed' else torques
        target[message.log_time_ns] = message.ros_msg.data
    assert speeds.keys() == torques.keys()
    recorder = McapRecorder(str(directory), prefix='joint_states', flush_period_s=1.0)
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


def replay_through_node(tmp_path, bag, params, *extra_params, rate=RATE, clock_hz=CLOCK_HZ):
    """
    Replay ``bag`` through the node with the params file; return (its log, its output).

    ``extra_params``: more ``name:=value`` parameters for the node; ``rate`` and
    ``clock_hz``: the replay's ``--rate`` and ``--clock``.
    """
    mcap_dir = tmp_path / 'mcap'
    args = ['-p', 'use_sim_time:=true', '-p', 'mcap_enabled:=true',
            '-p', f'mcap_directory:={mcap_dir}']
    for p in extra_params:
        args += ['-p', p]
    node = subprocess.Popen(
        [sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
         '--params-file', str(params)] + args,
        env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        replay = subprocess.run(
            [sys.executable, '-m', 'hypoid_ros.cli.replay', bag, '--rate', str(rate),
             '--clock', str(clock_hz), '--wait-for-subscribers', '120',
             # The node on sim time needs a /clock before the first sample: a sample before
             # it has no time and is dropped (counted), whatever order DDS delivers in.
             '--delay', '1'],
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
    return logs[0], out


def csv_rows(path):
    """Return the rows of a CSV file as dicts."""
    with open(path, newline='', encoding='utf-8') as stream:
        return list(csv.DictReader(stream))


def state_matches_durability(state_file, asset, bag, params, out_dir):
    """
    Assert the saved damage state equals ``durability`` on ``bag`` with ``params`` (1e-9).

    Per mode and flank, dynamic and K_v = 1, and the LDD's time and revolutions. Returns
    (the state's Accumulator, durability's damage rows).
    """
    from hypoid_ros.cli import durability as durability_cli
    from hypoid_ros.durability.accumulator import Accumulator, FLANK_NAMES
    from hypoid_ros.durability.config import DurabilityConfig
    from hypoid_ros.durability.damage import MODE_NAMES
    from hypoid_ros.durability.state import restore_state
    from hypoid_testing.durability_writer import bundled_model
    assert durability_cli.main([bag, '--params', str(params), '--output-dir', str(out_dir),
                                '--no-plot']) == 0
    stem = os.path.splitext(os.path.basename(bag))[0]
    restored = restore_state(state_file, asset)
    assert restored.status == 'restored', restored.message
    live = Accumulator(bundled_model(), DurabilityConfig())
    live.load_dict(restored.payload)
    damage = csv_rows(os.path.join(out_dir, f'{stem}_damage.csv'))
    for row in damage:
        m = MODE_NAMES.index(row['mode'])
        flanks = range(2) if row['flank'] == 'both' else [FLANK_NAMES.index(row['flank'])]
        for column, sums in (('damage_dynamic', live.damage_dynamic),
                             ('damage_kv1', live.damage_static)):
            want = float(row[column])
            assert float(sums[m, list(flanks)].sum()) == pytest.approx(want, rel=1e-9), row
    assert all(float(r['damage_dynamic']) > 0.0 for r in damage if r['flank'] == 'both')
    ldd = csv_rows(os.path.join(out_dir, f'{stem}_ldd.csv'))
    np.testing.assert_allclose(live.ldd_time_s.ravel(), [float(r['time_s']) for r in ldd],
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(live.ldd_revolutions.ravel(),
                               [float(r['revolutions']) for r in ldd], rtol=1e-9, atol=1e-9)
    return live, damage
