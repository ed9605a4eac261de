"""
Benchmark: building and querying the response surface, against references of the same work.

Run: ``bash run.sh exec python test/benchmarks/bench_surface.py [--quick]``. The build of
the default surface (``--quick``: the tests' coarse surface) is timed whole and by stage
(harmonics, cycle extremes, bounds P5/P50/P95, nonlinear nodes, critical speeds, the rest),
each stage's calls timed where the build makes them. Measured in the same run:

- the contact stage (the contact solution's harmonics, theory 13.8, and the cycle extremes
  at every grid point) against a naive loop that, per grid point, solves
  ``[K_bar - w^2 M + i w (C + G(Omega))] x = h`` densely per harmonic, fills the Hill system
  of eq. 13.8 entry by entry (dense_reference.py) and reconstructs the cycle (timed on a
  random sample of grid points and scaled to the grid; its values must equal the surface's
  contact tables to 1e-9: exit 1 otherwise); target >= 20x;
- the linear stage against its floor, the cycle extremes alone: target <= 2x;
- the whole build against the same work with the linear stage done by the naive loop (the
  bounds and nonlinear stages as measured): the share the linear method still decides;
- the whole build's wall time against its 60 s limit (docs/theory.md section 12.4, on the
  development machine: the one absolute figure, printed, not a ratio);
- the scalar query against a bare Python call taking and returning two floats.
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
import contextlib
import functools
import math
import os
from pathlib import Path
import sys
import time
import timeit
from unittest import mock

from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.dynamics.response import cycle_extrema
from hypoid_ros.dynamics.uncertainty import BoundsSolver
from hypoid_ros.surface import build
from hypoid_ros.surface.options import load_surface_options
from hypoid_ros.surface.table import FLANKS
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dense_reference import dense_contact_harmonics  # noqa: E402, I100

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'test'))
from hypoid_testing.real_surface import coarse_options  # noqa: E402, I100

GEAR_PAIR = ROOT / 'config' / 'gear_pair.yaml'
LIMIT = 1e-9
BUILD_LIMIT_S = 60.0


class StageClock:
    """Seconds per stage of calls wrapped by :meth:`wrap`; nested calls count to the outer."""

    def __init__(self):
        self.seconds = {}
        self._depth = 0

    def wrap(self, stage, function):
        @functools.wraps(function)
        def timed(*args, **kwargs):
            self._depth += 1
            started = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                self._depth -= 1
                if self._depth == 0:
                    self.seconds[stage] = (self.seconds.get(stage, 0.0)
                                           + time.perf_counter() - started)
        return timed


def timed_build(options):
    """Build the surface with its stages timed; return (seconds, stage seconds, surface)."""
    clock = StageClock()
    analysis = GearPairAnalysis(load_gear_pair(GEAR_PAIR), warn=False)
    analysis.response_at = clock.wrap('harmonics', analysis.response_at)
    analysis.contact_harmonics = clock.wrap('harmonics', analysis.contact_harmonics)
    # The linearised harmonics serve the bounds' spread only (theory 14.3).
    analysis.harmonics = clock.wrap('bounds', analysis.harmonics)
    analysis.critical_speeds = clock.wrap('critical speeds', analysis.critical_speeds)
    patches = [
        mock.patch.object(build, 'cycle_extrema', clock.wrap('cycle extremes', cycle_extrema)),
        mock.patch.object(BoundsSolver, 'bounds', clock.wrap('bounds', BoundsSolver.bounds)),
        mock.patch.object(build.lv, 'solve_levels',
                          clock.wrap('separating levels', build.lv.solve_levels)),
    ]
    with contextlib.ExitStack() as stack:
        for patch in patches:
            stack.enter_context(patch)
        started = time.perf_counter()
        surface = build.build_surface(analysis, options)
        seconds = time.perf_counter() - started
    return seconds, clock.seconds, surface


def naive_point(model, excitation, speed, static, n_phase):
    """Dense solve per harmonic and the Hill system at one grid point, then the extremes."""
    te, stiffness = dense_contact_harmonics(model, excitation, speed)
    extrema = cycle_extrema((te + static * stiffness)[None, :], static, n_phase=n_phase)
    return extrema.peak[0], extrema.minimum[0]


def naive_sample(surface, options, sample):
    """Per grid point seconds of the naive loop and its worst relative difference."""
    analysis = GearPairAnalysis(GEAR_PAIR, warn=False)
    models = {f: analysis.model(f) for f in FLANKS}
    speeds = surface.speeds_rad_s
    rng = np.random.default_rng(1)
    picks = []
    for _ in range(sample):
        flank = FLANKS[rng.integers(0, 2)]
        i = int(rng.integers(1, len(speeds)))        # speed 0 is singular for a dense solve
        j = int(rng.integers(0, len(surface.tables[flank].torques_n_m)))
        picks.append((flank, i, j))
    started = time.perf_counter()
    worst = 0.0
    for flank, i, j in picks:
        table = surface.tables[flank]
        static = table.static_force_per_torque * table.torques_n_m[j]
        peak, low = naive_point(models[flank], analysis.excitation, speeds[i], static,
                                options.phase_samples)
        scale = max(static, table.floor_force_n)
        worst = max(worst, abs(peak - table.force_max_n[i, j]) / scale,
                    abs(low - table.force_min_n[i, j]) / scale)
    return (time.perf_counter() - started) / sample, worst


def query_ratio(surface, calls):
    """Return (scalar query seconds, bare two-float call seconds) per call."""
    query = surface.query

    def bare(speed, torque):
        return speed + torque

    query_s = min(timeit.repeat(lambda: query(523.6, 100.0), number=calls, repeat=5)) / calls
    bare_s = min(timeit.repeat(lambda: bare(523.6, 100.0), number=calls, repeat=5)) / calls
    return query_s, bare_s


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help="the tests' coarse surface")
    args = parser.parse_args(argv)
    options = (coarse_options() if args.quick
               else load_surface_options(ROOT / 'config' / 'surface.yaml'))
    build_s, stages, surface = timed_build(options)
    grid_points = sum(len(surface.speeds_rad_s) * len(surface.tables[f].torques_n_m)
                      for f in FLANKS)
    per_point, worst = naive_sample(surface, options, 30 if args.quick else 300)
    naive_s = per_point * grid_points
    linear_s = stages['harmonics'] + stages['cycle extremes']
    other_s = build_s - linear_s
    query_s, bare_s = query_ratio(surface, 20000 if args.quick else 200000)

    print('grid: {} speed nodes, {} grid points (both flanks){}'.format(
        len(surface.speeds_rad_s), grid_points, ', coarse (--quick)' if args.quick else ''))
    print('build: {:.2f} s (limit {:.0f} s on the development machine: {})'.format(
        build_s, BUILD_LIMIT_S, 'met' if build_s <= BUILD_LIMIT_S else 'NOT met'))
    for stage in ('harmonics', 'cycle extremes', 'bounds', 'separating levels',
                  'critical speeds'):
        print('  {:16} {:8.3f} s  {:5.1%}'.format(stage, stages.get(stage, 0.0),
                                                  stages.get(stage, 0.0) / build_s))
    rest = build_s - sum(stages.values())
    print('  {:16} {:8.3f} s  {:5.1%}'.format('the rest', rest, rest / build_s))
    speedup = naive_s / linear_s
    floor = linear_s / stages['cycle extremes']
    print('linear stage {:.3f} s; naive dense loop (scaled from a sample) {:.1f} s: {:.0f}x '
          '(target >= 20x: {})'.format(linear_s, naive_s, speedup,
                                       'met' if speedup >= 20.0 else 'NOT met'))
    print('linear stage / its floor (cycle extremes alone) = {:.2f} (target <= 2: {})'.format(
        floor, 'met' if floor <= 2.0 else 'NOT met'))
    print('whole build against the same work with the naive linear loop: {:.1f}x '
          '({:.1f} s of bounds, nonlinear nodes and the rest in both)'.format(
              (naive_s + other_s) / build_s, other_s))
    print('scalar query: {:.2f} us (bare two-float call {:.3f} us, ratio {:.0f})'.format(
        query_s * 1e6, bare_s * 1e6, query_s / bare_s))
    agree = worst <= LIMIT and math.isfinite(worst)
    print('naive vs surface values, worst relative difference: {:.2e} (limit {:g}): {}'.format(
        worst, LIMIT, 'agree' if agree else 'DIFFER'))
    return 0 if agree else 1


if __name__ == '__main__':
    sys.exit(main())
