"""
Offline analysis with damage, as a multiple of real time, against analysis without it.

For each bundled bag: the wall time of ``analyze``'s inputs and core (as
bench_analyze.py) and then of the durability accumulation over its output samples (band
per sample, load spectrum, rainflow, damage; no file output), best of ``--repeat`` runs.
Prints the multiple of real time with damage (target: 10,000), without it, and the ratio
(the cost the damage adds). The damage model's one-time stress table is built before the
timing. The allocator is set up as ``analyze`` does (``--system-allocator``: glibc's
defaults), as in bench_analyze.py.

The speed target is printed, never asserted. ``--quick``: the smallest bag, one run.

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_durability.py
[--repeat 5] [--quick]``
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
import time

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.bands import band_per_sample
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.monitor.config import MonitorConfig

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_analyze import (  # noqa: E402, I100
    add_allocator_option, BAGS, load_safety, load_surface, read, REPO, set_allocator, TARGET)
sys.path.insert(0, os.path.join(REPO, 'test'))
from hypoid_testing.durability_writer import bundled_model  # noqa: E402, I100


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--quick', action='store_true', help='the smallest bag, one run')
    add_allocator_option(parser)
    args = parser.parse_args(argv)
    bags, repeat = (('resonance_dwell',), 1) if args.quick else (BAGS, args.repeat)
    set_allocator(args)
    surface = load_surface()
    config = MonitorConfig()
    safety = load_safety(surface)
    model = bundled_model()
    durability = DurabilityConfig()
    print(f'{"bag":16} {"samples":>8} {"bag s":>7} {"analyze ms":>10} {"damage ms":>9} '
          f'{"x real":>8} {"x real w/o":>10} {"ratio":>6}')
    worst = float('inf')
    for name in bags:
        path = os.path.join(REPO, 'bags', name + '.mcap')
        best = None
        for _ in range(repeat):
            t0 = time.perf_counter()
            result = analyze_samples(surface, config, safety=safety, **read(path))
            t1 = time.perf_counter()
            band, _ = band_per_sample(surface, result.speed_rad_s)
            Accumulator(model, durability).update(result.t_s, result.speed_rad_s,
                                                  result.torque_n_m, result.peak_force_n, band)
            t2 = time.perf_counter()
            if best is None or t2 - t0 < best[0]:
                best = (t2 - t0, t1 - t0, t2 - t1)
        total, analyze_s, damage_s = best
        duration = float(result.t_s[-1] - result.t_s[0])
        multiple = duration / total
        worst = min(worst, multiple)
        print(f'{name:16} {len(result):8d} {duration:7.1f} {analyze_s * 1e3:10.1f} '
              f'{damage_s * 1e3:9.1f} {multiple:8.0f} {duration / analyze_s:10.0f} '
              f'{total / analyze_s:6.2f}')
    print(f'slowest bag with damage: {worst:.0f}x real time (target {TARGET:.0f}x): '
          f'{"met" if worst >= TARGET else "NOT met"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
