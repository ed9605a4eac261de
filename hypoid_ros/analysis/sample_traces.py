"""
The pinion speed and torque traces of the sample bags in bags/ (numpy only, no rclpy).

Each trace is sampled at ``RATE_HZ`` from t = 0 and its values go into the bags on the
``QUANTUM`` grid: a drive cycle through the default VehicleModel
(:mod:`hypoid_ros.analysis.drive_cycle`), a linear run-up, a dwell at the example pair's
main resonance (:func:`main_resonance`) and a full-load pass through it;
:mod:`hypoid_ros.ros.sample_bags` writes them.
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
import os

from hypoid_ros.analysis import drive_cycle as dc
from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.common.paths import share_path
import numpy as np

RATE_HZ = 50
# Values are stored on a 2**-10 grid (about 0.001 rad/s and 0.001 N*m, finer than any
# speed or torque sensor): the low mantissa bits become zeros that compress well.
QUANTUM = 2.0 ** -10
DRIVE_CYCLE = os.path.join('drive_cycles', 'wltc_class3b.csv')

RUNUP_END_RPM = 10000.0
RUNUP_DURATION_S = 200.0
RUNUP_TORQUE_N_M = 100.0

DWELL_TORQUE_N_M = 100.0
DWELL_RAMP_S = 20.0
DWELL_HOLD_S = 60.0

# A full-load pass through the main resonance, as a sports car at wide-open throttle in top
# gear near its top speed: 510 N*m at the pinion (0.80 of the pair's rated torque; 428 kW
# at 8000 rpm) while the speed climbs from 7000 to 9000 rpm in 60 s, held 5 s at each end.
PASS_TORQUE_N_M = 510.0
PASS_RPM = (7000.0, 9000.0)
PASS_RAMP_S = 60.0
PASS_HOLD_S = 5.0


@dataclasses.dataclass(frozen=True)
class Trace:
    """Pinion speed (rad/s) and torque (N*m) at ``RATE_HZ`` from t = 0."""

    speed_rad_s: np.ndarray
    torque_n_m: np.ndarray


def bundled_drive_cycle() -> str:
    """Path of the bundled WLTC class 3b CSV (installed share, or the source tree)."""
    return share_path('bags', DRIVE_CYCLE)


def drive_cycle_trace(cycle_path: str, sha256=None) -> Trace:
    """Run a drive cycle through the default VehicleModel (hypoid_ros.analysis.drive_cycle)."""
    cycle = dc.load_drive_cycle(cycle_path, sha256)
    times = dc.sample_times(cycle.time_s[-1] - cycle.time_s[0], RATE_HZ) + cycle.time_s[0]
    load = dc.pinion_load(cycle, times)
    return Trace(load.pinion_speed_rad_s, load.pinion_torque_n_m)


def runup_trace() -> Trace:
    """Linear run-up 0 -> 10,000 rpm in 200 s (50 rpm/s) at a constant 100 N*m."""
    times = dc.sample_times(RUNUP_DURATION_S, RATE_HZ)
    speed = RUNUP_END_RPM * RPM * times / RUNUP_DURATION_S
    return Trace(speed, np.full_like(times, RUNUP_TORQUE_N_M))


def dwell_trace(dwell_speed_rad_s: float) -> Trace:
    """Ramp 0 -> dwell speed in 20 s, hold 60 s, ramp back to 0 in 20 s; 100 N*m."""
    times = dc.sample_times(2 * DWELL_RAMP_S + DWELL_HOLD_S, RATE_HZ)
    up = times / DWELL_RAMP_S
    down = (2 * DWELL_RAMP_S + DWELL_HOLD_S - times) / DWELL_RAMP_S
    speed = dwell_speed_rad_s * np.clip(np.minimum(up, down), 0.0, 1.0)
    return Trace(speed, np.full_like(times, DWELL_TORQUE_N_M))


def full_load_pass_trace() -> Trace:
    """7000 rpm for 5 s, up to 9000 rpm in 60 s, 9000 rpm for 5 s; 510 N*m throughout."""
    times = dc.sample_times(2 * PASS_HOLD_S + PASS_RAMP_S, RATE_HZ)
    ramp = np.clip((times - PASS_HOLD_S) / PASS_RAMP_S, 0.0, 1.0)
    speed = (PASS_RPM[0] + (PASS_RPM[1] - PASS_RPM[0]) * ramp) * RPM
    return Trace(speed, np.full_like(times, PASS_TORQUE_N_M))


def quantize(values: np.ndarray) -> np.ndarray:
    """Round to the ``QUANTUM`` grid (exact in binary floating point)."""
    return np.round(np.asarray(values, dtype=float) / QUANTUM) * QUANTUM


def main_resonance(torque_n_m: float = DWELL_TORQUE_N_M):
    """
    Return the main resonance of the example pair (a dynamics CriticalSpeed).

    The gear-pair mesh mode (the mode with the largest share of strain energy in the mesh)
    at the mesh harmonic that puts it in 0-10,000 rpm with the highest K_v at
    ``torque_n_m``: where the pair's dynamic load peaks over the operating range.
    """
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    analysis = GearPairAnalysis(warn=False)
    criticals = analysis.critical_speeds(speed_range_rpm=(0.0, RUNUP_END_RPM))
    if not criticals:
        raise ValueError('no critical speed below 10,000 rpm')
    top = max(c.mesh_energy_fraction for c in criticals)
    mesh = [c for c in criticals if c.mesh_energy_fraction == top]
    kv = analysis.kv([c.speed_rpm for c in mesh], torque_n_m)
    return mesh[int(np.argmax(kv))]
