"""
An analytic stand-in for hypoid_ros.surface.Surface, for tests of the monitor.

Each critical speed contributes an SDOF-like resonance term. With r = omega / omega_c and
|H(r)| = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2):

    K_v(omega) = 1 + sum_i (kv_peak_i - 1) * 2 zeta r_i |H(r_i)|

2 zeta r |H(r)| (the normalised velocity response of an SDOF oscillator) is 1 at r = 1,
1/sqrt(2) at the half-power points r = 1 +/- zeta (to first order) and falls to 0 away from
the resonance, so K_v reaches kv_peak_i at omega_c,i and each band is separate. Static mesh
force = |T| / base radius; the mesh force swings between static * (2.2 - K_v) and
static * K_v, so contact is lost above K_v = 2.2.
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
from typing import Optional, Sequence, Tuple

from hypoid_ros.surface.sample import (
    CriticalSpeed, FLANK_COAST, FLANK_DRIVE, STATUS_INVALID, STATUS_OK, STATUS_OUT_OF_RANGE,
    SurfaceSample)

# (speed rad/s, mode index, mode label, harmonic, kv_peak)
DEFAULT_MODES = (
    (100.0, 0, 'pinion bending', 1, 1.8),
    (250.0, 1, 'axle torsion', 1, 1.25),
    (400.0, 2, 'gear rocking', 2, 2.6),
)

BASE_RADIUS_M = 0.03
TEETH = 11
CONTACT_LIMIT = 2.2


class SdofSurface:
    """Test double implementing query, critical_speeds, zeta and the ranges."""

    def __init__(self, modes: Sequence[Tuple[float, int, str, int, float]] = DEFAULT_MODES,
                 zeta: float = 0.05, speed_range_rad_s=(10.0, 600.0),
                 torque_range_n_m=(-1000.0, 1000.0), light_load_n_m: float = 1.0):
        self.zeta = zeta
        self.speed_range_rad_s = tuple(speed_range_rad_s)
        self.torque_range_n_m = tuple(torque_range_n_m)
        self.light_load_n_m = light_load_n_m
        self._modes = tuple(modes)
        self.queries = 0
        crit = []
        for speed, index, label, harmonic, _ in self._modes:
            # The highest K_v over the half-power band, as the real surface records it.
            lo, hi = speed * (1.0 - zeta), speed * (1.0 + zeta)
            peak = max(self.kv_at(lo + (hi - lo) * k / 400.0) for k in range(401))
            crit.append(CriticalSpeed(
                speed_rad_s=speed, frequency_hz=harmonic * TEETH * speed / (2.0 * math.pi),
                mode_index=index, mode_label=label, harmonic=harmonic, kv_peak=peak))
        self.critical_speeds = tuple(sorted(crit, key=lambda c: c.speed_rad_s))

    def kv_at(self, speed_abs: float) -> float:
        """K_v at |speed| [rad/s] (independent of torque in this double)."""
        kv = 1.0
        for omega_c, _, _, _, kv_peak in self._modes:
            r = speed_abs / omega_c
            h = 1.0 / math.sqrt((1.0 - r * r) ** 2 + (2.0 * self.zeta * r) ** 2)
            kv += (kv_peak - 1.0) * 2.0 * self.zeta * r * h
        return kv

    def _nearest(self, speed_abs: float) -> Optional[CriticalSpeed]:
        return min(self.critical_speeds, key=lambda c: abs(c.speed_rad_s - speed_abs))

    def query(self, speed_rad_s: float, torque_n_m: float) -> SurfaceSample:
        """Return the sample at (speed, torque); zeros and a status outside the surface."""
        self.queries += 1
        if not (math.isfinite(speed_rad_s) and math.isfinite(torque_n_m)):
            return _empty(STATUS_INVALID, None)
        speed_abs = abs(speed_rad_s)
        nearest = self._nearest(speed_abs)
        lo, hi = self.speed_range_rad_s
        tlo, thi = self.torque_range_n_m
        if not (lo <= speed_abs <= hi and tlo <= torque_n_m <= thi):
            return _empty(STATUS_OUT_OF_RANGE, nearest)
        kv = self.kv_at(speed_abs)
        static = abs(torque_n_m) / BASE_RADIUS_M
        peak = static * kv
        minimum = static * (CONTACT_LIMIT - kv)
        flank = FLANK_DRIVE if torque_n_m * (speed_rad_s or 1.0) >= 0.0 else FLANK_COAST
        return SurfaceSample(
            status=STATUS_OK, kv=kv, peak_force_n=peak, min_force_n=minimum,
            static_force_n=static, mesh_frequency_hz=TEETH * speed_abs / (2.0 * math.pi),
            flank=flank, light_load=abs(torque_n_m) < self.light_load_n_m,
            contact_loss=minimum < 0.0,
            pinion_force_n=(0.8 * peak, 0.35 * peak, 0.45 * peak), nearest_critical=nearest)


def _empty(status: str, nearest: Optional[CriticalSpeed]) -> SurfaceSample:
    return SurfaceSample(
        status=status, kv=0.0, peak_force_n=0.0, min_force_n=0.0, static_force_n=0.0,
        mesh_frequency_hz=0.0, flank='none', light_load=False, contact_loss=False,
        pinion_force_n=(0.0, 0.0, 0.0), nearest_critical=nearest)
