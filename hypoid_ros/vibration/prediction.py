"""
The housing acceleration the model predicts at the mesh orders (docs/calibration.md section 5).

The pinion's bearing force harmonic n at static mesh force F_bar is
``B_n = bearing_te_n + F_bar bearing_stiffness_n`` (docs/theory.md 7.5); the sensor sees its
component along a unit weight ``w`` over the pinion's tangential, radial and axial
directions, through the housing path: ``a_n = |H(f_n)| |w . B_n|`` at f_n = n z_p |speed| / 60.
:class:`OrderPrediction` tabulates ``w . bearing_te`` and ``w . bearing_stiffness`` over
speed once, for the nominal model and every damping case of the uncertainty samples
(docs/theory.md section 14), so that a query costs an interpolation and a percentile.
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
import math
import time

from hypoid_ros.common.conventions import FLANK_DRIVE, FLANK_NONE, flank_of, FLANKS
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.dynamics import excitation as exc
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics import uncertainty as unc
from hypoid_ros.monitor.conditions import BAND_NOMINAL, BAND_P95
from hypoid_ros.vibration.records import order_frequency_hz
import numpy as np
from scipy.interpolate import CubicSpline

# The sensor's default reading: the pinion bearing force along the pinion's radial direction.
RADIAL = (0.0, 1.0, 0.0)
# The percentile of the samples each band statistic of the monitor stands for.
BAND_STATISTICS = {BAND_P95: 95.0, BAND_NOMINAL: None}
# Table nodes: speed 0, then geometric steps of this fraction from MIN_NODE_RPM up. A
# resonance's half-power band in speed is 2 zeta wide relative to its speed, so a constant
# relative step resolves every band alike: 1 % gives about four nodes across the band of
# the least damped mode the mesh strains (zeta 0.019, docs/theory.md 5.4).
SPEED_STEP_FRACTION = 0.01
MIN_NODE_RPM = 30.0
PINION = 0


@dataclass(frozen=True, eq=False)
class PredictedAmplitude:
    """
    Predicted housing acceleration amplitudes [m/s^2] at ``orders`` for one operating point.

    ``nominal``: the nominal model; ``band``: at ``band_statistic`` over the uncertainty
    samples (the nominal again for 'nominal'). Both are NaN only where ``in_range`` is
    False (a speed beyond the table).
    """

    orders: np.ndarray
    nominal: np.ndarray
    band: np.ndarray
    band_statistic: str
    flank: str
    in_range: bool


def unit_direction(direction):
    """Return ``direction`` (3 weights over tangential, radial, axial) scaled to unit length."""
    weights = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(weights)) if weights.shape == (3,) else 0.0
    if not (math.isfinite(norm) and norm > 0.0):
        raise ConfigError('direction', list(np.ravel(direction)),
                          'three finite weights over the pinion tangential, radial and '
                          'axial directions, not all zero')
    return weights / norm


def bearing_projection(harmonics, weights):
    """``(w . bearing_te, w . bearing_stiffness)`` of the pinion, each (n_speed, n_harm)."""
    return (harmonics.bearing_te[:, :, PINION] @ weights,
            harmonics.bearing_stiffness[:, :, PINION] @ weights)


def speed_nodes(speed_max_rpm, step_fraction=SPEED_STEP_FRACTION):
    """Return the table's pinion speeds [rpm]: 0, then geometric steps up to the maximum."""
    count = int(math.ceil(math.log(speed_max_rpm / MIN_NODE_RPM) / math.log1p(step_fraction)))
    return np.concatenate([[0.0], np.geomspace(MIN_NODE_RPM, speed_max_rpm, count + 1)])


class OrderPrediction:
    """
    Predicted mesh-order housing acceleration through a housing path, tabulated over speed.

    :param analysis: :class:`~hypoid_ros.dynamics.analysis.GearPairAnalysis` of the pair.
    :param path: :class:`~hypoid_ros.vibration.records.HousingPath`.
    :param band_statistic: 'p95' (default) or 'nominal', as the monitor's band statistic.
    :param direction: weights over the pinion's tangential, radial and axial bearing force
        the sensor sees (scaled to unit length; default radial).
    :param mesh_harmonics: mesh harmonics tabulated (orders z_p, 2 z_p, ...).
    :param speed_max_rpm: top of the table; queries above it give NaN.
    :param samples, damping_levels: the uncertainty design (docs/theory.md 14.1).
    """

    def __init__(self, analysis, path, band_statistic=BAND_P95, direction=RADIAL,
                 mesh_harmonics=3, speed_max_rpm=10000.0, samples=unc.DEFAULT_SAMPLES,
                 damping_levels=unc.DEFAULT_DAMPING_LEVELS):
        started = time.perf_counter()
        if band_statistic not in BAND_STATISTICS:
            raise ConfigError('band_statistic', band_statistic,
                              'one of ' + ', '.join(BAND_STATISTICS))
        count = analysis.excitation.count
        if isinstance(mesh_harmonics, bool) or not 1 <= int(mesh_harmonics) <= count:
            raise ConfigError('mesh_harmonics', mesh_harmonics,
                              "an integer from 1 to {} (the gear pair file's "
                              'harmonics)'.format(count))
        if not (math.isfinite(speed_max_rpm) and speed_max_rpm > MIN_NODE_RPM):
            raise ConfigError('speed_max_rpm', speed_max_rpm,
                              'a finite speed above {:g} rpm'.format(MIN_NODE_RPM))
        self.analysis = analysis
        self.path = path
        self.band_statistic = band_statistic
        self.weights = unit_direction(direction)
        keep = slice(0, int(mesh_harmonics))
        full = analysis.excitation
        excitation = exc.Excitation(orders=full.orders[keep], te=full.te[keep],
                                    stiffness=full.stiffness[keep])
        self.orders = excitation.orders * analysis.pinion_teeth
        self.speeds_rpm = speed_nodes(speed_max_rpm)
        solver = unc.BoundsSolver(analysis, samples, damping_levels, unc.DEFAULT_PHASES)
        cases = list(solver.design.cases())
        self._te_factor = solver.design.te_factor[:, keep]
        self._case_of_sample = np.empty(solver.design.count, dtype=int)
        for k, (_, rows) in enumerate(cases):
            self._case_of_sample[rows] = k
        speeds = self.speeds_rpm * RPM_TO_RAD_S
        self._tables = {}
        for flank in FLANKS:
            models = [analysis.model(flank)] + [solver.model(flank, zeta, reading)
                                                for (zeta, reading), _ in cases]
            projected = [bearing_projection(rsp.mesh_force_harmonics(
                model, excitation, speeds, unc.DirectResponse(model, speeds)), self.weights)
                for model in models]
            # Row 0: the nominal model; rows 1..: the damping cases of the samples. A cubic
            # spline in speed: near the least damped modes a linear interpolation of the
            # complex coefficients errs by several percent between nodes (docs/calibration.md).
            self._tables[flank] = CubicSpline(self.speeds_rpm, np.stack(
                [np.stack([p[0] for p in projected]), np.stack([p[1] for p in projected])],
                axis=-1), axis=1)
        self.build_seconds = time.perf_counter() - started

    def _coefficients(self, flank, speed_rpm):
        """Interpolated (te, stiffness) projections, (1 + cases, n_harm), at |speed| [rpm]."""
        both = self._tables[flank](speed_rpm)
        return both[..., 0], both[..., 1]

    def predict(self, speed_rpm, torque_n_m):
        """
        Return the :class:`PredictedAmplitude` at every tabulated mesh order.

        The flank follows the signs of speed and torque (zero torque: the drive flank
        without static force, as the steady state takes it).
        """
        speed = abs(float(speed_rpm))
        flank = str(flank_of(float(speed_rpm), float(torque_n_m)))
        if not speed <= self.speeds_rpm[-1]:
            nan = np.full(len(self.orders), np.nan)
            return PredictedAmplitude(self.orders, nan, nan, self.band_statistic, flank,
                                      False)
        table_flank = FLANK_DRIVE if flank == FLANK_NONE else flank
        static = float(self.analysis.static_force(abs(float(torque_n_m))))
        te, stiffness = self._coefficients(table_flank, speed)
        gain = np.abs(self.path.response(order_frequency_hz(self.orders, speed)))
        nominal = gain * np.abs(te[0] + static * stiffness[0])
        percentile = BAND_STATISTICS[self.band_statistic]
        if percentile is None:
            band = nominal
        else:
            rows = 1 + self._case_of_sample
            sampled = np.abs(self._te_factor * te[rows] + static * stiffness[rows])
            band = gain * np.percentile(sampled, percentile, axis=0)
        return PredictedAmplitude(self.orders, nominal, band, self.band_statistic, flank,
                                  True)

    def amplitude(self, order, speed_rpm, torque_n_m):
        """Return (nominal, band) [m/s^2] of one mesh ``order`` (a tabulated one)."""
        matches = np.nonzero(np.isclose(self.orders, order))[0]
        if not len(matches):
            raise ConfigError('order', order, 'a tabulated mesh order ({})'.format(
                ', '.join('{:g}'.format(o) for o in self.orders)))
        result = self.predict(speed_rpm, torque_n_m)
        k = int(matches[0])
        return float(result.nominal[k]), float(result.band[k])
