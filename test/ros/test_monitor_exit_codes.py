"""
The monitor executable maps how its process ended to the exit code (README, "Exit codes").

The node's process (hypoid_ros.ros.monitor_process.serve) raises the refusals and returns
an Outcome; hypoid_ros.cli.monitor.run turns each into its code and at most one line.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import signal

from hypoid_ros.cli import monitor
from hypoid_ros.monitor.config import ConfigError
from hypoid_ros.ros import monitor_process, ros_args
from hypoid_ros.ros.monitor_startup import StartupError
import pytest
from rclpy.exceptions import ParameterException

pytestmark = pytest.mark.unit


def _serving(result):
    def serve(args=None, *, surface=None, received=None):
        if isinstance(result, BaseException):
            raise result
        return result
    return serve


@pytest.mark.parametrize('result, code, line', [
    (monitor_process.Outcome(), 0, None),
    (monitor_process.Outcome(damage_not_saved=True), 1, None),
    (monitor_process.Outcome(stopped_early=signal.SIGTERM), 0,
     'monitor: SIGTERM during start-up: stopped before the node started'),
    (ros_args.RosArgsError("Couldn't parse remap rule: '-r a'"), 2,
     "monitor: --ros-args: Couldn't parse remap rule: '-r a'"),
    (ConfigError('kv_warn', 0.5, 'a value in [1, 10]'), 2, None),
    (StartupError('no surface file'), 1, None),
    (ParameterException('Invalid parameter value', 'use_sim_time'), 2,
     'monitor: --ros-args: Invalid parameter value: use_sim_time'),
])
def test_each_ending_has_its_exit_code(monkeypatch, capsys, result, code, line):
    monkeypatch.setattr(monitor_process, 'serve', _serving(result))
    assert monitor.run([]) == code
    err = capsys.readouterr().err.strip().splitlines()
    if line is None:
        # Start-up failures are the node's fatal log line (logged before rclpy shuts down).
        assert err == []
    else:
        assert len(err) == 1 and err[0].startswith(line), err
