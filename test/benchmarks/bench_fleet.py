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
Fleet throughput on dask.distributed: 1 against 2 LocalCluster workers, and the overhead.

A synthetic fleet (``--bags``, default 40; hypoid_ros.fleet.synthetic, written once to the
temporary directory) is analysed three times in the same run: serially in this process
(``analyze_task`` in a loop: the work without Dask), then on a LocalCluster of 1 and of 2
single-threaded worker processes (127.0.0.1, no dashboard), each started and warmed up
(surface loaded in every worker) before the clock starts. Printed: wall time, bags/s, the
2-worker speed-up over 1 worker (target >= 1.6x on a 2-core machine), and the scheduler
overhead per bag: (workers * wall - sum of the tasks' own times) / bags.

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_fleet.py``
"""

import argparse
import os
import shutil
import tempfile
import time

from distributed import Client
from hypoid_ros.cli import analyze_cli
from hypoid_ros.fleet import inputs, runner, synthetic

CACHE = os.path.join(tempfile.gettempdir(), 'hypoid_ros_bench')
TARGET = 1.6


def fleet_paths(count):
    root = os.path.join(CACHE, f'fleet_{count}')
    if not os.path.isdir(root):
        print(f'writing {count} synthetic bags to {root} (once) ...', flush=True)
        synthetic.write_fleet(root + '.part', count)
        os.replace(root + '.part', root)
    return inputs.expand_inputs([root])


def make_job(out):
    args = analyze_cli._parse(['x.mcap', '--output-dir', out, '--no-plot'])
    return analyze_cli.job_from_args(args)


def on_cluster(paths, job, workers):
    with runner.local_cluster(workers) as cluster, Client(cluster) as client:
        client.run(runner._surface_for, job.node_config)   # warm: surface in every worker
        run = runner.run_fleet(paths, job, client, progress=False)
    assert not run.failed, run.failed[:1]
    own = sum(r['task_s'] for r in run.rows)
    return run.wall_s, (workers * run.wall_s - own) / len(paths)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--bags', type=int, default=40)
    args = parser.parse_args()
    paths = fleet_paths(args.bags)
    out = tempfile.mkdtemp(prefix='bench_fleet_')
    try:
        job = make_job(out)
        runner._surface_for(job.node_config)
        t0 = time.perf_counter()
        rows = [runner.analyze_task(p, job) for p in paths]
        serial_s = time.perf_counter() - t0
        assert all(r['status'] == 'ok' for r in rows)
        bag_s = sum(r['duration_s'] for r in rows)
        one_s, one_overhead = on_cluster(paths, job, 1)
        two_s, two_overhead = on_cluster(paths, job, 2)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    n = len(paths)
    print(f'{n} bags, {bag_s / 3600:.1f} h of bag time, {os.cpu_count()} CPUs')
    print(f'{"run":22} {"wall s":>8} {"bags/s":>8} {"overhead ms/bag":>16}')
    print(f'{"serial (no Dask)":22} {serial_s:8.2f} {n / serial_s:8.2f} {"":>16}')
    print(f'{"LocalCluster 1 worker":22} {one_s:8.2f} {n / one_s:8.2f} '
          f'{one_overhead * 1e3:16.1f}')
    print(f'{"LocalCluster 2 workers":22} {two_s:8.2f} {n / two_s:8.2f} '
          f'{two_overhead * 1e3:16.1f}')
    speedup = one_s / two_s
    print(f'2 workers / 1 worker: {speedup:.2f}x throughput (target >= {TARGET:g}x): '
          f'{"met" if speedup >= TARGET else "NOT met"}; 1 worker / serial: '
          f'{serial_s / one_s:.2f}x')


if __name__ == '__main__':
    main()
