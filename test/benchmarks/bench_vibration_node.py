"""
Whether the monitor node keeps up with a 20 kHz accelerometer in 10 ms blocks on one core.

A driver (this process) publishes ``housing_vibration`` (sensor_msgs/LaserScan, 200
samples of 20 kHz per 10 ms block, 100 blocks/s: three mesh orders and noise at a steady
``--speed``) and ``joint_states`` (the pinion's speed and torque, stamped on the blocks'
timeline, ``--joint-rate`` Hz) for ``--seconds``, with the sensor-data QoS the node
subscribes with by default. Two processes take them at the same time, in the same run:
(a) a bare rclpy node that only counts the blocks it takes (sensor-data QoS), (b) the
monitor node with ``vibration_enabled`` (recording on, as by default). Both are pinned,
whole processes with their threads, to the same one CPU (as ``taskset -c``), the driver to
the others, so that both see the load of that core alike. Each reports the blocks it took:
the bare node on a topic, the monitor on /diagnostics (``housing_vibration received`` of
its ``housing vibration`` status; every block received is decoded, checked and tracked in
its callback), read once the counts have settled after the driver stopped. Processed/sent
is the share of the blocks sent that a node took; the monitor's share over the bare
node's is the figure of merit (target >= 0.95), per round and pooled over ``--rounds``
rounds. The node's CPU share and the revolution blocks it published on
``vibration_orders`` are printed too.

Both must take some of the blocks sent and no more than were sent, and the monitor must
publish revolution blocks (exit 1 otherwise); the ratio is printed against its target,
never asserted. ``--quick``: one round of 1 s.

Run from the repository root (``bash run.sh exec python test/benchmarks/
bench_vibration_node.py [--seconds 10] [--rounds 3] [--quick]``,
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a private ROS_DOMAIN_ID).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import argparse
import math
import os
import sys
import tempfile
import threading
import time

from bench_input_rate import _spin, RELIABLE, run_counter, SETTLE_S
from bench_monitor_latency import _cpu_seconds, start_node
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from hypoid_ros.bagio.vibration_cdr import encode_laser_scan
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState, LaserScan
from std_msgs.msg import Float64, Float64MultiArray

RATE_HZ = 20_000.0
BLOCK = 200
BLOCK_NS = 10_000_000
TORQUE_N_M = 150.0
RANGE = 100.0
TARGET_RATIO = 0.95
STATUS_SUFFIX = ': housing vibration'


class CountingNode(Node):
    """A bare rclpy node: takes the blocks, counts them, reports the count."""

    def __init__(self):
        super().__init__('block_counter')
        self.blocks = 0
        self.create_subscription(LaserScan, 'housing_vibration', self.on_block,
                                 qos_profile_sensor_data)
        self.pub = self.create_publisher(Float64, 'counted', RELIABLE)
        self.create_timer(0.2, lambda: self.pub.publish(Float64(data=float(self.blocks))))

    def on_block(self, msg):
        self.blocks += 1


class Driver(Node):
    """Publishes the blocks and the joint states; keeps the counts the nodes report."""

    def __init__(self, namespace):
        super().__init__('bench_vibration_driver', namespace=namespace)
        self.scan_pub = self.create_publisher(LaserScan, 'housing_vibration',
                                              qos_profile_sensor_data)
        self.joint_pub = self.create_publisher(JointState, 'joint_states',
                                               qos_profile_sensor_data)
        self.counts = {}
        self.revolution_blocks = 0
        self.create_subscription(Float64, 'counted', self._on_counted, RELIABLE)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                 RELIABLE)
        self.create_subscription(Float64MultiArray, 'vibration_orders', self._on_orders,
                                 RELIABLE)

    def _on_counted(self, msg):
        self.counts['bare'] = int(msg.data)

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name.endswith(STATUS_SUFFIX):
                values = {kv.key: kv.value for kv in status.values}
                self.counts['monitor'] = int(values['housing_vibration received'])

    def _on_orders(self, msg):
        if all(math.isfinite(v) for v in msg.data):
            self.revolution_blocks += 1

    def wait_matched(self, timeout=60.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.scan_pub.get_subscription_count() >= 2 and \
                    self.joint_pub.get_subscription_count() >= 1:
                return True
            time.sleep(0.05)
        return False


def _signal(k, speed_rpm, rng):
    t = (k * BLOCK + np.arange(BLOCK)) / RATE_HZ
    f = speed_rpm / 60.0
    return (1.0 * np.sin(2 * math.pi * 10 * f * t) + 2.0 * np.sin(2 * math.pi * 20 * f * t)
            + 0.5 * np.sin(2 * math.pi * 30 * f * t) + 0.1 * rng.standard_normal(BLOCK))


def drive(driver, seconds, speed_rpm, joint_rate_hz):
    """Publish blocks and joint states in real time for ``seconds``; return (blocks, rate)."""
    rng = np.random.default_rng(7)
    total = int(round(seconds * 1e9 / BLOCK_NS))
    joints_per_block = max(1, int(round(joint_rate_hz * BLOCK_NS * 1e-9)))
    joint = JointState()
    joint.name = ['pinion']
    joint.velocity = [speed_rpm * math.pi / 30.0]
    joint.effort = [TORQUE_N_M]
    t0_ns = time.time_ns()
    start = time.perf_counter_ns()
    for k in range(total):
        due = start + k * BLOCK_NS
        while True:
            remaining = due - time.perf_counter_ns()
            if remaining <= 0:
                break
            time.sleep(max(remaining - 150_000, 0) * 1e-9 if remaining > 200_000 else 0)
        stamp = t0_ns + k * BLOCK_NS
        for j in range(joints_per_block):
            t = stamp + j * BLOCK_NS // joints_per_block
            joint.header.stamp = Time(sec=t // 10**9, nanosec=t % 10**9)
            driver.joint_pub.publish(joint)
        driver.scan_pub.publish(encode_laser_scan(stamp, 'housing', RATE_HZ,
                                                  _signal(k, speed_rpm, rng), RANGE))
    return total, total / ((time.perf_counter_ns() - start) * 1e-9)


def settled(driver, timeout=30.0):
    """Wait until both reported counts have not changed for SETTLE_S; return them."""
    deadline = time.monotonic() + timeout
    last, since = None, time.monotonic()
    while time.monotonic() < deadline:
        now = (driver.counts.get('bare'), driver.counts.get('monitor'))
        if now != last:
            last, since = now, time.monotonic()
        elif None not in now and time.monotonic() - since >= SETTLE_S:
            return now
        time.sleep(0.05)
    raise RuntimeError(f'no settled counts (last {last})')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--seconds', type=float, default=10.0, help='sending time per round')
    parser.add_argument('--rounds', type=int, default=3, help='rounds (fresh processes)')
    parser.add_argument('--speed', type=float, default=6000.0, help='pinion speed [rpm]')
    parser.add_argument('--joint-rate', type=float, default=100.0,
                        help='joint_states rate [Hz]')
    parser.add_argument('--quick', action='store_true', help='one round of 1 s')
    parser.add_argument('--count-node', action='store_true', help=argparse.SUPPRESS)
    args, _ = parser.parse_known_args(argv)
    if args.quick:
        args.rounds, args.seconds = 1, 1.0
    if args.count_node:
        return run_counter(CountingNode)
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        sys.exit('set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and a private ROS_DOMAIN_ID)')
    node_cpus = None
    cpus = sorted(os.sched_getaffinity(0))
    if len(cpus) >= 2:
        node_cpus = {cpus[-1]}
        os.sched_setaffinity(0, set(cpus[:-1]))
    directory = tempfile.mkdtemp(prefix='bench_vibration_node_')
    bare_cmd = [sys.executable, os.path.abspath(__file__), '--count-node', '--ros-args']
    monitor_cmd = [sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
                   '-p', 'vibration_enabled:=true', '-p', 'input_mode:=joint_state',
                   '-p', 'max_stamp_offset_s:=10.0', '-p', 'log_throttle_s:=5.0',
                   '-p', f'mcap_directory:={directory}',
                   '-p', f'damage_state_directory:={directory}']
    rclpy.init()
    namespace = f'/bench_vibration_{os.getpid()}'
    driver = Driver(namespace)
    executor = SingleThreadedExecutor()
    executor.add_node(driver)
    spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
    spinner.start()
    pinned = 'not pinned (one CPU)' if node_cpus is None else \
        f'monitor and bare node on CPU {min(node_cpus)}'
    print(f'{RATE_HZ / 1000:g} kHz in {BLOCK_NS // 1_000_000} ms blocks, joint_states '
          f'{args.joint_rate:g} Hz, {args.speed:g} rpm, {args.seconds:g} s per round; '
          f'{pinned}, {os.cpu_count()} CPUs', flush=True)
    totals = {'bare': 0, 'monitor': 0, 'sent': 0}
    per_round, revolution_blocks, ok = [], 0, True
    try:
        for r in range(args.rounds):
            driver.counts.clear()
            driver.revolution_blocks = 0
            bare = start_node(bare_cmd, namespace, node_cpus)
            monitor = start_node(monitor_cmd, namespace, node_cpus)
            try:
                if not driver.wait_matched():
                    raise RuntimeError(f'nodes did not come up: {monitor.stderr.read()}')
                time.sleep(1.0)
                load = os.getloadavg()[0]
                cpu0, wall0 = _cpu_seconds(monitor.pid), time.perf_counter()
                sent, send_rate = drive(driver, args.seconds, args.speed, args.joint_rate)
                cpu = (_cpu_seconds(monitor.pid) - cpu0) / (time.perf_counter() - wall0)
                bare_count, monitor_count = settled(driver)
            finally:
                for proc in (monitor, bare):
                    proc.terminate()
                    proc.wait(timeout=30)
            shares = bare_count / sent, monitor_count / sent
            per_round.append(shares[1] / shares[0] if shares[0] else math.nan)
            totals['bare'] += bare_count
            totals['monitor'] += monitor_count
            totals['sent'] += sent
            revolution_blocks += driver.revolution_blocks
            ok = ok and 0 < bare_count <= sent and 0 < monitor_count <= sent and \
                driver.revolution_blocks > 0
            print(f'round {r + 1}: sent {sent} blocks ({send_rate:.1f}/s), bare took '
                  f'{bare_count} ({shares[0]:.3f}), monitor took {monitor_count} '
                  f'({shares[1]:.3f}), monitor / bare {per_round[-1]:.3f}; monitor CPU '
                  f'{100.0 * cpu:5.1f} %, {driver.revolution_blocks} revolution blocks '
                  f'published; load {load:.2f}', flush=True)
            time.sleep(1.0)
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        driver.destroy_node()
        rclpy.try_shutdown()
    bare_share = totals['bare'] / totals['sent']
    monitor_share = totals['monitor'] / totals['sent']
    ratio = monitor_share / bare_share if bare_share else math.nan
    verdict = 'meets' if ratio >= TARGET_RATIO else 'misses'
    print(f'processed/sent: bare {bare_share:.3f}, monitor {monitor_share:.3f}; monitor / '
          f'bare = {ratio:.3f} ({verdict} the >= {TARGET_RATIO:g} target); per round: '
          f'{", ".join(f"{x:.3f}" for x in per_round)}; {revolution_blocks} revolution '
          'blocks published')
    print('counts consistent' if ok else 'FAIL: a node took no blocks or more than were '
          'sent, or the monitor published no revolution block')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
