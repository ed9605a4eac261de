"""
What the virtual rig's runs truly contain: the values the vibration checks compare with.

Per run (one flank, one torque): the mesh-order amplitudes |H w . B_n| of the noise-free
housing acceleration over the run's speeds and their shaft-order sidebands, the peaks of
those order cuts (speed, amplitude, half-power damping of the noise-free cut), the true
pair's critical speeds with their modal damping (GearPairAnalysis.critical_speeds of the
rig's pair), among them the gear-pair mesh mode's, and the housing mode.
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
from typing import Tuple

from hypoid_ros.dynamics.critical_speed import CriticalSpeed
from hypoid_ros.vibration.records import order_frequency_hz
from hypoid_ros.vibration.rig import coefficient_grid, CoefficientGrid, rig_analysis
from hypoid_ros.vibration.rig_setup import RigProfile, RigSetup
import numpy as np
from scipy.signal import find_peaks

# The mode the mesh drives hardest: the largest share of strain energy in the mesh.
MESH_MODE_HARMONICS = (2, 3)
CRITICAL_RANGE_RPM = (0.0, 10000.0)
CRITICAL_HARMONICS = (1, 2, 3)
# A peak of an order cut counts when it stands this share of its own height above the cut.
PEAK_PROMINENCE = 0.1


@dataclass(frozen=True)
class CutPeak:
    """A peak of a noise-free order cut: speed [rpm], amplitude [m/s^2], half-power damping."""

    order: float
    speed_rpm: float
    frequency_hz: float
    amplitude: float
    damping_ratio: float


@dataclass(frozen=True, eq=False)
class RigTruth:
    """
    The truth of one run of the rig (module docstring).

    ``amplitude`` (n_speed, n_order): peak amplitude [m/s^2] of the mesh orders ``orders``
    at ``speeds_rpm``; ``sideband_amplitude`` the same of orders n z_p - 1 and n z_p + 1
    (m / 2 of it, equal on both sides). ``critical_speeds``: the rig pair's of this flank
    (harmonics 1-3, 0-10,000 rpm), each with its modal damping ratio; ``mesh_mode``: those
    of the gear-pair mesh mode at harmonics 2 and 3 (orders 20 and 30 for z_p = 10);
    ``peaks``: those of the noise-free acceleration's order cuts, ``bearing_peaks`` those
    of the sensed bearing force's (the housing path left out: where the gear modes peak);
    ``grid``: the coefficients H w . B_n the run's synthesis interpolates.
    """

    profile: RigProfile
    flank: str
    torque_n_m: float
    speeds_rpm: np.ndarray
    orders: np.ndarray
    amplitude: np.ndarray
    sideband_amplitude: np.ndarray
    peaks: Tuple[CutPeak, ...]
    bearing_peaks: Tuple[CutPeak, ...]
    critical_speeds: Tuple[CriticalSpeed, ...]
    mesh_mode: Tuple[CriticalSpeed, ...]
    housing_mode_hz: float
    housing_damping_ratio: float
    grid: CoefficientGrid

    def amplitude_at(self, order: float, speed_rpm) -> np.ndarray:
        """Return the true amplitude [m/s^2] of mesh order ``order`` at speeds [rpm]."""
        matches = np.flatnonzero(np.isclose(self.orders, order))
        if not matches.size:
            raise ValueError('order {:g} is not a mesh order of the rig ({})'.format(
                order, ', '.join('{:g}'.format(o) for o in self.orders)))
        speed = np.asarray(speed_rpm, dtype=float)
        return np.abs(self.grid.at(speed)[..., matches[0]])


def rig_truth(setup: RigSetup, profile: RigProfile) -> RigTruth:
    """Return the truth of one run of the rig (module docstring)."""
    analysis = rig_analysis(setup)
    flank = profile.flank
    grid = coefficient_grid(setup, flank, profile.torque_n_m,
                            (profile.start_rpm, profile.end_rpm))
    amplitude = np.abs(grid.coefficients)
    critical = tuple(analysis.critical_speeds(CRITICAL_RANGE_RPM, CRITICAL_HARMONICS,
                                              flank=flank))
    mode = max(critical, key=lambda c: c.mesh_energy_fraction).mode_index
    mesh = tuple(c for c in critical if c.mode_index == mode
                 and c.harmonic in MESH_MODE_HARMONICS)
    return RigTruth(
        profile=profile, flank=flank, torque_n_m=float(profile.torque_n_m),
        speeds_rpm=grid.speeds_rpm, orders=grid.orders, amplitude=amplitude,
        sideband_amplitude=0.5 * setup.runout_modulation * amplitude,
        peaks=_all_peaks(grid.speeds_rpm, amplitude, grid.orders),
        bearing_peaks=_all_peaks(grid.speeds_rpm, np.abs(grid.bearing), grid.orders),
        critical_speeds=critical, mesh_mode=mesh,
        housing_mode_hz=setup.housing.mode_hz,
        housing_damping_ratio=setup.housing.damping_ratio, grid=grid)


def _all_peaks(speeds_rpm, amplitude, orders):
    return tuple(p for n, order in enumerate(orders)
                 for p in cut_peaks(speeds_rpm, amplitude[:, n], order))


def cut_peaks(speeds_rpm, amplitude, order):
    """
    Return the CutPeaks of one noise-free order cut (half-power points interpolated).

    A peak counts when it stands PEAK_PROMINENCE of its own height above the cut around
    it; its damping is NaN where the cut does not fall to half power on both sides.
    """
    speeds = np.asarray(speeds_rpm, dtype=float)
    values = np.asarray(amplitude, dtype=float)
    found, props = find_peaks(values, prominence=0.0)
    out = []
    for i, prominence in zip(found, props['prominences']):
        if prominence < PEAK_PROMINENCE * values[i]:
            continue
        half = values[i] / np.sqrt(2.0)
        lo = _crossing(speeds, values, i, half, -1)
        hi = _crossing(speeds, values, i, half, +1)
        damping = (hi - lo) / (2.0 * speeds[i]) if lo is not None and hi is not None \
            else float('nan')
        out.append(CutPeak(order=float(order), speed_rpm=float(speeds[i]),
                           frequency_hz=float(order_frequency_hz(order, speeds[i])),
                           amplitude=float(values[i]), damping_ratio=float(damping)))
    return out


def _crossing(speeds, values, i, level, step):
    """
    Return the speed where the cut falls below ``level`` going from ``i`` by ``step``.

    None: not before the range ends or the cut rises again.
    """
    j = i
    while 0 <= j + step < len(values) and values[j + step] >= level:
        if values[j + step] > values[j]:
            return None
        j += step
    k = j + step
    if not 0 <= k < len(values):
        return None
    # Linear between the last point above and the first below.
    return float(speeds[j] + (speeds[k] - speeds[j]) * (values[j] - level)
                 / (values[j] - values[k]))
