"""
Benchmark: start-up of the monitor and of ``analyze``, each against a bare process.

Run as ``bash run.sh exec python test/benchmarks/bench_startup.py [--rounds 5] [--quick]``
(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a private ROS_DOMAIN_ID). Each round starts,
in alternation, the ``monitor`` executable as ``ros2 run`` starts it (``surface_path`` of a
private copy of the bundled surface, no build allowed) and a bare rclpy echo node that
answers every pinion_speed with a Float64; the time is from process start to the first
answer received by the benchmark's own node, DDS discovery included: what a user waits
for. The ratio of the medians is the start-up cost of the monitor itself (imports, surface
load, parameter declarations); the target is a monitor ready within 2 s. The monitor's
answer is checked against the surface's K_v at the speed and torque sent (exit 1 if it
differs or a node never answers). The bare node imports numpy and scipy before it answers,
as the monitor must: the target is the monitor's first answer within 2x the bare node's.

``analyze`` of the 30-minute WLTC bag as a whole process (``--no-plot``: the analysis, its
CSV and Parquet) against a bare process that imports numpy and scipy and reads the bag's
speed and torque (hypoid_ros.bagio.fast_mcap): the target is analyze within 2x it. Its CSV
is checked to hold one row per sample. ``--quick``: one round of the monitor and of the
analysis alone (answers checked, no ratio).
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
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

ECHO = """
import numpy, scipy  # noqa: F401 - what a node with the numerical stack imports first
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Float64
rclpy.init()
node = rclpy.create_node('echo')
pub = node.create_publisher(Float64, 'dynamic_load_factor', 10)
node.create_subscription(Float64, 'pinion_speed', lambda m: pub.publish(Float64(data=1.0)),
                         10)
try:
    rclpy.spin(node)
except (KeyboardInterrupt, ExternalShutdownException):
    pass
"""


# The bare process of the analysis: the numerical stack and the bag's reading.
READ = """
import sys
import numpy, scipy  # noqa: F401
from hypoid_ros.bagio import fast_mcap
read = fast_mcap.read_channels(sys.argv[1], ['/pinion_speed', '/pinion_torque'])
print(sum(len(m.log_time_ns) for m in read.values()))
"""
WLTC_SAMPLES = 90001

SPEED_RAD_S = 300.0
TORQUE_N_M = 100.0


def _surface(directory):
    """Return (path, Surface): a current copy of the bundled surface in ``directory``."""
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import load_or_build
    path = os.path.join(directory, 'gear_pair_surface.npz')
    shutil.copy(share_path('config', 'gear_pair_surface.npz'), path)
    surface = load_or_build(load_gear_pair(share_path('config', 'gear_pair.yaml')), path,
                            True, load_surface_options(share_path('config', 'surface.yaml')))
    return path, surface


def time_to_first_answer(cmd, namespace, timeout_s=60.0):
    """Start ``cmd`` in ``namespace``; return (seconds, value) of its first answer."""
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('startup_probe', namespace=namespace, context=context)
    got = []
    node.create_subscription(Float64, 'dynamic_load_factor', got.append, 10)
    speed = node.create_publisher(Float64, 'pinion_speed', 10)
    torque = node.create_publisher(Float64, 'pinion_torque', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd + ['-r', f'__ns:={namespace}'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while not got and time.monotonic() - t0 < timeout_s:
            torque.publish(Float64(data=TORQUE_N_M))
            speed.publish(Float64(data=SPEED_RAD_S))
            executor.spin_once(timeout_sec=0.005)
        return (time.monotonic() - t0, got[0].data) if got else (float('nan'), None)
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def time_process(cmd) -> float:
    """Run ``cmd`` to its end; return its wall time [s] (exit 1 of the benchmark if it fails)."""
    t0 = time.perf_counter()
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    elapsed = time.perf_counter() - t0
    if result.returncode != 0:
        sys.exit(f'FAIL: {cmd[2]} exited {result.returncode}: {result.stderr[-500:]}')
    return elapsed


def analyze_startup(directory, surface_path, rounds):
    """Time analyze of WLTC and the bare read in alternation; return (medians, CSV rows)."""
    from hypoid_ros.common.paths import share_path
    bag = share_path('bags', 'wltc_class3b.mcap')
    out = os.path.join(directory, 'analysis')
    analyze = [sys.executable, '-m', 'hypoid_ros.cli.analyze', bag, '--output-dir', out,
               '--surface', surface_path, '--no-plot']
    bare = [sys.executable, '-c', READ, bag]
    times = {'analyze': [], 'bare': []}
    for k in range(rounds):
        for name, cmd in (('bare', bare), ('analyze', analyze)):
            times[name].append(time_process(cmd))
            print(f'round {k + 1}: {name:<8} {times[name][-1]:6.2f} s', flush=True)
    with open(os.path.join(out, 'wltc_class3b_analysis.csv'), encoding='utf-8') as f:
        rows = sum(1 for _ in f) - 1
    return {name: statistics.median(v) for name, v in times.items()}, rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--rounds', type=int, default=5)
    parser.add_argument('--quick', action='store_true', help='one round, the monitor alone')
    args = parser.parse_args(argv)
    rounds = 1 if args.quick else args.rounds
    ok = True
    with tempfile.TemporaryDirectory() as directory:
        path, surface = _surface(directory)
        run, rows = analyze_startup(directory, path, rounds)
        same = rows == WLTC_SAMPLES
        ok = ok and same
        print(f'analyze of WLTC: {rows} CSV rows ({"as expected" if same else "DIFFERS"})')
        if not args.quick:
            ratio = run['analyze'] / run['bare']
            print(f'median: analyze {run["analyze"]:.2f} s, numpy + scipy + reading the bag '
                  f'{run["bare"]:.2f} s, ratio {ratio:.2f}; target <= 2 '
                  f'({"met" if ratio <= 2.0 else "NOT met"})', flush=True)
        expected = {'echo': 1.0, 'monitor': surface.query(SPEED_RAD_S, TORQUE_N_M).kv}
        monitor = [sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
                   '-p', f'surface_path:={path}', '-p', 'allow_build:=false',
                   '-p', f'mcap_directory:={os.path.join(directory, "mcap")}',
                   '-p', f'damage_state_directory:={os.path.join(directory, "state")}']
        echo = [sys.executable, '-c', ECHO, '--ros-args']
        nodes = [('monitor', monitor)] if args.quick else [('echo', echo), ('monitor', monitor)]
        times = {name: [] for name, _ in nodes}
        for k in range(rounds):
            for name, cmd in nodes:
                ns = f'/startup_{os.getpid()}_{name}_{k}'
                t, value = time_to_first_answer(cmd, ns)
                same = value is not None and abs(value - expected[name]) <= 1e-9
                ok = ok and same
                times[name].append(t)
                print(f'round {k + 1}: {name:<8} {t:6.2f} s, answer {value} '
                      f'(expected {expected[name]:.6f}: {"same" if same else "DIFFERS"})',
                      flush=True)
    med = {name: statistics.median(v) for name, v in times.items()}
    if 'echo' in med:
        ratio = med['monitor'] / med['echo']
        print(f'median: monitor {med["monitor"]:.2f} s, bare echo node (numpy, scipy, '
              f'rclpy) {med["echo"]:.2f} s, ratio {ratio:.2f}; target <= 2 '
              f'({"met" if ratio <= 2.0 else "NOT met"})')
    print('answers as expected' if ok else 'FAIL: a node did not answer, or answered wrong')
    return 0 if ok else 1


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    sys.exit(main())
