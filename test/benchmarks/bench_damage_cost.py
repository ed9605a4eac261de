"""
Per-sample cost of the node's damage accumulation, against the monitor core it rides on.

In one process, on the runup bag's samples as joint states (10001 samples, repeated to
``--samples``, at ``--rate`` Hz): the monitor core stepped per sample as the node steps
it, and then its outputs through the node's damage path alone (``LiveDamage.add`` per
output; a flush, rate update and due save per block of ``--block`` samples, one
diagnostics period at the input rate; a save every 5 s, the node's defaults). Best of
``--repeat`` runs each, interleaved; prints microseconds per sample of each and their
ratio. No DDS: the node-level figure is bench_monitor_latency.py's p99 ratio.

The ratio is printed, never asserted (docs/durability.md section 10: 0.038 with blocks of
1000). ``--quick``: 2,000 samples, one run.

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_damage_cost.py
[--samples 40000] [--rate 1000] [--block 500] [--quick]``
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
import time

from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.live import LiveDamage
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_analyze import load_surface, read, REPO  # noqa: E402, I100
sys.path.insert(0, os.path.join(REPO, 'test'))
from hypoid_testing.durability_writer import bundled_model  # noqa: E402, I100


def run_core(surface, samples):
    """Step the core per sample as the node does; return (seconds, outputs)."""
    t, w, q = samples
    core = MonitorCore(surface, MonitorConfig())
    outs = []
    t0 = time.perf_counter()
    for k in range(len(t)):
        core.on_joint_state(t[k], w[k], q[k])
        outs.append(core.step(t[k]))
    return time.perf_counter() - t0, outs


def run_damage(live, outs, block):
    """Hand the outputs to LiveDamage as the node does; return seconds."""
    t0 = time.perf_counter()
    for k, out in enumerate(outs):
        live.add(out.t_s, out.speed_rad_s, out.torque_n_m, out.peak_force_n)
        if k % block == block - 1:
            live.tick(out.t_s)
    return time.perf_counter() - t0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--samples', type=int, default=40000)
    parser.add_argument('--rate', type=float, default=1000.0, help='input rate (Hz)')
    parser.add_argument('--block', type=int, default=500)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--quick', action='store_true', help='2,000 samples, one run')
    args = parser.parse_args(argv)
    if args.quick:
        args.samples, args.repeat = 2000, 1
    surface = load_surface()
    bag = read(os.path.join(REPO, 'bags', 'runup.mcap'))
    # The bag's values at the node's input rate, so that blocks and saves come as often as
    # in the node (a block per 0.5 s diagnostics period, a save per 5 s).
    reps = -(-args.samples // bag['speeds'].size)
    t = np.arange(args.samples) / args.rate
    torque_at_speed = np.interp(bag['speed_times'], bag['torque_times'], bag['torques'])
    samples = (t.tolist(), np.tile(bag['speeds'], reps)[:args.samples].tolist(),
               np.tile(torque_at_speed, reps)[:args.samples].tolist())
    model = bundled_model()
    state = os.path.join(tempfile.mkdtemp(prefix='hypoid_ros_bench_'), 'state.json')
    best = {'core': float('inf'), 'damage': float('inf')}
    for _ in range(args.repeat):
        seconds, outs = run_core(surface, samples)
        best['core'] = min(best['core'], seconds)
        live = LiveDamage(model, DurabilityConfig(), surface, state, 'bench', 5.0, 60.0)
        best['damage'] = min(best['damage'], run_damage(live, outs, args.block))
    n = args.samples
    for name, seconds in best.items():
        print(f'{name:8} {seconds / n * 1e6:7.2f} us per sample')
    print(f'damage / core = {best["damage"] / best["core"]:.3f}, blocks of {args.block}; '
          f'load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs')
    return 0


if __name__ == '__main__':
    sys.exit(main())
