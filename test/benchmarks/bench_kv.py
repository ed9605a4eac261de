"""
Benchmark: K_v at 2,000 speeds x 10 harmonics, vectorised against a dense loop.

Run as ``bash run.sh exec python test/benchmarks/bench_kv.py [--quick]``. The reference
(dense_reference.py) solves ``[K_bar - w^2 M + i w (C + G(Omega))] x = h`` with numpy for
each (speed, harmonic) pair in a Python loop, from the model's public matrices: the same
physics as the package's path, gyroscopic terms included, without its eigen-decomposition.
The package's path (``GearPairAnalysis.harmonics``, a fresh analysis, nothing cached)
diagonalises the first-order elastic system (docs/theory.md section 7.3): once for every
speed when the model has no gyroscopic terms, once per speed (batched) when it has
(section 4.8: the 14dof default, whose poles move with the speed). Both models are timed;
both give the mesh-force harmonics, then K_v through the same cycle reconstruction. The
script exits 1 unless both paths agree to a relative 1e-9; the speed-ups are printed
against their targets, never asserted. ``--quick``: 100 speeds.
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

from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics.analysis import GearPairAnalysis, RPM
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dense_reference import dense_harmonics_over  # noqa: E402, I100

TORQUE = 100.0
LIMIT = 1e-9
# Speed-up targets of the harmonic solution: with one decomposition for all speeds
# (docs/theory.md 9.5, about 18x measured), and with one per speed (the gyroscopic
# default): no slower than the loop.
TARGETS = {False: 18.0, True: 1.0}


def compare(dof_model, speeds):
    """Time both paths for ``dof_model``; return the timings, differences and K_v."""
    pair = GearPairAnalysis(dof_model=dof_model, warn=False)
    model = pair.model()
    force = float(pair.static_force(TORQUE))
    start = time.perf_counter()
    fast = GearPairAnalysis(pair.source_config, dof_model=dof_model,
                            warn=False).harmonics(speeds)
    t_fast = time.perf_counter() - start
    start = time.perf_counter()
    te, stiffness = dense_harmonics_over(model, pair.excitation, speeds)
    t_naive = time.perf_counter() - start
    coeff = te[:, None, :] + force * stiffness[:, None, :]
    start = time.perf_counter()
    kv_naive = rsp.cycle_extrema(coeff, force).max_abs[:, 0] / force
    t_cycle = time.perf_counter() - start
    coeff_fast = fast.coefficients([force])
    kv_fast = rsp.cycle_extrema(coeff_fast, force).max_abs[:, 0] / force
    diff_coeff = float(np.abs(coeff_fast - coeff).max() / np.abs(coeff).max())
    diff_kv = float(np.abs(kv_fast / kv_naive - 1.0).max())
    return (model.has_gyroscopics, pair.excitation.count, t_fast, t_naive, t_cycle, diff_coeff,
            diff_kv, kv_fast)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--quick', action='store_true', help='100 speeds')
    args = parser.parse_args(argv)
    count = 100 if args.quick else 2000
    # 5 rpm to 10,000 rpm: the dense matrix is singular at 0 (free rigid-body mode).
    speeds = np.linspace(5.0, 10000.0, count) * RPM
    ok = True
    for dof_model in ('14dof', '10dof'):
        gyro, harmonics, t_fast, t_naive, t_cycle, diff_coeff, diff_kv, kv = compare(
            dof_model, speeds)
        ratio = t_naive / t_fast
        target = TARGETS[gyro]
        print('{}: K_v at {} speeds x {} harmonics ({})'.format(
            dof_model, count, harmonics, 'gyroscopic: one decomposition per speed' if gyro
            else 'no gyroscopic terms: one decomposition for all speeds'))
        print('  harmonics, vectorised:                {:8.4f} s'.format(t_fast))
        print('  harmonics, dense loop ({:5d} solves):  {:8.4f} s'.format(
            count * harmonics, t_naive))
        print('  cycle reconstruction (shared by both): {:8.4f} s'.format(t_cycle))
        print('  speed-up of the harmonic solution {:.1f}x (target >= {:g}x: {}); end to '
              'end {:.1f}x'.format(ratio, target, 'met' if ratio >= target else 'NOT met',
                                   (t_naive + t_cycle) / (t_fast + t_cycle)))
        agree = diff_coeff <= LIMIT and diff_kv <= LIMIT
        print('  max relative difference: harmonics {:.2e}, K_v {:.2e} (limit {:g}): {}'
              .format(diff_coeff, diff_kv, LIMIT, 'agree' if agree else 'DIFFER'))
        print('  K_v range {:.4f} .. {:.4f}'.format(kv.min(), kv.max()))
        ok = ok and agree
    print('results agree with the dense reference' if ok else 'FAIL: results differ')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
