"""
Many bags on dask.distributed: one task per bag, each running ``analyze_file``.

The tasks are ``analyze_task(path, job)``: the same ``hypoid_ros.analysis.job
.analyze_file`` serial ``analyze`` runs, then the bag's fleet-table row
(hypoid_ros.fleet.rows). A bag larger than ``job.part_bytes`` is read in chunk ranges,
one ``read_part`` task each, and its ``analyze_task`` joins them and runs the monitor once
(the monitor carries state from sample to sample, so only the reading is split). A bag
that cannot be analysed (missing, corrupt, foreign) gives a failed row with its one-line
error; the others go on. By default the tasks run on an in-process ``LocalCluster``
(worker processes on 127.0.0.1, no dashboard); ``scheduler`` points them at a running Dask
scheduler instead, whose workers need hypoid_ros installed and the bags (and output
directory) at the same paths.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import os
import sys
import threading
import time
from typing import List, Optional

from hypoid_ros.fleet import rows as fleet_rows
from hypoid_ros.fleet import table as fleet_table

# One surface per worker process and configuration: loaded by the first task that needs it.
_SURFACES = {}
_SURFACE_LOCK = threading.Lock()


def _surface_for(node_config):
    from hypoid_ros.analysis.job import load_surface_for
    with _SURFACE_LOCK:
        if node_config not in _SURFACES:
            _SURFACES[node_config] = load_surface_for(node_config)
        return _SURFACES[node_config]


def output_dirs(paths: List[str], output_dir: str) -> List[str]:
    """Per-bag output directories under ``output_dir/files`` mirroring the input tree."""
    parents = [os.path.dirname(os.path.abspath(p)) for p in paths]
    root = os.path.commonpath(parents) if parents else ''
    return [os.path.join(output_dir, 'files', os.path.relpath(d, root)) for d in parents]


def read_part(path: str, summary, topics: List[str], chunks) -> object:
    """Read one chunk range of a large bag; return its messages, or its one-line error."""
    from hypoid_ros.bagio.fast_mcap import read_channels
    from hypoid_ros.bagio.mcap_reading import BagError
    try:
        return read_channels(path, topics, summary, chunks=chunks)
    except BagError as exc:
        return str(exc)


def analyze_task(path: str, job, parts=None, summary=None) -> dict:
    """
    Analyse one bag (outputs into ``job.output_dir``); return its fleet row, never raise.

    ``parts``: the results of ``read_part`` over the bag's chunk ranges, in file order, and
    ``summary`` its MCAP summary (a large bag read in parallel): joined, they are what one
    read of the whole bag gives, and the monitor runs once over them.
    """
    from hypoid_ros.analysis.errors import AnalyzeError
    from hypoid_ros.analysis.job import analyze_file
    from hypoid_ros.bagio.chunk_ranges import join_parts
    from hypoid_ros.bagio.mcap_reading import BagError
    from hypoid_ros.common.allocator import retain_freed_memory
    # In the worker process, as the serial analysis does (hypoid_ros.common.allocator).
    retain_freed_memory()
    t0, cpu0 = time.perf_counter(), time.process_time()
    try:
        messages = None
        if parts is not None:
            failed = [p for p in parts if isinstance(p, str)]
            if failed:
                raise BagError(failed[0])
            messages = join_parts(parts)
        report = analyze_file(path, job, lambda: _surface_for(job.node_config), summary,
                              messages)
        row = fleet_rows.fleet_row(report, job.monitor_config)
    except (AnalyzeError, BagError) as exc:
        row = fleet_rows.failed_row(path, str(exc))
    except Exception as exc:  # a bug on one bag must not stop the fleet: report it there
        text = str(exc).strip().splitlines()
        row = fleet_rows.failed_row(
            path, f'{type(exc).__name__}: {text[0]}' if text else type(exc).__name__)
    row['task_s'] = time.perf_counter() - t0
    # The worker's CPU time: on a loaded machine the wall time also counts waiting for a core.
    row['task_cpu_s'] = time.process_time() - cpu0
    return row


def plan_parts(path: str, job):
    """
    Return (summary, input topics, chunk ranges) for a bag read in parts, else None.

    A bag is read in parts when it is larger than ``job.part_bytes`` (0: never) and its
    chunks make more than one range; a bag whose summary or topics do not fit is left to
    its one task, which reports why.
    """
    from hypoid_ros.analysis.errors import AnalyzeError
    from hypoid_ros.analysis.inputs import input_topics
    from hypoid_ros.bagio.chunk_ranges import plan_ranges
    from hypoid_ros.bagio.mcap_reading import BagError, read_summary
    try:
        if not job.part_bytes or os.path.getsize(path) <= job.part_bytes:
            return None
        _, summary = read_summary(path)
        topics = input_topics(path, summary, job, job.node_config)
    except (OSError, AnalyzeError, BagError):
        return None
    ranges = plan_ranges(summary, topics, job.part_bytes)
    return (summary, topics, ranges) if len(ranges) > 1 else None


def _submit(client, path: str, job):
    """Submit the task(s) of one bag; return the future of its row."""
    plan = plan_parts(path, job)
    if plan is None:
        return client.submit(analyze_task, path, job, pure=False)
    summary, topics, ranges = plan
    # The summary goes to every part once (pickled) instead of being read again by each.
    summary_future = client.scatter(summary, hash=False)
    parts = [client.submit(read_part, path, summary_future, topics, r, pure=False)
             for r in ranges]
    return client.submit(analyze_task, path, job, parts, summary_future, pure=False)


@dataclasses.dataclass
class FleetRun:
    """Rows in input order and what the run took."""

    rows: List[dict]
    wall_s: float
    workers: int

    @property
    def failed(self) -> List[dict]:
        """Return the rows of the bags that could not be analysed."""
        return [r for r in self.rows if r['status'] != 'ok']


def local_cluster(workers: Optional[int] = None, processes: bool = True):
    """
    Start a LocalCluster of ``workers`` single-threaded workers, no dashboard.

    Worker processes talk to the scheduler over loopback (127.0.0.1); with ``processes``
    False the workers are threads of this process on Dask's in-process transport.
    """
    import dask
    from distributed import LocalCluster
    network = {'host': '127.0.0.1'} if processes else {}
    # Without a dashboard nobody reads the workers' statistical profiler (a stack sample
    # every 10 ms) or the system monitor's samples: off, and the monitor every 2 s, so that
    # idle workers take about 1.5 % of a core each instead of 2.5 %.
    with dask.config.set({'distributed.worker.profile.enabled': False,
                          'distributed.admin.system-monitor.interval': '2s'}):
        return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                            processes=processes, dashboard_address=None, **network)


def run_fleet(paths: List[str], job, client, progress: bool = True) -> FleetRun:
    """
    Analyse ``paths`` on the Dask ``client``; outputs under ``job.output_dir``.

    Per-bag outputs go to ``job.output_dir/files/<the bag's directory relative to the
    inputs' common directory>``; the rows come back in the order of ``paths``.
    """
    from distributed import as_completed
    from tqdm import tqdm
    jobs = [dataclasses.replace(job, output_dir=d) for d in output_dirs(paths, job.output_dir)]
    workers = len(client.scheduler_info(n_workers=-1).get('workers', {}))
    t0 = time.perf_counter()
    futures = [_submit(client, p, j) for p, j in zip(paths, jobs)]
    index = {f.key: i for i, f in enumerate(futures)}
    rows: List[Optional[dict]] = [None] * len(paths)
    with tqdm(total=len(paths), unit='bag', disable=not progress, file=sys.stderr) as bar:
        for future in as_completed(futures):
            row = future.result()
            rows[index[future.key]] = row
            bar.update(1)
            if row['status'] != 'ok':
                bar.write(f'analyze: {row["error"]}', file=sys.stderr)
    return FleetRun(rows, time.perf_counter() - t0, workers)


def write_fleet_outputs(run: FleetRun, output_dir: str, plot: bool = True) -> List[str]:
    """Write the fleet table (Parquet, CSV) and, unless ``plot`` is False, the summary plot."""
    os.makedirs(output_dir, exist_ok=True)
    base = os.path.join(output_dir, fleet_table.FLEET_STEM)
    written = fleet_table.write_table(run.rows, base)
    if plot:
        fleet_table.write_plot(run.rows, base + '_summary.png')
        written.append(base + '_summary.png')
    return written


def run_fleet_cli(paths: List[str], job, args) -> int:
    """``analyze`` with several inputs: exit status 1 when any bag failed."""
    from distributed import Client
    # The surface once, before any task: a build (stale or missing file) happens here and
    # not in every worker at once.
    _surface_for(job.node_config)
    cluster = None
    try:
        if args.scheduler:
            try:
                client = Client(args.scheduler, timeout='30s')
            except (OSError, TimeoutError, ValueError) as exc:
                from hypoid_ros.analysis.errors import AnalyzeError
                raise AnalyzeError(f'--scheduler {args.scheduler}: cannot connect '
                                   f'({type(exc).__name__}: {exc})') from None
        else:
            cluster = local_cluster(args.workers)
            client = Client(cluster)
        with client:
            run = run_fleet(paths, job, client, progress=not args.no_progress)
    finally:
        if cluster is not None:
            cluster.close()
    written = write_fleet_outputs(run, job.output_dir)
    ok = len(run.rows) - len(run.failed)
    bag_s = sum(r.get('duration_s') or 0.0 for r in run.rows if r['status'] == 'ok')
    print(f'fleet: {len(run.rows)} bags, {ok} analysed, {len(run.failed)} failed; '
          f'{bag_s:.0f} s of bag time in {run.wall_s:.1f} s on {run.workers} workers '
          f'({len(run.rows) / run.wall_s:.2f} bags/s)')
    for row in run.failed:
        print(f'  failed: {row["error"]}')
    print('wrote ' + ', '.join(written))
    return 1 if run.failed else 0
