"""
Input loss over real DDS: a burst the node cannot take is lost, counted and warned about.

The node's input subscriptions are best effort with a queue of 5 (sensor-data QoS). The
test stops the node's executor while it publishes a burst, so the node takes the 5 newest
of it; the rest is overwritten in the queue. Samples sent are
counted by the test, samples processed by the monitor core (its own input count, not the
loss counter); the node's reported loss must equal the difference exactly, since samples
follow the burst that the node takes (a loss at the very end would not be visible yet).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_testing.waiting import wait_for, wait_until_quiet
import pytest
from std_msgs.msg import Float64

pytestmark = pytest.mark.dds

BURST = 300


def _values(status):
    return {kv.key: kv.value for kv in status.values}


def test_burst_loss_equals_sent_minus_processed_and_warns(harness_factory):
    # A 5 s window, and fresh samples while waiting for the WARN: the status must still see
    # the loss and a live input when it is sent, however slowly a busy machine gets there.
    h = harness_factory(input_loss_warn_percent=5.0, input_rate_window_s=5.0)
    node, core = h.node, h.node.core
    for _ in range(3):
        h.send_synced(120.0, 150.0)
    sent0, processed0 = 3, core.pairing.speed.count
    lost0 = node.inputs.input_loss['pinion_speed'].lost
    sent = 0
    with h.paused():
        for k in range(BURST):
            h.probe.speed_pub.publish(Float64(data=100.0 + 0.01 * k))
            sent += 1
    wait_until_quiet(lambda: core.pairing.speed.count)
    for _ in range(3):
        h.send_synced(120.0, 150.0)
        sent += 1
    processed = core.pairing.speed.count - processed0
    lost = node.inputs.input_loss['pinion_speed'].lost - lost0
    assert lost == sent - processed
    # The loss is real: the queue kept only a handful of the burst.
    assert lost > BURST // 2, (lost, processed)
    assert node.inputs.input_loss['pinion_torque'].lost == 0
    total_lost = lost0 + lost
    total_received = node.inputs.input_loss['pinion_speed'].received
    assert total_received == processed0 + processed and total_received >= sent0

    name = f'{node.get_name()}: mesh dynamics'

    def warned():
        h.send_synced(120.0, 150.0)
        for _, status in h.probe.statuses(name):
            values = _values(status)
            if status.level == DiagnosticStatus.WARN and \
                    values.get('pinion_speed lost') == str(total_lost):
                return status, values
        return None
    # Polled (not woken by each callback, as h.wait_for is): every check sends a sample,
    # and samples as fast as the node takes them would dilute the window's loss.
    got = wait_for(warned)
    assert got, [(s.level, s.message) for _, s in h.probe.statuses(name)[-5:]]
    status, values = got
    assert 'pinion_speed' in status.message and 'lost in the last' in status.message
    assert values['pinion_speed loss counted from'] == 'sequence'
    assert values['pinion_torque lost'] == '0'
    assert float(values['pinion_speed lost in window [%]']) > 5.0
    # A later window without loss carries no loss warning (the input then goes stale,
    # which is its own state), with the loss still in the totals.
    h.send_synced(120.0, 150.0)

    def calm():
        statuses = h.probe.statuses(name)
        if not statuses:
            return None
        status = statuses[-1][1]
        values = _values(status)
        return (status.level != DiagnosticStatus.WARN and 'lost' not in status.message and
                values['pinion_speed lost in window [%]'] == '0' and values)
    values = h.wait_for(calm)
    assert values and values['pinion_speed lost'] == str(total_lost)
