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
Benchmark: K_v at 2,000 speeds x 10 harmonics, vectorised against a naive dense loop.

Run as ``bash run.sh exec python test/benchmarks/bench_kv.py``. The vectorised path
diagonalises the first-order elastic system once (docs/theory.md section 7.3) and evaluates every
(speed, harmonic) pair as a sum over poles; the reference solves
``[-w^2 M + i w C + K_bar] x = F`` densely for each pair in a Python loop. Both give the
mesh-force harmonics, then K_v through the same cycle reconstruction; the script checks
that they agree to a relative 1e-9 and prints the speed-up.
"""

import math
import sys
import time
import warnings

from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics.analysis import GearPairAnalysis, RPM
import numpy as np

N_SPEEDS = 2000
TORQUE = 100.0


def naive_harmonics(model, excitation, speeds):
    """Mesh-force harmonics by one dense complex solve per (speed, harmonic)."""
    k_m, c_f = model.mesh_stiffness, model.mesh_force_damping
    delta = 1.0 / k_m
    te = np.zeros((len(speeds), excitation.count), dtype=complex)
    stiffness = np.zeros_like(te)
    z_p = model.config.pinion.teeth
    for i, speed in enumerate(speeds):
        for j, order in enumerate(excitation.orders):
            w = order * z_p * speed
            matrix = -w ** 2 * model.mass + 1j * w * model.damping + model.stiffness
            z = k_m + 1j * w * c_f
            # TE part and stiffness part (per newton of static force) as two right-hand
            # sides of one solve (theory 7.4).
            rhs = np.column_stack([model.h * (z * excitation.te[j]),
                                   -model.h * (excitation.stiffness[j] * k_m * delta)])
            x = model.h @ np.linalg.solve(matrix, rhs)
            te[i, j] = z * (x[0] - excitation.te[j])
            stiffness[i, j] = z * x[1] + excitation.stiffness[j] * k_m * delta
    return te, stiffness


def main():
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        pair = GearPairAnalysis()
    # 5 rpm to 10,000 rpm: the dense matrix is singular at 0 (free rigid-body mode).
    speeds = np.linspace(5.0, 10000.0, N_SPEEDS) * RPM
    model = pair.model()
    force = float(pair.static_force(TORQUE))

    start = time.perf_counter()
    # Includes building the diagonalised receptance (a fresh analysis, nothing cached).
    fast = GearPairAnalysis(pair.source_config, warn=False).harmonics(speeds)
    t_fast = time.perf_counter() - start
    kv_fast = rsp.cycle_extrema(fast.coefficients([force]), force).max_abs[:, 0] / force

    start = time.perf_counter()
    te, stiffness = naive_harmonics(model, pair.excitation, speeds)
    t_naive = time.perf_counter() - start
    coeff = te[:, None, :] + force * stiffness[:, None, :]
    start = time.perf_counter()
    kv_naive = rsp.cycle_extrema(coeff, force).max_abs[:, 0] / force
    t_cycle = time.perf_counter() - start

    coeff_fast = fast.coefficients([force])
    diff_coeff = np.abs(coeff_fast - coeff).max() / np.abs(coeff).max()
    diff_kv = np.abs(kv_fast / kv_naive - 1.0).max()
    print('K_v at {} speeds x {} harmonics ({}, {} damping)'.format(
        N_SPEEDS, pair.excitation.count, pair.dof_model, pair.damping_model))
    print('  harmonics, vectorised (one eigen-decomposition): {:8.4f} s'.format(t_fast))
    print('  harmonics, naive dense loop ({} solves):      {:8.4f} s'.format(
        N_SPEEDS * pair.excitation.count, t_naive))
    print('  cycle reconstruction and K_v (shared by both):   {:8.4f} s'.format(t_cycle))
    print('  speed-up of the harmonic solution: {:.0f}x; end to end: {:.1f}x'.format(
        t_naive / t_fast, (t_naive + t_cycle) / (t_fast + t_cycle)))
    print('  max relative difference: harmonics {:.2e}, K_v {:.2e} (limit 1e-9)'.format(
        diff_coeff, diff_kv))
    print('  K_v range {:.4f} .. {:.4f}'.format(kv_fast.min(), kv_fast.max()))
    ok = diff_coeff <= 1e-9 and diff_kv <= 1e-9 and math.isfinite(t_naive / t_fast)
    print('PASS' if ok else 'FAIL')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
