"""
The monitor process and its damage state file: one process per asset, no silent loss.

An asset id with a space names a safe file and is kept as given; a second monitor on an
asset whose state a running monitor holds is refused with one line (exit 1); a final save
that fails makes the exit code 1.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import os
import shutil
import signal
import subprocess
import sys
import threading

from hypoid_ros.durability.state import state_path
from hypoid_testing.env import ros_env
from hypoid_testing.waiting import wait_for
import pytest

pytestmark = pytest.mark.process

ASSET = 'axle 1'


class Monitor:
    """A monitor process with the analytic surface double; its output lines collected."""

    def __init__(self, state_dir, namespace):
        cmd = [sys.executable, '-m', 'hypoid_testing.run_monitor_double', '--ros-args',
               '-r', f'__ns:={namespace}', '-p', 'mcap_enabled:=false',
               '-p', f'damage_state_directory:={state_dir}', '-p', f'asset_id:={ASSET}']
        self.proc = subprocess.Popen(cmd, env=ros_env(RCUTILS_LOGGING_BUFFERED_STREAM='0'),
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True)
        self.lines = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.lines.append(line.rstrip('\n'))

    def saw(self, text):
        return any(text in line for line in self.lines)

    def stop(self):
        """SIGINT, as ``ros2 launch`` sends it; return the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            code = self.proc.wait(timeout=60)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
        self._reader.join(timeout=10)
        return code


def test_a_second_monitor_on_a_held_asset_is_refused(tmp_path):
    first = Monitor(tmp_path, f'/held_{os.getpid()}_a')
    try:
        assert wait_for(lambda: first.saw(f'fatigue damage of {ASSET}:'), 120), first.lines
        second = Monitor(tmp_path, f'/held_{os.getpid()}_b')
        assert second.proc.wait(timeout=120) == 1
        second._reader.join(timeout=10)
        refusals = [line for line in second.lines if 'held by another running process' in line]
        assert len(refusals) == 1 and f'(pid {first.proc.pid})' in refusals[0], second.lines
        assert not any('Traceback' in line for line in second.lines), second.lines
    finally:
        code = first.stop()
    assert code == 0, first.lines
    # The id is kept as given; the file name is derived from it.
    path = state_path(str(tmp_path), ASSET)
    assert os.path.basename(path) == 'axle%201.durability.json'
    with open(path, encoding='utf-8') as stream:
        assert json.load(stream)['asset_id'] == ASSET


def test_a_final_save_that_fails_is_exit_1(tmp_path):
    state_dir = tmp_path / 'state'
    monitor = Monitor(state_dir, f'/unsaved_{os.getpid()}')
    try:
        assert wait_for(lambda: monitor.saw(f'fatigue damage of {ASSET}:'), 120), monitor.lines
        # The folder becomes a file: no save can succeed any more.
        shutil.rmtree(state_dir)
        state_dir.write_text('not a folder')
    finally:
        code = monitor.stop()
    assert code == 1, monitor.lines
    assert monitor.saw('fatigue damage state not saved'), monitor.lines
