"""
Calibration of the gear-pair model to the resonances of a run-up or coast-down.

:func:`calibrate` fits what the identified gear resonances make observable and no more
(docs/calibration.md): the mesh stiffness scale and the damping ratio, by weighted least
squares (``scipy.optimize.least_squares``) of the model's critical speeds and modal damping
ratios against the identified speeds and half-power dampings, each weighted by its 95 %
interval. Identifiability, parameter intervals and correlations come from the Jacobian at
the solution. The transmission-error scale is reported unidentifiable: only amplitudes see
it, and they see it only times the housing transfer gain. Resonances of the transfer path
go to :mod:`hypoid_ros.vibration.transfer_path`, never into the gear parameters.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, replace
from typing import Optional, Tuple

from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.critical_speed import CriticalSpeed
from hypoid_ros.vibration import model_fit as fit
from hypoid_ros.vibration.damping_update import DampingUpdate, update_damping
from hypoid_ros.vibration.prediction import OrderPrediction, RADIAL
from hypoid_ros.vibration.records import IdentifiedResonance
from hypoid_ros.vibration.transfer_path import estimate_gain, estimate_path
from hypoid_ros.vibration.transfer_path import HousingPathEstimate
import numpy as np
from scipy.optimize import least_squares

STIFFNESS = 'mesh_stiffness_scale'
DAMPING = 'damping_ratio'
TE_SCALE = 'transmission_error_scale'
FIELDS = {STIFFNESS: 'pair.mesh_stiffness_N_per_m (factor)', DAMPING: 'pair.damping_ratio',
          TE_SCALE: 'assumed.excitation.transmission_error_um (factor)'}
# A parameter counts as identified when its 95 % half-interval is below this share of its
# value and the relative Jacobian is this far from singular (condition number).
IDENTIFIED_RELATIVE_CI = 0.25
MAX_CONDITION = 1.0e8
BOUNDS = ((0.25, 1.0e-3, 0.01), (4.0, 0.5, 100.0))
# Relative finite-difference step: the critical speeds are solved to 1e-11 (theory 5.4).
DIFF_STEP = 1.0e-6
TE_NOTE = ('not identifiable: resonance speeds and widths do not depend on it; the '
           'amplitudes see it only times the unknown housing transfer gain (give the gain '
           'to fit it)')


@dataclass(frozen=True)
class FittedParameter:
    """One parameter: its file value before and after, 95 % interval, identifiability."""

    name: str
    field: str
    initial: float
    value: float
    ci_95: Tuple[float, float]
    identifiable: bool
    relative_sensitivity: float
    note: str = ''


@dataclass(frozen=True, eq=False)
class Identifiability:
    """
    The relative Jacobian d(weighted residual) / d(ln parameter) at the solution.

    ``singular_values`` and ``condition_number`` of it; ``correlation`` of the fitted
    parameters (``names``) from the covariance (J^T J)^-1.
    """

    names: Tuple[str, ...]
    singular_values: np.ndarray
    condition_number: float
    correlation: np.ndarray


@dataclass(frozen=True)
class ResonanceComparison:
    """One gear resonance against the model's critical speed before and after calibration."""

    resonance: IdentifiedResonance
    before: Optional[CriticalSpeed]
    after: Optional[CriticalSpeed]

    @staticmethod
    def _shift(identified, model):
        return None if model is None else 100.0 * (identified - model.speed_rpm) / model.speed_rpm

    @property
    def shift_before_percent(self):
        """Return 100 (identified - predicted) / predicted with the nominal model."""
        return self._shift(self.resonance.speed_rpm, self.before)

    @property
    def shift_after_percent(self):
        """Return 100 (identified - predicted) / predicted with the calibrated model."""
        return self._shift(self.resonance.speed_rpm, self.after)


@dataclass(frozen=True, eq=False)
class Calibration:
    """
    What :func:`calibrate` found.

    ``config``: the calibrated GearPairConfig (with the narrowed damping range);
    ``parameters``: by name; ``comparisons``: every gear resonance before and after;
    ``path``: the housing path estimate from the path resonances; ``chi_square`` and
    ``degrees_of_freedom`` of the fit.
    """

    config: object
    parameters: dict
    identifiability: Identifiability
    comparisons: Tuple[ResonanceComparison, ...]
    path: HousingPathEstimate
    damping_update: Optional[DampingUpdate]
    chi_square: float
    degrees_of_freedom: int


def _covariance(jac, residuals):
    """(J^T J)^-1, inflated by the reduced chi-square when the residuals exceed the CIs."""
    m, n = jac.shape
    cov = np.linalg.pinv(jac.T @ jac)
    if m > n:
        cov = cov * max(1.0, float(residuals @ residuals) / (m - n))
    return cov


def _identifiability(names, x, jac, cov):
    relative = jac * x[None, :]
    singular = np.linalg.svd(relative, compute_uv=False)
    condition = float(singular[0] / singular[-1]) if singular[-1] > 0.0 else float('inf')
    sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    with np.errstate(divide='ignore', invalid='ignore'):
        corr = cov / np.outer(sd, sd)
    return Identifiability(tuple(names), singular, condition, corr), relative


def calibrate(config, resonances, transfer_gain=None, torques_n_m=None, direction=RADIAL,
              amplitude_ci_relative=0.2, order_amplitudes=None, update_samples=None):
    """
    Fit the mesh stiffness scale and damping ratio (and the TE scale) to resonances.

    :param config: the nominal :class:`~hypoid_ros.dynamics.config.GearPairConfig`.
    :param resonances: list of :class:`~hypoid_ros.vibration.records.IdentifiedResonance`;
        SOURCE_GEAR ones (with their matched critical speed) enter the fit, SOURCE_PATH
        ones the housing path estimate.
    :param transfer_gain: the housing transfer gain [m/s^2 per N], when known from
        elsewhere: the peak amplitudes then enter the fit and make the TE scale observable;
        ``torques_n_m`` (flank -> the run's pinion torque) and ``direction`` (the sensor's
        weight over the pinion's tangential, radial, axial force) are then needed, and
        ``amplitude_ci_relative`` is the peak amplitudes' 95 % relative interval.
    :param order_amplitudes: the runs' :class:`~hypoid_ros.vibration.records.OrderAmplitudes`
        (without a known gain): the housing path's gain is then estimated from them away
        from resonance, through the calibrated model (sensor ``direction``).
    :param update_samples: samples of the Bayesian damping update (default: its own).
    :raises ConfigError: a record or argument calibration cannot use (the field is named).
    """
    gear, path_items = fit.check_resonances(resonances)
    amplitudes = None if transfer_gain is None else fit.amplitude_model(
        gear, estimate_path(path_items).path(gain=transfer_gain), torques_n_m, direction,
        amplitude_ci_relative)
    names = (STIFFNESS, DAMPING) + (() if amplitudes is None else (TE_SCALE,))
    x0 = np.array([1.0, config.damping_ratio, 1.0][:len(names)])
    trials = {}

    def trial(x):
        key = (float(x[0]), float(x[1]))
        if key not in trials:
            trials.clear()  # one point and its finite differences at a time
            trials[key] = fit.TrialModel(config, *key)
        return trials[key]

    if gear:
        def residuals(x):
            te_scale = x[2] if len(x) > 2 else 1.0
            return np.array(fit.weighted_residuals(trial(x), gear, te_scale, amplitudes))
        bounds = tuple(b[:len(names)] for b in BOUNDS)
        result = least_squares(residuals, x0, bounds=bounds, x_scale=x0,
                               diff_step=DIFF_STEP, method='trf')
        x, jac, r = result.x, result.jac, result.fun
        cov = _covariance(jac, r)
        ident, relative = _identifiability(names, x, jac, cov)
        chi2, dof = float(r @ r), len(r) - len(x)
    else:
        x = x0
        cov = np.full((len(names),) * 2, np.inf)
        ident = Identifiability(names, np.zeros(0), float('inf'),
                                np.full((len(names),) * 2, np.nan))
        relative, chi2, dof = np.zeros((0, len(names))), 0.0, 0
    parameters = {}
    for j, name in enumerate(names):
        half = fit.Z95 * float(np.sqrt(cov[j, j]))
        ok = bool(gear) and half < IDENTIFIED_RELATIVE_CI * x[j] and (
            ident.condition_number < MAX_CONDITION)
        parameters[name] = FittedParameter(
            name=name, field=FIELDS[name], initial=float(x0[j]),
            value=float(x[j]) if ok else float(x0[j]),
            ci_95=(float(x[j] - half), float(x[j] + half)), identifiable=ok,
            relative_sensitivity=float(np.linalg.norm(relative[:, j])),
            note='' if ok else 'not identifiable from these resonances: left unchanged')
    if amplitudes is None:
        parameters[TE_SCALE] = FittedParameter(
            name=TE_SCALE, field=FIELDS[TE_SCALE], initial=1.0, value=1.0,
            ci_95=(float('nan'), float('nan')), identifiable=False, relative_sensitivity=0.0,
            note=TE_NOTE)
    scale, zeta = parameters[STIFFNESS].value, parameters[DAMPING].value
    calibrated = fit.scaled_te(fit.configured(config, scale, zeta), parameters[TE_SCALE].value)
    update = None
    if gear and parameters[DAMPING].identifiable:
        update = update_damping(calibrated, gear, fitted_interval=parameters[DAMPING].ci_95,
                                **({} if update_samples is None else
                                   {'samples': update_samples}))
        calibrated = update.apply(calibrated)
    before = fit.TrialModel(config, 1.0, config.damping_ratio)
    after = fit.TrialModel(config, scale, zeta)
    comparisons = tuple(ResonanceComparison(item, before.critical_of(item),
                                            after.critical_of(item)) for item in gear)
    path = estimate_path(path_items)
    if transfer_gain is not None:
        path = replace(path, gain=float(transfer_gain), gain_ci=(float(transfer_gain),) * 2)
    elif order_amplitudes:
        unit = OrderPrediction(GearPairAnalysis(calibrated, warn=False), path.path(gain=1.0),
                               band_statistic='nominal', direction=direction)
        path = estimate_gain(path, unit, order_amplitudes)
    return Calibration(config=calibrated, parameters=parameters, identifiability=ident,
                       comparisons=comparisons, path=path, damping_update=update,
                       chi_square=chi2, degrees_of_freedom=dof)
