"""
Benchmark: the model's work with one BLAS thread (the package default) against BLAS's own.

Run as ``bash run.sh exec python test/benchmarks/bench_blas_threads.py [--rounds 3]
[--quick]``. Each round times the 2dof jump sweep of the nonlinear validation (hundreds of
small solves) in a fresh process twice, start to exit: with ``OPENBLAS_NUM_THREADS=1``
(what ``import hypoid_ros`` sets when the user has not) and with it set to the number of
CPUs (OpenBLAS's default). Prints both medians and their ratio (README: 11x on the busy
2-core development machine; the target is that one thread is not slower, ratio >= 1); run
it on an idle and on a busy machine (e.g. one core kept busy by ``python3 -c 'while True:
pass'``): the spin-waiting BLAS threads cost most when the cores are taken. Both thread
counts must give the same sweep (F_max at every speed, both directions, to 1e-9
relative; exit 1 otherwise). ``--quick``: one round, every 25th speed of the sweep.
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
import json
import os
import statistics
import subprocess
import sys
import time

WORK = """
import json, sys
from hypoid_ros.validation import nonlinear as nv
if sys.argv[1] == 'quick':
    nv.JUMP_SPEEDS_RPM = nv.JUMP_SPEEDS_RPM[::25]
sweep = nv.jump_sweeps()
print(json.dumps([s.force_max_n for s in sweep.up + sweep.down]))
"""
LIMIT = 1e-9


def _run(threads, quick):
    """Return (seconds, F_max list) of the sweep in a fresh process with ``threads``."""
    env = dict(os.environ)
    for name in ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS'):
        env[name] = str(threads)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, '-c', WORK, 'quick' if quick else 'full'],
                          env=env, check=True, capture_output=True, text=True)
    return time.perf_counter() - t0, json.loads(proc.stdout.splitlines()[-1])


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--quick', action='store_true', help='one round, fewer speeds')
    args = parser.parse_args(argv)
    rounds = 1 if args.quick else args.rounds
    cpus = os.cpu_count() or 1
    one, many = [], []
    worst = 0.0
    for _ in range(rounds):
        t_one, f_one = _run(1, args.quick)
        t_many, f_many = _run(cpus, args.quick)
        one.append(t_one)
        many.append(t_many)
        worst = max([worst] + [abs(a / b - 1.0) for a, b in zip(f_one, f_many)])
        same_length = len(f_one) == len(f_many) > 0
    ratio = statistics.median(many) / statistics.median(one)
    print(f'jump sweep, {rounds} rounds, load {os.getloadavg()[0]:.1f}: 1 BLAS thread '
          f'median {statistics.median(one):.2f} s, {cpus} threads median '
          f'{statistics.median(many):.2f} s; ratio {ratio:.1f}x (target >= 1: '
          f'{"met" if ratio >= 1.0 else "NOT met"})')
    agree = same_length and worst <= LIMIT
    print(f'F_max of {len(f_one)} sweep points, 1 against {cpus} threads: worst relative '
          f'difference {worst:.1e} (limit {LIMIT:g}): {"agree" if agree else "DIFFER"}')
    return 0 if agree else 1


if __name__ == '__main__':
    sys.exit(main())
