"""
A signal at any moment of the monitor's start-up ends it with exit 0 and no traceback.

As ``ros2 launch`` stops a node: SIGINT, then SIGTERM if it still runs 5 s later. The
moments are spread over the start-up (imports, rclpy, surface and rating, first spin) with
a fixed seed; the executable is the installed console script, as ``ros2 run`` starts it.
They count from the moment the package's code runs (its handlers show in the process's
caught signals): before that the interpreter itself is starting, and a SIGINT then meets
CPython's own start-up (a fatal error in its site import on a busy machine), which no
package reaches. The start-up's length is the machine's of the moment: the first run is
stopped once its node is up, and the moments of the others are spread over that length
and a little past it (at most over 3.8 s), so that they fall into the start-up on a fast
machine too (fixed moments up to 3.8 s spent most of the runs on a node long up there).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from concurrent.futures import ThreadPoolExecutor
import os
import random
import signal
import subprocess
import sys
import time

from hypoid_testing.env import ros_env
import pytest

pytestmark = pytest.mark.process

RUNS = 20


def _stop_as_launch_does(proc):
    proc.send_signal(signal.SIGINT)
    return _finish_as_launch_does(proc)


def _finish_as_launch_does(proc):
    """After launch's SIGINT: SIGTERM if still running 5 s later; return the output."""
    try:
        return proc.communicate(timeout=5.0)[0]
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGTERM)
    try:
        return proc.communicate(timeout=60.0)[0]
    finally:
        if proc.poll() is None:
            proc.kill()


def _wait_until_the_package_runs(proc, timeout_s=60.0):
    """Wait until ``proc`` catches SIGTERM: the console script's main() has begun."""
    bit = 1 << (signal.SIGTERM - 1)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        try:
            with open(f'/proc/{proc.pid}/status', encoding='ascii') as status:
                caught = next(line for line in status if line.startswith('SigCgt:'))
        except (OSError, StopIteration):
            caught = 'SigCgt: 0'
        if int(caught.split()[1], 16) & bit:
            return
        time.sleep(0.002)


def _start(script, tmp_path, k):
    """Start the monitor (run ``k``); return it once the package's code runs."""
    proc = subprocess.Popen(
        [script, '--ros-args', '-r', f'__ns:=/startup_{os.getpid()}_{k}',
         '-p', 'mcap_enabled:=false', '-p', f'damage_state_directory:={tmp_path / str(k)}'],
        env=ros_env(RCUTILS_LOGGING_BUFFERED_STREAM='0'), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    _wait_until_the_package_runs(proc)
    return proc


def _read_until_up(proc):
    """Read the node's output up to its 'monitoring ...' line (it is up); return it."""
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if ': monitoring ' in line:
            return ''.join(lines)
    raise AssertionError('the node did not come up:\n' + ''.join(lines))


def _check_stopped(proc, moment, out):
    assert proc.returncode == 0, (moment, out)
    assert 'Traceback' not in out and 'KeyboardInterrupt' not in out, (moment, out)
    assert 'Failed to publish log message to rosout' not in out, (moment, out)


def test_signals_at_random_moments_of_start_up_exit_0_without_a_traceback(tmp_path):
    script = os.path.join(os.path.dirname(sys.executable), 'monitor')
    proc = _start(script, tmp_path, 0)
    began = time.monotonic()
    head = _read_until_up(proc)
    startup_s = time.monotonic() - began
    _check_stopped(proc, startup_s, head + _stop_as_launch_does(proc))
    # The other runs' moments: evenly over 1.2 times the start-up, in a shuffled order; on
    # a slow machine over at most the 3.8 s that fixed moments (0.2 s apart) covered.
    span_s = min(1.2 * startup_s, 0.2 * (RUNS - 1))
    moments = random.Random(20).sample(
        [span_s * k / (RUNS - 1) for k in range(RUNS - 1)], RUNS - 1)
    # Each run's exit is awaited on a thread of its own while the next one starts (its
    # moment counts from its own start): the runs' exits overlap, not their start-ups.
    with ThreadPoolExecutor(max_workers=4) as pool:
        stopping = []
        for k, moment in enumerate(moments, start=1):
            proc = _start(script, tmp_path, k)
            time.sleep(moment)
            proc.send_signal(signal.SIGINT)
            stopping.append((moment, proc, pool.submit(_finish_as_launch_does, proc)))
        outcomes = [(round(startup_s, 1), 0)]
        for moment, proc, out in stopping:
            _check_stopped(proc, moment, out.result())
            outcomes.append((round(moment, 1), proc.returncode))
    assert len(outcomes) == RUNS


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_after_the_node_stopped_ends_the_exit_with_its_code(signum):
    """
    The interpreter's teardown after the node stopped may outlast launch's 5 s.

    A second signal then ends the process at once with the node's exit code, not -15 or a
    KeyboardInterrupt: here the teardown is a sleep, the code 0 (and 1, a failed save).
    """
    for code in (0, 1):
        script = ('import os, signal, time\n'
                  'from hypoid_ros.cli import monitor\n'
                  f'monitor.exit_on_signal({code})\n'
                  'print("stopped", flush=True)\n'
                  f'os.kill(os.getpid(), {int(signum)})\n'
                  'time.sleep(60)\n')
        proc = subprocess.run([sys.executable, '-c', script], env=ros_env(),
                              capture_output=True, text=True, timeout=60)
        assert proc.returncode == code, proc.stderr
        assert proc.stdout == 'stopped\n' and 'Traceback' not in proc.stderr
