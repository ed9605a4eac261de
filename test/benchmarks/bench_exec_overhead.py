"""
Benchmark: set-up overhead of ``bash run.sh exec CMD`` when nothing changed.

Run as ``python3 test/benchmarks/bench_exec_overhead.py [--rounds 10] [--quick]`` from the
repository (the environment must exist: run ``bash run.sh exec true`` once first).
Alternates ``bash run.sh exec true`` with the bare command (``bash -c true``), each a whole
process from start to exit, and prints the median overhead; the target is under 1 s (the
difference of two medians measured in the same run, printed, never asserted).
``--quick``: 3 rounds.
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
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _seconds(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--rounds', type=int, default=10)
    parser.add_argument('--quick', action='store_true', help='3 rounds')
    args = parser.parse_args(argv)
    rounds = 3 if args.quick else args.rounds
    _seconds(['bash', 'run.sh', 'exec', 'true'])  # installs if anything changed
    wrapped, bare = [], []
    for _ in range(rounds):
        wrapped.append(_seconds(['bash', 'run.sh', 'exec', 'true']))
        bare.append(_seconds(['bash', '-c', 'true']))
    overhead = statistics.median(wrapped) - statistics.median(bare)
    print(f'run.sh exec true: median {statistics.median(wrapped):.3f} s, bare '
          f'{statistics.median(bare):.3f} s; set-up overhead {overhead:.3f} s '
          f'(target < 1 s: {"met" if overhead < 1.0 else "not met"})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
