"""
The virtual test rig: housing vibration and tacho speed of a run of the true pair.

The true pair is the nominal gear pair with the rig's changes (:class:`RigSetup`). Its
steady bearing-force harmonics B_n (theory 7.5) at static mesh force F_bar pass the
housing path H and the sensor direction w; a run's acceleration is the quasi-stationary
synthesis

    a(t) = (1 + m cos theta) Re sum_n H(n z_p f(t)) (w . B_n(speed(t))) exp(i n z_p theta(t))

with theta the pinion angle and f its shaft frequency, the coefficients interpolated on a
fine speed grid (docs/virtual_rig.md says why it holds at the rig's sweep rate and how it
is checked against time integration), plus white noise. The speed reference is what a tacho
measures (:mod:`hypoid_ros.vibration.tacho`).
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
import functools
import math
from typing import List
import zlib

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.config import load_gear_pair
from hypoid_ros.vibration import tacho
from hypoid_ros.vibration.records import order_frequency_hz, VibrationBlock
from hypoid_ros.vibration.rig_setup import ANTI_ALIAS_SHARE, RigProfile, RigSetup
import numpy as np

PINION = 0


def rig_config(setup: RigSetup):
    """Return the true pair's GearPairConfig: the nominal file with the rig's changes."""
    nominal = load_gear_pair(setup.gear_pair_path)
    return dataclasses.replace(
        nominal, mesh_stiffness_n_per_m=nominal.mesh_stiffness_n_per_m
        * setup.mesh_stiffness_scale, damping_ratio=setup.damping_ratio)


@functools.lru_cache(maxsize=4)
def rig_analysis(setup: RigSetup) -> GearPairAnalysis:
    """Return the GearPairAnalysis of the true pair (cached per set-up)."""
    return GearPairAnalysis(rig_config(setup), warn=False)


@dataclass(frozen=True, eq=False)
class CoefficientGrid:
    """
    The sensed harmonics of the true pair over a speed grid, one flank and torque.

    ``bearing`` (n_speed, n_harm): w . B_n, the pinion's bearing force along the sensor
    [N]; ``housing`` (n_speed, n_harm): H(n z_p f) [m/s^2 per N]; ``coefficients`` their
    product [m/s^2]; ``orders`` the pinion orders n z_p.
    """

    speeds_rpm: np.ndarray
    orders: np.ndarray
    bearing: np.ndarray
    housing: np.ndarray

    @property
    def coefficients(self) -> np.ndarray:
        """Return H w . B_n [m/s^2], (n_speed, n_harm)."""
        return self.housing * self.bearing

    def at(self, speed_rpm) -> np.ndarray:
        """
        Return the coefficients at speeds [rpm], linear in real and imaginary parts.

        NaN outside the grid's speeds (nothing is extrapolated).
        """
        speed = np.asarray(speed_rpm, dtype=float)
        c = self.coefficients
        out = np.empty(speed.shape + (c.shape[1],), dtype=complex)
        for n in range(c.shape[1]):
            out[..., n] = (
                np.interp(speed, self.speeds_rpm, c[:, n].real, np.nan, np.nan)
                + 1j * np.interp(speed, self.speeds_rpm, c[:, n].imag, np.nan, np.nan))
        return out


def coefficient_grid(setup: RigSetup, flank: str, torque_n_m: float, speed_range_rpm,
                     speeds_rpm=None) -> CoefficientGrid:
    """
    Evaluate the true pair's sensed harmonics over a speed range (or at ``speeds_rpm``).

    The range is covered with a step of at most ``setup.grid_step_rpm``; cached.
    """
    if speeds_rpm is None:
        lo, hi = sorted(float(s) for s in speed_range_rpm)
        count = int(math.ceil((hi - lo) / setup.grid_step_rpm)) + 1
        return _grid(setup, flank, float(abs(torque_n_m)), lo, hi, count)
    return _evaluate(setup, flank, abs(torque_n_m), np.asarray(speeds_rpm, dtype=float))


@functools.lru_cache(maxsize=8)
def _grid(setup, flank, torque, lo, hi, count):
    return _evaluate(setup, flank, torque, np.linspace(lo, hi, count))


def _evaluate(setup, flank, torque, speeds_rpm):
    analysis = rig_analysis(setup)
    harmonics = analysis.harmonics(np.abs(speeds_rpm) * RPM_TO_RAD_S, flank)
    count = setup.mesh_harmonics
    force = float(analysis.static_force(torque))
    total = (harmonics.bearing_te[:, :count, PINION]
             + force * harmonics.bearing_stiffness[:, :count, PINION])
    bearing = total @ np.asarray(setup.sensor_weights, dtype=float)
    orders = analysis.pinion_teeth * harmonics.orders[:count]
    frequency = order_frequency_hz(orders[None, :], np.abs(speeds_rpm)[:, None])
    return CoefficientGrid(speeds_rpm=speeds_rpm, orders=orders.astype(float),
                           bearing=bearing, housing=setup.housing.response(frequency))


def check_bandwidth(setup: RigSetup, profile: RigProfile) -> None:
    """Refuse a profile whose highest synthesised harmonic passes the anti-alias limit."""
    top = max(abs(profile.start_rpm), abs(profile.end_rpm)) / 60.0
    highest = top * rig_analysis(setup).pinion_teeth * setup.mesh_harmonics
    limit = ANTI_ALIAS_SHARE * setup.sample_rate_hz
    if highest > limit:
        raise ConfigError('mesh_harmonics', setup.mesh_harmonics,
                          'harmonics below the anti-alias limit {:g} Hz at {:g} rpm '
                          '(the highest is at {:.0f} Hz)'.format(
                              limit, top * 60.0, highest))


def housing_acceleration(setup: RigSetup, profile: RigProfile, t_s) -> np.ndarray:
    """Return the noise-free housing acceleration [m/s^2] of a run at times [s]."""
    t = np.asarray(t_s, dtype=float)
    speed = profile.speed_rpm(t)
    theta = profile.angle_rad(t)
    grid = coefficient_grid(setup, profile.flank, profile.torque_n_m,
                            (profile.start_rpm, profile.end_rpm))
    coefficients = grid.at(speed)
    out = np.zeros(t.shape)
    for n, order in enumerate(grid.orders):
        out += (coefficients[..., n] * np.exp(1j * order * theta)).real
    if setup.runout_modulation:
        out *= 1.0 + setup.runout_modulation * np.cos(theta)
    return out


@dataclass(frozen=True, eq=False)
class RigRun:
    """
    One generated run: the tacho speed reference and the housing-vibration blocks.

    Speed samples: measurement times ``speed_t_ns`` (the middle of their counting window),
    the times they are delivered ``speed_publish_ns`` (the window's end, every
    1 / speed_rate_hz), the tacho speed ``speed_rpm``, the true speed at the stamp
    ``true_speed_rpm`` and the torque ``torque_n_m``. ``blocks``: VibrationBlocks whose
    samples are float32 values (what a bag stores). ``signal_rms`` / ``noise_rms``
    [m/s^2]: the noise-free signal's RMS over the run and the noise's design RMS;
    ``saturated``: samples clipped at the sensor's range.
    """

    profile: RigProfile
    start_ns: int
    speed_t_ns: np.ndarray
    speed_publish_ns: np.ndarray
    speed_rpm: np.ndarray
    true_speed_rpm: np.ndarray
    torque_n_m: np.ndarray
    blocks: List[VibrationBlock]
    signal_rms: float
    noise_rms: float
    saturated: int


def run_seeds(setup: RigSetup, profile: RigProfile):
    """Return the (noise, tacho) random generators of a run: fixed by seed and profile name."""
    sequence = np.random.SeedSequence([setup.seed, zlib.crc32(profile.name.encode())])
    noise, jitter = sequence.spawn(2)
    return np.random.default_rng(noise), np.random.default_rng(jitter)


def rig_run(setup: RigSetup, profile: RigProfile, start_ns: int = 0) -> RigRun:
    """
    Generate one run of the rig: tacho speed, torque and housing-vibration blocks.

    Times are integer ns from ``start_ns`` (the first sample's time); the same set-up and
    profile give the same numbers.
    """
    check_bandwidth(setup, profile)
    noise_rng, tacho_rng = run_seeds(setup, profile)
    rate = setup.sample_rate_hz
    per_block = setup.block_samples
    blocks = int(profile.duration_s * rate) // per_block
    count = blocks * per_block
    t = np.arange(count) / rate
    clean = housing_acceleration(setup, profile, t)
    signal_rms = float(np.sqrt(np.mean(clean ** 2)))
    noise_rms = signal_rms * setup.noise_factor
    measured = clean + noise_rms * noise_rng.standard_normal(count)
    limit = setup.range_m_s2
    saturated = int(np.count_nonzero(np.abs(measured) > limit))
    samples = np.clip(measured, -limit, limit).astype(np.float32).astype(np.float64)
    step_ns = 1e9 / rate
    out_blocks = [
        VibrationBlock(stamp_ns=start_ns + int(round(k * per_block * step_ns)),
                       sample_rate_hz=rate,
                       samples=samples[k * per_block:(k + 1) * per_block])
        for k in range(blocks)]
    speed = tacho.tacho_speed(profile, setup.tacho_pulses_per_rev, setup.tacho_jitter_s,
                              setup.speed_rate_hz, tacho_rng)
    return RigRun(
        profile=profile, start_ns=start_ns,
        speed_t_ns=start_ns + np.round(speed.stamp_s * 1e9).astype(np.int64),
        speed_publish_ns=start_ns + np.round(speed.publish_s * 1e9).astype(np.int64),
        speed_rpm=speed.speed_rpm, true_speed_rpm=profile.speed_rpm(speed.stamp_s),
        torque_n_m=np.full(len(speed.speed_rpm), float(profile.torque_n_m)),
        blocks=out_blocks, signal_rms=signal_rms, noise_rms=noise_rms, saturated=saturated)
