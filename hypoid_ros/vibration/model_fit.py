"""
The model's side of a calibration: a gear pair at trial parameters, its matched resonances.

The parameters a run-up or coast-down makes observable through the resonances of the gear
mesh are the mesh stiffness scale (on ``pair.mesh_stiffness_N_per_m``) and the damping
ratio (``pair.damping_ratio``); each identified resonance is compared with the model's
critical speed of the same flank, mode and mesh harmonic, and the identified half-power
damping with that mode's own modal damping ratio there (docs/calibration.md section 2).
With a housing path of known gain the peak amplitudes join them, and with them the
transmission-error scale (:class:`AmplitudeModel`).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
from dataclasses import dataclass
import math

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.modes import speed_dependent_modes
from hypoid_ros.vibration.prediction import unit_direction
from hypoid_ros.vibration.records import order_frequency_hz, SOURCE_GEAR, SOURCE_PATH
import numpy as np

# A 95 % interval spans +/- this many standard deviations of a normal estimate.
Z95 = 1.959963984540054
# The model's critical speed is sought up to this factor either side of the identified one.
SEARCH_FACTOR = 2.0


def configured(config, stiffness_scale, damping_ratio):
    """Return ``config`` with the mesh stiffness scaled and the damping ratio replaced."""
    return dataclasses.replace(
        config, mesh_stiffness_n_per_m=config.mesh_stiffness_n_per_m * stiffness_scale,
        damping_ratio=damping_ratio)


def sigma_of(interval, field):
    """Return the standard deviation of a normal estimate from its 95 % interval (lo, hi)."""
    try:
        lo, hi = (float(v) for v in interval)
    except (TypeError, ValueError):
        raise ConfigError(field, interval, 'a 95 % interval [lo, hi]') from None
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise ConfigError(field, [lo, hi], 'a finite 95 % interval [lo, hi] with hi > lo')
    return (hi - lo) / (2.0 * Z95)


def check_resonances(resonances):
    """
    Refuse records calibration cannot use; return (gear resonances, path resonances).

    A gear resonance needs its matched critical speed (flank, mode, harmonic), a speed
    and damping with their intervals; a path resonance a frequency and damping.
    """
    gear, path = [], []
    for k, item in enumerate(resonances):
        name = 'resonances[{}]'.format(k)
        if item.source not in (SOURCE_GEAR, SOURCE_PATH):
            raise ConfigError(name + '.source', item.source,
                              "'{}' or '{}'".format(SOURCE_GEAR, SOURCE_PATH))
        for field in ('speed_rpm', 'damping_ratio', 'frequency_hz', 'order'):
            value = getattr(item, field)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                    math.isfinite(value) and value > 0.0):
                raise ConfigError('{}.{}'.format(name, field), value, 'a positive number')
        sigma_of(item.speed_ci_rpm, name + '.speed_ci_rpm')
        sigma_of(item.damping_ci, name + '.damping_ci')
        if item.source == SOURCE_PATH:
            path.append(item)
            continue
        if item.matched is None:
            raise ConfigError(name + '.matched', None, "the model's critical speed of the "
                              "resonance (flank, mode, harmonic) for source '{}'".format(
                                  SOURCE_GEAR))
        gear.append(item)
    return gear, path


class TrialModel:
    """
    One gear pair at trial parameters: the critical speeds matching identified resonances.

    :param config: the nominal :class:`~hypoid_ros.dynamics.config.GearPairConfig`;
        ``damping_model`` None keeps its reading of the damping ratio.
    """

    def __init__(self, config, stiffness_scale, damping_ratio, damping_model=None):
        self.analysis = GearPairAnalysis(configured(config, stiffness_scale, damping_ratio),
                                         damping_model=damping_model, warn=False)
        self._critical = {}

    def critical_of(self, resonance):
        """Return the model's CriticalSpeed of ``resonance``'s flank, mode, harmonic (or None)."""
        if id(resonance) not in self._critical:
            self._critical[id(resonance)] = self._find(resonance)
        return self._critical[id(resonance)]

    def _find(self, resonance):
        wanted = resonance.matched
        top = SEARCH_FACTOR * max(resonance.speed_rpm, wanted.speed_rpm)
        found = [c for c in self.analysis.critical_speeds(
            (top / SEARCH_FACTOR ** 2, top), harmonics=(wanted.harmonic,),
            flank=wanted.flank or resonance.flank) if c.mode_index == wanted.mode_index]
        if not found:
            return None
        return min(found, key=lambda c: abs(c.speed_rpm - resonance.speed_rpm))

    def modal_damping_at(self, resonance):
        """Return the matched mode's own damping ratio at the identified speed (one eigensolve)."""
        wanted = resonance.matched
        model = self.analysis.model(wanted.flank or resonance.flank)
        at = speed_dependent_modes(model, [resonance.speed_rpm * RPM_TO_RAD_S])
        return float(at.damping_ratios[0, wanted.mode_index])


@dataclass(frozen=True, eq=False)
class AmplitudeModel:
    """
    The peak amplitudes' side of the model, for a housing path of known gain.

    ``path``: the :class:`~hypoid_ros.vibration.records.HousingPath`; ``torques_n_m``: the
    pinion torque of each flank's run; ``weights``: the sensor's unit weight over the
    pinion's tangential, radial and axial bearing force; ``sigma_log``: the standard
    deviation of a peak amplitude's logarithm (its relative uncertainty).
    """

    path: object
    torques_n_m: dict
    weights: np.ndarray
    sigma_log: float

    def peak(self, trial, resonance, critical, te_scale):
        """Return the housing acceleration amplitude at the model's critical speed [m/s^2]."""
        flank = critical.flank
        harmonics = trial.analysis.harmonics([critical.speed_rad_s], flank)
        n = critical.harmonic - 1
        static = trial.analysis.static_force(abs(self.torques_n_m[flank]))
        force = (te_scale * harmonics.bearing_te[0, n, 0]
                 + static * harmonics.bearing_stiffness[0, n, 0]) @ self.weights
        frequency = order_frequency_hz(resonance.order, critical.speed_rpm)
        return float(abs(self.path.response(frequency)) * abs(force))


def weighted_residuals(trial, resonances, te_scale=1.0, amplitudes=None):
    """
    Return (model - identified) / sigma of the speeds, then dampings, then log amplitudes.

    Amplitudes enter only with an :class:`AmplitudeModel` (a known housing gain). A mode
    that no longer crosses the harmonic inside the search window counts as the window's
    edge (a large, finite residual the least squares steers away from).
    """
    speed, damping, amplitude = [], [], []
    for item in resonances:
        found = trial.critical_of(item)
        model_speed = (found.speed_rpm if found is not None
                       else SEARCH_FACTOR * item.speed_rpm)
        model_zeta = found.damping_ratio if found is not None else 0.0
        speed.append((model_speed - item.speed_rpm) / sigma_of(item.speed_ci_rpm, 'speed'))
        damping.append((model_zeta - item.damping_ratio)
                       / sigma_of(item.damping_ci, 'damping'))
        if amplitudes is not None:
            model_peak = (amplitudes.peak(trial, item, found, te_scale) if found is not None
                          else 0.0)
            amplitude.append(math.log(max(model_peak, 1e-300) / item.peak_amplitude)
                             / amplitudes.sigma_log)
    return speed + damping + amplitude


def amplitude_model(gear, path, torques_n_m, direction, amplitude_ci_relative):
    """Return the peak amplitudes' model through a housing ``path`` of known gain."""
    torques = dict(torques_n_m or {})
    for k, item in enumerate(gear):
        if item.flank not in torques:
            raise ConfigError('torques_n_m', torques, 'the pinion torque of the {} run (a '
                              'housing gain makes the amplitudes count)'.format(item.flank))
        peak = item.peak_amplitude
        if not (isinstance(peak, (int, float)) and math.isfinite(peak) and peak > 0.0):
            raise ConfigError('resonances[{}].peak_amplitude'.format(k), peak,
                              'a positive amplitude [m/s^2] (a housing gain is given)')
    if not (math.isfinite(amplitude_ci_relative) and 0.0 < amplitude_ci_relative < 1.0):
        raise ConfigError('amplitude_ci_relative', amplitude_ci_relative, 'in (0, 1)')
    sigma_log = math.log1p(amplitude_ci_relative) / Z95
    return AmplitudeModel(path=path, torques_n_m=torques, weights=unit_direction(direction),
                          sigma_log=sigma_log)


def scaled_te(config, factor):
    """Return ``config`` with every transmission-error amplitude multiplied by ``factor``."""
    if factor == 1.0:
        return config
    excitation = config.excitation
    return dataclasses.replace(config, excitation=dataclasses.replace(
        excitation, te_amplitude_m=tuple(factor * v for v in excitation.te_amplitude_m)))
