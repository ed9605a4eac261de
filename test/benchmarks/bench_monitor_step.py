"""
CPU time of one MonitorCore step per speed sample, as the node steps it, against a baseline tree.

In one process, on a bundled bag's speed and torque samples in their recorded order (the
WLTC bag by default; ``--bag``), with the bundled rating's stress criteria as the node
judges them: each speed sample's ``on_speed`` and ``step`` (what the node's sample callback
asks of the core), each torque sample's ``on_torque``, timed one by one in the thread's CPU
time, with the start-up's objects frozen out of the garbage collector as the node process
does. Prints the mean, median, 99th and 99.9th percentile and the longest step [ms], and
how many steps took more than the executor-hold target of 0.5 ms, after ``--warmup``
samples; best mean of ``--repeat`` runs. The surface query alone (``Surface.query`` at
each paired sample) is timed beside it: the part of a step that hypoid_ros.surface owns.

With ``--baseline-tree PATH`` (a checkout of another commit, e.g. ``git archive main | tar
-x -C ../base``), the same measurement runs in a child process with PYTHONPATH at that
tree's package, in alternation with the current one; the ratio of the means is printed.
Both trees' outputs (level, state, K_v, peak force, safety) are compared sample by sample:
exit 1 if they differ. Times are printed, never asserted. ``--quick``: 3,000 samples, one
run.

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_monitor_step.py
[--bag wltc_class3b] [--repeat 3] [--baseline-tree PATH] [--quick]``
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
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

TARGET_MS = 0.5
HERE = os.path.dirname(os.path.abspath(__file__))


def _inputs(bag, limit):
    """(kind, time, value) of the bag's samples in their recorded order (kind 0: speed)."""
    from bench_analyze import read, REPO
    inputs = read(os.path.join(REPO, 'bags', bag + '.mcap'))
    times = (inputs['speed_times'], inputs['torque_times'])
    values = (inputs['speeds'], inputs['torques'])
    at = [0, 0]
    out = []
    for kind in inputs['order'][:limit].tolist():
        k = at[kind]
        at[kind] += 1
        out.append((kind, float(times[kind][k]), float(values[kind][k])))
    return out


def _run(surface, safety, samples, warmup):
    """Step a fresh core through ``samples``; return (step CPU ms per speed sample, outputs)."""
    from hypoid_ros.monitor.config import MonitorConfig
    from hypoid_ros.monitor.core import MonitorCore
    core = MonitorCore(surface, MonitorConfig(), safety)
    cpu = time.thread_time_ns
    steps = []
    outputs = []
    for kind, t, value in samples:
        if kind:
            core.on_torque(t, value)
            continue
        c0 = cpu()
        core.on_speed(t, value)
        out = core.step(t)
        steps.append(cpu() - c0)
        outputs.append(None if out is None else (
            int(out.level), list(out.state), out.kv, out.peak_force_n,
            None if out.safety is None else list(out.safety)))
    return np.array(steps[warmup:]) * 1e-6, outputs


def _query_ms(surface, samples):
    """CPU ms of Surface.query per speed sample paired with the latest torque."""
    torque = None
    spent = []
    cpu = time.thread_time_ns
    for kind, t, value in samples:
        if kind:
            torque = value
        elif torque is not None:
            c0 = cpu()
            surface.query(value, torque)
            spent.append(cpu() - c0)
    return np.array(spent) * 1e-6


def measure(bag, limit, repeat, warmup):
    """Return the figures of this tree's package (a dict, JSON-ready)."""
    sys.path.insert(0, HERE)
    from bench_analyze import load_safety, load_surface
    surface = load_surface()
    safety = load_safety(surface)
    samples = _inputs(bag, limit)
    # As the node process does after start-up (ros/monitor_process.py): what was built
    # stays out of the collector's passes, whose full collections would time the heap.
    gc.freeze()
    best = None
    for _ in range(repeat):
        steps, outputs = _run(surface, safety, samples, warmup)
        if best is None or steps.mean() < best.mean():
            best = steps
    query = _query_ms(surface, samples)
    return {'steps': best.tolist(), 'query_mean_ms': float(query.mean()),
            'outputs': outputs}


def _baseline(tree, bag, limit, repeat, warmup):
    """Run :func:`measure` in a child process on the package of ``tree``."""
    if not os.path.isdir(os.path.join(tree, 'hypoid_ros')):
        raise SystemExit(f'--baseline-tree: no hypoid_ros package in {tree}')
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONPATH'}
    env['PYTHONPATH'] = os.path.abspath(tree)
    with tempfile.NamedTemporaryFile(suffix='.json') as out:
        # The current directory outside any tree: only PYTHONPATH's package is imported.
        subprocess.run([sys.executable, os.path.abspath(__file__), '--child', out.name,
                        '--bag', bag, '--limit', str(limit), '--repeat', str(repeat),
                        '--warmup', str(warmup)], env=env, cwd=tempfile.gettempdir(),
                       check=True)
        with open(out.name) as stream:
            return json.load(stream)


def _line(name, figures):
    steps = np.array(figures['steps'])
    over = int(np.count_nonzero(steps > TARGET_MS))
    return (f'  {name:9} mean {steps.mean():.4f}  p50 {np.percentile(steps, 50):.4f}  '
            f'p99 {np.percentile(steps, 99):.4f}  p99.9 {np.percentile(steps, 99.9):.4f}  '
            f'max {steps.max():.3f} ms;  {over} of {steps.size} above {TARGET_MS} ms;  '
            f'surface query {figures["query_mean_ms"]:.4f} ms')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--bag', default='wltc_class3b')
    parser.add_argument('--limit', type=int, default=40000,
                        help='samples of the bag (speed and torque) to step')
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--warmup', type=int, default=500, help='speed samples not counted')
    parser.add_argument('--baseline-tree', metavar='PATH')
    parser.add_argument('--quick', action='store_true', help='3,000 samples, one run')
    parser.add_argument('--child', metavar='JSON', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.quick:
        args.limit, args.repeat, args.warmup = 3000, 1, 100
    if args.child:
        with open(args.child, 'w') as stream:
            json.dump(measure(args.bag, args.limit, args.repeat, args.warmup), stream)
        return 0
    print(f'MonitorCore per speed sample, {args.bag}, first {args.limit} samples, CPU time, '
          f'best mean of {args.repeat}; load average {os.getloadavg()[0]:.2f}')
    current = measure(args.bag, args.limit, args.repeat, args.warmup)
    print(_line('current', current), flush=True)
    if not args.baseline_tree:
        return 0
    base = _baseline(args.baseline_tree, args.bag, args.limit, args.repeat, args.warmup)
    print(_line('baseline', base))
    ratio = np.mean(current['steps']) / np.mean(base['steps'])
    # Both as the child's JSON gives them (tuples as lists, the same float values).
    same = json.loads(json.dumps(current['outputs'])) == base['outputs']
    print(f'  current / baseline = {ratio:.3f}; outputs ' + ('the same' if same else 'DIFFER'))
    return 0 if same else 1


if __name__ == '__main__':
    sys.exit(main())
