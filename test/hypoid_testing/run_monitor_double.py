"""Run the monitor node with the analytic surface double (``python -m`` this module)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import sys

from hypoid_ros.cli.monitor import run
from hypoid_testing.surface_double import SdofSurface

# How often the recorder tries again to open a file it could not (McapRecorder's 2 s by
# default): a test of the retries waits for a few of them.
RETRY_ENV = 'HYPOID_TEST_RECORDER_RETRY_S'
# A pinion speed [rad/s] whose surface query raises: a test of a failure in the judging.
FAILING_SPEED_ENV = 'HYPOID_TEST_FAILING_SPEED'


class FailingAt(SdofSurface):
    """The surface double, whose query at one speed raises RuntimeError."""

    def __init__(self, speed_rad_s: float):
        super().__init__()
        self.failing_speed_rad_s = speed_rad_s

    def query(self, speed_rad_s, torque_n_m):
        if speed_rad_s == self.failing_speed_rad_s:
            raise RuntimeError(f'surface query failed at {speed_rad_s} rad/s')
        return super().query(speed_rad_s, torque_n_m)


if __name__ == '__main__':
    if os.environ.get(RETRY_ENV):
        from hypoid_ros.ros.mcap_recorder import McapRecorder
        McapRecorder.retry_period_s = float(os.environ[RETRY_ENV])
    failing = os.environ.get(FAILING_SPEED_ENV)
    surface = SdofSurface() if not failing else FailingAt(float(failing))
    sys.exit(run(sys.argv, surface=surface))
