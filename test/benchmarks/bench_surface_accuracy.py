"""
Benchmark: the surface against direct solves at random points, the separating regime included.

Run: ``bash run.sh exec python test/benchmarks/bench_surface_accuracy.py [--quick]
[--seed N] [--misses FILE.csv]``. On the bundled surface, 2000 random points of both flanks
(``--quick``: 30), 500 of them inside the separating regime and 200 within 1 N*m of a
separation boundary (hypoid_ros/validation/separating_accuracy.py), against the contact
solution where contact holds and the upper steady motion where the teeth separate (the
harmonic balance's orbit on its upper branch where the motion keeps it, the marched motion
where it leaves it or where a larger motion from the contact start coexists): F_max and
F_min within max(0.5 % of the direct F_max, 22 N), and the contact / separation status at
every point (docs/theory.md section 12.4). Prints per class of point the count, the
undefined samples and those over the tolerance, the worst case, and beside them the orbits
the motion leaves, the points with two steady motions, the count over the tolerance against
the orbit alone, and of the points over the tolerance against a statistic (marched, or a
load ramp's) those whose statistic is not defined to the tolerance (it moves by more at
+-0.05 % of the speed or over four windows) and those where no force lies within the
tolerance of every take; the target is none over the tolerance and none undefined. Exit 1
when the status disagrees or a point where contact holds is over the tolerance (the contact
side is exact by construction); the separating regime's figures are printed against the
target, not judged. A status that differs within the interpolation error of T_sep between
speed nodes (at most 0.015 N*m) is counted and printed, not judged. ``--misses`` writes
every point over the tolerance to a CSV file (separating_accuracy.MISS_FIELDS: where, both
forces, the error in tolerances, what the reference is).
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
import csv
from pathlib import Path
import sys
import time

from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.surface.store import load_surface
from hypoid_ros.validation import separating_accuracy as accuracy
import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='30 points instead of 2000')
    parser.add_argument('--seed', type=int, default=20261223)
    parser.add_argument('--misses', help='write the points over the tolerance to this CSV')
    args = parser.parse_args(argv)
    count, separating, boundary = (30, 8, 3) if args.quick else (2000, 500, 200)
    started = time.perf_counter()
    surface = load_surface(ROOT / 'config' / 'gear_pair_surface.npz')
    analysis = GearPairAnalysis(ROOT / 'config' / 'gear_pair.yaml', warn=False)
    points = accuracy.random_points(surface, analysis, np.random.default_rng(args.seed),
                                    count, separating, boundary)
    result = accuracy.separating_accuracy(surface, analysis, points)
    print('surface vs direct solves, {} points (seed {}), tolerance max({:g} x F_max, {:g} N)'
          .format(count, args.seed, accuracy.TOLERANCE_FRACTION, accuracy.TOLERANCE_N))
    for line in result.summary():
        print('  ' + line)
    if args.misses:
        with open(args.misses, 'w', newline='') as out:
            writer = csv.DictWriter(out, fieldnames=accuracy.MISS_FIELDS)
            writer.writeheader()
            writer.writerows(result.misses)
        print('{} points over the tolerance written to {}'.format(
            len(result.misses), args.misses))
    met = (result.worst_ratio <= 1.0 and not any(result.undefined.values()))
    print('target (none over the tolerance, none undefined): {}'.format(
        'met' if met else 'NOT met'))
    sound = (result.status_margin_n_m < accuracy.T_SEP_INTERPOLATION_N_M
             and result.contact_failures == 0)
    print('status and contact values {}; {:.1f} s'.format(
        'agree' if sound else 'DIFFER', time.perf_counter() - started))
    return 0 if sound else 1


if __name__ == '__main__':
    sys.exit(main())
