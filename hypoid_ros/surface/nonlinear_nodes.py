"""
Validity codes of the surface nodes, the separation torque, and the zero-torque nodes.

docs/theory.md section 12.4. Per node: linear-valid (the contact solution's F_min >= 0:
contact holds over the whole cycle), nonlinear (the teeth separate; the harmonic balance
of the mesh with backlash converged, section 13; at zero torque the force-free orbit in
the backlash, exact, section 13.7) or undefined (no periodic solution is known). The
separation torque per speed, below which the contact solution loses contact, is exact
from its two harmonic parts (eq. 13.1).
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
import math

from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics.marching import MeshMarch
from hypoid_ros.dynamics.response import cycle_extrema
import numpy as np

VALID_LINEAR, VALID_NONLINEAR, VALID_UNDEFINED = 0, 1, 2
VALIDITY_NAMES = ('linear', 'nonlinear', 'undefined')
# The solver of record of a node: the linear model (or none, where undefined), the
# harmonic balance, the statistics of the marched motion where no periodic solution is
# found (theory 13.9), the force-free orbit at zero torque (exact, theory 13.7).
SOLVER_LINEAR, SOLVER_HARMONIC_BALANCE, SOLVER_TIME_INTEGRATION, SOLVER_FREE_ORBIT = 0, 1, 2, 3
SOLVER_NAMES = ('linear', 'harmonic_balance', 'time_integration', 'free_orbit')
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


def balance_of(analysis, flank):
    """Return the harmonic balance of ``flank``'s mesh with backlash (theory 13)."""
    model = analysis.model(flank)
    law = nl.mesh_law(model, analysis.config.backlash_m)
    return nl.HarmonicBalance(model, analysis.excitation, law,
                              response=analysis.response(flank))


def march_of(analysis, flank):
    """Return the marching of ``flank``'s mesh with backlash (theory 13.9)."""
    model = analysis.model(flank)
    return MeshMarch(model, analysis.excitation, nl.mesh_law(model, analysis.config.backlash_m))


def boundary_coefficients(harmonics_chunks, separation_torque, per_torque):
    """
    Return the contact solution's deflection at each speed node's T_sep as (n, 2H + 1).

    The real unknowns of :class:`~hypoid_ros.dynamics.nonlinear.HarmonicBalance`
    ([D_0, Re D_1, Im D_1, ...]): contact holds there, so the contact solution (theory
    13.8, exact) is the periodic solution the levels below continue from.
    """
    deflection = np.concatenate([
        harmonics.deflection_te + static[:, None] * harmonics.deflection_stiffness
        for harmonics, static in _at_separation(harmonics_chunks, separation_torque,
                                                per_torque)])
    x = np.empty((len(deflection), 2 * deflection.shape[1] - 1))
    x[:, 0] = deflection[:, 0].real
    x[:, 1::2] = deflection[:, 1:].real
    x[:, 2::2] = deflection[:, 1:].imag
    return x


def boundary_force_max(harmonics_chunks, separation_torque, per_torque):
    """Return the contact F_max (N) at each speed node's separation torque (the boundary)."""
    return contact_extrema(harmonics_chunks, separation_torque, per_torque)[0]


def contact_extrema(harmonics_chunks, torque_n_m, per_torque):
    """Return the contact solution's (F_max, F_min) (N) at one torque per speed node."""
    extrema = [cycle_extrema(harmonics.te + static[:, None] * harmonics.stiffness, static)
               for harmonics, static in _at_separation(harmonics_chunks, torque_n_m,
                                                       per_torque)]
    return (np.concatenate([e.peak for e in extrema]),
            np.concatenate([e.minimum for e in extrema]))


def _at_separation(harmonics_chunks, separation_torque, per_torque):
    """Yield each chunk's contact harmonics with F_bar (N) at its speeds' T_sep (or torque)."""
    at = 0
    for harmonics in harmonics_chunks:
        count = harmonics.te.shape[0]
        yield harmonics, per_torque * separation_torque[at:at + count]
        at += count


def zero_torque_nodes(table, free_orbit_fits):
    """
    Return ``table`` with its zero-torque nodes set (theory 13.7).

    No static load: where the linear solution separates and the transmission error fits in
    the backlash, the only periodic state is the force-free orbit (exact, F = 0, apart the
    whole cycle), the limit of the solutions as T -> 0; without room for it the node is
    undefined.
    """
    apart = table.force_min_n[:, 0] < 0.0
    arrays = {name: np.array(getattr(table, name)) for name in (
        'nonlinear_force_max_n', 'nonlinear_force_min_n', 'separation_fraction', 'validity',
        'solver')}
    if free_orbit_fits:
        arrays['nonlinear_force_max_n'][apart, 0] = 0.0
        arrays['nonlinear_force_min_n'][apart, 0] = 0.0
        arrays['separation_fraction'][apart, 0] = 1.0
        arrays['validity'][apart, 0] = VALID_NONLINEAR
        arrays['solver'][apart, 0] = SOLVER_FREE_ORBIT
    else:
        arrays['validity'][apart, 0] = VALID_UNDEFINED
    return dataclasses.replace(table, **arrays)


# A march that tests an orbit's stability starts this much off it (theory 12.4).
ORBIT_PERTURBATION = 0.02


def perturbed(harmonics, fraction=ORBIT_PERTURBATION):
    """
    Return an orbit's harmonics R_0 .. R_H with the oscillation ``fraction`` larger.

    A march started exactly on a weakly unstable orbit stays on it for hundreds of mesh
    periods (only the round-off grows, by the Floquet multiplier each period); started a
    few per cent off, it leaves an unstable orbit within its periods and returns to a
    stable one.
    """
    out = np.array(harmonics, dtype=complex)
    out[:, 1:] *= 1.0 + fraction
    return out
