"""
Live == offline on a bag: the node's recorded vibration_orders equal track_orders on the bag.

A run-up bag (LaserScan blocks at 20 kHz and stamped joint states, as the virtual rig's
bags carry them) is replayed in real time through the monitor node (use_sim_time,
reliable input, recording on); the revolution blocks the node recorded, the last ones at
its shutdown (log time = the block's middle,
speed and mesh-order amplitudes) equal, to rounding, those of ``track_orders`` run on the
bag's own messages, read as ``analyze`` reads them, with the node's tracking settings.
The same holds for the virtual rig's run-up bag with its params file.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.params.params_file import load_vibration_config
from hypoid_testing.env import REPO_ROOT
from hypoid_testing.live_replay import replay_through_node
from hypoid_testing.vibration_replay import (
    node_vibration_orders, offline_vibration_orders, write_vibration_bag)
import numpy as np
import pytest

pytestmark = pytest.mark.process

PARAMS = """hypoid_monitor:
  ros__parameters:
    input_mode: joint_state
    input_qos: reliable
    vibration_enabled: true
    damage_state_directory: {directory}
{robust}    vibration_tracking:
      revolutions_per_block: 8
{robust_tracking}"""
RIG_RUNUP = str(REPO_ROOT / 'bags' / 'rig_runup.mcap')
# Appended to config/rig_monitor.yaml's parameters (a '/**' entry).
RIG_EXTRA = """    vibration_enabled: true
    input_qos: reliable
    damage_state_directory: {directory}
{robust}    vibration_tracking:
{robust_tracking}"""
# A loaded test machine can hold one input of the node back behind the other, and its sim
# clock, for up to about a second: the tracker waits that long for the other input (its
# reorder window: any arrival order within it gives the same blocks), and stamps that far
# from the clock are still taken.
ROBUST = """    max_stamp_offset_s: 5.0
"""
ROBUST_TRACKING = """      reorder_window_s: 3.0
      speed_timeout_s: 6.0
"""


def test_the_node_records_the_orders_track_orders_gives_on_the_bag(tmp_path):
    bag = write_vibration_bag(tmp_path / 'bag', start_ns=1_767_225_600 * 10**9)
    params = tmp_path / 'monitor.yaml'
    params.write_text(PARAMS.format(directory=tmp_path / 'damage', robust=ROBUST,
                                    robust_tracking=ROBUST_TRACKING))
    _, settings = load_vibration_config(str(params), 'hypoid_monitor', pinion_teeth=10)
    assert settings.revolutions_per_block == 8
    offline = offline_vibration_orders(bag, settings)
    # 3 s from 3000 to 3600 rpm: 165 revolutions, 20 blocks of 8 (less the filter's reach).
    assert len(offline) >= 15
    # In real time: 1000 messages/s of the bag are what the node takes live.
    log, _ = replay_through_node(tmp_path, bag, params, rate=1.0)
    live = node_vibration_orders(log)
    assert [t for t, _ in live] == [t for t, _ in offline]
    for (_, got), (_, want) in zip(live, offline):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)
    # The tones sent: orders 10, 20, 30 at 1, 2, 0.5 m/s^2 (20 dB above the noise).
    amplitudes = np.array([row[1:] for _, row in live])
    np.testing.assert_allclose(amplitudes, [[1.0, 2.0, 0.5]] * len(live), rtol=0.02)


def test_the_rig_runup_live_equals_the_offline_reading_of_the_bag(tmp_path):
    # The virtual rig's run-up (41 s, 4100 blocks of 20 kHz) with its params file, the
    # housing vibration on: every revolution block the node records is the one the bag
    # gives read as analyze reads it, to rounding.
    params = tmp_path / 'rig_monitor.yaml'
    params.write_text((REPO_ROOT / 'config' / 'rig_monitor.yaml').read_text() +
                      RIG_EXTRA.format(directory=tmp_path / 'damage', robust=ROBUST,
                                       robust_tracking=ROBUST_TRACKING))
    _, settings = load_vibration_config(str(params), 'hypoid_monitor', pinion_teeth=10)
    offline = offline_vibration_orders(RIG_RUNUP, settings)
    assert len(offline) > 400
    log, _ = replay_through_node(tmp_path, RIG_RUNUP, params, rate=1.0)
    live = node_vibration_orders(log)
    assert [t for t, _ in live] == [t for t, _ in offline]
    for (_, got), (_, want) in zip(live, offline):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=0.0)
