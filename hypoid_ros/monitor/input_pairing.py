"""
Latest-sample pairing of pinion speed and torque, with ages, validation and unit conversion.

Times are seconds on whatever clock the caller uses (the node clock live, the bag's clock
offline); this module never reads a clock itself.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
from typing import NamedTuple, Optional

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.conditions import (
    PAIR_INVALID, PAIR_NO_INPUT, PAIR_OK, PAIR_STALE, pair_status, PAIR_UNPAIRED, value_valid)
from hypoid_ros.monitor.config import MonitorConfig, SPEED_UNIT_RPM

__all__ = ('Channel', 'InputPairing', 'Pair', 'PAIR_INVALID', 'PAIR_NO_INPUT', 'PAIR_OK',
           'PAIR_STALE', 'PAIR_UNPAIRED', 'RPM_TO_RAD_S')


class Channel:
    """Latest sample of one input: value (SI) when valid, the reason when not, and counts."""

    __slots__ = ('name', 'unit', 'limit', 'value', 'raw', 't_s', 'valid', 'reason',
                 'count', 'invalid_count')

    def __init__(self, name: str, unit: str, limit: float):
        self.name = name
        self.unit = unit
        self.limit = limit
        self.value: Optional[float] = None
        self.raw: Optional[float] = None
        self.t_s: Optional[float] = None
        self.valid = False
        self.reason = f'no {name} received'
        self.count = 0
        self.invalid_count = 0

    def update(self, t_s: float, value_si: Optional[float], raw: Optional[float]) -> bool:
        """Store a sample already converted to SI; return whether it is valid."""
        self.t_s = t_s
        self.raw = raw
        self.count += 1
        if value_valid(value_si, self.limit):
            self.value = value_si
            self.valid = True
            self.reason = ''
            return True
        if value_si is None:
            reason = f'{self.name} missing'
        elif math.isnan(value_si):
            reason = f'{self.name} is NaN'
        elif math.isinf(value_si):
            reason = f'{self.name} is infinite'
        else:
            reason = (f'{self.name} {value_si:.6g} {self.unit} beyond the sensor limit '
                      f'{self.limit:.6g} {self.unit}')
        # An invalid sample replaces the last valid one: reusing an older value would
        # report a speed the sensor no longer vouches for.
        self.value = None
        self.valid = False
        self.reason = reason
        self.invalid_count += 1
        return False

    def age(self, t_s: float) -> Optional[float]:
        """Age [s] of the latest sample at time ``t_s``, None before the first one."""
        return None if self.t_s is None else t_s - self.t_s

    def reset(self) -> None:
        """Forget the sample; the counts stay."""
        self.value = None
        self.raw = None
        self.t_s = None
        self.valid = False
        self.reason = f'no {self.name} received'


class Pair(NamedTuple):
    """Outcome of pairing at one instant: ``status`` PAIR_*; values only when PAIR_OK."""

    status: str
    reason: str
    speed_rad_s: Optional[float] = None
    torque_n_m: Optional[float] = None


def _as_float(value) -> Optional[float]:
    if value is None:
        return None
    try:
        return float(value)
    except (TypeError, ValueError):
        return float('nan')


class InputPairing:
    """Pairs the latest speed with the latest torque, each no older than allowed."""

    def __init__(self, config: MonitorConfig):
        self.speed = Channel('speed', 'rad/s', config.speed_limit_rad_s)
        self.torque = Channel('torque', 'N*m', config.torque_limit_n_m)
        self.configure(config)

    def configure(self, config: MonitorConfig) -> None:
        """Apply a new configuration; the stored samples stay."""
        self._config = config
        self._speed_scale = RPM_TO_RAD_S if config.speed_unit == SPEED_UNIT_RPM else 1.0
        self.speed.limit = config.speed_limit_rad_s
        self.torque.limit = config.torque_limit_n_m

    def on_speed(self, t_s: float, value) -> bool:
        """Store a pinion speed in the configured unit; return whether it is valid."""
        raw = _as_float(value)
        si = None if raw is None else raw * self._speed_scale
        return self.speed.update(t_s, si, raw)

    def on_torque(self, t_s: float, value) -> bool:
        """Store a pinion torque [N*m]; return whether it is valid."""
        raw = _as_float(value)
        return self.torque.update(t_s, raw, raw)

    def pair(self, t_s: float) -> Pair:
        """Pair the latest samples at time ``t_s`` (usually the time of the newest speed)."""
        cfg = self._config
        speed, torque = self.speed, self.torque
        status = pair_status(t_s, speed.t_s, torque.t_s, speed.valid, torque.valid,
                             cfg.input_timeout_s, cfg.max_pairing_age_s)
        if status == PAIR_OK:
            return Pair(PAIR_OK, '', speed.value, torque.value)
        return Pair(status, self._reason(status, t_s))

    def _reason(self, status: str, t_s: float) -> str:
        cfg = self._config
        channels = (self.speed, self.torque)
        if status == PAIR_NO_INPUT:
            ch = next(ch for ch in channels if ch.t_s is None)
            return f'no {ch.name} received'
        if status == PAIR_STALE:
            ch = next(ch for ch in channels if t_s - ch.t_s > cfg.input_timeout_s)
            return (f'{ch.name} {t_s - ch.t_s:.3f} s old (timeout '
                    f'{cfg.input_timeout_s:g} s)')
        if status == PAIR_INVALID:
            return next(ch for ch in channels if not ch.valid).reason
        gap = abs(self.speed.t_s - self.torque.t_s)
        return (f'speed and torque {gap:.3f} s apart (max '
                f'{cfg.max_pairing_age_s:g} s)')

    def reset(self) -> None:
        """Forget the stored samples (e.g. when the clock jumps back in a replay)."""
        self.speed.reset()
        self.torque.reset()
