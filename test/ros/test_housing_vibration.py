"""
The monitor node with a housing accelerometer: tracked mesh orders and their status over DDS.

A probe publishes stamped joint states (a steady pinion speed) and LaserScan blocks (or
Imu samples) of known order amplitudes; the node's ``vibration_orders`` must give those
amplitudes (the tracker's accuracy on a steady tone, 1e-3 relative here with float32
samples), its ``housing vibration`` status the same, and blocks outside the input contract
their counts and a WARN, never a NaN. The probe waits until the node has taken what it
sent before it sends more (no reliance on delivery order across topics: the tracker pairs
by stamp); the blocks are stamped on one timeline starting a minute ahead of the node's
clock (``max_stamp_offset_s`` is wide), so that no status goes STALE while a test sends.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import threading

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_ros.bagio.vibration_cdr import encode_imu, encode_laser_scan
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.ros.monitor_node import MonitorNode
from hypoid_ros.vibration import block_checks as bc
from hypoid_ros.vibration.housing_path_file import write_housing_path
from hypoid_ros.vibration.prediction import OrderPrediction
from hypoid_ros.vibration.records import HousingPath
from hypoid_testing.surface_double import SdofSurface
from hypoid_testing.waiting import wait_for
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu, JointState, LaserScan
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.dds

RELIABLE = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
STATUS = 'hypoid_monitor: housing vibration'
RATE_HZ = 20_000.0
BLOCK = 200                 # 10 ms at 20 kHz
MS = 1_000_000
SPEED_RPM = 3000.0
TORQUE_N_M = 200.0
# Order -> amplitude [m/s^2] of the housing acceleration sent.
TONES = {10.0: 1.0, 20.0: 2.0, 30.0: 0.5}
RANGE = 50.0
AHEAD_NS = 60 * 10**9
PARAMS = dict(input_mode='joint_state', input_qos='reliable', vibration_enabled=True,
              max_stamp_offset_s=3600.0, diagnostics_period_s=0.2)


def _signal(first_sample, count, rate_hz, speed_rpm, tones):
    t = (first_sample + np.arange(count)) / rate_hz
    shaft_hz = speed_rpm / 60.0
    return sum(a * np.sin(2.0 * math.pi * order * shaft_hz * t) for order, a in tones.items())


class VibrationProbe:
    """Publishes stamped joint states, LaserScan blocks and Imu samples; keeps the orders."""

    def __init__(self, h):
        self.h = h
        probe = h.probe
        self.lock = threading.Lock()
        self.orders = []
        self.scan_pub = probe.create_publisher(LaserScan, 'housing_vibration', RELIABLE)
        self.imu_pub = probe.create_publisher(Imu, 'housing_imu', RELIABLE)
        probe.create_subscription(Float64MultiArray, 'vibration_orders', self._store, RELIABLE)
        # Ahead of the node clock (max_stamp_offset_s is wide): the probe's blocks never
        # lie input_timeout_s behind the clock while a test runs, however slowly it sends.
        self.t0_ns = h.node.get_clock().now().nanoseconds + AHEAD_NS

    def _store(self, msg):
        with self.lock:
            self.orders.append((msg.layout.dim[0].label, list(msg.data)))

    def snapshot(self):
        with self.lock:
            return list(self.orders)

    def joint(self, t_ns, speed_rpm=SPEED_RPM, torque=TORQUE_N_M):
        msg = JointState()
        msg.header.stamp = Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9)
        msg.name, msg.velocity, msg.effort = ['pinion'], [speed_rpm * RPM_TO_RAD_S], [torque]
        self.h.probe.joint_pub.publish(msg)

    def wait_taken(self, joints, name, messages):
        node = self.h.node
        assert wait_for(lambda: node.core.samples >= joints and
                        node.vibration.received.get(name, 0) >= messages, poll_s=0.002)

    def run_scans(self, blocks, tones=TONES, speed_rpm=SPEED_RPM, joints_per_block=5,
                  first=0):
        """
        Send ``blocks`` 10 ms blocks with their speed samples; wait for the node each time.

        ``first``: the index of the first block on the timeline (blocks before it not sent).
        """
        core = self.h.node.core
        joints0, scans0 = core.samples, self.h.node.vibration.received['housing_vibration']
        for n, k in enumerate(range(first, first + blocks)):
            stamp = self.t0_ns + k * 10 * MS
            for j in range(joints_per_block):
                self.joint(stamp + j * 10 * MS // joints_per_block, speed_rpm)
            samples = _signal(k * BLOCK, BLOCK, RATE_HZ, speed_rpm, tones)
            self.scan_pub.publish(encode_laser_scan(stamp, 'housing', RATE_HZ, samples, RANGE))
            self.wait_taken(joints0 + (n + 1) * joints_per_block, 'housing_vibration',
                            scans0 + n + 1)
        return self.t0_ns + (first + blocks) * 10 * MS

    def status(self, after_ns=0):
        """Return the latest housing vibration status stamped after ``after_ns``."""
        found = None
        for _, array in self.h.probe.snapshot('diagnostics'):
            stamp = array.header.stamp.sec * 10**9 + array.header.stamp.nanosec
            for status in array.status:
                if status.name == STATUS and stamp > after_ns:
                    found = status
        return found


def _values(status):
    return {kv.key: kv.value for kv in status.values}


def _published_numbers(orders):
    return [v for _, data in orders for v in data]


def test_steady_speed_gives_the_mesh_order_amplitudes_sent(harness_factory):
    h = harness_factory(**PARAMS)
    probe = VibrationProbe(h)
    assert wait_for(lambda: probe.scan_pub.get_subscription_count() > 0)
    probe.run_scans(250)
    orders = wait_for(lambda: len(probe.snapshot()) >= 5 and probe.snapshot())
    assert len(orders) >= 5
    for label, data in orders:
        assert label == 'vibration_orders: speed_rad_s order_10 order_20 order_30'
        assert len(data) == 4
        assert data[0] == pytest.approx(SPEED_RPM * RPM_TO_RAD_S, rel=1e-6)
        assert data[1:] == pytest.approx([TONES[10.0], TONES[20.0], TONES[30.0]], rel=1e-3)
    after = h.node.get_clock().now().nanoseconds
    status = wait_for(lambda: probe.status(after))
    values = _values(status)
    assert status.level == DiagnosticStatus.OK, status.message
    assert float(values['order 20 measured [m/s^2]']) == pytest.approx(2.0, rel=1e-3)
    assert float(values['latest speed [rpm]']) == pytest.approx(SPEED_RPM, abs=0.1)
    assert values['housing_vibration received'] == '250'
    assert values['blocks refused'] == '0'
    assert values['amplitude comparison'] == 'off (no vibration_transfer_path)'


def test_an_order_far_above_the_model_is_a_warn_naming_it(harness_factory, tmp_path):
    path = HousingPath(gain=0.02, mode_hz=2000.0, damping_ratio=0.03)
    path_file = write_housing_path(tmp_path / 'housing_path.yaml', path)
    # The reference: the model's prediction at the node's band statistic (P95), as the
    # calibration's OrderPrediction gives it for this operating point.
    reference = OrderPrediction(GearPairAnalysis(load_gear_pair()), path, 'p95',
                                mesh_harmonics=3).predict(SPEED_RPM, TORQUE_N_M)
    predicted = dict(zip(reference.orders.tolist(), reference.band.tolist()))
    # Orders 10 and 30 as predicted, order 20 at 3 x its prediction (warn above 2 x).
    tones = {10.0: predicted[10], 20.0: 3.0 * predicted[20], 30.0: predicted[30]}
    h = harness_factory(**PARAMS, vibration_transfer_path=str(path_file))
    probe = VibrationProbe(h)
    assert wait_for(lambda: probe.scan_pub.get_subscription_count() > 0)
    probe.run_scans(250, tones=tones)
    assert wait_for(lambda: len(probe.snapshot()) >= 5)
    after = h.node.get_clock().now().nanoseconds
    status = wait_for(lambda: probe.status(after))
    values = _values(status)
    assert values['amplitude comparison'] == 'on'
    for order in (10, 20, 30):
        assert float(values[f'order {order} predicted [m/s^2]']) == pytest.approx(
            predicted[order], rel=1e-3)
    assert float(values['order 10 measured / predicted']) == pytest.approx(1.0, rel=2e-3)
    assert float(values['order 20 measured / predicted']) == pytest.approx(3.0, rel=2e-3)
    assert status.level == DiagnosticStatus.WARN
    assert status.message.startswith(
        'the axle does not behave like its model: order 20 at 3000 rpm')
    assert 'order 10 at' not in status.message and 'order 30 at' not in status.message


def test_a_gap_and_a_late_block_are_the_trackers_states_not_numbers(harness_factory):
    h = harness_factory(**PARAMS)
    probe = VibrationProbe(h)
    assert wait_for(lambda: probe.scan_pub.get_subscription_count() > 0)
    probe.run_scans(60)
    # Five blocks never sent, then 150 ms of blocks: past the tracker's reorder window
    # (0.1 s), short of the next revolution block (10 revolutions at 3000 rpm, 0.2 s).
    probe.run_scans(15, first=65)
    after = h.node.get_clock().now().nanoseconds
    status = wait_for(lambda: probe.status(after))
    values = _values(status)
    assert status.level == DiagnosticStatus.WARN
    assert status.message.startswith('gap of 50.000 ms before'), status.message
    assert values['tracker: gaps'] == '1'
    # A block overlapping what the tracker has taken is dropped as late, and said so.
    received = h.node.vibration.received['housing_vibration']
    probe.scan_pub.publish(encode_laser_scan(probe.t0_ns + 30 * 10 * MS, 'housing', RATE_HZ,
                                             np.zeros(BLOCK), RANGE))
    probe.wait_taken(0, 'housing_vibration', received + 1)
    after = h.node.get_clock().now().nanoseconds
    values = _values(wait_for(lambda: probe.status(after)))
    assert values['tracker: late blocks'] == '1'
    numbers = _published_numbers(probe.snapshot())
    assert numbers and all(math.isfinite(v) for v in numbers)


def test_blocks_outside_the_contract_are_counted_and_publish_no_nan(harness_factory):
    h = harness_factory(**PARAMS)
    probe = VibrationProbe(h)
    assert wait_for(lambda: probe.scan_pub.get_subscription_count() > 0)
    end = probe.run_scans(60)
    good = _signal(0, BLOCK, RATE_HZ, SPEED_RPM, TONES)
    bad = {
        bc.REASON_NOT_FINITE: encode_laser_scan(end, 'housing', RATE_HZ,
                                                np.where(np.arange(BLOCK) == 7, np.nan, good),
                                                RANGE),
        bc.REASON_SATURATED: encode_laser_scan(end, 'housing', RATE_HZ,
                                               np.where(np.arange(BLOCK) == 9, RANGE, good),
                                               RANGE),
        bc.REASON_RATE: encode_laser_scan(end, 'housing', 60_000.0, good, RANGE),
        bc.REASON_LONG: encode_laser_scan(end, 'housing', RATE_HZ, np.tile(good, 2), RANGE),
        bc.REASON_STAMP: encode_laser_scan(1, 'housing', RATE_HZ, good, RANGE),
        bc.REASON_UNDECODABLE: b'\x00\x01\x00\x00\x05',
    }
    received = h.node.vibration.received['housing_vibration']
    for k, payload in enumerate(bad.values(), start=1):
        probe.scan_pub.publish(payload)
        probe.wait_taken(0, 'housing_vibration', received + k)
    after = h.node.get_clock().now().nanoseconds
    status = wait_for(lambda: probe.status(after))
    values = _values(status)
    assert values['blocks refused'] == str(len(bad))
    for reason in bad:
        assert values[f'blocks refused: {reason}'] == '1', reason
    # Each refusal raises the status after it to WARN and is named in its message.

    def raised(reason):
        return any(s.level == DiagnosticStatus.WARN and 'blocks refused: ' in s.message and
                   f'1 {reason}' in s.message for _, a in h.probe.snapshot('diagnostics')
                   for s in a.status if s.name == STATUS)
    for reason in bad:
        assert wait_for(lambda: raised(reason)), reason
    numbers = _published_numbers(probe.snapshot())
    assert numbers and all(math.isfinite(v) for v in numbers)


def test_imu_orders_above_its_limit_are_not_published(harness_factory):
    imu_rate = 2000.0
    # Orders 10, 20, 30 at 333, 667, 1000 Hz: order 30 lies above the trusted band of a
    # 2 kHz input (0.8 x its Nyquist frequency, 800 Hz).
    speed = 2000.0
    h = harness_factory(**{**PARAMS, 'vibration_topic': '', 'imu_topic': 'housing_imu',
                           'imu_axis': 'y', 'imu_sample_rate_hz': imu_rate})
    probe = VibrationProbe(h)
    assert wait_for(lambda: probe.imu_pub.get_subscription_count() > 0)
    tones = {10.0: 1.5, 20.0: 0.8, 30.0: 0.4}
    core = h.node.core
    joints0 = core.samples
    samples = _signal(0, 4000, imu_rate, speed, tones)
    step = int(round(1e9 / imu_rate))
    for k, value in enumerate(samples):
        stamp = probe.t0_ns + k * step
        if k % 4 == 0:
            probe.joint(stamp, speed)
        probe.imu_pub.publish(encode_imu(stamp, 'housing', (0.0, value, 9.81)))
        if k % 40 == 39:
            probe.wait_taken(joints0 + (k + 4) // 4, 'housing_imu', k + 1)
    orders = wait_for(lambda: len(probe.snapshot()) >= 2 and probe.snapshot())
    assert len(orders) >= 2
    for _, data in orders:
        # Order 30 is unobservable: left off, no NaN in its place.
        assert len(data) == 3
        assert data[1:] == pytest.approx([1.5, 0.8], rel=2e-3)
    after = h.node.get_clock().now().nanoseconds
    values = _values(wait_for(lambda: probe.status(after)))
    assert values['order 30 measured [m/s^2]'] == 'n/a'
    assert float(values['order 10 measured [m/s^2]']) == pytest.approx(1.5, rel=2e-3)
    assert int(values['tracker: unobservable blocks']) >= len(orders)


@pytest.mark.parametrize('name, value', [
    ('vibration_tracking.revolutions_per_block', 0),
    ('vibration_tracking.window', 'triangle'),
    ('imu_axis', 'w'),
    ('vibration_warn_ratio', 0.5),
    ('vibration_transfer_path', '/nonexistent/housing_path.yaml'),
])
def test_a_refused_vibration_parameter_stops_the_node_naming_it(ros_context, name, value):
    overrides = [Parameter('vibration_enabled', value=True),
                 Parameter('mcap_enabled', value=False), Parameter(name, value=value)]
    with pytest.raises(ConfigError) as info:
        MonitorNode(surface=SdofSurface(), context=ros_context,
                    parameter_overrides=overrides)
    assert info.value.field == name
