"""
Validity of every surface node, and the nonlinear result where the teeth separate.

docs/theory.md section 12.4. Per node: linear-valid (the linear F_min >= 0: contact holds
over the whole cycle), nonlinear (the linear solution separates; the harmonic balance of
the mesh with backlash converged, section 13; at zero torque the force-free orbit in the
backlash, exact, section 13.7) or undefined (no periodic solution is known).
The separation torque per speed, below which the linear solution loses contact, is exact
from the two harmonic parts of eq. 7.8.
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

from hypoid_ros.dynamics import nonlinear as nl
import numpy as np

VALID_LINEAR, VALID_NONLINEAR, VALID_UNDEFINED = 0, 1, 2
VALIDITY_NAMES = ('linear', 'nonlinear', 'undefined')
# The solver of record of a node: the linear model (or none, where undefined), the
# harmonic balance, the time integration (where no harmonic balance converged), the
# force-free orbit at zero torque (exact, theory 13.7).
SOLVER_LINEAR, SOLVER_HARMONIC_BALANCE, SOLVER_TIME_INTEGRATION, SOLVER_FREE_ORBIT = 0, 1, 2, 3
SOLVER_NAMES = ('linear', 'harmonic_balance', 'time_integration', 'free_orbit')
# Shooting of the time integration: accepted below this periodicity residual.
_SHOOTING_TOL = 1e-8
# Phases per cycle of the separation-torque evaluation.
_PHASES = 1024


def solvers_by_validity(validity):
    """Solver codes of a table that names none: the harmonic balance where nonlinear."""
    return np.where(np.asarray(validity) == VALID_NONLINEAR, SOLVER_HARMONIC_BALANCE,
                    SOLVER_LINEAR).astype(np.int8)


def separation_torque(harmonics, per_torque):
    """
    Torque (N m) per speed below which the contact solution loses contact (theory 12.4).

    The teeth part where the mesh deflection reaches zero (eq. 13.1). The contact solution
    of the physical law (theory 13.8) gives the deflection,
    ``delta(t) = F_bar D(t) + A(t)`` (A its TE part, D its part per newton), and contact
    holds exactly when ``F_bar >= -A(t) / D(t)`` at every phase: T_sep =
    max_t max(0, -A / D) / g, with g = F_bar per N m (the maximum over the phase samples,
    refined by the parabola through the best sample and its neighbours). Harmonics that
    carry the force only (the linearisation of section 7) take the same form on its
    contact-loss criterion F_min = 0, ``F(t) = F_bar (1 + S(t)) + A(t)`` (eq. 7.8).
    """
    theta = 2.0 * math.pi * np.arange(_PHASES) / _PHASES
    if harmonics.deflection_te is not None:
        orders = np.arange(harmonics.deflection_te.shape[1])
        rotor = np.exp(1j * np.outer(orders, theta))
        te = (harmonics.deflection_te @ rotor).real
        stiffness = (harmonics.deflection_stiffness @ rotor).real
    else:
        rotor = np.exp(1j * np.outer(harmonics.orders, theta))
        te = (harmonics.te @ rotor).real
        stiffness = 1.0 + (harmonics.stiffness @ rotor).real
    # 1 + S > 0 for any physical stiffness variation; guard the ratio all the same.
    ratio = np.where(stiffness > 0.0, -te / np.where(stiffness > 0.0, stiffness, 1.0), np.inf)
    best = ratio.argmax(axis=1)
    rows = np.arange(len(ratio))
    left, top, right = (ratio[rows, (best + k) % _PHASES] for k in (-1, 0, 1))
    curvature = left - 2.0 * top + right
    with np.errstate(invalid='ignore'):
        # The vertex of the parabola; a flat or non-peaked neighbourhood keeps the sample.
        vertex = top - 0.125 * (right - left) ** 2 / np.where(curvature < 0.0, curvature, -1.0)
    peak = np.where((curvature < 0.0) & np.isfinite(vertex), np.maximum(vertex, top), top)
    return np.maximum(peak, 0.0) / per_torque


@dataclass(frozen=True, eq=False)
class NodeResults:
    """Per node [speed, torque]: forces (N), codes, separation fraction, impact."""

    force_max_n: np.ndarray
    force_min_n: np.ndarray
    validity: np.ndarray
    separation_fraction: np.ndarray
    impact: np.ndarray
    solver: np.ndarray


def _runs(mask):
    """Contiguous runs of True in a 1-D mask, as (start, stop) index pairs."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)))


def balance_of(analysis, flank):
    """Return the harmonic balance of ``flank``'s mesh with backlash (theory 13)."""
    model = analysis.model(flank)
    law = nl.mesh_law(model, analysis.config.backlash_m)
    return nl.HarmonicBalance(model, analysis.excitation, law,
                              response=analysis.response(flank))


def solve_runs(balance, speeds, mask, static):
    """
    Nonlinear F_max, F_min, separation fraction, impact per speed where ``mask`` holds.

    Each run of masked speeds is swept up and down (both ends start from the linear
    solution, which is near contact there); where two solutions coexist the node keeps the
    larger peak (and the lower minimum), a conservative envelope. NaN forces (and
    separation) where no sweep converged or the mask is off; last, the mask itself.
    """
    f_max = np.full(len(speeds), np.nan)
    f_min = np.full(len(speeds), np.nan)
    separation = np.full(len(speeds), np.nan)
    impact = np.zeros(len(speeds), dtype=np.int8)
    for start, stop in _runs(mask):
        run = speeds[start:stop]
        up = nl.sweep(balance, run, static, 'up')
        down = nl.sweep(balance, run, static, 'down')
        for k, (a, b) in enumerate(zip(up, down)):
            good = [s for s in (a, b) if s.converged]
            if not good:
                continue
            i = start + k
            peak = max(good, key=lambda s: s.force_max_n)
            f_max[i] = peak.force_max_n
            f_min[i] = min(s.force_min_n for s in good)
            separation[i] = peak.separation_fraction
            impact[i] = max(s.impact for s in good)
    return f_max, f_min, separation, impact, np.asarray(mask, dtype=bool)


def nonlinear_nodes(analysis, flank, speeds, torques, force_max, force_min, solved=None):
    """
    Solve the nodes where the linear solution separates (theory 12.4, 13.7).

    :param analysis: the :class:`~hypoid_ros.dynamics.analysis.GearPairAnalysis`.
    :param speeds: speed nodes (rad/s); ``torques``: torque nodes (N m), first 0.
    :param force_max: linear F_max [speed, torque] (N); ``force_min`` linear F_min.
    :param solved: {torque: solve_runs result} already solved (the torque refinement).
    :returns: :class:`NodeResults`; linear values are kept where the node is linear-valid
        or undefined. A loaded node where no harmonic balance converged is solved by the
        time integration (:mod:`hypoid_ros.dynamics.impact_timedomain`), flagged so.
    """
    balance = balance_of(analysis, flank)
    solved = solved or {}
    f_max = np.array(force_max, dtype=float)
    f_min = np.array(force_min, dtype=float)
    validity = np.where(f_min < 0.0, VALID_UNDEFINED, VALID_LINEAR).astype(np.int8)
    solver = np.full(f_max.shape, SOLVER_LINEAR, dtype=np.int8)
    separation = np.zeros_like(f_max)
    impact = np.zeros(f_max.shape, dtype=np.int8)
    floats = nl.unloaded_orbit_fits(analysis.excitation, analysis.config.backlash_m)
    for j, torque in enumerate(torques):
        if torque <= 0.0:
            if floats:
                # No static load: the only periodic state is the force-free orbit in the
                # backlash (theory 13.7), exact, and the limit of the solutions as T -> 0.
                apart = f_min[:, j] < 0.0
                f_max[apart, j] = 0.0
                f_min[apart, j] = 0.0
                separation[apart, j] = 1.0
                validity[apart, j] = VALID_NONLINEAR
                solver[apart, j] = SOLVER_FREE_ORBIT
            continue
        static = float(analysis.static_force(torque))
        separating = f_min[:, j] < 0.0
        known = solved.get(float(torque))
        if known is None:
            known = solve_runs(balance, speeds, separating, static)
        elif (separating & ~known[4]).any():
            # Nodes the refinement did not take as separating (round-off at T_sep).
            extra = solve_runs(balance, speeds, separating & ~known[4], static)
            known = tuple(np.where(extra[4], e, k) for e, k in zip(extra, known))
        done = separating & np.isfinite(known[0])
        f_max[done, j] = known[0][done]
        f_min[done, j] = known[1][done]
        separation[done, j] = known[2][done]
        impact[done, j] = known[3][done]
        validity[done, j] = VALID_NONLINEAR
        solver[done, j] = SOLVER_HARMONIC_BALANCE
    oscillator = None
    for i, j in np.argwhere(validity == VALID_UNDEFINED):
        if oscillator is None:
            # Imported here: scipy.integrate costs every start-up that only queries a
            # surface (the node, analyze) about half a second.
            from hypoid_ros.dynamics import impact_timedomain
            oscillator = impact_timedomain.ImpactOscillator(
                analysis.model(flank), analysis.excitation, balance.law)
        found = time_solution(oscillator, speeds[i], float(analysis.static_force(torques[j])))
        if found is not None:
            f_max[i, j], f_min[i, j] = found.force_max_n, found.force_min_n
            separation[i, j], impact[i, j] = found.separation_fraction, found.impact
            validity[i, j] = VALID_NONLINEAR
            solver[i, j] = SOLVER_TIME_INTEGRATION
    return NodeResults(force_max_n=f_max, force_min_n=f_min, validity=validity,
                       separation_fraction=separation, impact=impact, solver=solver)


def time_solution(oscillator, speed_rad_s, static_force):
    """
    Return the periodic solution by shooting (theory 13.5), None where it does not converge.

    rtol 1e-8 of the integration: 13.6 case 4 shows 7e-9 between 1e-8 and 1e-10.
    """
    try:
        found = oscillator.periodic(speed_rad_s, static_force, rtol=1e-8, tol=_SHOOTING_TOL)
    except RuntimeError:
        return None  # more contact changes than a period can hold: no period-1 orbit
    return found if found.residual < _SHOOTING_TOL else None
