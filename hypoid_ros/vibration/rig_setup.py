"""
The virtual test rig's set-up and its speed profiles (docs/virtual_rig.md).

:class:`RigSetup` says how the true pair differs from the nominal gear pair file (mesh
stiffness, damping ratio), how its bearing force reaches the housing accelerometer
(:class:`~hypoid_ros.vibration.records.HousingPath`, sensor direction), and what the
sensors add (noise, tacho jitter). :class:`RigProfile` is a run: a steady lead-in, then a
linear speed ramp at constant torque.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, field
import math
from typing import Optional, Tuple

from hypoid_ros.common.conventions import flank_of
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.vibration.records import HousingPath
import numpy as np

# A 10 kg housing moves 0.1 m/s^2 per N below its first mode; that mode at 2000 Hz, damping
# ratio 0.03, lies on order 20 at 6000 rpm and on no mode of the gear-pair model.
DEFAULT_HOUSING = HousingPath(gain=0.1, mode_hz=2000.0, damping_ratio=0.03)
# The sensor's anti-alias limit as a share of the sample rate: the mesh harmonics the rig
# synthesises must stay below it over a run.
ANTI_ALIAS_SHARE = 0.45


@dataclass(frozen=True)
class RigSetup:
    """
    The true pair, its transfer path and the sensors of the virtual rig.

    ``gear_pair_path``: the nominal gear pair file (None: the package's example pair);
    the true pair has its mesh stiffness times ``mesh_stiffness_scale`` and the damping
    ratio ``damping_ratio``. The accelerometer sees the pinion's bearing force weighted by
    ``sensor_weights`` over its (tangential, radial, axial) directions (a unit vector)
    through ``housing``. ``mesh_harmonics`` mesh harmonics are synthesised;
    ``runout_modulation`` modulates the acceleration at the pinion's shaft order
    (1 + m cos(theta)): sidebands of m / 2 at orders n z_p +- 1. Noise: white, RMS = the
    run's signal RMS / 10^(snr_db / 20); samples beyond +-``range_m_s2`` saturate. Tacho:
    ``tacho_pulses_per_rev`` edges per revolution with ``tacho_jitter_s`` RMS timing
    jitter, a speed every 1 / ``speed_rate_hz`` s from the edges counted since the last
    one. Housing acceleration at ``sample_rate_hz`` in blocks of ``block_samples``.
    """

    gear_pair_path: Optional[str] = None
    mesh_stiffness_scale: float = 1.06
    damping_ratio: float = 0.04
    housing: HousingPath = field(default=DEFAULT_HOUSING)
    sensor_weights: Tuple[float, float, float] = (0.0, 1.0, 0.0)
    mesh_harmonics: int = 5
    runout_modulation: float = 0.05
    snr_db: float = 20.0
    range_m_s2: float = 100.0
    tacho_pulses_per_rev: int = 60
    tacho_jitter_s: float = 1.0e-6
    speed_rate_hz: float = 100.0
    sample_rate_hz: float = 20000.0
    block_samples: int = 200
    frame_id: str = 'housing_accelerometer'
    seed: int = 20260101
    # Speed step [rpm] of the grid the harmonic coefficients are interpolated on.
    grid_step_rpm: float = 2.0

    def __post_init__(self):
        """Refuse a value outside its range, naming the field."""
        _positive('mesh_stiffness_scale', self.mesh_stiffness_scale)
        _within('damping_ratio', self.damping_ratio, 0.0, 1.0)
        _positive('housing.gain', self.housing.gain)
        _positive('housing.mode_hz', self.housing.mode_hz)
        _within('housing.damping_ratio', self.housing.damping_ratio, 0.0, 1.0)
        weights = np.asarray(self.sensor_weights, dtype=float)
        if weights.shape != (3,) or abs(float(np.linalg.norm(weights)) - 1.0) > 1e-9:
            raise ConfigError('sensor_weights', self.sensor_weights,
                              'a unit vector over (tangential, radial, axial)')
        if not 1 <= int(self.mesh_harmonics) <= 10:
            raise ConfigError('mesh_harmonics', self.mesh_harmonics, 'an integer in [1, 10]')
        _within('runout_modulation', self.runout_modulation, 0.0, 0.5)
        _within('snr_db', self.snr_db, 0.0, 200.0)
        _positive('range_m_s2', self.range_m_s2)
        if int(self.tacho_pulses_per_rev) < 1:
            raise ConfigError('tacho_pulses_per_rev', self.tacho_pulses_per_rev, '>= 1')
        _within('tacho_jitter_s', self.tacho_jitter_s, 0.0, 1e-3)
        _within('speed_rate_hz', self.speed_rate_hz, 1.0, 10000.0)
        _within('sample_rate_hz', self.sample_rate_hz, 1000.0, 1.0e6)
        if int(self.block_samples) < 1:
            raise ConfigError('block_samples', self.block_samples, '>= 1')
        _within('grid_step_rpm', self.grid_step_rpm, 0.01, 100.0)

    @property
    def noise_factor(self) -> float:
        """Noise RMS per signal RMS."""
        return 10.0 ** (-self.snr_db / 20.0)


def _positive(name, value):
    if not (math.isfinite(value) and value > 0.0):
        raise ConfigError(name, value, '> 0')


def _within(name, value, lo, hi):
    if not (math.isfinite(value) and lo <= value <= hi):
        raise ConfigError(name, value, 'in [{:g}, {:g}]'.format(lo, hi))


@dataclass(frozen=True)
class RigProfile:
    """
    One run: ``lead_in_s`` at ``start_rpm``, then linear to ``end_rpm`` in ``ramp_s``.

    Pinion torque ``torque_n_m`` throughout (its sign with the speed's picks the flank);
    the pinion angle is 0 at t = 0.
    """

    name: str
    torque_n_m: float
    start_rpm: float
    end_rpm: float
    ramp_s: float
    lead_in_s: float = 1.0

    @property
    def duration_s(self) -> float:
        """Return the run's length [s]."""
        return self.lead_in_s + self.ramp_s

    @property
    def flank(self) -> str:
        """Return the loaded flank."""
        return flank_of(self.start_rpm, self.torque_n_m)

    @property
    def rate_rpm_s(self) -> float:
        """Return the ramp's speed change per second [rpm/s]."""
        return (self.end_rpm - self.start_rpm) / self.ramp_s

    def speed_rpm(self, t_s):
        """Return the pinion speed [rpm] at times [s]."""
        ramp = np.clip(np.asarray(t_s, dtype=float) - self.lead_in_s, 0.0, self.ramp_s)
        return self.start_rpm + self.rate_rpm_s * ramp

    def angle_rad(self, t_s):
        """Return the pinion angle [rad] at times [s] (0 at t = 0), the speed's integral."""
        t = np.asarray(t_s, dtype=float)
        ramp = np.clip(t - self.lead_in_s, 0.0, self.ramp_s)
        beyond = np.clip(t - self.duration_s, 0.0, None)
        revs_s = (self.start_rpm * (t - beyond) + 0.5 * self.rate_rpm_s * ramp ** 2
                  + self.end_rpm * beyond) / 60.0
        return 2.0 * math.pi * revs_s

    def time_at_angle(self, angle_rad):
        """Return the times [s] at which the pinion reaches angles [rad] (inverse of angle)."""
        revs = np.asarray(angle_rad, dtype=float) / (2.0 * math.pi)
        w0, rate = self.start_rpm / 60.0, self.rate_rpm_s / 60.0
        lead_revs = w0 * self.lead_in_s
        end_revs = float(self.angle_rad(self.duration_s)) / (2.0 * math.pi)
        extra = np.clip(revs, None, end_revs) - lead_revs
        extra = np.clip(extra, 0.0, None)
        # w0 tau + rate tau^2 / 2 = extra, in the cancellation-free form of the root.
        tau = 2.0 * extra / (w0 + np.sqrt(w0 * w0 + 2.0 * rate * extra))
        after = np.clip(revs - end_revs, 0.0, None) / (self.end_rpm / 60.0)
        return np.where(revs <= lead_revs, revs / w0, self.lead_in_s + tau + after)


#: The run-up: drive flank, +200 N*m, 4500 -> 9500 rpm in 40 s (125 rpm/s).
RUN_UP = RigProfile('runup', 200.0, 4500.0, 9500.0, 40.0)
#: The coast-down: coast flank, -150 N*m, 9500 -> 4500 rpm in 40 s.
COAST_DOWN = RigProfile('coastdown', -150.0, 9500.0, 4500.0, 40.0)
PROFILES = (RUN_UP, COAST_DOWN)
