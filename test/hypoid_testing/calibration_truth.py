"""The synthetic truth of the calibration tests: a pair with stiffer mesh and less damping."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.vibration.model_fit import scaled_te
from hypoid_ros.vibration.records import HousingPath, IdentifiedResonance, SOURCE_GEAR
from hypoid_ros.vibration.records import SOURCE_PATH
import numpy as np

TRUE_SCALE = 1.06
TRUE_DAMPING = 0.04
# Realistic 95 % intervals of an identification: +/- 0.2 % in speed, +/- 10 % in damping.
SPEED_CI = 0.002
DAMPING_CI = 0.10


def nominal_config():
    """Return the bundled gear pair."""
    return load_gear_pair()


def truth_config(config):
    """Return the true pair: mesh stiffness x1.06, damping ratio 0.04."""
    return dataclasses.replace(
        config, mesh_stiffness_n_per_m=config.mesh_stiffness_n_per_m * TRUE_SCALE,
        damping_ratio=TRUE_DAMPING)


def truth_resonances(config, flanks=('drive', 'coast'), harmonics=(2, 3), offsets=None):
    """
    Return the true pair's mesh-mode critical speeds and modal dampings as identified resonances.

    Each is matched to the nominal model's critical speed of its flank, mode and harmonic.
    ``offsets`` (per resonance: speed and damping shifts in standard deviations) perturb the
    identified values within their intervals.
    """
    nominal = GearPairAnalysis(config, warn=False)
    truth = GearPairAnalysis(truth_config(config), warn=False)
    out = []
    for flank in flanks:
        matched = {(c.mode_index, c.harmonic): c for c in nominal.critical_speeds(
            (0.0, 10000.0), harmonics, flank, min_mesh_energy_fraction=0.5)}
        for c in truth.critical_speeds((0.0, 10000.0), harmonics, flank,
                                       min_mesh_energy_fraction=0.5):
            speed, zeta = c.speed_rpm, c.damping_ratio
            du, dz = (0.0, 0.0) if offsets is None else offsets[len(out)]
            speed += du * SPEED_CI * speed / 1.96
            zeta += dz * DAMPING_CI * zeta / 1.96
            out.append(IdentifiedResonance(
                order=10.0 * c.harmonic, flank=flank, speed_rpm=speed,
                speed_ci_rpm=(speed * (1 - SPEED_CI), speed * (1 + SPEED_CI)),
                frequency_hz=10.0 * c.harmonic * speed / 60.0, damping_ratio=zeta,
                damping_ci=(zeta * (1 - DAMPING_CI), zeta * (1 + DAMPING_CI)),
                peak_amplitude=1.0, source=SOURCE_GEAR,
                matched=matched[(c.mode_index, c.harmonic)]))
    return out


def housing_resonance():
    """Return the rig's housing mode: 2000 Hz, damping 0.03, on order 20 at 6000 rpm."""
    return IdentifiedResonance(
        order=20.0, flank='drive', speed_rpm=6000.0, speed_ci_rpm=(5988.0, 6012.0),
        frequency_hz=2000.0, damping_ratio=0.03, damping_ci=(0.027, 0.033),
        peak_amplitude=2.0, source=SOURCE_PATH)


TRUE_TE_SCALE = 1.3
TRUE_PATH = HousingPath(gain=0.02, mode_hz=2000.0, damping_ratio=0.03)
TORQUES = {'drive': 200.0, 'coast': -150.0}


def with_peak_amplitudes(config, resonances):
    """
    Return ``resonances`` with the truth's peak housing amplitudes (TE x1.3, radial sensor).

    The peak is the largest amplitude of the order cut on a fine speed grid around the
    resonance, through the rig's housing path, as an identification would read it.
    """
    truth = GearPairAnalysis(scaled_te(truth_config(config), TRUE_TE_SCALE), warn=False)
    out = []
    for item in resonances:
        speeds = item.speed_rpm * np.linspace(0.97, 1.03, 601)
        h = truth.harmonics(speeds * RPM_TO_RAD_S, item.flank)
        n = int(round(item.order / truth.pinion_teeth)) - 1
        static = truth.static_force(abs(TORQUES[item.flank]))
        force = h.bearing_te[:, n, 0, 1] + static * h.bearing_stiffness[:, n, 0, 1]
        cut = np.abs(TRUE_PATH.response(item.order * speeds / 60.0)) * np.abs(force)
        out.append(dataclasses.replace(item, peak_amplitude=float(cut.max())))
    return out
