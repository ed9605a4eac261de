"""
Fleet throughput on dask.distributed: 1 against 2 LocalCluster workers, and the overhead.

A synthetic fleet (``--bags``, default 40; hypoid_ros.fleet.synthetic, written once to the
temporary directory) is analysed on a LocalCluster of 1 and of 2 single-threaded worker
processes (127.0.0.1, no dashboard), each started and warmed up (surface loaded and the
per-file imports done in every worker) before the clock starts; with ``--serial`` also in
this process without Dask. Printed per run: wall time, bags/s, the machine's load average
before and after, and

- the CPU time each worker process used during the run (``time.process_time`` read in the
  workers before and after) and its share of a core (CPU / wall): on a machine shared with
  other work the wall time also counts waiting for a core;
- bags/s if each worker had a core to itself: bags / the largest worker CPU time;
- scheduler overhead per bag: (workers * wall - sum of the tasks' own wall times) / bags,
  the CPU this process (scheduler and client) used per bag, and the round trip of an empty
  task (200 of them, one after another on one worker).

The 2-worker speed-up over 1 worker is printed on wall time (target >= 1.6x on a 2-core
machine) and on the CPU-bound estimate, which shows whether the work parallelises when the
cores are free.

Every bag's fleet row (its results; the timing columns aside) must be the same on 1 and on
2 workers (and serially with ``--serial``): exit 1 otherwise. The speed-up is printed, never
asserted. ``--quick``: a copy of the smallest bundled bag, serially and on 1 worker not
warmed up (no speed-up: the rows compared).

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_fleet.py``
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
import sys
import tempfile
import time

from distributed import Client
from hypoid_ros.cli import analyze as analyze_cli
from hypoid_ros.fleet import inputs, runner, synthetic

CACHE = os.path.join(tempfile.gettempdir(), 'hypoid_ros_bench')
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = 1.6
TIMING = ('task_s', 'task_cpu_s', 'read_s', 'core_s')


def fleet_paths(count, cache=CACHE):
    root = os.path.join(cache, f'fleet_{count}')
    if not os.path.isdir(root):
        print(f'writing {count} synthetic bags to {root} (once) ...', flush=True)
        synthetic.write_fleet(root + '.part', count)
        os.replace(root + '.part', root)
    return inputs.expand_inputs([root])


def quick_paths():
    """Return [a copy of the smallest bundled bag] in a fresh temporary folder."""
    root = tempfile.mkdtemp(prefix='hypoid_ros_bench_')
    shutil.copy(os.path.join(REPO, 'bags', 'resonance_dwell.mcap'), root)
    return inputs.expand_inputs([root])


def make_job(out):
    args = analyze_cli._parse(['x.mcap', '--output-dir', out, '--no-plot'])
    return analyze_cli.job_from_args(args)


def load():
    with open('/proc/loadavg') as stream:
        return float(stream.read().split()[0])


def _warm(path, job):
    """Load the surface and do the first analysis (imports: pyarrow, csv) in this worker."""
    runner.analyze_task(path, job)


def _noop(i):
    return i


def _cpu_seconds():
    return time.process_time()


def on_cluster(paths, job, workers, warm=True, noops=200):
    """Return the measurements of one LocalCluster run (``warm``: warmed up first)."""
    with runner.local_cluster(workers) as cluster, Client(cluster) as client:
        if warm:
            client.run(_warm, paths[0], job)
        t0 = time.perf_counter()
        client.gather(client.map(_noop, range(noops), pure=False, workers=[
            next(iter(client.scheduler_info()['workers']))]))
        noop_s = (time.perf_counter() - t0) / noops
        load_before = load()
        cpu_before = client.run(_cpu_seconds)
        own_before = time.process_time()
        run = runner.run_fleet(paths, job, client, progress=False)
        own_cpu = time.process_time() - own_before
        cpu_after = client.run(_cpu_seconds)
        load_after = load()
    assert not run.failed, run.failed[:1]
    worker_cpu = sorted(cpu_after[w] - cpu_before[w] for w in cpu_after)
    n = len(paths)
    return dict(
        rows=run.rows, wall=run.wall_s, load=(load_before, load_after), worker_cpu=worker_cpu,
        task_cpu=sum(r['task_cpu_s'] for r in run.rows),
        overhead=(workers * run.wall_s - sum(r['task_s'] for r in run.rows)) / n,
        scheduler_cpu=own_cpu / n, noop=noop_s, cpu_bound=n / max(worker_cpu))


def differences(rows, other):
    """Return the columns (timing aside) whose values differ between two runs' rows."""
    by_file = {row['file']: row for row in other}
    if sorted(by_file) != sorted(row['file'] for row in rows):
        return ['file']
    return sorted({key for row in rows for key in set(row) | set(by_file[row['file']])
                   if key not in TIMING
                   and repr(row.get(key)) != repr(by_file[row['file']].get(key))})


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--bags', type=int, default=40)
    parser.add_argument('--serial', action='store_true', help='also run without Dask')
    parser.add_argument('--quick', action='store_true', help='1 bag, serial and 1 worker')
    args = parser.parse_args(argv)
    paths = quick_paths() if args.quick else fleet_paths(args.bags)
    args.serial = args.serial or args.quick
    n = len(paths)
    out = tempfile.mkdtemp(prefix='bench_fleet_')
    runs = {}
    try:
        job = make_job(out)
        if args.serial:
            runner._surface_for(job.node_config)
            loads = [load()]
            t0, c0 = time.perf_counter(), time.process_time()
            rows = [runner.analyze_task(p, job) for p in paths]
            serial_s, serial_cpu = time.perf_counter() - t0, time.process_time() - c0
            loads.append(load())
            assert all(r['status'] == 'ok' for r in rows)
            serial_rows = rows
        for workers in (1,) if args.quick else (1, 2):
            runs[workers] = (on_cluster(paths, job, workers, warm=False, noops=20)
                             if args.quick else on_cluster(paths, job, workers))
    finally:
        shutil.rmtree(out, ignore_errors=True)
    print(f'{n} bags, {os.cpu_count()} CPUs')
    print(f'{"run":24} {"wall s":>7} {"bags/s":>7} {"load":>11} {"worker CPU s":>13} '
          f'{"core share":>11} {"bags/s CPU":>10} {"overhead":>9} {"sched CPU":>9} '
          f'{"no-op":>7}')
    if args.serial:
        print(f'{"serial (no Dask)":24} {serial_s:7.2f} {n / serial_s:7.2f} '
              f'{loads[0]:5.2f}-{loads[1]:<5.2f} {serial_cpu:13.2f} '
              f'{serial_cpu / serial_s:11.2f} {n / serial_cpu:10.2f}')
    for workers, r in runs.items():
        cpu = '+'.join(f'{c:.1f}' for c in r['worker_cpu'])
        share = '+'.join(f'{c / r["wall"]:.2f}' for c in r['worker_cpu'])
        label = f'LocalCluster {workers} worker' + ('s' if workers > 1 else '')
        print(f'{label:24} {r["wall"]:7.2f} {n / r["wall"]:7.2f} '
              f'{r["load"][0]:5.2f}-{r["load"][1]:<5.2f} {cpu:>13} {share:>11} '
              f'{r["cpu_bound"]:10.2f} {r["overhead"] * 1e3:6.1f} ms '
              f'{r["scheduler_cpu"] * 1e3:6.1f} ms {r["noop"] * 1e3:4.1f} ms')
    if 2 in runs:
        one, two = runs[1], runs[2]
        speedup = one['wall'] / two['wall']
        cpu_speedup = two['cpu_bound'] / one['cpu_bound']
        print(f"tasks' own CPU: {one['task_cpu']:.2f} s on 1 worker, {two['task_cpu']:.2f} s "
              'on 2')
        print(f'2 workers / 1 worker: {speedup:.2f}x throughput on wall time (target >= '
              f'{TARGET:g}x): {"met" if speedup >= TARGET else "NOT met"}; {cpu_speedup:.2f}x '
              "with a core per worker (from the workers' CPU time)")
    differ = differences(runs[2]['rows'], runs[1]['rows']) if 2 in runs else []
    if args.serial:
        differ += differences(serial_rows, runs[1]['rows'])
    if differ:
        print('FAIL: the fleet rows differ between runs in ' + ', '.join(differ))
        return 1
    print('fleet rows the same: ' + ', '.join(
        [f'{w} worker' + 's' * (w > 1) for w in runs] + ['serial'] * args.serial))
    return 0


if __name__ == '__main__':
    sys.exit(main())
