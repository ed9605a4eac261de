"""
What the monitor node does with a housing accelerometer: inputs, order tracking, comparison.

Declared like NodeConfig (field metadata become the parameter descriptors, validated with
errors naming the field); no rclpy, so a params file reads into it offline too. Every
field is read-only: the subscriptions and the tracker are made once at start-up.
The tracker's own settings (hypoid_ros.vibration.settings.TrackingSettings) are
parameters too, one ``vibration_tracking.<field>`` per field (their descriptions, ranges
and defaults are the settings' own); :func:`tracking_settings` builds them and names the
node's parameter when one is refused.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, fields
from typing import Any, Mapping, Tuple

from hypoid_ros.bagio.vibration_cdr import AXES
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.monitor.config import config_param, ValidatedConfig
from hypoid_ros.vibration.settings import TrackingSettings

# The node's parameters of the tracker's settings: ``vibration_tracking.<field>`` for
# every TrackingSettings field but the pinion's teeth, which come from the gear pair.
TRACKING_PREFIX = 'vibration_tracking.'
NOT_PARAMETERS = ('pinion_teeth',)


@dataclass(frozen=True)
class VibrationConfig(ValidatedConfig):
    """The node's housing-vibration input and its comparison with the model."""

    vibration_enabled: bool = config_param(
        False, 'Order-track a housing accelerometer against the pinion speed and compare the '
        "mesh orders with the model's prediction (README, Housing vibration)",
        read_only=True)
    vibration_topic: str = config_param(
        'housing_vibration', 'Topic of the accelerometer blocks (sensor_msgs/LaserScan: '
        'header.stamp the first sample, time_increment 1/rate, ranges the accelerations '
        '[m/s^2], range_max the measuring range); empty: none', read_only=True)
    imu_topic: str = config_param(
        '', 'Topic of an IMU taken as the accelerometer (sensor_msgs/Imu, one sample per '
        'message); empty: none', read_only=True)
    imu_axis: str = config_param(
        'x', 'Axis of linear_acceleration of imu_topic that is the housing acceleration',
        read_only=True, choices=AXES)
    imu_sample_rate_hz: float = config_param(
        1000.0, 'Sample rate [Hz] of imu_topic; orders above the trusted share of its '
        'Nyquist frequency (vibration_tracking.antialias_fraction) are unobservable and '
        'never published', low=10.0, high=10000.0, read_only=True)
    vibration_cut_bin_rpm: float = config_param(
        20.0, 'Width [rpm] of the speed bins of the running order cut in which resonances are '
        'looked for', low=1.0, high=1000.0, read_only=True)
    vibration_transfer_path: str = config_param(
        '', 'HousingPath YAML written by the calibration (bearing force to housing '
        'acceleration); empty: no predicted amplitudes, the comparison of amplitudes off '
        '(said on /diagnostics)', read_only=True)
    vibration_warn_ratio: float = config_param(
        2.0, 'WARN when a measured mesh-order amplitude exceeds this multiple of the '
        "model's prediction at band_statistic (the axle does not behave like its model)",
        low=1.0, high=1000.0, read_only=True)

    def _check_relations(self) -> None:
        if self.vibration_enabled and not (self.vibration_topic or self.imu_topic):
            raise ConfigError('vibration_topic', self.vibration_topic,
                              'a topic (or imu_topic) while vibration_enabled is true')


def tracking_fields():
    """Return the TrackingSettings fields that are node parameters (TRACKING_PREFIX + name)."""
    return tuple(f for f in fields(TrackingSettings) if f.name not in NOT_PARAMETERS)


def _renamed(exc: ConfigError) -> ConfigError:
    """Return ``exc`` naming the node's parameter of a TrackingSettings field."""
    field = exc.field if exc.field in NOT_PARAMETERS or exc.field.startswith(
        TRACKING_PREFIX) else TRACKING_PREFIX + exc.field
    return ConfigError(field, exc.value, exc.accepted)


def with_pinion_teeth(settings: TrackingSettings, pinion_teeth: int) -> TrackingSettings:
    """
    Return ``settings`` for a pinion of ``pinion_teeth`` teeth (the gear pair's).

    :raises ConfigError: a relation breaks with these teeth (e.g. too few samples per
        revolution for the top order); the error names the node's parameter.
    """
    try:
        return settings.with_values(pinion_teeth=int(pinion_teeth))
    except ConfigError as exc:
        raise _renamed(exc) from None


def tracking_settings(values: Mapping[str, Any], pinion_teeth: int) -> TrackingSettings:
    """
    Return the TrackingSettings of parameter ``values`` for a pinion of ``pinion_teeth``.

    ``values`` maps parameter names (``vibration_tracking.<field>``; others are ignored)
    to values, as a params file gives them; a field not given keeps its default.

    :raises ConfigError: a value is refused; the error names the node's parameter.
    """
    given = {name[len(TRACKING_PREFIX):]: value for name, value in values.items()
             if name.startswith(TRACKING_PREFIX)}
    unknown = sorted(set(given) - {f.name for f in tracking_fields()})
    if unknown:
        raise ConfigError(TRACKING_PREFIX + unknown[0], given[unknown[0]],
                          'a TrackingSettings field (unknown field)')
    try:
        return TrackingSettings.from_mapping({**given, 'pinion_teeth': int(pinion_teeth)})
    except ConfigError as exc:
        raise _renamed(exc) from None


def vibration_parameter_names() -> Tuple[str, ...]:
    """Return every parameter name of the housing vibration (for the unknown-key check)."""
    return tuple(f.name for f in fields(VibrationConfig)) + tuple(
        TRACKING_PREFIX + f.name for f in tracking_fields())
