"""
The monitor's last log lines at an exit by signal, and its exit code.

rclpy's signal handler shuts the context down; what the node logs after that (the saved
damage state) cannot reach /rosout, and rcl prints "Failed to publish log message to
rosout" for each such line. The node finishes while its context is valid instead.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import signal
import subprocess
import sys
import threading

from hypoid_testing.env import ros_env
from hypoid_testing.waiting import wait_for
import pytest

pytestmark = pytest.mark.process

ASSET = 'exit_log'
START_LINE = 'monitoring '


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP],
                         ids=lambda sig: sig.name)
def test_exit_by_signal_logs_nothing_after_the_context_is_gone(tmp_path, sig):
    cmd = [sys.executable, '-m', 'hypoid_testing.run_monitor_double', '--ros-args',
           '-r', f'__ns:=/exit_log_{os.getpid()}_{sig.name.lower()}',
           '-p', 'mcap_enabled:=false', '-p', f'damage_state_directory:={tmp_path}',
           '-p', f'asset_id:={ASSET}']
    proc = subprocess.Popen(cmd, env=ros_env(RCUTILS_LOGGING_BUFFERED_STREAM='0'),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines = []
    # extend() appends line by line as the process writes them.
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    try:
        # Generous guards against a hang, not timing assertions.
        assert wait_for(lambda: any(START_LINE in line for line in lines), 120), lines
        proc.send_signal(sig)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    reader.join(10)
    out = ''.join(lines)
    assert proc.returncode == 0, out
    assert 'Failed to publish log message to rosout' not in out, out
    # The final lines are still logged, once each.
    assert out.count('fatigue damage state saved to') == 1, out
    assert 'Traceback' not in out, out
