"""The node's fatigue damage over DDS: one state file per asset, the topic and its layout."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import threading

from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.live import QUANTITIES
from hypoid_ros.durability.state import restore_state, state_path
from hypoid_testing.durability_writer import bundled_model
from hypoid_testing.node_harness import Harness
from hypoid_testing.surface_double import SdofSurface
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.dds


def _saved_samples(state_dir, asset):
    """Return the sample count of the asset's saved state (None before the first save)."""
    acc = Accumulator(bundled_model(), DurabilityConfig())
    result = restore_state(state_path(str(state_dir), asset), asset, check=acc.load_dict)
    assert result.status != 'corrupt', result.message
    return acc.totals['samples'] if result.status == 'restored' else None


def _run_asset(h, state_dir, asset, samples):
    """Feed ``samples`` to the node of ``asset``; return its fatigue_damage and status then."""
    received, lock = [], threading.Lock()

    def store(msg):
        with lock:
            received.append(msg)
    h.probe.create_subscription(Float64MultiArray, 'fatigue_damage', store, 10)
    for k in range(samples):
        h.send_synced(200.0 + k, 150.0)
    name = f'{h.node.get_name()}: fatigue damage'

    def counted():
        statuses = h.probe.statuses(name)
        values = statuses and {v.key: v.value for v in statuses[-1][1].values}
        return values and values['damage samples'] == str(samples) and values
    values = h.wait_for(counted)
    assert values, h.probe.statuses(name)[-1:]
    # A message sent after every sample was accumulated (no sample comes any more).
    with lock:
        seen = len(received)
    assert h.wait_for(lambda: len(received) > seen)
    # Saved at a flush after the last sample (save period 0.1 s).
    assert h.wait_for(lambda: _saved_samples(state_dir, asset) == samples)
    with lock:
        return received[-1], values


def test_each_asset_has_its_own_state_and_the_topic_is_labelled(ros_context, namespace,
                                                                tmp_path):
    # Two axles' nodes at once, each in a namespace of its own (its own inputs).
    harnesses = {}
    try:
        for asset in ('truck_1/front', 'truck_1/rear'):
            h = Harness(ros_context, namespace + '_' + asset.split('/')[1], SdofSurface(),
                        damage_state_directory=str(tmp_path), asset_id=asset,
                        damage_save_period_s=0.1)
            harnesses[asset] = h
            h.wait_connected()
        front, front_values = _run_asset(harnesses['truck_1/front'], tmp_path,
                                         'truck_1/front', 12)
        rear, rear_values = _run_asset(harnesses['truck_1/rear'], tmp_path, 'truck_1/rear', 7)
    finally:
        for h in harnesses.values():
            h.close()
    assert front_values['asset id'] == 'truck_1/front' and rear_values['state at start'] == 'new'
    assert front_values['state file'] == state_path(str(tmp_path), 'truck_1/front')
    # Each node saved its own asset's state, also at shutdown.
    assert _saved_samples(tmp_path, 'truck_1/front') == 12
    assert _saved_samples(tmp_path, 'truck_1/rear') == 7
    # The layout names its rows and columns; 4 x 4 values, row-major.
    labels = [d.label for d in front.layout.dim]
    assert labels == ['quantity: ' + ' '.join(QUANTITIES), 'mode: ' + ' '.join(MODE_NAMES)]
    assert [(d.size, d.stride) for d in front.layout.dim] == [(4, 16), (4, 4)]
    assert len(front.data) == 16 and np.all(np.isfinite(front.data))
    # The topic and /diagnostics carry the same sums (repr: exact).
    data = np.reshape(front.data, (4, 4))
    for m, mode in enumerate(('pitting pinion', 'pitting wheel', 'bending pinion',
                              'bending wheel')):
        assert float(front_values[f'damage {mode} (dynamic) [-]']) == data[0, m] > 0.0
        assert float(front_values[f'damage {mode} (K_v = 1) [-]']) == data[1, m] > 0.0


def test_monitors_of_default_parameters_in_two_namespaces_keep_apart(ros_context, namespace,
                                                                     tmp_path):
    # A front and a rear axle's monitor with default parameters: the hardware_id and the
    # asset are the node's name, so the statuses differ and each has its own state; the
    # state of the former shared default asset is continued by the first, not orphaned.
    from hypoid_ros.durability.state import save_state
    model = bundled_model()
    former = Accumulator(model, DurabilityConfig())
    t = np.arange(5) * 0.01
    former.update(t, np.full(5, 200.0), np.full(5, 150.0), np.full(5, 2000.0))
    old_path = state_path(str(tmp_path), 'hypoid_gear_pair')
    save_state(old_path, 'hypoid_gear_pair', former.to_dict())
    harnesses = {}
    try:
        for axle in ('front', 'rear'):
            h = Harness(ros_context, f'{namespace}/{axle}', SdofSurface(),
                        damage_state_directory=str(tmp_path), damage_save_period_s=0.1)
            harnesses[axle] = h
            h.wait_connected()
        ids = {axle: f'{namespace.lstrip("/")}/{axle}/hypoid_monitor' for axle in harnesses}
        sent = {'front': 8, 'rear': 3}
        expected = {'front': 5 + 8, 'rear': 3}
        for axle, h in harnesses.items():
            for k in range(sent[axle]):
                h.send_synced(200.0 + k, 150.0)

        def latest(h, name, axle):
            # /diagnostics is one topic for both nodes: this node's statuses by hardware_id.
            ours = [s for _, s in h.probe.statuses(name) if s.hardware_id == ids[axle]]
            return ours and {v.key: v.value for v in ours[-1].values}

        values = {}
        for axle, h in harnesses.items():
            values[axle] = h.wait_for(lambda: (
                (v := latest(h, 'hypoid_monitor: fatigue damage', axle))
                and v['damage samples'] == str(expected[axle]) and v))
            assert values[axle], latest(h, 'hypoid_monitor: fatigue damage', axle)
            assert h.wait_for(lambda: latest(h, 'hypoid_monitor: mesh dynamics', axle))
            assert h.wait_for(lambda: _saved_samples(tmp_path, ids[axle]) == expected[axle])
    finally:
        for h in harnesses.values():
            h.close()
    # The status names stay those the shipped aggregator file groups; the ids tell them apart.
    for axle in harnesses:
        assert values[axle]['asset id'] == ids[axle]
        assert values[axle]['state file'] == state_path(str(tmp_path), ids[axle])
    # The front node started first and continued the former default's 5 samples.
    assert values['front']['state at start'] == 'restored'
    assert values['front']['damage samples'] == str(5 + 8)
    assert values['rear']['state at start'] == 'new'
    assert not os.path.exists(old_path)
    assert _saved_samples(tmp_path, ids['front']) == 13
    assert _saved_samples(tmp_path, ids['rear']) == 3
