"""
Does the monitor node keep up with 1 kHz input? Processed/sent against a bare counting node.

A driver publishes pinion_torque and pinion_speed (std_msgs/Float64, sensor-data QoS: best
effort, a queue of 5, as the node subscribes by default) at ``--rate`` Hz for ``--seconds``
to one node process at a time: (a) a bare rclpy node that only counts what it takes, (b)
the monitor node (recording on, as by default). Each node reports the speed samples it
took: the bare node on a topic, the monitor on /diagnostics (``pinion_speed received``,
the input-loss counter), read once the count has settled after the driver stopped.
Processed/sent is the share of the speed samples sent that the node took; the ratio of the
monitor's to the bare node's is the figure of merit (target >= 0.95). The monitor's own
reported loss is printed beside sent - processed (it cannot see samples lost before its
first one, nor after its last).

Bare and monitor alternate in ``--rounds`` rounds so that load from other processes falls
on both alike; the 1-minute load average is printed per round. The driver's achieved send
rate is printed too: a driver that falls behind catches up in bursts, which both nodes get.

Both nodes must take some of the samples sent and no more than were sent (exit 1
otherwise); the ratio is printed against its target, never asserted. ``--quick``: one round
of 0.5 s of the monitor alone (its counts checked, no ratio).

Run from the repository root (``bash run.sh exec python test/benchmarks/bench_input_rate.py
[--rate 1000] [--seconds 10] [--rounds 3] [--quick]``, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
and a private ROS_DOMAIN_ID).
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
import os
import sys
import tempfile
import threading
import time

from bench_monitor_latency import _cpu_seconds, start_node
from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

TORQUE_N_M = 120.0
TARGET_RATIO = 0.95
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
SETTLE_S = 1.5


class CountingNode(Node):
    """A bare rclpy node: takes both inputs, counts the speed samples, reports the count."""

    def __init__(self):
        super().__init__('counter')
        self.speed = 0
        self.torque = 0
        self.create_subscription(Float64, 'pinion_speed', self.on_speed, qos_profile_sensor_data)
        self.create_subscription(Float64, 'pinion_torque', self.on_torque,
                                 qos_profile_sensor_data)
        self.pub = self.create_publisher(Float64, 'counted', RELIABLE)
        self.create_timer(0.2, lambda: self.pub.publish(Float64(data=float(self.speed))))

    def on_speed(self, msg):
        self.speed += 1

    def on_torque(self, msg):
        self.torque += 1


def run_counter(node_class=None):
    """Spin a counting node (``node_class``, default CountingNode) until terminated."""
    rclpy.init()
    node = (node_class or CountingNode)()
    try:
        rclpy.spin(node)
    except Exception:  # noqa: B902 - SIGTERM ends the benchmark's counting process
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


class Driver(Node):
    """Publishes the inputs at a fixed rate; keeps the latest count each node reports."""

    def __init__(self, namespace):
        super().__init__('bench_driver', namespace=namespace)
        self.speed_pub = self.create_publisher(Float64, 'pinion_speed', qos_profile_sensor_data)
        self.torque_pub = self.create_publisher(Float64, 'pinion_torque',
                                                qos_profile_sensor_data)
        self.counts = {}
        self.create_subscription(Float64, 'counted', self._on_counted, RELIABLE)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics,
                                 RELIABLE)

    def _on_counted(self, msg):
        self.counts['bare'] = (int(msg.data), None)

    def _on_diagnostics(self, msg):
        for status in msg.status:
            if status.name.endswith(': mesh dynamics'):
                values = {kv.key: kv.value for kv in status.values}
                if 'pinion_speed received' in values:
                    self.counts['monitor'] = (int(values['pinion_speed received']),
                                              int(values['pinion_speed lost']))

    def wait_matched(self, timeout=60.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.speed_pub.get_subscription_count() and \
                    self.torque_pub.get_subscription_count():
                return True
            time.sleep(0.05)
        return False


def drive(driver, rate_hz, seconds):
    """Publish torque then speed at ``rate_hz`` for ``seconds``; return (sent, send rate)."""
    period_ns = int(1e9 / rate_hz)
    total = int(seconds * rate_hz)
    speed_msg, torque_msg = Float64(), Float64(data=TORQUE_N_M)
    t0 = time.perf_counter_ns()
    t_next = t0
    for k in range(total):
        t_next += period_ns
        while True:
            remaining = t_next - time.perf_counter_ns()
            if remaining <= 0:
                break
            if remaining > 200_000:
                time.sleep((remaining - 150_000) * 1e-9)
        driver.torque_pub.publish(torque_msg)
        speed_msg.data = 50.0 + (k % 500)
        driver.speed_pub.publish(speed_msg)
    return total, total / ((time.perf_counter_ns() - t0) * 1e-9)


def settled_count(driver, name, timeout=30.0):
    """Wait until the node's reported count has not changed for SETTLE_S; return it."""
    deadline = time.monotonic() + timeout
    last, since = None, time.monotonic()
    while time.monotonic() < deadline:
        now = driver.counts.get(name)
        if now != last:
            last, since = now, time.monotonic()
        elif now is not None and time.monotonic() - since >= SETTLE_S:
            return now
        time.sleep(0.05)
    raise RuntimeError(f'{name}: no settled count (last {last})')


def _spin(executor):
    try:
        executor.spin()
    except Exception:  # noqa: B902 - shutdown at the end of the run
        pass


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--rate', type=float, default=1000.0, help='input rate (Hz)')
    parser.add_argument('--seconds', type=float, default=10.0, help='sending time per run (s)')
    parser.add_argument('--rounds', type=int, default=3, help='bare/monitor alternations')
    parser.add_argument('--quick', action='store_true',
                        help='one round of 0.5 s, the monitor alone')
    parser.add_argument('--count-node', action='store_true', help=argparse.SUPPRESS)
    args, _ = parser.parse_known_args(argv)
    if args.quick:
        args.rounds, args.seconds = 1, 0.5
    if args.count_node:
        return run_counter()
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        sys.exit('set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and a private ROS_DOMAIN_ID)')
    # The monitor loads the bundled surface (config/gear_pair_surface.npz), as by default.
    mcap_directory = tempfile.mkdtemp(prefix='bench_input_rate_')
    runs = [
        ('bare', [sys.executable, os.path.abspath(__file__), '--count-node', '--ros-args']),
        ('monitor', [sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
                     '-p', 'log_throttle_s:=5.0', '-p', f'mcap_directory:={mcap_directory}',
                     '-p', f'damage_state_directory:={mcap_directory}']),
    ]
    if args.quick:
        runs = runs[1:]
    rclpy.init()
    namespace = f'/bench_rate_{os.getpid()}'
    driver = Driver(namespace)
    executor = SingleThreadedExecutor()
    executor.add_node(driver)
    spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
    spinner.start()
    totals = {name: [0, 0] for name, _ in runs}
    per_round = []
    print(f'input {args.rate:g} Hz speed + torque, {args.seconds:g} s per run, '
          f'{os.cpu_count()} CPUs', flush=True)
    try:
        for r in range(args.rounds):
            shares = {}
            for name, cmd in runs:
                driver.counts.pop(name, None)
                proc = start_node(cmd, namespace)
                try:
                    if not driver.wait_matched():
                        raise RuntimeError(f'{name} did not come up: {proc.stderr.read()}')
                    time.sleep(0.2 if args.quick else 1.0)
                    load = os.getloadavg()[0]
                    cpu0, wall0 = _cpu_seconds(proc.pid), time.perf_counter()
                    sent, send_rate = drive(driver, args.rate, args.seconds)
                    cpu = (_cpu_seconds(proc.pid) - cpu0) / (time.perf_counter() - wall0)
                    processed, lost = settled_count(driver, name)
                finally:
                    proc.terminate()
                    proc.wait(timeout=20)
                shares[name] = processed / sent
                totals[name][0] += processed
                totals[name][1] += sent
                extra = '' if lost is None else \
                    f', reported lost {lost} (sent - processed {sent - processed})'
                print(f'round {r + 1} {name:8s} processed/sent {processed}/{sent} = '
                      f'{shares[name]:.3f}  send rate {send_rate:7.1f} Hz  node CPU '
                      f'{100.0 * cpu:5.1f} %  load {load:.2f}{extra}', flush=True)
                time.sleep(0.2 if args.quick else 1.0)
            if 'bare' in shares:
                per_round.append(shares['monitor'] / shares['bare'])
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        driver.destroy_node()
        rclpy.try_shutdown()
    share = {name: p / s for name, (p, s) in totals.items()}
    if 'bare' in share:
        ratio = share['monitor'] / share['bare']
        verdict = 'meets' if ratio >= TARGET_RATIO else 'misses'
        print(f'processed/sent: bare {share["bare"]:.3f}, monitor {share["monitor"]:.3f}; '
              f'monitor / bare = {ratio:.3f} ({verdict} the >= {TARGET_RATIO:g} target); '
              f'per round: {", ".join(f"{x:.3f}" for x in per_round)}')
    ok = all(0 < p <= s for p, s in totals.values())
    print('counts consistent' if ok else 'FAIL: a node took no samples, or more than were sent')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
