# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.


"""
Benchmark: monitor process start-up with a cached surface, against a bare rclpy node.

Run as ``bash run.sh exec python test/benchmarks/bench_startup.py [ROUNDS]``. Each round
starts, in alternation, the monitor (``surface_path`` of a built surface, no build allowed)
and a bare rclpy echo node that answers every pinion_speed with a Float64; the time is from
process start to the first answer received by the benchmark's own node, DDS discovery
included. The ratio of the medians is the start-up cost of the monitor itself (imports,
surface load, parameter declarations); the target is a monitor ready within 2 s.
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

ECHO = """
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


def _surface_path(directory):
    from hypoid_ros.common.paths import share_path
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import load_or_build
    path = os.path.join(directory, 'gear_pair_surface.npz')
    load_or_build(share_path('config', 'gear_pair.yaml'), path, True,
                  load_surface_options(share_path('config', 'surface.yaml')))
    return path


def time_to_first_answer(cmd, namespace, timeout_s=60.0):
    """Start ``cmd`` in ``namespace``; return seconds until its first dynamic_load_factor."""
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
    proc = subprocess.Popen(cmd + ['--ros-args', '-r', f'__ns:={namespace}'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while not got and time.monotonic() - t0 < timeout_s:
            torque.publish(Float64(data=100.0))
            speed.publish(Float64(data=300.0))
            executor.spin_once(timeout_sec=0.005)
        return time.monotonic() - t0 if got else float('nan')
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    rounds = int(argv[0]) if argv else 5
    with tempfile.TemporaryDirectory() as directory:
        surface = _surface_path(directory)
        monitor = [sys.executable, '-m', 'hypoid_ros.cli.monitor']
        monitor_args = ['-p', f'surface_path:={surface}', '-p', 'allow_build:=false']
        echo = [sys.executable, '-c', ECHO]
        times = {'monitor': [], 'echo': []}
        for k in range(rounds):
            for name, cmd, extra in (('echo', echo, []), ('monitor', monitor, monitor_args)):
                ns = f'/startup_{os.getpid()}_{name}_{k}'
                t = time_to_first_answer(cmd + (['--ros-args'] + extra if extra else []), ns)
                times[name].append(t)
                print(f'round {k + 1}: {name:<8} {t:6.2f} s', flush=True)
    med = {name: statistics.median(v) for name, v in times.items()}
    print(f'median: monitor {med["monitor"]:.2f} s, bare echo node {med["echo"]:.2f} s, '
          f'ratio {med["monitor"] / med["echo"]:.2f}; target: monitor ready < 2 s '
          f'({"met" if med["monitor"] < 2.0 else "not met"})')
    return 0


if __name__ == '__main__':
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    sys.exit(main())
