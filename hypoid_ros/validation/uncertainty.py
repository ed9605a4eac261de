"""
Checks of the K_v bounds (docs/theory.md section 14), shared by the tests and the report.

Each returns the measured number; ``test/dynamics/test_uncertainty.py`` asserts it and
``validation_report`` prints it.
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

from hypoid_ros.dynamics import excitation as exc
from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics import uncertainty as unc
from hypoid_ros.dynamics.analysis import GearPairAnalysis
import numpy as np
from scipy import stats


def collapsed(analysis):
    """Return the same pair with every range collapsed to its nominal point."""
    config = analysis.source_config
    ranges = dataclasses.replace(
        config.uncertainty, damping_ratio_range=(config.damping_ratio,) * 2,
        damping_models=(config.damping_model,), te_scale_range=(1.0, 1.0),
        te_phase_span_rad=0.0)
    return GearPairAnalysis(dataclasses.replace(config, uncertainty=ranges),
                            dof_model=analysis.dof_model, warn=False)


def nominal_grid(analysis, speeds_rad_s, static_force, flank='drive'):
    """Nominal harmonics and their Newton-refined cycle extremes at speeds x static forces."""
    nominal = analysis.harmonics(speeds_rad_s, flank)
    return nominal, rsp.cycle_extrema(nominal.coefficients(static_force),
                                      np.asarray(static_force)[None, :])


def collapsed_deviation(analysis, speeds_rad_s, static_force):
    """Largest |P_q / nominal - 1| over percentiles, speeds and forces, ranges collapsed."""
    pair = collapsed(analysis)
    nominal, extrema = nominal_grid(pair, speeds_rad_s, static_force)
    found = unc.BoundsSolver(pair, unc.DEFAULT_SAMPLES, unc.DEFAULT_DAMPING_LEVELS,
                             unc.DEFAULT_PHASES).bounds(
        'drive', speeds_rad_s, static_force, nominal, extrema.peak, extrema.minimum)
    return max(float(np.max(np.abs(found.force_max_n / extrema.peak - 1.0))),
               float(np.max(np.abs(found.peak_abs_n / extrema.max_abs - 1.0))))


def superposition_error(analysis, speeds_rad_s, static_force, row):
    """
    Largest relative difference of sample ``row``'s harmonics (eq. 14.1) from its own solve.

    The reference builds the sample's model (its damping ratio and reading) and excitation
    (TE times its factor) and solves it by the diagonalised receptance (theory 7.3).
    Returns ``(error, extremes_within_bound)``: the second says whether its phase-sampled
    extremes lie within the phase-sampling bound of 8.1 of the refined ones.
    """
    solver = unc.BoundsSolver(analysis, unc.DEFAULT_SAMPLES, unc.DEFAULT_DAMPING_LEVELS,
                              unc.DEFAULT_PHASES)
    design = solver.design
    zeta, reading = float(design.damping_ratio[row]), design.damping_model[row]
    factor = design.te_factor[row]
    config = dataclasses.replace(analysis.config, damping_ratio=zeta)
    model = mdl.build_model(config, 'drive', analysis.dof_model, reading)
    excitation = exc.make_excitation(analysis.excitation.te * factor,
                                     analysis.excitation.stiffness)
    expected = rsp.mesh_force_harmonics(model, excitation, speeds_rad_s).coefficients(
        static_force)
    case = solver.harmonics('drive', speeds_rad_s, zeta, reading)
    superposed = (case.te[:, None, :] * factor
                  + np.asarray(static_force)[None, :, None] * case.stiffness[:, None])
    error = float(np.max(np.abs(superposed - expected)) / np.max(np.abs(expected)))
    peak, minimum = unc.sample_extremes(case.te, case.stiffness, static_force, factor[None],
                                        solver.n_phase)
    static = np.asarray(static_force)[None, :]
    exact = rsp.cycle_extrema(expected, static)
    bound = rsp.cycle_extrema(expected, static, n_phase=solver.n_phase).error_bound
    slack = 1e-9 * float(np.max(static_force))
    within = bool(np.all(np.abs(peak[:, 0] - exact.peak) <= bound + slack)
                  and np.all(np.abs(minimum[:, 0] - exact.minimum) <= bound + slack))
    return error, within


def p95_rank(analysis, speeds_rad_s, static_force, few=(64, 8), many=(1024, 32)):
    """
    Where the P95 of ``few`` samples sits in the distribution of ``many`` (theory 14.4).

    ``few``, ``many``: (samples, damping levels). Returns ``(ranks, (low, high))``: per
    speed the share of the ``many`` samples at or below the ``few``-sample P95 of max |F|
    at ``static_force`` (one value, N), and the 99 % range of that share for the linear P95
    of ``few[0]`` independent draws (a Beta law of its order statistic).
    """
    static = np.atleast_1d(np.asarray(static_force, dtype=float))[:1]
    nominal, extrema = nominal_grid(analysis, speeds_rad_s, static)
    small = unc.BoundsSolver(analysis, few[0], few[1], unc.DEFAULT_PHASES)
    p95 = small.bounds('drive', speeds_rad_s, static, nominal, extrema.peak,
                       extrema.minimum).peak_abs_n[2, :, 0]
    large = unc.BoundsSolver(analysis, many[0], many[1], unc.DEFAULT_PHASES)
    reference = _sample_peaks(large, speeds_rad_s, static, nominal, extrema)
    ranks = (reference <= p95[:, None]).mean(axis=1)
    k = 0.95 * (few[0] - 1) + 1
    low, high = stats.beta(k, few[0] + 1 - k).ppf([0.005, 0.995])
    return ranks, (float(low) - 1.0 / many[0], float(high) + 1.0 / many[0])


def _sample_peaks(solver, speeds, static, nominal, extrema):
    """Every sample's max |F| at one static force, as the percentiles see it (eq. 14.2)."""
    ones = np.ones((1, nominal.te.shape[-1]), dtype=complex)
    ref_peak, ref_min = (v[:, 0, 0] for v in unc.sample_extremes(
        nominal.te, nominal.stiffness, static, ones, solver.n_phase))
    out = np.empty((len(speeds), solver.design.count))
    for (zeta, reading), rows in solver.design.cases():
        h = solver.harmonics('drive', speeds, zeta, reading, nominal)
        peak, minimum = unc.sample_extremes(h.te, h.stiffness, static,
                                            solver.design.te_factor[rows], solver.n_phase)
        out[:, rows] = np.maximum(peak, -minimum)[:, :, 0]
    return extrema.max_abs[:, :1] + out - np.maximum(ref_peak, -ref_min)[:, None]


def nominal_inside_share(table):
    """
    Shares of a FlankTable's linear-valid loaded nodes by where the nominal K_v lies.

    Returns a dict: 'inside' [P5, P95], 'below' P5, 'above' P95, and 'separating' (nodes
    where any sample's linear solution loses contact), each a fraction of those nodes.
    """
    valid, kv = table.loaded_kv()
    _, low = table.loaded_kv(0)
    _, high = table.loaded_kv(2)
    kv, low, high = kv[valid], low[valid], high[valid]
    return {'nodes': int(valid.sum()), 'inside': float(np.mean((kv >= low) & (kv <= high))),
            'below': float(np.mean(kv < low)), 'above': float(np.mean(kv > high)),
            'separating': float(np.mean(table.bound_separating[valid] > 0.0))}
