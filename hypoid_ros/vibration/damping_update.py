"""
Bayesian update of the assumed damping range by identified modal dampings.

The uncertainty samples of docs/theory.md section 14 are draws from the prior of the
assumed values. Each sample's damping ratio and damping reading give the matched modes
their modal damping ratios; the identified half-power dampings (normal, sigma from their
95 % intervals) give each sample a likelihood, hence a posterior weight (importance
weights: the samples already follow the prior). The weighted central 95 % of the damping
ratio becomes the narrowed ``damping_ratio_range``; what the dampings do not see (TE scale
and phases) keeps its range (docs/calibration.md section 4). Where the identified dampings
are so precise that few samples carry the weight (the rig's: one), the samples no longer
resolve the posterior, and the range is widened to the fit's own 95 % interval.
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
from typing import Tuple

from hypoid_ros.dynamics.uncertainty import sample_design
from hypoid_ros.vibration import model_fit as fit
import numpy as np

# The design of theory 14.1 (same seed), with one damping level per sample: the Latin
# hypercube then puts exactly one sample in each of SAMPLES equal strata of the range, so
# the posterior resolves the damping ratio to 1/SAMPLES of the prior range.
SAMPLES = 256
CREDIBLE = 0.95
# Fewer effective samples than this do not resolve a posterior interval.
MIN_EFFECTIVE_SAMPLES = 20.0
UNCHANGED = (
    ('assumed.uncertainty.damping_models', "kept: one mode's damping is met by either "
     'reading at another damping ratio (the posterior share of each is reported)'),
    ('assumed.uncertainty.transmission_error_scale_range', 'kept: resonance speeds and '
     'widths do not depend on the TE amplitude'),
    ('assumed.uncertainty.te_stiffness_phase_span_deg', 'kept: not observable in '
     'resonance speeds and widths'))


@dataclass(frozen=True, eq=False)
class DampingUpdate:
    """
    Posterior of the damping ratio over the uncertainty samples.

    ``damping_ratio``, ``damping_model`` and ``weight`` per sample (weights sum to 1);
    ``prior_range`` and ``posterior_range`` (central ``CREDIBLE`` by stratum edges, widened
    to hold the calibrated nominal); ``effective_samples`` = 1 / sum(w^2);
    ``model_share``: posterior weight of each damping reading; ``unchanged``: the ranges
    kept, each with its reason.
    """

    damping_ratio: np.ndarray
    damping_model: tuple
    weight: np.ndarray
    prior_range: Tuple[float, float]
    posterior_range: Tuple[float, float]
    effective_samples: float
    model_share: dict
    unchanged: tuple = UNCHANGED

    @property
    def posterior_mean(self):
        """Return the posterior mean damping ratio."""
        return float(self.weight @ self.damping_ratio)

    def apply(self, config):
        """Return ``config`` with its damping range replaced by the posterior one."""
        return replace(config, uncertainty=replace(
            config.uncertainty, damping_ratio_range=tuple(self.posterior_range)))


def _credible_range(zeta, weight, lo, hi, credible):
    """Central ``credible`` interval of the weighted strata, by their edges."""
    half_width = 0.5 * (hi - lo) / len(zeta)
    order = np.argsort(zeta)
    cumulative = np.cumsum(weight[order])
    tail = 0.5 * (1.0 - credible)
    first = order[min(np.searchsorted(cumulative, tail), len(zeta) - 1)]
    last = order[min(np.searchsorted(cumulative, 1.0 - tail), len(zeta) - 1)]
    return (max(lo, float(zeta[first] - half_width)), min(hi, float(zeta[last] + half_width)))


def update_damping(config, resonances, samples=SAMPLES, credible=CREDIBLE,
                   fitted_interval=None):
    """
    Posterior weights of the damping samples given identified gear resonances.

    :param config: the calibrated GearPairConfig (its stiffness is the fitted one; its
        ``uncertainty`` the prior).
    :param resonances: SOURCE_GEAR :class:`IdentifiedResonance` s with matched modes.
    :param fitted_interval: the fitted damping ratio's 95 % interval; the posterior range
        covers it when fewer than MIN_EFFECTIVE_SAMPLES carry the weight.
    """
    ranges = config.uncertainty
    design = sample_design(ranges, config.excitation.harmonics, samples, samples)
    identified = np.array([item.damping_ratio for item in resonances])
    sigma = np.array([fit.sigma_of(item.damping_ci, 'damping_ci') for item in resonances])
    log_likelihood = np.empty(design.count)
    for (zeta, reading), rows in design.cases():
        trial = fit.TrialModel(config, 1.0, zeta, damping_model=reading)
        modal = np.array([trial.modal_damping_at(item) for item in resonances])
        log_likelihood[rows] = -0.5 * float((((modal - identified) / sigma) ** 2).sum())
    weight = np.exp(log_likelihood - log_likelihood.max())
    weight /= weight.sum()
    lo, hi = ranges.damping_ratio_range
    low, high = _credible_range(design.damping_ratio, weight, lo, hi, credible)
    nominal = config.damping_ratio
    effective = float(1.0 / (weight ** 2).sum())
    if fitted_interval is not None and effective < MIN_EFFECTIVE_SAMPLES:
        low = max(lo, min(low, float(fitted_interval[0])))
        high = min(hi, max(high, float(fitted_interval[1])))
    share = {name: float(weight[[m == name for m in design.damping_model]].sum())
             for name in ranges.damping_models}
    return DampingUpdate(
        damping_ratio=design.damping_ratio, damping_model=design.damping_model,
        weight=weight, prior_range=(float(lo), float(hi)),
        posterior_range=(min(low, nominal), max(high, nominal)),
        effective_samples=effective, model_share=share)
