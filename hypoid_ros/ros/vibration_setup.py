"""
Start-up of the node's housing vibration: its parameters, the tracker and the model it is held to.

The parameters are VibrationConfig's and the tracker's own (``vibration_tracking.<field>``
of TrackingSettings, hypoid_ros/params/vibration_config.py); the pinion's teeth (the mesh
order) are the surface's. With ``vibration_transfer_path`` the measured amplitudes are
compared with OrderPrediction (hypoid_ros/vibration/prediction.py) of the node's gear
pair at its ``band_statistic``; resonances are matched to the surface's critical speeds
with the monitor's band figures (what makes a band dangerous, or safe).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.params.vibration_config import (
    NOT_PARAMETERS, TRACKING_PREFIX, VibrationConfig, with_pinion_teeth)
from hypoid_ros.ros.parameters import declare_config
from hypoid_ros.vibration.housing_path_file import load_housing_path
from hypoid_ros.vibration.live import LiveVibration
from hypoid_ros.vibration.settings import TrackingSettings


def declare_vibration(node, pinion_teeth: int):
    """
    Declare the vibration parameters on ``node``; return (VibrationConfig, TrackingSettings).

    :raises ConfigError: a value is refused (the message names the parameter).
    """
    config = declare_config(node, VibrationConfig)
    settings = declare_config(node, TrackingSettings, TRACKING_PREFIX, NOT_PARAMETERS)
    return config, with_pinion_teeth(settings, pinion_teeth)


def pinion_teeth_of(surface, node_config) -> int:
    """Return the pinion's teeth: the surface's, else the configured gear pair's."""
    teeth = getattr(surface, 'pinion_teeth', None)
    if teeth:
        return int(teeth)
    from hypoid_ros.dynamics.config import load_gear_pair
    return int(load_gear_pair(node_config.gear_pair_path or None).pinion.teeth)


def order_prediction(config: VibrationConfig, node_config, band_statistic: str,
                     mesh_harmonics: int):
    """
    Return (OrderPrediction, HousingPath) of ``vibration_transfer_path``, or (None, None).

    :raises ConfigError: the file cannot be read or is no housing path.
    """
    if not config.vibration_transfer_path:
        return None, None
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.vibration.prediction import OrderPrediction
    try:
        path = load_housing_path(config.vibration_transfer_path)
    except (OSError, ConfigError) as exc:
        raise ConfigError('vibration_transfer_path', config.vibration_transfer_path,
                          f'a readable housing path file ({exc})') from None
    analysis = GearPairAnalysis(load_gear_pair(node_config.gear_pair_path or None))
    return OrderPrediction(analysis, path, band_statistic,
                           mesh_harmonics=mesh_harmonics), path


def live_vibration(node, config: VibrationConfig, settings: TrackingSettings) -> LiveVibration:
    """Return the LiveVibration of the node: tracker, prediction, critical speeds, limits."""
    from hypoid_ros.vibration.resonance import identify_resonances
    from hypoid_ros.vibration.tracking import OrderTracker
    prediction, path = order_prediction(config, node.node_config,
                                        node.monitor_config.band_statistic,
                                        settings.mesh_harmonics)
    return LiveVibration(
        OrderTracker(settings), settings.pinion_teeth, settings.mesh_harmonics,
        cut_bin_rpm=config.vibration_cut_bin_rpm, warn_ratio=config.vibration_warn_ratio,
        prediction=prediction, path=path, criticals=node.core.index.criticals,
        limits=node.core.limits, identify=identify_resonances)
