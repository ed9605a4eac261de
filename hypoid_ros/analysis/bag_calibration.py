"""
The gear pair calibrated from recorded runs: bags in, calibrated gear pair file out.

Each bag (a run-up, a coast-down) is order-tracked and its resonances identified as
``analyze`` does (:mod:`hypoid_ros.analysis.vibration_run`); the gear resonances of all
bags calibrate the model (:func:`hypoid_ros.vibration.calibration.calibrate`, the housing
gain estimated from the runs' order amplitudes through the calibrated model), the
transfer-path ones give the housing mode. :func:`build_calibrated_surface` builds the
response surface of the calibrated file where the monitor looks for it.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import os
from typing import Tuple

from hypoid_ros.analysis.errors import AnalyzeError
from hypoid_ros.analysis.vibration_run import bag_vibration, VibrationResult
from hypoid_ros.vibration.records import SOURCE_GEAR
import numpy as np


@dataclass(frozen=True, eq=False)
class BagCalibration:
    """The runs' vibration (one VibrationResult per bag) and the calibration they gave."""

    runs: Tuple[VibrationResult, ...]
    calibration: object       # hypoid_ros.vibration.calibration.Calibration


def run_torques(runs) -> dict:
    """Return {flank: the median |pinion torque| of its revolution blocks} over the runs."""
    torques = {}
    for flank in {f for run in runs for f in run.flanks}:
        values = [abs(item.torque_n_m) for run in runs for item in run.amplitudes
                  if item.flank == flank]
        torques[flank] = float(np.median(values))
    return torques


def calibrate_bags(paths, config, job, speed, transfer_gain=None) -> BagCalibration:
    """
    Track and identify the housing vibration of each bag and calibrate ``config`` to it.

    ``config``: the nominal GearPairConfig; ``job``: the VibrationJob (topic, axis, tracker
    settings); ``speed``: the SpeedSource of the bags; ``transfer_gain``: the housing gain
    when known from elsewhere (the TE scale is then fitted too). AnalyzeError when no bag
    shows a gear resonance (nothing to calibrate to).
    """
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    from hypoid_ros.vibration.calibration import calibrate
    analysis = GearPairAnalysis(config, warn=False)
    runs = tuple(bag_vibration(path, job, speed, analysis) for path in paths)
    resonances = [item for run in runs for item in run.resonances]
    if not any(item.source == SOURCE_GEAR for item in resonances):
        raise AnalyzeError('{}: no resonance of a gear-pair mode identified; nothing to '
                           'calibrate to'.format(', '.join(paths)))
    amplitudes = [item for run in runs for item in run.amplitudes]
    calibration = calibrate(config, resonances, transfer_gain=transfer_gain,
                            torques_n_m=run_torques(runs),
                            order_amplitudes=None if transfer_gain is not None
                            else amplitudes)
    return BagCalibration(runs, calibration)


def build_calibrated_surface(gear_pair_path: str, progress=None) -> str:
    """Build and store the response surface of a gear pair file; return the surface path."""
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface import store
    from hypoid_ros.surface.location import surface_files
    from hypoid_ros.surface.options import load_surface_options
    files = surface_files(os.fspath(gear_pair_path), '', '')
    surface = store.build_for(load_gear_pair(files.gear_pair_path),
                              load_surface_options(files.options_path), progress=progress)
    store.save_surface(surface, files.surface_path)
    return files.surface_path
