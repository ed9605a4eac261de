"""
Benchmark: the batched harmonic balance against the loop of one-point solves.

Run: ``bash run.sh exec python test/benchmarks/bench_harmonic_balance.py [--quick]``. On the
bundled pair, random points of both flanks (speeds 1000-10000 rpm, half of them near the
main resonance at 7800-8300 rpm; torques 1-40 N m: many with the teeth parting), measured
in the same run, wall time and the process's CPU time:

- ``HarmonicBalance.solve_batch`` of all points against ``HarmonicBalance.solve`` point by
  point from the same (linear) starts, each from a fresh solver, so both include the
  receptances at the points' speeds (one eigenproblem per speed with the 14-DOF model's
  gyroscopic terms, theory 4.8): the cost of a first solve at new speeds;
- the same again with the receptances kept (the cost of a solve at speeds seen before);
- that on the points Newton's method settles alone (no hybrid or shifted-grid fallback,
  which both run point by point): the batched Newton's own ratio;
- the whole process, from its start (imports, the pair's models) to the last answer, with
  either solver (the set-up measured once, added to each).

Both must give the same F_max, F_min (relative to F_max), separated part of the cycle and
impact code to 1e-9 (exit 1 otherwise). The ratio with the receptances kept is printed
against its target (>= 10x). ``--quick``: 80 points instead of 1200 (half of them near the
resonance, both flanks, many with the teeth parting: what the agreement is checked on).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import time

START = (time.perf_counter(), time.process_time())

import argparse  # noqa: E402, I100
import math  # noqa: E402
import sys  # noqa: E402

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # noqa: E402
from hypoid_ros.dynamics.analysis import GearPairAnalysis  # noqa: E402
# A fresh harmonic balance per flank: no receptance solved yet.
from hypoid_ros.surface.nonlinear_nodes import balance_of as fresh  # noqa: E402
import numpy as np  # noqa: E402

LIMIT = 1e-9
TARGET = 10.0


def points(count, rng):
    """Speeds (rad/s) and torques (N m): half near the main resonance."""
    near = count // 2
    rpm = np.concatenate([rng.uniform(7800.0, 8300.0, near),
                          rng.uniform(1000.0, 10000.0, count - near)])
    return rpm * RPM, rng.uniform(1.0, 40.0, count)


def timed(function):
    """Return (result, wall seconds, CPU seconds) of ``function()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    result = function()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def loop(balance, speeds, static):
    """Solve point by point; the answers as arrays like the batch's."""
    found = [balance.solve(s, f) for s, f in zip(speeds, static)]
    return {name: np.array([getattr(s, name) for s in found])
            for name in ('force_max_n', 'force_min_n', 'separation_fraction', 'impact')}


def difference(batch, single):
    """Worst difference: forces relative to F_max, separation fraction, impact codes."""
    scale = np.abs(single['force_max_n'])
    forces = np.maximum(np.abs(batch.force_max_n - single['force_max_n']),
                        np.abs(batch.force_min_n - single['force_min_n'])) / scale
    apart = np.abs(batch.separation_fraction - single['separation_fraction'])
    codes = np.count_nonzero(batch.impact != single['impact'])
    return float(max(forces.max(), apart.max())), codes


def line(name, count, loop_times, batch_times):
    """Print one comparison; return the CPU ratio."""
    wall = loop_times[0] / batch_times[0]
    cpu = loop_times[1] / batch_times[1]
    print('{}: {} points; loop {:.2f} ms, batch {:.2f} ms per point (wall), ratio {:.1f}; '
          'CPU ratio {:.1f}'.format(name, count, 1e3 * loop_times[0] / count,
                                    1e3 * batch_times[0] / count, wall, cpu))
    return wall, cpu


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='80 points instead of 1200')
    args = parser.parse_args(argv)
    analysis = GearPairAnalysis(warn=False)
    for flank in ('drive', 'coast'):
        analysis.response(flank)
    setup = (time.perf_counter() - START[0], time.process_time() - START[1])
    count = 80 if args.quick else 1200
    rng = np.random.default_rng(7)
    totals = {key: np.zeros(2) for key in ('cold loop', 'cold batch', 'warm loop', 'warm batch',
                                           'newton loop', 'newton batch')}
    worst, codes, settled, fallbacks, apart = 0.0, 0, 0, 0, 0
    for flank in ('drive', 'coast'):
        speeds, torques = points(count // 2, rng)
        static = analysis.static_force(torques)
        looped, balance = fresh(analysis, flank), fresh(analysis, flank)
        single, *cold_loop = timed(lambda: loop(looped, speeds, static))
        batch, *cold_batch = timed(lambda: balance.solve_batch(speeds, static))
        warm_single, *warm_loop = timed(lambda: loop(looped, speeds, static))
        warm, *warm_batch = timed(lambda: balance.solve_batch(speeds, static))
        alone = batch.converged & ~batch.alternate_grid & (batch.iterations < 40)
        _, *newton_loop = timed(lambda: loop(looped, speeds[alone], static[alone]))
        _, *newton_batch = timed(lambda: balance.solve_batch(speeds[alone], static[alone]))
        for key, value in (('cold loop', cold_loop), ('cold batch', cold_batch),
                           ('warm loop', warm_loop), ('warm batch', warm_batch),
                           ('newton loop', newton_loop), ('newton batch', newton_batch)):
            totals[key] += value
        for a, b in ((batch, single), (warm, warm_single)):
            found = difference(a, b)
            worst, codes = max(worst, found[0]), codes + found[1]
        settled += int(alone.sum())
        fallbacks += int((~alone).sum())
        apart += int((batch.separation_fraction > 0.0).sum())
    print('{} points ({} with the teeth apart part of the cycle); {} settled by Newton alone, '
          '{} through the fallbacks'.format(count, apart, settled, fallbacks))
    line('first solve (receptances included)', count, totals['cold loop'], totals['cold batch'])
    _, ratio = line('receptances kept', count, totals['warm loop'], totals['warm batch'])
    line('Newton alone, receptances kept', settled, totals['newton loop'],
         totals['newton batch'])
    whole_loop = setup + totals['cold loop']
    whole_batch = setup + totals['cold batch']
    print('whole process from start: set-up {:.2f} s; with the loop {:.2f} s, with the batch '
          '{:.2f} s (wall), ratio {:.1f}'.format(setup[0], whole_loop[0], whole_batch[0],
                                                 whole_loop[0] / whole_batch[0]))
    print('per-point ratio with the receptances kept (CPU) {:.1f} (target >= {:g}: {})'.format(
        ratio, TARGET, 'met' if ratio >= TARGET else 'NOT met'))
    agree = worst <= LIMIT and codes == 0 and math.isfinite(worst)
    print('F_max, F_min, separation and impact of the batch against the loop: worst {:.2e} '
          '(limit {:g}), {} impact codes differ: {}'.format(
              worst, LIMIT, codes, 'results agree' if agree else 'DIFFER'))
    return 0 if agree else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
