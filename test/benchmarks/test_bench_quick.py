"""
Every benchmark of this folder runs to the end in its quick mode, from a fresh process.

Each ``bench_*.py`` is started with ``--quick`` (a small problem) as a child process, as it
is run by hand. A benchmark exits 1 when its results disagree with the reference it measures
against (e.g. K_v of the vectorised path and of the dense loop to 1e-9, the new MCAP reader's
messages and the mcap library's, the monitor's answers and the surface's K_v), so exit 0 is
that agreement. Speed ratios and targets are printed, never asserted: no wall-clock check.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from pathlib import Path
import subprocess
import sys

from hypoid_testing.env import ros_env
import pytest

pytestmark = pytest.mark.benchmark

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BENCHMARKS = sorted(p.name for p in HERE.glob('bench_*.py'))
# The sentence each prints when its results agree with its reference (exit 0 says it too).
AGREEMENT = {
    'bench_analyze.py': 'results agree',
    'bench_blas_threads.py': ': agree',
    'bench_executor_holds.py': 'answers as expected',
    'bench_fleet.py': 'fleet rows the same',
    'bench_harmonic_balance.py': 'results agree',
    'bench_input_rate.py': 'counts consistent',
    'bench_kv.py': 'results agree with the dense reference',
    'bench_monitor_latency.py': 'answers as expected',
    'bench_reader.py': "equal to the mcap reader's",
    'bench_recorder.py': 'every file holds the same messages',
    'bench_startup.py': 'answers as expected',
    'bench_surface.py': ': agree',
    'bench_surface_accuracy.py': 'status and contact values agree',
    'bench_surface_bounds.py': ': agree',
    'bench_vibration_node.py': 'counts consistent',
}


def test_every_benchmark_is_listed():
    # A new benchmark runs here too: the parametrised test below takes the folder's files.
    assert len(BENCHMARKS) >= 13 and set(AGREEMENT) <= set(BENCHMARKS)


@pytest.mark.parametrize('name', BENCHMARKS)
def test_quick_mode_runs_to_the_end(name):
    proc = subprocess.run([sys.executable, str(HERE / name), '--quick'], cwd=ROOT,
                          env=ros_env(), capture_output=True, text=True, timeout=600)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output
    assert 'FAIL' not in proc.stdout and 'Traceback' not in proc.stderr, output
    assert AGREEMENT.get(name, '') in proc.stdout, output
