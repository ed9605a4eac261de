"""
Accuracy of a surface against the direct frequency-domain computation (theory 12.2, 12.4).

K_v and F_min are compared at the query points the surface answers from the contact solution
(validity linear: contact holds); the counts of nonlinear and undefined points are reported.

Used by the test suite (which asserts the bound) and by the validation report (which
prints the statistics), so both speak of the same numbers.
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

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.surface import nonlinear_nodes as nln
from hypoid_ros.surface.table import CODE_OK
import numpy as np


@dataclass(frozen=True)
class AccuracyReport:
    """Relative errors of K_v and of the minimum force (vs max(F_bar, F_sep)), linear points."""

    points: int
    points_near_critical: int
    kv_error_max: float
    kv_error_p99: float
    kv_error_mean: float
    worst_speed_rpm: float
    worst_torque_n_m: float
    min_force_error_max: float
    contact_flag_disagreements: int
    # Largest |F_min| / reference among points whose contact-loss flags disagree.
    contact_disagreement_margin: float
    all_in_range: bool
    linear_points: int = 0
    nonlinear_points: int = 0
    undefined_points: int = 0


def direct(analysis, speeds, torques):
    """
    K_v, cycle extremes and F_sep (N) from the dynamics core at each (speed, torque) point.

    The contact solution of the physical mesh law (theory 13.8), as the surface tabulates;
    K_v is referenced to F_bar, as the surface does (theory 12.4); F_sep is the static force
    at the separation torque of that speed.
    """
    speeds = np.asarray(speeds, dtype=float)
    torques = np.asarray(torques, dtype=float)
    kv = np.empty(len(speeds))
    f_min = np.empty(len(speeds))
    f_max = np.empty(len(speeds))
    f_sep = np.empty(len(speeds))
    coast = (torques * speeds < 0.0) | ((speeds == 0.0) & (torques < 0.0))
    for flank, mask in (('drive', ~coast), ('coast', coast)):
        if not mask.any():
            continue
        harmonics = analysis.contact_harmonics(speeds[mask], flank)
        static = analysis.static_force(np.abs(torques[mask]))
        extrema = rsp.cycle_extrema(harmonics.te + static[:, None] * harmonics.stiffness,
                                    static)
        per_torque = float(analysis.static_force(1.0))
        f_sep[mask] = per_torque * nln.separation_torque(harmonics, per_torque)
        with np.errstate(divide='ignore', invalid='ignore'):
            kv[mask] = extrema.max_abs / static
        f_min[mask] = extrema.minimum
        f_max[mask] = extrema.peak
    return kv, f_max, f_min, f_sep


def random_points(surface, zeta, rng, count):
    """
    Random (speed, torque) points inside the surface; half near critical speeds.

    Half the speeds lie within +/- 2 zeta n_crit of a critical speed, where the response
    changes fastest; a tenth run in reverse; 30 % load the coast flank.
    """
    speed_max = surface.speed_range_rad_s[1]
    lo, hi = surface.torque_range_n_m
    speeds = rng.uniform(0.0, speed_max, count)
    crit = np.array([c.speed_rad_s for c in surface.critical_speeds])
    near = count // 2
    speeds[:near] = crit[rng.integers(0, crit.size, near)] * (
        1.0 + rng.uniform(-2.0 * zeta, 2.0 * zeta, near))
    speeds = np.clip(speeds, 0.0, speed_max)
    direction = np.where(rng.uniform(size=count) < 0.1, -1.0, 1.0)
    speeds *= direction
    coast = rng.uniform(size=count) < 0.3
    magnitude = np.where(coast, rng.uniform(0.0, -lo, count), rng.uniform(0.0, hi, count))
    torques = np.where(coast, -direction, direction) * magnitude
    return speeds, torques, near


def surface_accuracy(surface, analysis, count=10000, seed=20261213):
    """Compare ``surface`` with ``analysis`` (a GearPairAnalysis) at random points."""
    rng = np.random.default_rng(seed)
    speeds, torques, near = random_points(surface, analysis.config.damping_ratio, rng, count)
    result = surface.query_arrays(speeds, torques)
    kv, _, f_min, f_sep = direct(analysis, speeds, torques)
    linear = result.validity == nln.VALID_LINEAR
    kv_error = np.where(linear, np.abs(result.kv - kv) / kv, 0.0)
    worst = int(np.argmax(kv_error))
    reference = np.maximum(analysis.static_force(np.abs(torques)), f_sep)
    min_error = np.where(linear, np.abs(result.min_force_n - f_min) / reference, 0.0)
    disagree = result.contact_loss != (f_min < 0.0)
    margin = float((np.abs(f_min[disagree]) / reference[disagree]).max()) if (
        disagree.any()) else 0.0
    return AccuracyReport(
        points=count, points_near_critical=near, kv_error_max=float(kv_error.max()),
        kv_error_p99=float(np.quantile(kv_error[linear], 0.99)),
        kv_error_mean=float(kv_error[linear].mean()),
        worst_speed_rpm=float(abs(speeds[worst]) / RPM), worst_torque_n_m=float(torques[worst]),
        min_force_error_max=float(min_error.max()),
        contact_flag_disagreements=int(disagree.sum()), contact_disagreement_margin=margin,
        all_in_range=bool((result.status == CODE_OK).all()),
        linear_points=int(linear.sum()),
        nonlinear_points=int((result.validity == nln.VALID_NONLINEAR).sum()),
        undefined_points=int((result.validity == nln.VALID_UNDEFINED).sum()))
