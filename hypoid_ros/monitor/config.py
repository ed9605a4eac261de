"""
Monitor configuration: typed, frozen, validated once, shared by the node and offline analysis.

Every field carries its description, unit, accepted range and whether it may change at run
time in the dataclass field metadata. The node turns that metadata into ROS parameter
descriptors (hypoid_ros/ros/parameters.py; the node's own fields are in
hypoid_ros/params/node_config.py, declared with :func:`config_param`); offline analysis builds
the same objects from a mapping (``from_mapping``). Validation errors name the field, the
value and the accepted range.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, field, fields, replace
import math
from typing import Any, Mapping, Optional, Tuple

from hypoid_ros.common.errors import ConfigError

SPEED_UNIT_RAD_S = 'rad_s'
SPEED_UNIT_RPM = 'rpm'
# The value of a K_v threshold (kv_warn, kv_error) that turns it off; of a safety-factor
# minimum or of the amplitude limit that turns that criterion off.
KV_OFF = 0.0
CRITERION_OFF = 0.0


def config_param(default: Any, description: str, *, low: Optional[float] = None,
                 high: Optional[float] = None, read_only: bool = False,
                 choices: Optional[Tuple[str, ...]] = None,
                 subset_of: Optional[Tuple[str, ...]] = None):
    """Declare a config field with what a parameter descriptor and the validation need."""
    metadata = {
        'description': description,
        'low': low,
        'high': high,
        'read_only': read_only,
        'choices': choices,
        'subset_of': subset_of,
    }
    if isinstance(default, (list, tuple)):
        return field(default=tuple(default), metadata=metadata)
    return field(default=default, metadata=metadata)


def _check_field(obj: Any, f) -> None:
    value = getattr(obj, f.name)
    meta = f.metadata
    expected = type(f.default)
    if expected is float and isinstance(value, int) and not isinstance(value, bool):
        # A YAML or mapping value written as 2 means 2.0; accept it as the float it is.
        value = float(value)
        object.__setattr__(obj, f.name, value)
    if expected is tuple:
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise ConfigError(f.name, value, 'a list of strings')
        value = tuple(value)
        object.__setattr__(obj, f.name, value)
    elif not isinstance(value, expected) or (expected is not bool and isinstance(value, bool)):
        raise ConfigError(f.name, value, f'a value of type {expected.__name__} (got '
                          f'{type(value).__name__})')
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f.name, value, 'a finite number')
    low, high = meta.get('low'), meta.get('high')
    if low is not None and high is not None and not (low <= value <= high):
        raise ConfigError(f.name, value, f'a value in the range [{low}, {high}]')
    choices = meta.get('choices')
    if choices is not None and value not in choices:
        raise ConfigError(f.name, value, f'one of {", ".join(choices)}')
    subset = meta.get('subset_of')
    if subset is not None:
        unknown = [v for v in value if v not in subset]
        if unknown:
            raise ConfigError(f.name, value, f'entries from {", ".join(subset)} (unknown: '
                              f'{", ".join(unknown)})')


class ValidatedConfig:
    """Shared checks and constructors of the frozen config dataclasses."""

    def __post_init__(self):
        for f in fields(self):
            _check_field(self, f)
        self._check_relations()

    def _check_relations(self) -> None:
        pass

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]):
        """Build from a mapping of field names (e.g. a YAML section); unknown keys are errors."""
        names = {f.name for f in fields(cls)}
        for key in values:
            if key not in names:
                raise ConfigError(str(key), values[key], f'a {cls.__name__} field name '
                                  '(unknown field)')
        return cls(**dict(values))

    def with_values(self, **values):
        """Return a validated copy with some fields changed."""
        names = {f.name for f in fields(self)}
        for key in values:
            if key not in names:
                raise ConfigError(key, values[key], f'a {type(self).__name__} field name '
                                  '(unknown field)')
        return replace(self, **values)


@dataclass(frozen=True)
class MonitorConfig(ValidatedConfig):
    """How the monitor core pairs, checks and judges samples. SI units unless the name says."""

    speed_unit: str = config_param(
        SPEED_UNIT_RAD_S, 'Unit of the incoming pinion speed: rad_s (REP-103) or rpm',
        choices=(SPEED_UNIT_RAD_S, SPEED_UNIT_RPM))
    max_pairing_age_s: float = config_param(
        0.05, 'Oldest torque sample [s] paired with a new speed sample', low=1e-4, high=10.0)
    input_timeout_s: float = config_param(
        0.5, 'Input age [s] after which the monitor reports STALE', low=0.01, high=60.0)
    speed_limit_rad_s: float = config_param(
        2000.0, 'Sensor limit on |pinion speed| [rad/s] after unit conversion; beyond it the '
        'sample is invalid', low=1e-3, high=1e6)
    torque_limit_n_m: float = config_param(
        20000.0, 'Sensor limit on |pinion torque| [N*m]; beyond it the sample is invalid',
        low=1e-3, high=1e7)
    light_load_torque_n_m: float = config_param(
        2.0, 'Below this |pinion torque| [N*m] the mesh is lightly loaded (rattle risk) and '
        'K_v is not defined', low=0.0, high=1e5)
    light_load_min_speed_rad_s: float = config_param(
        10.0, 'Light load is a rattle risk only while the pinion turns faster than this '
        '[rad/s]; at standstill it raises nothing', low=0.0, high=1e5)
    light_load_dwell_s: float = config_param(
        2.0, 'Light load must last this long [s] while turning before its WARN is raised '
        '(torque crosses zero at every change between drive and overrun)', low=0.0, high=600.0)
    kv_warn: float = config_param(
        KV_OFF, 'K_v [-] at which WARN is raised (also marks a critical speed as dangerous); '
        '0 = off (the default: tooth stress, separation and force amplitude judge instead)',
        low=0.0, high=100.0)
    kv_warn_clear: float = config_param(
        1.4, 'K_v [-] below which a K_v WARN clears (<= kv_warn)', low=1.0, high=100.0)
    kv_error: float = config_param(
        KV_OFF, 'K_v [-] at which ERROR is raised (> kv_warn); 0 = off (the default)',
        low=0.0, high=100.0)
    kv_error_clear: float = config_param(
        1.9, 'K_v [-] below which a K_v ERROR clears (<= kv_error)', low=1.0, high=100.0)
    band_statistic: str = config_param(
        'p95', 'Which statistic of the model judges: the peak mesh force of the tooth '
        'stresses (of every sample and of a band prediction) and the K_v of a band: '
        'nominal, or p95 (the 95th percentile over the assumed ranges, docs/theory.md '
        'section 14)',
        choices=('nominal', 'p95'), read_only=True)
    s_h_warn: float = config_param(
        1.1, 'Pitting safety S_H [-] (ISO 10300-2 at the dynamic mesh force, with the life '
        'factor at the load cycles run, docs/rating.md section 14) below which WARN is '
        'raised; 0 = off', low=0.0, high=10.0)
    s_h_error: float = config_param(
        1.0, 'Pitting safety S_H [-] below which ERROR is raised (<= s_h_warn); 0 = off',
        low=0.0, high=10.0)
    s_f_warn: float = config_param(
        1.56, 'Root safety S_F [-] (ISO 10300-3, pinion or wheel, at the dynamic mesh force) '
        'below which WARN is raised; 0 = off', low=0.0, high=10.0)
    s_f_error: float = config_param(
        1.3, 'Root safety S_F [-] below which ERROR is raised (<= s_f_warn); 0 = off',
        low=0.0, high=10.0)
    amplitude_warn_fraction: float = config_param(
        0.5, 'WARN when the dynamic mesh force amplitude (F_max - F_min)/2 exceeds this '
        'fraction of the static mesh force at the rating torque T_1 [-]; 0 = off',
        low=0.0, high=100.0)
    criteria_clear_fraction: float = config_param(
        0.05, 'Hysteresis of the stress and amplitude alerts [-]: a safety alert clears above '
        '(1 + this) times its minimum, an amplitude alert below (1 - this) times its limit',
        low=0.0, high=0.5)
    separation_alert: bool = config_param(
        True, 'ERROR when the surface predicts that the teeth separate (contact loss) while '
        'the pinion turns faster than separation_min_speed_rad_s')
    separation_min_speed_rad_s: float = config_param(
        10.0, 'Separation raises its ERROR only above this |pinion speed| [rad/s]',
        low=0.0, high=1e5)
    band_set_zeta_multiple: float = config_param(
        1.0, 'Critical band half-width for raising, in units of zeta*omega_c (1.0 = the '
        'half-power band)', low=0.01, high=50.0)
    band_clear_zeta_multiple: float = config_param(
        1.5, 'Critical band half-width for clearing, in units of zeta*omega_c '
        '(>= band_set_zeta_multiple)', low=0.01, high=50.0)
    raise_dwell_s: float = config_param(
        0.1, 'A condition must hold this long [s] before its alert is raised',
        low=0.0, high=60.0)
    clear_dwell_s: float = config_param(
        1.0, 'A clear condition must hold this long [s] before an alert clears',
        low=0.0, high=600.0)
    trend_horizon_s: float = config_param(
        3.0, 'Early WARN when the speed trend reaches a dangerous critical band within this '
        'time [s]; 0 disables', low=0.0, high=600.0)
    trend_window_s: float = config_param(
        0.5, 'Window [s] of the least-squares speed trend', low=0.01, high=60.0)
    trend_min_rate_rad_s2: float = config_param(
        5.0, 'Speed rates below this |d omega/dt| [rad/s^2] are no trend', low=0.0, high=1e6)
    decimation: int = config_param(
        1, 'Publish every n-th sample (alerts still see every sample)', low=1, high=10000)
    warning_period_s: float = config_param(
        1.0, 'Period [s] of resonance_warning repeats while WARN or ERROR is active',
        low=0.05, high=60.0)

    def _check_relations(self) -> None:
        for name in ('kv_warn', 'kv_error'):
            value = getattr(self, name)
            if value != KV_OFF and value < 1.0:
                raise ConfigError(name, value, f'{KV_OFF:g} (off) or a value in the range '
                                  '[1.0, 100.0]')
        if self.kv_warn != KV_OFF and self.kv_warn_clear > self.kv_warn:
            raise ConfigError('kv_warn_clear', self.kv_warn_clear,
                              f'a value <= kv_warn ({self.kv_warn})')
        if self.kv_error != KV_OFF and self.kv_error <= self.kv_warn:
            raise ConfigError('kv_error', self.kv_error, f'a value > kv_warn ({self.kv_warn})')
        if self.kv_error != KV_OFF and self.kv_error_clear > self.kv_error:
            raise ConfigError('kv_error_clear', self.kv_error_clear,
                              f'a value <= kv_error ({self.kv_error})')
        for error, warn in (('s_h_error', 's_h_warn'), ('s_f_error', 's_f_warn')):
            low, high = getattr(self, error), getattr(self, warn)
            if high != CRITERION_OFF and low > high:
                raise ConfigError(error, low, f'a value <= {warn} ({high})')
        if self.band_clear_zeta_multiple < self.band_set_zeta_multiple:
            raise ConfigError('band_clear_zeta_multiple', self.band_clear_zeta_multiple,
                              f'a value >= band_set_zeta_multiple '
                              f'({self.band_set_zeta_multiple})')
        if self.max_pairing_age_s > self.input_timeout_s:
            raise ConfigError('max_pairing_age_s', self.max_pairing_age_s,
                              f'a value <= input_timeout_s ({self.input_timeout_s})')


def config_field_names(cls) -> Tuple[str, ...]:
    """Names of the fields of a config dataclass, in declaration order."""
    return tuple(f.name for f in fields(cls))
