"""
The housing transfer path estimated from what the gear model does not explain.

A peak no mode of the gear model explains (SOURCE_PATH: one frequency on every order and
both flanks) is the housing's own mode: its frequency and damping are the inverse-variance
weighted means of those peaks. The path's gain follows from measured over predicted
mesh-order amplitudes away from every resonance when order amplitudes are given; it is
then the housing gain times the ratio of the true to the model's bearing force (the TE
amplitude is one of its factors, docs/calibration.md section 3), else it is unknown.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, replace
import math
from typing import Optional, Tuple

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.monitor.conditions import band_half_width
from hypoid_ros.vibration import model_fit as fit
from hypoid_ros.vibration.records import HousingPath, order_frequency_hz
import numpy as np

# Order amplitudes count as "away from resonance" outside this multiple of every half-power
# band: the gear criticals' speed * (1 +/- zeta) and the housing mode's f * (1 +/- zeta).
AWAY_BAND_MULTIPLE = 3.0


@dataclass(frozen=True)
class HousingPathEstimate:
    """
    The housing path's mode and gain as far as the data show them.

    ``mode_hz`` is inf (and ``damping_ratio`` 0) when no path resonance was identified:
    the path is then the rigid-housing gain alone. ``gain`` None: unknown. The ``*_ci``
    pairs are 95 % intervals; ``resonances`` the path resonances used.
    """

    mode_hz: float
    mode_ci_hz: Tuple[float, float]
    damping_ratio: float
    damping_ci: Tuple[float, float]
    gain: Optional[float] = None
    gain_ci: Optional[Tuple[float, float]] = None
    resonances: tuple = ()

    def path(self, gain=None):
        """Return the :class:`HousingPath` (``gain`` given here when the estimate has none)."""
        value = self.gain if gain is None else gain
        if value is None or not (math.isfinite(value) and value > 0.0):
            raise ConfigError('gain', value, 'a positive housing transfer gain [m/s^2 per N] '
                              '(the estimate has none: no order amplitudes were given)')
        return HousingPath(gain=float(value), mode_hz=self.mode_hz,
                           damping_ratio=self.damping_ratio)


def _weighted_mean(values, sigmas):
    weight = 1.0 / np.asarray(sigmas) ** 2
    mean = float((weight * values).sum() / weight.sum())
    half = fit.Z95 / math.sqrt(weight.sum())
    return mean, (mean - half, mean + half)


def estimate_path(resonances):
    """Housing mode from SOURCE_PATH resonances (frequency and damping, 95 % intervals)."""
    if not resonances:
        return HousingPathEstimate(mode_hz=math.inf, mode_ci_hz=(math.inf, math.inf),
                                   damping_ratio=0.0, damping_ci=(0.0, 0.0))
    frequency = np.array([item.frequency_hz for item in resonances])
    frequency_sigma = [order_frequency_hz(item.order,
                                          fit.sigma_of(item.speed_ci_rpm, 'speed_ci_rpm'))
                       for item in resonances]
    damping = np.array([item.damping_ratio for item in resonances])
    damping_sigma = [fit.sigma_of(item.damping_ci, 'damping_ci') for item in resonances]
    mode, mode_ci = _weighted_mean(frequency, frequency_sigma)
    zeta, zeta_ci = _weighted_mean(damping, damping_sigma)
    return HousingPathEstimate(mode_hz=mode, mode_ci_hz=mode_ci, damping_ratio=zeta,
                               damping_ci=zeta_ci, resonances=tuple(resonances))


def _away(prediction, estimate, order, speed_rpm, flank):
    """Tell whether ``order`` at ``speed_rpm`` is outside every resonance band (flank's)."""
    frequency = order_frequency_hz(order, abs(speed_rpm))
    if math.isfinite(estimate.mode_hz) and abs(frequency / estimate.mode_hz - 1.0) <= (
            AWAY_BAND_MULTIPLE * estimate.damping_ratio):
        return False
    harmonic = int(round(order / prediction.analysis.pinion_teeth))
    for critical in prediction.analysis.critical_speeds(
            (0.0, prediction.speeds_rpm[-1]), harmonics=(harmonic,), flank=flank):
        # The monitor's band of that critical speed, AWAY_BAND_MULTIPLE half-widths wide.
        if abs(abs(speed_rpm) * RPM_TO_RAD_S - critical.speed_rad_s) <= band_half_width(
                critical, critical.damping_ratio, AWAY_BAND_MULTIPLE):
            return False
    return True


def estimate_gain(estimate, prediction, amplitudes):
    """
    Return the estimate with its gain from measured / predicted amplitudes off resonance.

    :param prediction: an :class:`~hypoid_ros.vibration.prediction.OrderPrediction` whose
        path has unit gain and this estimate's mode (its nominal amplitudes are divided).
    :param amplitudes: :class:`~hypoid_ros.vibration.records.OrderAmplitudes` blocks.
    :returns: the estimate with ``gain`` (geometric mean of the ratios) and its interval;
        unchanged when no block lies away from resonance.
    """
    ratios = []
    for block in amplitudes:
        predicted = prediction.predict(block.speed_rpm, block.torque_n_m)
        if not predicted.in_range:
            continue
        for k, order in enumerate(predicted.orders):
            measured = np.isclose(block.orders, order) & block.observable
            if measured.any() and _away(prediction, estimate, order, block.speed_rpm,
                                        predicted.flank):
                ratios.append(float(block.amplitude[measured][0]) / predicted.nominal[k])
    if not ratios:
        return estimate
    logs = np.log(ratios)
    half = fit.Z95 * (logs.std(ddof=1) / math.sqrt(len(logs)) if len(logs) > 1 else math.inf)
    mean = float(logs.mean())
    return replace(estimate, gain=math.exp(mean),
                   gain_ci=(math.exp(mean - half), math.exp(mean + half)))
