"""
The records the vibration layer passes between its steps (no ROS, no model).

A housing accelerometer delivers :class:`VibrationBlock` s; order tracking against the
pinion speed turns them into :class:`OrderAmplitudes` per revolution block; the order cuts
of a run-up or coast-down give :class:`IdentifiedResonance` s; :class:`HousingPath` is the
assumed transfer path from the pinion's bearing force to the housing acceleration.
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
from typing import Optional, Tuple

from hypoid_ros.dynamics.critical_speed import CriticalSpeed
import numpy as np


def order_frequency_hz(order, speed_rpm):
    """Return the frequency [Hz] of pinion order ``order`` at pinion speed ``speed_rpm``."""
    return order * speed_rpm / 60.0


def order_speed_rpm(order, frequency_hz):
    """Return the pinion speed [rpm] at which pinion order ``order`` has ``frequency_hz``."""
    return 60.0 * frequency_hz / order


def order_of(frequency_hz, speed_rpm):
    """Return the pinion order that has ``frequency_hz`` at pinion speed ``speed_rpm``."""
    return 60.0 * frequency_hz / speed_rpm


# Where a peak in an order cut comes from: a mode of the gear-pair model, or the housing
# transfer path (a peak at one frequency on every order and both flanks that no mode of the
# model explains: calibration leaves it out of the gear parameters).
SOURCE_GEAR = 'gear mesh mode'
SOURCE_PATH = 'transfer path'


@dataclass(frozen=True, eq=False)
class VibrationBlock:
    """
    One stamped block of housing acceleration as it was received.

    ``stamp_ns`` is the time of the first sample (the sensor's clock, the speed's clock
    after pairing), ``sample_rate_hz`` the sampling rate, ``samples`` the accelerations
    [m/s^2] (float64). An IMU delivers blocks of one sample.
    """

    stamp_ns: int
    sample_rate_hz: float
    samples: np.ndarray

    @property
    def end_ns(self) -> int:
        """Return the time one sample interval after the last sample [ns]."""
        return self.stamp_ns + int(round(len(self.samples) * 1e9 / self.sample_rate_hz))


@dataclass(frozen=True, eq=False)
class OrderAmplitudes:
    """
    The tracked orders of one revolution block.

    ``t_ns`` is the block's middle, ``speed_rpm`` its mean pinion speed (signed) and
    ``speed_spread_rpm`` the change of speed across it (the speed smearing), ``torque_n_m``
    its mean pinion torque and ``flank`` the loaded flank. ``orders`` are pinion orders
    (the mesh order is the pinion's number of teeth), ``amplitude`` their peak
    acceleration amplitudes [m/s^2], ``observable`` False where an order lies above the
    input's anti-alias limit (its amplitude is NaN there, never a number).
    """

    t_ns: int
    speed_rpm: float
    speed_spread_rpm: float
    torque_n_m: float
    flank: str
    orders: np.ndarray
    amplitude: np.ndarray
    observable: np.ndarray


@dataclass(frozen=True)
class IdentifiedResonance:
    """
    A resonance peak in one order cut of a run-up or coast-down.

    ``order`` is the pinion order of the cut, ``speed_rpm`` the pinion speed of the peak
    and ``frequency_hz`` = order x speed / 60; ``damping_ratio`` its half-power damping;
    the ``*_ci`` pairs are 95 % confidence intervals. ``matched`` is the model's critical
    speed it belongs to (None: none), ``shift_percent`` = 100 (identified - predicted) /
    predicted, ``source`` SOURCE_GEAR or SOURCE_PATH. ``also_on_orders``: the other orders
    whose cuts show a resonance at the same frequency (a housing mode shows on every order,
    a gear mode on every mesh harmonic that passes it).
    """

    order: float
    flank: str
    speed_rpm: float
    speed_ci_rpm: Tuple[float, float]
    frequency_hz: float
    damping_ratio: float
    damping_ci: Tuple[float, float]
    peak_amplitude: float
    source: str
    matched: Optional[CriticalSpeed] = None
    shift_percent: Optional[float] = None
    also_on_orders: Tuple[float, ...] = ()


@dataclass(frozen=True)
class HousingPath:
    """
    Transfer path from the pinion's bearing force to the housing acceleration [m/s^2 per N].

    A rigid-housing gain plus one housing mode: the accelerance of a base-excited
    single-degree-of-freedom housing mode, H(f) = gain (1 + 2 i zeta r) / (1 - r^2 + 2 i zeta r)
    with r = f / mode_hz (unity below the mode, the mode's peak 1 / (2 zeta) at it).
    """

    gain: float
    mode_hz: float
    damping_ratio: float

    def response(self, frequency_hz):
        """Return the complex accelerance H(f) at frequencies [Hz] (array or float)."""
        r = np.asarray(frequency_hz, dtype=float) / self.mode_hz
        two_zeta_r = 2j * self.damping_ratio * r
        return self.gain * (1.0 + two_zeta_r) / (1.0 - r ** 2 + two_zeta_r)
