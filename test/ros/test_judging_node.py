"""
The monitor node judges on its judging thread: the executor only takes the samples.

Checked by thread identity and by counts, never by time: the core's methods run on the
judging thread and the samples' arrival on the executor's; samples held up behind the
judging are all judged, recorded and in the damage state after the node is destroyed;
beyond the queue's limit the executor waits for room (counted on /diagnostics) while the
samples wait in the subscription's queue; a tick is judged
after the samples taken before it, so a held-up judging never makes a live input stale.
The node's lock held by the test is what holds the judging up (the thread takes it for
every sample); the executor goes on taking samples meanwhile.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import collections
import threading

from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_ros.ros.judging_thread import WAITED_KEY
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.node_harness import Harness
from hypoid_testing.readers import folder_counts
from hypoid_testing.state_files import saved_samples
from hypoid_testing.surface_double import SdofSurface
from hypoid_testing.waiting import EVENT_TIMEOUT_S, wait_for
import pytest

pytestmark = pytest.mark.dds

JOINT = ['pinion']
JOINT_STATE = dict(input_mode='joint_state', joint_name='pinion', input_qos='reliable')
ASSET = 'judging_test'


def _spy(seen, what, method):
    """Return ``method`` noting in ``seen[what]`` the name of each thread that calls it."""
    def spied(*args, **kwargs):
        seen[what].add(threading.current_thread().name)
        return method(*args, **kwargs)
    return spied


def test_the_core_is_judged_on_the_judging_thread_the_samples_taken_on_the_executor(
        harness_factory):
    h = harness_factory()
    node, core = h.node, h.node.core
    seen = collections.defaultdict(set)
    for what in ('on_speed', 'on_torque', 'step', 'tick'):
        setattr(core, what, _spy(seen, what, getattr(core, what)))
    node.inputs._arrival = _spy(seen, 'arrival', node.inputs._arrival)
    node.damage.add = _spy(seen, 'damage', node.damage.add)
    node.outputs.kv_pub.publish = _spy(seen, 'K_v published', node.outputs.kv_pub.publish)
    for k in range(5):
        h.send_synced(100.0 + k, 150.0)
    assert h.wait_for(lambda: seen['tick'] and seen['K_v published'])
    executor = h._thread.name
    assert seen['arrival'] == {executor}
    for what in ('on_speed', 'on_torque', 'step', 'tick', 'damage', 'K_v published'):
        assert seen[what] == {'judging'}, (what, seen[what], executor)


def _received(node):
    return node.inputs.input_loss['joint_states'].received


def _send_taken(h, speeds, torque=150.0):
    """Publish a joint state per speed, each once the node's executor took the one before."""
    node = h.node
    for speed in speeds:
        before = _received(node)
        h.probe.send_joint(JOINT, [speed], [torque])
        assert h.wait_for(lambda: _received(node) > before), 'the sample was not taken'


def test_destroying_the_node_judges_records_and_saves_every_sample_taken(
        ros_context, namespace, tmp_path):
    h = Harness(ros_context, namespace, SdofSurface(), **KV_ON, **JOINT_STATE,
                mcap_directory=str(tmp_path / 'mcap'),
                damage_state_directory=str(tmp_path / 'state'), asset_id=ASSET)
    node = h.node
    closed = False
    try:
        h.wait_connected()
        sent = 150
        node.judging.limit = 1000           # all of them wait in the judging's queue
        with node.lock:
            _send_taken(h, [100.0 + 0.1 * k for k in range(sent)])
            # Every sample taken, none judged: they wait for the judging thread.
            assert _received(node) == sent and node.core.samples == 0
            closing = threading.Thread(target=h.close)
            closing.start()
            # The executor has stopped; the node's destruction waits for its judging.
            assert wait_for(lambda: not h._thread.is_alive())
            assert node.core.samples == 0
        closing.join(EVENT_TIMEOUT_S)
        assert not closing.is_alive()
        closed = True
    finally:
        if not closed:
            h.close()
    assert node.core.samples == node.core.paired == sent
    recorded = folder_counts(tmp_path / 'mcap')
    assert recorded['joint_states'] == sent
    for output in ('dynamic_load_factor', 'dynamic_mesh_force', 'pinion_mesh_force'):
        assert recorded[output] == sent, (output, recorded)
    assert saved_samples(tmp_path / 'state', ASSET) == sent


def _mesh_values(h):
    name = f'{h.node.get_name()}: mesh dynamics'
    return [(s.level, s.message, {kv.key: kv.value for kv in s.values})
            for _, s in h.probe.statuses(name)]


def test_a_full_queue_holds_the_executor_back_and_the_waits_are_counted(harness_factory):
    h = harness_factory(**JOINT_STATE, diagnostics_period_s=0.1)
    node = h.node
    node.judging.limit = 20
    sent = 100
    with node.lock:
        for k in range(sent):
            h.probe.send_joint(JOINT, [100.0 + 0.1 * k], [150.0])
        # The executor took what the queue holds and waits for room; the rest waits in
        # the reliable subscription's queue.
        assert h.wait_for(lambda: node.judging.waited == 1)
        taken = _received(node)
        assert node.judging.limit <= taken < sent
    assert h.wait_for(lambda: node.core.samples == sent)
    # Nothing lost: the samples waited in the subscription's queue.
    assert node.inputs.input_loss['joint_states'].lost == 0
    waited = node.judging.waited
    assert h.wait_for(lambda: any(values.get(WAITED_KEY) == str(waited)
                                  for _, _, values in _mesh_values(h)))
    warned = [message for level, message, _ in _mesh_values(h)
              if level == DiagnosticStatus.WARN and 'the judging fell behind' in message]
    assert warned and 'hand-overs of input samples waited' in warned[0], _mesh_values(h)[-3:]


def test_a_tick_is_judged_after_the_samples_taken_before_it_never_stale(harness_factory):
    timeout = 0.3
    h = harness_factory(**JOINT_STATE, input_timeout_s=timeout, max_pairing_age_s=timeout,
                        use_sim_time=True, stamp_source='arrival')
    h.wait_sim_clock_connected()
    node = h.node
    t0 = 1000.0
    h.set_sim_time(t0)
    h.send_joint_synced(JOINT, [120.0], [150.0])
    ticks = []
    judge_tick = node._judge_tick

    def noted_tick(now, t_ns, inputs):
        ticks.append(t_ns * 1e-9)
        judge_tick(now, t_ns, inputs)
    node._judge_tick = noted_tick
    before = len(h.published_states())
    steps = 20
    # Sim time goes on for 1 s, over three input timeouts, with a sample every 0.05 s;
    # the judging is held up all along (the samples and ticks wait for it).
    with node.lock:
        for k in range(1, steps + 1):
            h.set_sim_time(t0 + 0.05 * k)
            _send_taken(h, [120.0])
        judged = node.core.samples
    assert judged == 1
    assert h.wait_for(lambda: node.core.samples == steps + 1)
    # Ticks of the clock the samples were taken at (the timer ran while the judging waited).
    assert h.wait_for(lambda: [t for t in ticks if t >= t0 + 0.05 * steps])
    assert [t for t in ticks if t0 + 2 * timeout < t <= t0 + 0.05 * steps]
    states = h.published_states()[before:]
    assert not [s for s in states if s[0] == DiagnosticStatus.STALE], states
