"""
Benchmark: the scalar surface query with its K_v bounds, against a plain per-point loop.

Run: ``bash run.sh exec python test/benchmarks/bench_surface_bounds.py [--quick]``. On the
bundled surface (a private copy; rebuilt first only when stale) and random loaded drive
points in its linear regime (above the separation torque, inside the range), measured in
the same run:

- ``Surface.query`` (nominal K_v and its P95 bound, theory section 14, with the flank,
  validity, forces and nearest critical speed it also answers);
- the reference: a plain Python loop doing only what those two numbers need (bisection of
  the speed and torque nodes, one bilinear step of F_max, F_min and the P95 peak force on
  lists of the table's arrays, the peak over the static force).

Both must give the same K_v and P95 K_v to 1e-12 (exit 1 otherwise); the ratio of their
times is printed against its target (<= 2: the whole answer for at most twice the bare
arithmetic). The bounds' share of the build is bench_surface.py's bounds stage.
``--quick``: 200 points, fewer repeats.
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
from bisect import bisect_right
import math
from pathlib import Path
import sys
import tempfile
import timeit

from hypoid_ros.surface.table import FLANK_DRIVE, P95
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'test'))
from hypoid_testing.real_surface import build_once  # noqa: E402, I100

LIMIT = 1e-12
TARGET = 2.0


def plain_kv(speeds, torques, fmax, fmin, p95, per_torque, speed, torque):
    """(K_v, P95 K_v) at a loaded linear point by bisection and one bilinear step."""
    i = min(bisect_right(speeds, speed), len(speeds) - 1) - 1
    j = min(bisect_right(torques, torque), len(torques) - 1) - 1
    ws = (speed - speeds[i]) / (speeds[i + 1] - speeds[i])
    wt = (torque - torques[j]) / (torques[j + 1] - torques[j])

    def bilinear(v):
        return ((1.0 - wt) * ((1.0 - ws) * v[i][j] + ws * v[i + 1][j])
                + wt * ((1.0 - ws) * v[i][j + 1] + ws * v[i + 1][j + 1]))

    peak = max(bilinear(fmax), -bilinear(fmin))
    static = per_torque * torque
    return peak / static, bilinear(p95) / static


def loaded_points(surface, count, rng):
    """``count`` random drive points inside the range where the query is linear."""
    table = surface.tables[FLANK_DRIVE]
    points = []
    while len(points) < count:
        speed = float(rng.uniform(1.0, surface.speeds_rad_s[-1]))
        torque = float(rng.uniform(1.0, table.torques_n_m[-1]))
        sample = surface.query(speed, torque)
        if sample.validity == 'linear' and not sample.light_load:
            points.append((speed, torque))
    return points


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='200 points, fewer repeats')
    args = parser.parse_args(argv)
    _, surface = build_once(tempfile.mkdtemp(prefix='hypoid_ros_bench_'))
    table = surface.tables[FLANK_DRIVE]
    arrays = (surface.speeds_rad_s.tolist(), table.torques_n_m.tolist(),
              table.force_max_n.tolist(), table.force_min_n.tolist(),
              table.peak_abs_bounds_n[P95].tolist(), float(table.static_force_per_torque))
    points = loaded_points(surface, 200 if args.quick else 2000, np.random.default_rng(3))
    worst = 0.0
    for speed, torque in points:
        sample = surface.query(speed, torque)
        kv, kv_p95 = plain_kv(*arrays, speed, torque)
        worst = max(worst, abs(sample.kv / kv - 1.0), abs(sample.kv_p95 / kv_p95 - 1.0))

    def run_query():
        for speed, torque in points:
            surface.query(speed, torque)

    def run_plain():
        for speed, torque in points:
            plain_kv(*arrays, speed, torque)

    number, repeat = (5, 3) if args.quick else (20, 5)
    query_s = min(timeit.repeat(run_query, number=number, repeat=repeat))
    plain_s = min(timeit.repeat(run_plain, number=number, repeat=repeat))
    per = 1e6 / (number * len(points))
    ratio = query_s / plain_s
    print('scalar query with P95: {:.2f} us; plain bisection and bilinear loop: {:.2f} us; '
          'ratio {:.2f} (target <= {:g}: {})'.format(
              query_s * per, plain_s * per, ratio, TARGET,
              'met' if ratio <= TARGET else 'NOT met'))
    agree = worst <= LIMIT and math.isfinite(worst)
    print('K_v and P95 K_v against the plain loop at {} points: worst relative difference '
          '{:.2e} (limit {:g}): {}'.format(len(points), worst, LIMIT,
                                           'agree' if agree else 'DIFFER'))
    return 0 if agree else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
