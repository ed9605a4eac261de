"""
Offline analysis speed: the whole ``analyze`` process, and its core against per-sample stepping.

Whole process (what a user waits for): ``analyze BAG --output-dir DIR`` (CSV, Parquet and
PNG, as by default) started as a child process, from its start to its exit, on a private
copy of the bundled surface, best of ``--repeat`` runs per bag. With ``--baseline-tree
PATH`` (a checkout or worktree of another commit, e.g. ``git worktree add ../base
f25cccf``) the same command of that tree runs in alternation with the current one, with
PYTHONPATH at that tree's package and its own bundled surface (its console entry is
``hypoid_ros.cli.analyze_cli`` before the package's reorganisation into layers,
``hypoid_ros.cli.analyze`` after); the ratio current / baseline is printed against the
target (within 10 %: <= 1.10) and their CSV outputs are compared.

In process, for each bundled bag: reading the speed and torque with
hypoid_ros.bagio.fast_mcap, then hypoid_ros.analysis.offline.analyze_samples with the
bundled rating's stress criteria as ``analyze`` runs them, best of ``--repeat`` runs; the
bag's duration over that time is the multiple of real time (target: 10,000). In the same
run, the baseline: the same samples stepped through MonitorCore one by one as the node does
(``step_samples``), and the ratio; also the mcap library's reader for the same messages,
for the reading part. The process keeps freed memory for reuse as ``analyze`` does
(hypoid_ros.common.allocator); with ``--system-allocator`` it runs on glibc's default
settings instead.

Exit 1 if ``analyze_samples`` and per-sample stepping differ, the mcap reader counts other
messages, an ``analyze`` process fails, or the two trees' CSV outputs differ; the speed
targets are printed, never asserted. ``--quick``: the smallest bag, one run each, no PNG.

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_analyze.py
[--repeat 5] [--baseline-tree PATH]``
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
import filecmp
import os
import shutil
import subprocess
import sys
import tempfile
import time

from hypoid_ros.analysis.offline import analyze_samples, step_samples
from hypoid_ros.bagio import fast_mcap
from hypoid_ros.common.allocator import retain_freed_memory
from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.tooth_safety import load_tooth_safety
from hypoid_ros.rating.data import rating_file
from hypoid_ros.surface.options import load_surface_options
from hypoid_ros.surface.store import load_or_build
from mcap.reader import make_reader
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BAGS = ('wltc_class3b', 'runup', 'resonance_dwell')
TOPICS = ('/pinion_speed', '/pinion_torque')
TARGET = 10000.0
BASELINE_TARGET = 1.10


def load_surface():
    # A private copy of the bundled surface: a shared temp file may be another version's,
    # which would be rebuilt (minutes) before the timing.
    path = os.path.join(tempfile.mkdtemp(prefix='hypoid_ros_bench_'), 'gear_pair_surface.npz')
    shutil.copy(os.path.join(REPO, 'config', 'gear_pair_surface.npz'), path)
    return load_or_build(load_gear_pair(share_path('config', 'gear_pair.yaml')), path, True,
                         load_surface_options(share_path('config', 'surface.yaml')))


def read(path):
    messages = fast_mcap.read_channels(path, TOPICS)
    s, q = messages['/pinion_speed'], messages['/pinion_torque']
    kinds = np.concatenate([np.zeros(s.rank.size, np.int8), np.ones(q.rank.size, np.int8)])
    return dict(speed_times=s.log_time_ns.astype(np.float64) * 1e-9,
                speeds=fast_mcap.decode_float64(s),
                torque_times=q.log_time_ns.astype(np.float64) * 1e-9,
                torques=fast_mcap.decode_float64(q),
                order=kinds[np.argsort(np.concatenate([s.rank, q.rank]), kind='stable')])


def add_allocator_option(parser):
    parser.add_argument('--system-allocator', action='store_true',
                        help="glibc's default malloc settings, not analyze's")


def set_allocator(args):
    """Set up the allocator as ``analyze`` does, unless --system-allocator; print which."""
    applied = not args.system_allocator and retain_freed_memory()
    print('allocator: ' + ('freed memory retained (as analyze)' if applied else
                           'system defaults'))


def load_safety(surface):
    """Return the bundled rating's ToothSafety, as ``analyze`` gives it to the core."""
    return load_tooth_safety(rating_file(), surface)


def mcap_reader_seconds(path):
    t0 = time.perf_counter()
    with open(path, 'rb') as stream:
        count = sum(1 for _ in make_reader(stream, validate_crcs=True).iter_messages(
            topics=list(TOPICS)))
    return time.perf_counter() - t0, count


def analyze_command(tree):
    """Return (argv prefix, environment) of ``analyze`` from ``tree`` (None: installed)."""
    env = {k: v for k, v in os.environ.items() if k != 'PYTHONPATH'}
    if tree is None:
        return [sys.executable, '-m', 'hypoid_ros.cli.analyze'], env
    package = os.path.join(tree, 'hypoid_ros')
    if not os.path.isdir(package):
        raise SystemExit(f'--baseline-tree: no hypoid_ros package in {tree}')
    old = os.path.isfile(os.path.join(package, 'cli', 'analyze_cli.py'))
    env['PYTHONPATH'] = os.path.abspath(tree)
    return [sys.executable, '-m', 'hypoid_ros.cli.analyze_cli' if old
            else 'hypoid_ros.cli.analyze'], env


def process_seconds(command, bag, work, extra):
    """Run ``analyze`` on ``bag`` into a fresh folder of ``work``; return (seconds, csv)."""
    prefix, env, surface = command
    out = tempfile.mkdtemp(dir=work)
    argv = prefix + [bag, '--output-dir', out, '--surface', surface] + extra
    t0 = time.perf_counter()
    # The work folder as the current directory: no package source on sys.path but the
    # one chosen (python -m puts the current directory first).
    proc = subprocess.run(argv, env=env, cwd=work, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        print(f'FAIL: {" ".join(argv)} exited {proc.returncode}: {proc.stderr.strip()}')
        return None, None
    name = os.path.splitext(os.path.basename(bag))[0] + '_analysis.csv'
    return seconds, os.path.join(out, name)


def whole_process(bags, repeat, baseline_tree, extra=()):
    """Time the ``analyze`` process per bag (and the baseline tree's); return whether ok."""
    work = tempfile.mkdtemp(prefix='hypoid_ros_bench_')
    sources = {'current': share_path('config', 'gear_pair_surface.npz')}
    if baseline_tree:
        sources['baseline'] = os.path.join(baseline_tree, 'config', 'gear_pair_surface.npz')
    commands = {}
    for name, source in sources.items():
        surface = os.path.join(work, name + '_surface.npz')
        shutil.copy(source, surface)
        commands[name] = analyze_command(None if name == 'current' else baseline_tree) + (
            surface,)
    print(f'whole analyze process{" " + " ".join(extra) if extra else ""}, best of {repeat}' + (
        f'; baseline: {baseline_tree} ({" ".join(commands["baseline"][0][1:])})'
        if baseline_tree else ''))
    ok = True
    totals = {name: 0.0 for name in commands}
    for bag_name in bags:
        bag = os.path.join(REPO, 'bags', bag_name + '.mcap')
        best = {name: float('inf') for name in commands}
        csv = {}
        for _ in range(repeat):
            for name, command in commands.items():
                seconds, csv[name] = process_seconds(command, bag, work, list(extra))
                if seconds is None:
                    return False
                best[name] = min(best[name], seconds)
        line = f'  {bag_name:16} current {best["current"]:6.2f} s'
        if baseline_tree:
            same = filecmp.cmp(csv['current'], csv['baseline'], shallow=False)
            ok = ok and same
            line += (f', baseline {best["baseline"]:6.2f} s, current / baseline '
                     f'{best["current"] / best["baseline"]:.3f}, CSV '
                     + ('same' if same else 'DIFFERS'))
        for name in commands:
            totals[name] += best[name]
        print(line, flush=True)
    if baseline_tree:
        ratio = totals['current'] / totals['baseline']
        print(f'  all bags: current / baseline = {ratio:.3f} (target <= '
              f'{BASELINE_TARGET:g}: {"met" if ratio <= BASELINE_TARGET else "NOT met"})')
    shutil.rmtree(work, ignore_errors=True)
    return ok


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--baseline-tree', metavar='PATH',
                        help='also time the analyze process of this source tree')
    parser.add_argument('--quick', action='store_true', help='the smallest bag, one run each')
    parser.add_argument('--no-plot', action='store_true', help='both trees without their '
                        'PNGs: the analysis and its tables alike (the current tree also '
                        'writes a risk map and more panels)')
    add_allocator_option(parser)
    args = parser.parse_args(argv)
    bags = ('resonance_dwell',) if args.quick else BAGS
    repeat = 1 if args.quick else args.repeat
    ok = whole_process(bags, repeat, args.baseline_tree,
                       ['--no-plot'] if args.quick or args.no_plot else [])
    set_allocator(args)
    surface = load_surface()
    config = MonitorConfig()
    safety = load_safety(surface)
    print(f'{"bag":16} {"samples":>8} {"bag s":>7} {"read ms":>8} {"core ms":>8} '
          f'{"total ms":>9} {"x real":>8} {"stepped":>8} {"step ms":>8} {"x real":>7} '
          f'{"speedup":>8} {"mcap ms":>8}')
    worst = float('inf')
    for name in bags:
        path = os.path.join(REPO, 'bags', name + '.mcap')
        best = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            inputs = read(path)
            t1 = time.perf_counter()
            result = analyze_samples(surface, config, safety=safety, **inputs)
            t2 = time.perf_counter()
            if best is None or t2 - t0 < best[0]:
                best = (t2 - t0, t1 - t0, t2 - t1)
        total, read_s, core_s = best
        duration = float(result.t_s[-1] - result.t_s[0])
        t0 = time.perf_counter()
        baseline = step_samples(surface, config, safety=safety, **inputs)
        step_s = time.perf_counter() - t0
        same = (np.array_equal(baseline.level, result.level) and
                baseline.warnings == result.warnings and
                np.array_equal(baseline.kv, result.kv, equal_nan=True))
        mcap_s, count = mcap_reader_seconds(path)
        same = same and count == len(inputs['speeds']) + len(inputs['torques'])
        ok = ok and same
        multiple = duration / total
        worst = min(worst, multiple)
        print(f'{name:16} {len(result):8d} {duration:7.1f} {read_s * 1e3:8.1f} '
              f'{core_s * 1e3:8.1f} {total * 1e3:9.1f} {multiple:8.0f} {result.stepped:8d} '
              f'{step_s * 1e3:8.0f} {duration / (read_s + step_s):7.0f} '
              f'{(read_s + step_s) / total:7.1f}x {mcap_s * 1e3:8.0f}'
              + ('' if same else '  RESULTS DIFFER'))
    print(f'slowest bag: {worst:.0f}x real time (target {TARGET:.0f}x): '
          f'{"met" if worst >= TARGET else "NOT met"}')
    print('x real (first): read + analyze_samples; x real (second): read + per-sample '
          'stepping; speedup: their ratio; mcap ms: mcap reader for the same messages')
    print('results agree' if ok else 'FAIL: results differ or a process failed')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
