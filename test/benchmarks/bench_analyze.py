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
Offline analysis speed, as a multiple of real time, against per-sample MonitorCore stepping.

For each bundled bag: the wall time of ``analyze`` without its outputs (reading the speed
and torque with hypoid_ros.bagio.fast_mcap, then hypoid_ros.analysis.offline.analyze_samples),
split into reading and core, best of ``--repeat`` runs, with the bundled rating's stress
criteria as ``analyze`` runs them; the bag's duration over that time is the multiple of
real time (target: 10,000). In the same run, the baseline: the same samples
stepped through MonitorCore one by one as the node does (``step_samples``), and the ratio.
Also the mcap library's reader for the same messages, for the reading part. The process
keeps freed memory for reuse as ``analyze`` does (hypoid_ros.common.allocator); with
``--system-allocator`` it runs on glibc's default settings instead.

Run from the repository root (AMENT_PREFIX_PATH and PYTHONPATH=. as for the tests):
``python test/benchmarks/bench_analyze.py [--repeat 5]``
"""

import argparse
import os
import shutil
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


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeat', type=int, default=5)
    add_allocator_option(parser)
    args = parser.parse_args()
    set_allocator(args)
    surface = load_surface()
    config = MonitorConfig()
    safety = load_safety(surface)
    print(f'{"bag":16} {"samples":>8} {"bag s":>7} {"read ms":>8} {"core ms":>8} '
          f'{"total ms":>9} {"x real":>8} {"stepped":>8} {"step ms":>8} {"x real":>7} '
          f'{"speedup":>8} {"mcap ms":>8}')
    worst = float('inf')
    for name in BAGS:
        path = os.path.join(REPO, 'bags', name + '.mcap')
        best = None
        for _ in range(args.repeat):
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
        multiple = duration / total
        worst = min(worst, multiple)
        print(f'{name:16} {len(result):8d} {duration:7.1f} {read_s * 1e3:8.1f} '
              f'{core_s * 1e3:8.1f} {total * 1e3:9.1f} {multiple:8.0f} {result.stepped:8d} '
              f'{step_s * 1e3:8.0f} {duration / (read_s + step_s):7.0f} '
              f'{(read_s + step_s) / total:7.1f}x {mcap_s * 1e3:8.0f}'
              + ('' if same else '  RESULTS DIFFER'))
        assert count == len(inputs['speeds']) + len(inputs['torques'])
    print(f'slowest bag: {worst:.0f}x real time (target {TARGET:.0f}x): '
          f'{"met" if worst >= TARGET else "NOT met"}')
    print('x real (first): read + analyze_samples; x real (second): read + per-sample '
          'stepping; speedup: their ratio; mcap ms: mcap reader for the same messages')


if __name__ == '__main__':
    main()
