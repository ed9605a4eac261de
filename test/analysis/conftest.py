"""
Fixtures of the analysis tests: ``calibrate`` of the two rig bags, run once for the session.

The run tracks both bags, identifies their resonances and calibrates the pair: the costliest
computation of these tests, which several of them check from different sides (the printed
and written results of the command, the library's tracking of each bag, the calibration
itself). They share the one run; their module or test carries ``groups.rig_calibration``
so that one xdist worker makes it.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import contextlib
import io
from types import SimpleNamespace

from hypoid_testing.env import REPO_ROOT
import pytest

RUNUP = str(REPO_ROOT / 'bags' / 'rig_runup.mcap')
COASTDOWN = str(REPO_ROOT / 'bags' / 'rig_coastdown.mcap')


@pytest.fixture(scope='session')
def rig_calibration(tmp_path_factory):
    """
    Run ``calibrate RUNUP COASTDOWN --output-dir DIR`` once; return what it gave.

    ``status``, ``out`` (its standard output), ``directory``, and ``found``: the
    BagCalibration the command computed (its ``runs``: each bag's VibrationResult, in the
    order given; its ``calibration``). The command's call of ``calibrate_bags`` is checked
    to be the library call the tests would make themselves: the bundled pair, the default
    vibration job (required) and speed source, no transfer gain, the default tracking.
    """
    from hypoid_ros.analysis import bag_calibration
    from hypoid_ros.analysis.vibration_inputs import SpeedSource
    from hypoid_ros.analysis.vibration_run import tracking_settings_for, VibrationJob
    from hypoid_ros.cli import calibrate
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.vibration.settings import TrackingSettings
    calls = []
    real = bag_calibration.calibrate_bags

    def recorded(*args):
        calls.append((args, real(*args)))
        return calls[-1][1]

    directory = tmp_path_factory.mktemp('rig_calibration')
    out = io.StringIO()
    with pytest.MonkeyPatch.context() as patch, contextlib.redirect_stdout(out):
        patch.setattr(bag_calibration, 'calibrate_bags', recorded)
        status = calibrate.main([RUNUP, COASTDOWN, '--output-dir', str(directory)])
    ((args, found),) = calls
    job = VibrationJob(required=True)
    assert args == ([RUNUP, COASTDOWN], load_gear_pair(), job, SpeedSource(), None), args
    analysis = GearPairAnalysis(load_gear_pair(), warn=False)
    assert tracking_settings_for(job, analysis) == TrackingSettings(
        pinion_teeth=analysis.pinion_teeth)
    return SimpleNamespace(status=status, out=out.getvalue(), directory=directory,
                           found=found)
