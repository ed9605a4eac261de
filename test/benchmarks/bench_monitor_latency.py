"""
End-to-end latency and CPU of the monitor node at 1 kHz input, against a bare echo node.

Both nodes run as their own processes, one after the other in the same run, fed by the
same driver: pinion_torque and pinion_speed (std_msgs/Float64, sensor-data QoS) at
``--rate`` Hz. The echo node subscribes to both and republishes each speed value on
dynamic_load_factor; the monitor publishes K_v there. Latency is from the driver's
publish of a speed sample to the driver's receipt of the answer to it.

Samples are matched by value: the driver cycles through a set of speeds whose answers are
all different (for the monitor the exact K_v the surface gives, computed in the driver
from the same surface file), so a lost or late message cannot shift the pairing. CPU is
the node process's user+system time over the measurement window, in % of one core.

The monitor runs twice per round: with the fatigue damage accumulation off
(``damage_enabled: false``) and on (the default), so the cost of the damage is the p99 ratio
of the two in the same run (target: at most 1.10). Echo, monitor and monitor with damage
alternate in ``--rounds`` rounds so that load from other processes falls on all alike; the
figures pool the rounds, and the p99 ratios of each round are printed too.
A fourth node, ``plain``, is the monitor node given the surface without the gear pair's
rating (no tooth-stress or amplitude criteria, damage off): ``monitor / plain`` is the cost
of those criteria in the same run. A fifth, ``again``, is the monitor without damage once
more: ``monitor again / monitor`` is the same node against itself, the spread a ratio of
this benchmark has (the p99 of every round is printed as well).
The bundled surface is copied to a private directory of the run (nothing is rebuilt).
By default (``--pin``) the node under test runs on a CPU of its own and the driver on the
others, and the driver's garbage collector is off while it measures: a full collection
over the samples recorded stops its receipts for 60-95 ms, which would count against
whichever node runs then. ``--damage-flush-period`` sets the damage node's
``damage_flush_period_s``.

Every answer must be one the driver expects (the echo's speed, the monitor's surface K_v
at that speed), and every node must answer: exit 1 otherwise. The ratios are printed
against their targets, never asserted. ``--quick``: the monitor alone (its answers
checked, no ratio), one round of 0.5 s after a 0.2 s warm-up.

Run from the repository root, with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a private
ROS_DOMAIN_ID: ``bash run.sh exec python test/benchmarks/bench_monitor_latency.py
[--rate 1000] [--seconds 12] [--rounds 3] [--quick]``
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
import gc
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

TORQUE_N_M = 120.0
N_VALUES = 97
# echo: a bare node; monitor: damage_enabled false; damage: the monitor as shipped; again:
# the monitor once more (monitor against itself: the spread of the measurement).
NAMES = ('echo', 'plain', 'monitor', 'damage', 'again')
# (label, numerator, denominator, target or None) of the p99 ratios printed.
RATIOS = (('monitor / echo', 'monitor', 'echo', 1.25),
          ('monitor with damage / without', 'damage', 'monitor', 1.10),
          ('monitor / plain (the stress and amplitude criteria)', 'monitor', 'plain', None),
          ('monitor again / monitor (the same node: the spread)', 'again', 'monitor', None))


class EchoNode(Node):
    """A bare rclpy node: the speed value back out, nothing else."""

    def __init__(self):
        super().__init__('echo')
        self.torque = 0.0
        self.pub = self.create_publisher(
            Float64, 'dynamic_load_factor',
            QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.create_subscription(Float64, 'pinion_speed', self.on_speed, qos_profile_sensor_data)
        self.create_subscription(Float64, 'pinion_torque', self.on_torque,
                                 qos_profile_sensor_data)

    def on_torque(self, msg):
        self.torque = msg.data

    def on_speed(self, msg):
        self.pub.publish(msg)


def run_plain(surface_path, ros_args):
    """Run the monitor node on the surface file, without rating data (no stress criteria)."""
    from hypoid_ros.cli.monitor import run
    from hypoid_ros.surface.store import load_surface
    return run(ros_args, surface=load_surface(surface_path))


def run_echo():
    rclpy.init()
    node = EchoNode()
    try:
        # Spin with a timeout, as the monitor node does: a shutdown whose wake-up of the
        # wait set is lost still ends the process.
        while rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.5)
    except Exception:  # noqa: B902 - SIGTERM ends the benchmark's echo process
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _cpu_seconds(pid):
    with open(f'/proc/{pid}/stat') as f:
        fields = f.read().rsplit(')', 1)[1].split()
    ticks = os.sysconf('SC_CLK_TCK')
    return (int(fields[11]) + int(fields[12])) / ticks


def _percentile(sorted_values, q):
    if not sorted_values:
        return float('nan')
    k = min(len(sorted_values) - 1, max(0, int(round(q / 100.0 * (len(sorted_values) - 1)))))
    return sorted_values[k]


class Driver(Node):
    """Publishes the inputs at a fixed rate and timestamps every answer."""

    def __init__(self, namespace):
        super().__init__('bench_driver', namespace=namespace)
        self.speed_pub = self.create_publisher(Float64, 'pinion_speed', qos_profile_sensor_data)
        self.torque_pub = self.create_publisher(Float64, 'pinion_torque',
                                                qos_profile_sensor_data)
        self.received = []
        self.create_subscription(
            Float64, 'dynamic_load_factor',
            lambda m: self.received.append((time.perf_counter_ns(), m.data)),
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))

    def wait_matched(self, timeout=20.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.speed_pub.get_subscription_count() and \
                    self.count_publishers(self.resolve_topic_name('dynamic_load_factor')):
                return True
            time.sleep(0.05)
        return False


def measure(driver, pid, speeds, answers, rate_hz, seconds, warmup_s):
    """Drive one node; return (latencies in us, sent, answered, cpu %, unexpected)."""
    index_of = {answer: i for i, answer in enumerate(answers)}
    sends = []  # (t_ns, index)
    period_ns = int(1e9 / rate_hz)
    total = int((warmup_s + seconds) * rate_hz)
    n_warm = int(warmup_s * rate_hz)
    driver.received.clear()
    # Torque first, so the first speed has something to pair with.
    driver.torque_pub.publish(Float64(data=TORQUE_N_M))
    time.sleep(0.05)
    speed_msg, torque_msg = Float64(), Float64(data=TORQUE_N_M)
    cpu0 = None
    t_next = time.perf_counter_ns()
    for k in range(total):
        if k == n_warm:
            cpu0, wall0 = _cpu_seconds(pid), time.perf_counter()
        t_next += period_ns
        while True:
            remaining = t_next - time.perf_counter_ns()
            if remaining <= 0:
                break
            if remaining > 200_000:
                time.sleep((remaining - 150_000) * 1e-9)
        i = k % len(speeds)
        driver.torque_pub.publish(torque_msg)
        speed_msg.data = speeds[i]
        t = time.perf_counter_ns()
        driver.speed_pub.publish(speed_msg)
        sends.append((t, i))
    cpu = (_cpu_seconds(pid) - cpu0) / (time.perf_counter() - wall0) * 100.0
    time.sleep(0.3)
    # Latest send of each index before a receipt: indices repeat every len(speeds) periods,
    # far longer than any latency, so the match is unambiguous.
    last_send = {}
    latencies = []
    j = 0
    t_warm = sends[n_warm][0]
    answered = 0
    unexpected = sum(1 for _, value in driver.received if value not in index_of)
    for t_recv, value in sorted(driver.received):
        while j < len(sends) and sends[j][0] <= t_recv:
            last_send[sends[j][1]] = sends[j][0]
            j += 1
        i = index_of.get(value)
        if i is None or i not in last_send:
            continue
        t_send = last_send[i]
        if t_send >= t_warm:
            latencies.append((t_recv - t_send) / 1000.0)
            answered += 1
    return sorted(latencies), total - n_warm, answered, cpu, unexpected


def _spin(executor):
    try:
        executor.spin()
    except Exception:  # noqa: B902 - shutdown at the end of the run
        pass


def bench_surface():
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import load_or_build
    # A private copy of the bundled (current) surface in a directory of this run: the
    # bundled file may be rebuilt by someone else during the run, and a shared temp file
    # may be another version's, which would be rebuilt here first.
    directory = tempfile.mkdtemp(prefix='hypoid_ros_bench_')
    path = os.path.join(directory, 'gear_pair_surface.npz')
    shutil.copy(share_path('config', 'gear_pair_surface.npz'), path)
    surface = load_or_build(load_gear_pair(share_path('config', 'gear_pair.yaml')), path, True,
                            load_surface_options(share_path('config', 'surface.yaml')))
    return path, surface


def speeds_and_answers(surface):
    """Return speeds spread over the surface whose K_v answers are all different."""
    speeds, answers = [], []
    lo, hi = 20.0, 0.9 * surface.speed_range_rad_s[1]
    k = 0
    while len(speeds) < N_VALUES:
        speed = lo + (hi - lo) * ((k * 0.6180339887) % 1.0)
        kv = surface.query(speed, TORQUE_N_M).kv
        if kv not in answers:
            speeds.append(speed)
            answers.append(kv)
        k += 1
    return speeds, answers


def pin_driver():
    """Keep this process off the last CPU; return {that CPU} for the node (None: one CPU)."""
    if len(os.sched_getaffinity(0)) < 2:
        return None
    cpus = sorted(os.sched_getaffinity(0))
    os.sched_setaffinity(0, set(cpus[:-1]))
    return {cpus[-1]}


def start_node(cmd, namespace, cpus=None):
    env = dict(os.environ)
    pin = None if cpus is None else (lambda: os.sched_setaffinity(0, cpus))
    return subprocess.Popen(cmd + ['-r', f'__ns:={namespace}'], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            preexec_fn=pin)


def _report(name, lat, sent, answered, cpu):
    print(f'{name:8s} n={answered}/{sent}  p50 {_percentile(lat, 50):7.1f} us  '
          f'p90 {_percentile(lat, 90):7.1f} us  p99 {_percentile(lat, 99):7.1f} us  '
          f'max {lat[-1] if lat else float("nan"):8.1f} us  CPU {cpu:5.1f} %')


def drive_options(parser, seconds, rounds):
    """Add the driver's options (rate, measured time, warm-up, rounds) to ``parser``."""
    parser.add_argument('--rate', type=float, default=1000.0, help='input rate (Hz)')
    parser.add_argument('--seconds', type=float, default=seconds,
                        help='measured time per node (s), shared by the rounds')
    parser.add_argument('--warmup', type=float, default=1.0,
                        help='unmeasured start of each round (s)')
    parser.add_argument('--rounds', type=int, default=rounds,
                        help='alternations of the nodes sharing the measured time')
    parser.add_argument('--pin', action=argparse.BooleanOptionalAction, default=True,
                        help='node under test on a CPU of its own, the driver on the others')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    drive_options(parser, seconds=12.0, rounds=3)
    parser.add_argument('--nodes', type=lambda text: text.split(','), default=list(NAMES),
                        help=f'comma-separated nodes to run, of {",".join(NAMES)}')
    parser.add_argument('--damage-flush-period', type=float, metavar='S',
                        help="the damage node's damage_flush_period_s (default: its own)")
    parser.add_argument('--quick', action='store_true',
                        help='the monitor alone, one round of 0.5 s')
    parser.add_argument('--echo-node', action='store_true', help=argparse.SUPPRESS)
    parser.add_argument('--plain-node', metavar='SURFACE', help=argparse.SUPPRESS)
    args, _ = parser.parse_known_args(argv)
    unknown = set(args.nodes) - set(NAMES)
    if unknown:
        parser.error(f'--nodes: {",".join(sorted(unknown))}: expected some of {",".join(NAMES)}')
    if args.quick:
        args.nodes, args.rounds, args.seconds, args.warmup = ['monitor'], 1, 0.5, 0.2
    if args.echo_node:
        return run_echo()
    if args.plain_node:
        return run_plain(args.plain_node, sys.argv[sys.argv.index('--ros-args'):])
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        sys.exit('set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and a private ROS_DOMAIN_ID)')

    surface_path, surface = bench_surface()
    speeds, answers = speeds_and_answers(surface)
    node_cpus = pin_driver() if args.pin else None
    rclpy.init()
    namespace = f'/bench_{os.getpid()}'
    driver = Driver(namespace)
    executor = SingleThreadedExecutor()
    executor.add_node(driver)
    spinner = threading.Thread(target=_spin, args=(executor,), daemon=True)
    spinner.start()
    results = {name: ([], 0, 0, []) for name in NAMES}
    unexpected = {name: 0 for name in NAMES}
    mcap_directory = os.path.join(os.path.dirname(surface_path), 'mcap')
    state_directory = os.path.join(os.path.dirname(surface_path), 'durability')
    monitor = [sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
               '-p', f'surface_path:={surface_path}', '-p', 'allow_build:=true',
               '-p', 'input_timeout_s:=2.0', '-p', 'log_throttle_s:=5.0',
               # Recording on, as by default, into the temp directory.
               '-p', f'mcap_directory:={mcap_directory}',
               '-p', f'damage_state_directory:={state_directory}']
    runs = [
        ('echo', [sys.executable, os.path.abspath(__file__), '--echo-node', '--ros-args'],
         speeds),
        ('plain', [sys.executable, os.path.abspath(__file__), '--plain-node', surface_path,
                   '--ros-args', '-p', 'input_timeout_s:=2.0', '-p', 'log_throttle_s:=5.0',
                   '-p', f'mcap_directory:={mcap_directory}', '-p', 'damage_enabled:=false'],
         answers),
        ('monitor', monitor + ['-p', 'damage_enabled:=false'], answers),
        ('again', monitor + ['-p', 'damage_enabled:=false'], answers),
        ('damage', monitor + ['-p', 'damage_enabled:=true'] + (
            [] if args.damage_flush_period is None else
            ['-p', f'damage_flush_period_s:={args.damage_flush_period}']), answers),
    ]
    runs = [run for run in runs if run[0] in args.nodes]
    per_round = []
    try:
        # The nodes alternate in rounds, in reverse order every other round, so that load
        # from other processes and drift fall on all alike.
        for k in range(args.rounds):
            p99 = {}
            for name, cmd, expected in (runs if k % 2 == 0 else runs[::-1]):
                proc = start_node(cmd, namespace, node_cpus)
                try:
                    if not driver.wait_matched():
                        raise RuntimeError(f'{name} did not come up: {proc.stderr.read()}')
                    time.sleep(0.5)
                    # The driver's own garbage collection would stop its receipts for
                    # tens of milliseconds (a full collection over the samples so far),
                    # which would count against whichever node runs then.
                    gc.collect()
                    gc.disable()
                    lat, sent, answered, cpu, wrong = measure(
                        driver, proc.pid, speeds, expected, args.rate,
                        args.seconds / args.rounds, args.warmup)
                    unexpected[name] += wrong
                finally:
                    gc.enable()
                    proc.terminate()
                    proc.wait(timeout=20)
                pooled = results[name]
                results[name] = (pooled[0] + lat, pooled[1] + sent, pooled[2] + answered,
                                 pooled[3] + [cpu])
                p99[name] = _percentile(lat, 99)
                # Let the graph forget the node before the next one starts.
                time.sleep(0.2 if args.quick else 1.0)
            per_round.append(p99)
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        driver.destroy_node()
        rclpy.try_shutdown()
    for name in results:
        lat, sent, answered, cpus = results[name]
        results[name] = (sorted(lat), sent, answered, sum(cpus) / max(1, len(cpus)))

    print(f'input {args.rate:g} Hz speed + torque, {args.seconds:g} s measured in '
          f'{args.rounds} rounds, {os.cpu_count()} CPUs, node under test '
          f'{"on CPU " + str(min(node_cpus)) + " of its own" if node_cpus else "not pinned"}')
    for name in args.nodes:
        _report(name, *results[name])
    print('p99 per round (us): ' + '; '.join(
        f'{name} ' + ', '.join(f'{r[name]:.0f}' for r in per_round) for name in args.nodes))
    for label, num, den, target in RATIOS:
        if num not in args.nodes or den not in args.nodes:
            continue
        pooled = _percentile(results[num][0], 99) / _percentile(results[den][0], 99)
        median = statistics.median(r[num] / r[den] for r in per_round)
        verdict = '' if target is None else (
            f' ({"meets" if pooled <= target else "misses"} the <= {target:g} target)')
        print(f'p99 {label} = {pooled:.2f}{verdict}; median of rounds {median:.2f}; '
              f'per round: {", ".join(f"{r[num] / r[den]:.2f}" for r in per_round)}')
    ok = True
    for name in args.nodes:
        answered, wrong = results[name][2], unexpected[name]
        print(f'{name}: {answered} answers matched, {wrong} not among the expected values')
        ok = ok and answered > 0 and wrong == 0
    print('answers as expected' if ok else 'FAIL: a node did not answer, or answered wrong')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
