"""
A real :class:`hypoid_ros.surface.table.Surface` over analytic force tables, for the criteria.

The dynamic force is TE-driven and independent of torque: its amplitude over speed is

    A(omega) = base + sum_i A_i * 2 zeta r_i |H(r_i)|,   r_i = omega / omega_i

(the normalised velocity response of an SDOF oscillator: A_i at omega_i, A_i / sqrt(2) at
the half-power points), and the total mesh force swings between F_bar - A and F_bar + A,
F_bar = g |T| with the bundled pair's g (F_bar = 4361.1 N at 100 N*m, docs/rating.md
section 11). Where F_bar < A the teeth separate: those nodes are nonlinear (F_max as the
linear one, F_min -10 N, a fifth of the cycle apart), the zero-torque column undefined; the
separation torque is A / g. Both flanks share the table; every critical counts for either.
Query, array query, validity and band figures are the package's own code.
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

from hypoid_ros.surface.nonlinear_nodes import VALID_LINEAR, VALID_NONLINEAR, VALID_UNDEFINED
from hypoid_ros.surface.sample import CriticalSpeed
from hypoid_ros.surface.table import FlankTable, Surface
import numpy as np

# F_bar per pinion torque of the bundled pair (N per N*m): 4361.1 N at 100 N*m.
STATIC_PER_TORQUE = 43.611398
TEETH = 11
# Separating levels (fractions of the separation torque), the boundary s = 1 the last.
LEVELS = np.array([0.05, 0.25, 0.5, 0.75, 1.0])
BOUNDARY = LEVELS == 1.0


def amplitude_at(speed_abs, base_n, resonances, zeta):
    """A(omega) [N] of the module docstring at |speed| [rad/s] (floats or arrays)."""
    a = base_n + 0.0 * np.asarray(speed_abs, dtype=float)
    for omega, peak in resonances:
        r = np.asarray(speed_abs, dtype=float) / omega
        a = a + peak * 2.0 * zeta * r / np.sqrt((1.0 - r * r) ** 2 + (2.0 * zeta * r) ** 2)
    return a


def criteria_surface(base_n=100.0, resonances=((300.0, 3000.0),), zeta=0.02,
                     speed_max=600.0, torque_max=600.0):
    """Build the surface; ``resonances``: (omega_i [rad/s], A_i [N]) pairs."""
    speeds = np.linspace(0.0, speed_max, int(speed_max) + 1)
    torques = np.linspace(0.0, torque_max, int(torque_max / 5.0) + 1)
    amp = amplitude_at(speeds, base_n, resonances, zeta)[:, None]
    static = STATIC_PER_TORQUE * torques[None, :]
    f_max = static + amp
    f_min = static - amp
    validity = np.where(f_min >= 0.0, VALID_LINEAR, VALID_NONLINEAR).astype(np.int8)
    validity[:, 0] = VALID_UNDEFINED
    nonlinear = validity == VALID_NONLINEAR
    table = FlankTable(
        torques_n_m=torques, force_max_n=f_max, force_min_n=f_min,
        static_force_per_torque=STATIC_PER_TORQUE, floor_force_n=0.05 * STATIC_PER_TORQUE * 100.0,
        pinion_direction=(0.8, 0.35, 0.45),
        nonlinear_force_max_n=f_max, nonlinear_force_min_n=np.where(nonlinear, -10.0, f_min),
        validity=validity, separation_fraction=np.where(nonlinear, 0.2, 0.0),
        impact=nonlinear.astype(np.int8), separation_torque_n_m=amp[:, 0] / STATIC_PER_TORQUE,
        # F_max grows with the static force at slope 1 (no stiffness variation), and no
        # assumption is uncertain: the bound beyond the range and every percentile are exact.
        stiffness_factor_max=np.ones(speeds.size), stiffness_factor_min=np.ones(speeds.size),
        force_max_bounds_n=np.stack([f_max] * 3),
        peak_abs_bounds_n=np.stack([np.maximum(f_max, -f_min)] * 3),
        bound_separating=np.zeros(f_max.shape),
        # Below T_sep: F_max the contact value at the level's torque, F_min -10 N, the
        # teeth apart a fifth of the cycle (at the boundary node F_min 0, none apart);
        # undefined under the lowest level.
        separating_levels=LEVELS,
        level_force_max_n=amp * (1.0 + LEVELS[None, :]),
        level_force_min_n=np.tile(np.where(BOUNDARY, 0.0, -10.0), (speeds.size, 1)),
        level_separation_fraction=np.tile(np.where(BOUNDARY, 0.0, 0.2), (speeds.size, 1)),
        level_impact=np.tile(np.where(BOUNDARY, 0, 1), (speeds.size, 1)).astype(np.int8),
        level_validity=np.full((speeds.size, LEVELS.size), VALID_NONLINEAR, dtype=np.int8))
    criticals = []
    for k, (omega, peak) in enumerate(resonances):
        band = np.abs(speeds - omega) <= zeta * omega
        with np.errstate(divide='ignore', invalid='ignore'):
            kv = np.where(validity == VALID_LINEAR, f_max / static, np.nan)[band]
        criticals.append(CriticalSpeed(
            speed_rad_s=omega, frequency_hz=TEETH * omega / (2.0 * math.pi), mode_index=k,
            mode_label=f'mode {k + 1}', harmonic=1, damping_ratio=zeta,
            kv_peak=float(np.nanmax(kv)), kv_peak_p95=float(np.nanmax(kv))))
    return Surface(speeds, {'drive': table, 'coast': table}, TEETH, criticals, zeta, {})
