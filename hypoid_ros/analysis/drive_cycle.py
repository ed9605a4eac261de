"""
Vehicle speed trace to pinion speed and torque: the load a drive cycle puts on the pair.

A longitudinal vehicle model in the EPA coast-down form (40 CFR 1066 road-load
coefficients), pure numpy/scipy so the bag generator, offline analysis and tests share it:

- speed: the cycle's 1 Hz trace, in m/s, interpolated by a shape-preserving cubic (PCHIP),
  which does not overshoot (no negative speed at a stop, no peak above the trace's) and has
  a continuous derivative, the acceleration ``a = dv/dt``;
- tractive force at the wheels ``F = F0 + F1 v + F2 v^2 + m a + m g sin(grade)``, with the
  road-load terms only while the car moves (at a stop the brakes hold it and no torque
  passes the axle);
- wheel torque ``T_w = r F``; pinion speed ``w_p = i v / r``;
- pinion torque ``T_p = T_w / (i eta)`` when driving (``T_w >= 0``) and ``T_p = T_w eta / i``
  on overrun: negative, the coast flank loaded, the axle losses now reducing the torque
  that reaches the pinion. The whole braking force is taken through the driveline (no
  friction-brake share), an upper bound of the coast-side load.

Units: SI inside (s, m/s, m/s^2, N, rad/s, N*m); km/h only in the cycle files.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv
import dataclasses
import hashlib
import math

import numpy as np

GRAVITY_M_S2 = 9.80665
KMH = 1.0 / 3.6  # m/s per km/h

#: SHA-256 of the bundled WLTC class 3b file, bags/drive_cycles (source: bags/README.md).
WLTC_CLASS3B_SHA256 = 'd6f960e2fded87cfc272b756c462d78f531b82bb9e4dd6c87530429a64dcb2f2'


@dataclasses.dataclass(frozen=True)
class VehicleModel:
    """
    Vehicle and axle data; defaults: the EPA 2022 Test Car List Subaru BRZ with the pair.

    Road-load coefficients and test weight are the published BRZ figures; the axle ratio is
    the example pair's 41/10 (the BRZ's is 4.10 too); the rolling radius is a typical value
    for such a car (0.31-0.33 m); the axle efficiency is an assumed value.
    """

    mass_kg: float = 1417.0
    f0_n: float = 120.1
    f1_n_per_m_s: float = 3.435
    f2_n_per_m2_s2: float = 0.3820
    axle_ratio: float = 41.0 / 10.0
    rolling_radius_m: float = 0.32
    axle_efficiency: float = 0.95
    grade_rad: float = 0.0

    def __post_init__(self):
        """Validate once, naming the field and the accepted range."""
        for name in ('mass_kg', 'axle_ratio', 'rolling_radius_m'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        if not 0.0 < self.axle_efficiency <= 1.0:
            raise ValueError(f'axle_efficiency must be in (0, 1], got {self.axle_efficiency}')
        for name in ('f0_n', 'f1_n_per_m_s', 'f2_n_per_m2_s2'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')


@dataclasses.dataclass(frozen=True)
class DriveCycle:
    """A speed trace: times (s) and target vehicle speeds (km/h)."""

    time_s: np.ndarray
    speed_kmh: np.ndarray

    def interpolant(self):
        """Vehicle speed v(t) in m/s, shape-preserving cubic through the trace."""
        # Imported here: scipy.interpolate costs about a second of every start-up that
        # reads no drive cycle (analyze, the node).
        from scipy.interpolate import PchipInterpolator
        return PchipInterpolator(self.time_s, self.speed_kmh * KMH)

    def distance_m(self) -> float:
        """Distance (m) under the interpolated speed over the whole cycle."""
        speed = self.interpolant()
        return float(speed.integrate(self.time_s[0], self.time_s[-1]))


def load_drive_cycle(path, sha256: str | None = None) -> DriveCycle:
    """
    Read a ``time_s,speed_kmh`` CSV (one row per second from t = 0).

    ``sha256``, when given, must match the file (guards generated data against a changed
    source).
    """
    with open(path, 'rb') as stream:
        raw = stream.read()
    if sha256 is not None and hashlib.sha256(raw).hexdigest() != sha256:
        raise ValueError(f'{path}: SHA-256 differs from the documented {sha256}')
    try:
        rows = list(csv.reader(raw.decode('utf-8').splitlines()))
    except UnicodeDecodeError:
        raise ValueError(f'{path}: not a UTF-8 text file') from None
    if not rows or [c.strip() for c in rows[0]] != ['time_s', 'speed_kmh']:
        raise ValueError(f'{path}: expected header time_s,speed_kmh')
    values = []
    for line, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        try:
            if len(row) != 2:
                raise ValueError
            values.append([float(c) for c in row])
        except ValueError:
            raise ValueError(f'{path}: line {line}: expected two numbers time_s,speed_kmh') \
                from None
    data = np.array(values, dtype=float).reshape(-1, 2)
    if not np.isfinite(data).all():
        raise ValueError(f'{path}: non-finite time or speed')
    time_s, speed_kmh = data[:, 0], data[:, 1]
    if len(time_s) < 2 or not np.all(np.diff(time_s) > 0):
        raise ValueError(f'{path}: times must increase')
    if np.any(speed_kmh < 0):
        raise ValueError(f'{path}: negative speed')
    return DriveCycle(time_s, speed_kmh)


@dataclasses.dataclass(frozen=True)
class PinionLoad:
    """Vehicle and pinion quantities at the sample times, all arrays of the same length."""

    time_s: np.ndarray
    vehicle_speed_m_s: np.ndarray
    acceleration_m_s2: np.ndarray
    tractive_force_n: np.ndarray
    wheel_torque_n_m: np.ndarray
    pinion_speed_rad_s: np.ndarray
    pinion_torque_n_m: np.ndarray


def pinion_load(cycle: DriveCycle, time_s, model: VehicleModel = VehicleModel()
                ) -> PinionLoad:
    """Evaluate the vehicle model of the module docstring at the times ``time_s`` (s)."""
    time_s = np.asarray(time_s, dtype=float)
    speed = cycle.interpolant()
    v = np.maximum(speed(time_s), 0.0)
    a = speed.derivative()(time_s)
    moving = v > 0.0
    road = np.where(moving,
                    model.f0_n + model.f1_n_per_m_s * v + model.f2_n_per_m2_s2 * v * v, 0.0)
    force = road + model.mass_kg * (a + GRAVITY_M_S2 * math.sin(model.grade_rad))
    # Standing still with no acceleration demand: held by the brakes, nothing on the axle.
    force = np.where(moving | (a > 0.0), force, 0.0)
    wheel_torque = model.rolling_radius_m * force
    i, eta = model.axle_ratio, model.axle_efficiency
    pinion_torque = np.where(wheel_torque >= 0.0, wheel_torque / (i * eta),
                             wheel_torque * eta / i)
    pinion_speed = i * v / model.rolling_radius_m
    return PinionLoad(time_s, v, a, force, wheel_torque, pinion_speed, pinion_torque)


def sample_times(duration_s: float, rate_hz: int) -> np.ndarray:
    """Return times 0, 1/rate, ... duration (s), computed from integers so they are exact."""
    count = int(round(duration_s * rate_hz))
    return np.arange(count + 1, dtype=np.int64) / float(rate_hz)
