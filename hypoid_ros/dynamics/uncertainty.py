"""
K_v and F_max bounds from sampling the assumed ranges (docs/theory.md section 14).

The assumed damping ratio, damping reading, transmission-error (TE) amplitude and TE phase
relative to the stiffness variation each have a range (``assumed.uncertainty`` of the gear
pair file). A fixed-seed Latin hypercube samples them; each sample's cycle extremes give,
per node, the percentiles P5, P50 and P95.

Cost rests on linearity (theory 14.2): for fixed damping the mesh-force harmonics are
``s exp(i phi_n) te_n + F_bar stiffness_n``, so TE amplitude and phase need no new solve;
only the damping levels do, and those are solved directly at each speed (theory 7.2).
Percentiles are ``nominal + percentile(sample - nominal)`` with both terms of the
difference from the same phase-sampled extremes, so the nominal keeps its Newton-refined
value and collapsed ranges give it back exactly.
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

from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics import response as rsp
import numpy as np
from scipy.stats import qmc

PERCENTILES = (5.0, 50.0, 95.0)
SEED = 20260217
# Samples, damping levels and phases per cycle the report uses (the surface's defaults,
# surface/options.py; the convergence of the P95 at these is checked in the tests).
DEFAULT_SAMPLES = 64
DEFAULT_DAMPING_LEVELS = 8
DEFAULT_PHASES = 32


@dataclasses.dataclass(frozen=True, eq=False)
class SampleDesign:
    """
    Samples of the assumed ranges (theory 14.1), one row per sample.

    ``damping_ratio`` (N,) and ``damping_model`` (N,) pick the solve; ``te_factor`` (N, H)
    multiplies each TE harmonic (scale times exp(i phase)).
    """

    damping_ratio: np.ndarray
    damping_model: tuple
    te_factor: np.ndarray

    @property
    def count(self):
        """Return the number of samples N."""
        return len(self.damping_ratio)

    def cases(self):
        """Yield ((damping ratio, damping model), sample indices) per distinct solve."""
        keys = list(zip(self.damping_ratio.tolist(), self.damping_model))
        for key in sorted(set(keys)):
            yield key, np.array([i for i, k in enumerate(keys) if k == key])


def sample_design(ranges, harmonics, samples, damping_levels):
    """
    Latin-hypercube design of ``samples`` points over the ranges (theory 14.1).

    :param ranges: :class:`~hypoid_ros.dynamics.config.UncertaintyData`.
    :param harmonics: number of mesh harmonics H (one phase each).
    :param damping_levels: the damping ratio takes the middle of the stratum of
        ``damping_levels`` equal strata its draw falls in (a midpoint rule: one solve per
        level and reading instead of one per sample).
    """
    unit = qmc.LatinHypercube(d=3 + harmonics, rng=SEED).random(samples)
    lo, hi = ranges.damping_ratio_range
    level = np.minimum(np.floor(unit[:, 0] * damping_levels), damping_levels - 1)
    zeta = lo + (level + 0.5) * (hi - lo) / damping_levels
    models = ranges.damping_models
    pick = np.minimum(np.floor(unit[:, 1] * len(models)), len(models) - 1).astype(int)
    s_lo, s_hi = ranges.te_scale_range
    scale = s_lo * (s_hi / s_lo) ** unit[:, 2]
    phase = ranges.te_phase_span_rad * unit[:, 3:]
    return SampleDesign(damping_ratio=zeta, damping_model=tuple(models[k] for k in pick),
                        te_factor=scale[:, None] * np.exp(1j * phase))


class DirectResponse:
    """
    Receptances by a direct solve of [K - w^2 M + i w (C + G(Omega))] x = h (theory 7.2).

    Same interface as :class:`~hypoid_ros.dynamics.response.FrequencyResponse` for
    frequencies ``omega`` (n_speed, ...) at pinion speeds ``speeds_rad_s``; one batched
    solve serves both receptances. w = 0 (standstill) takes the stationary diagonalised
    form, as the free-free matrix is singular there.
    """

    def __init__(self, model, speeds_rad_s):
        self.model = model
        self.speeds = np.abs(np.asarray(speeds_rad_s, dtype=float))
        self._omega = None

    def _solve(self, omega):
        omega = np.asarray(omega, dtype=float)
        if self._omega is not None and np.array_equal(self._omega, omega):
            return self._g, self._bearing
        m = self.model
        w = omega[..., None, None]
        speed = self.speeds.reshape(self.speeds.shape + (1,) * (omega.ndim + 1))
        damping = m.damping + speed * m.gyroscopic_per_speed
        matrix = m.stiffness - w ** 2 * m.mass + 1j * w * damping
        zero = omega == 0.0
        matrix[zero] = np.eye(m.n_dof)
        rhs = np.broadcast_to(m.h.astype(complex), omega.shape + (m.n_dof,))[..., None]
        x = np.linalg.solve(matrix, rhs)[..., 0]
        g = x @ m.h
        bearing = np.einsum('mdq,...q->...md', m.bearing_map, x)
        if zero.any():
            still = rsp.frequency_response(m)
            g[zero] = still.mesh_receptance(omega[zero])
            bearing[zero] = still.bearing_receptance(omega[zero])
        self._omega, self._g, self._bearing = omega, g, bearing
        return g, bearing

    def mesh_receptance(self, omega):
        """h^T G(omega) h (m/N)."""
        return self._solve(omega)[0]

    def bearing_receptance(self, omega):
        """Bearing deflections per unit mesh force along h, omega.shape + (2, 3)."""
        return self._solve(omega)[1]


def sample_extremes(te, stiffness, static_force, te_factor, n_phase):
    """
    Cycle peak and minimum of every sample at every static force (theory 14.2), N.

    ``F(theta) = F_bar (1 + Re sum S_n e^{i n theta}) + Re sum f_kn te_n e^{i n theta}``
    on ``n_phase`` phases, the best sample refined by the parabola through it and its
    neighbours. :param te: (n_speed, H) TE harmonics (N); :param stiffness: (n_speed, H)
    per N of static force; :param static_force: (n_torque,) N; :param te_factor: (K, H).
    :returns: (peak, minimum), each (n_speed, K, n_torque).
    """
    orders = np.arange(1, te.shape[-1] + 1)
    theta = 2.0 * math.pi * np.arange(n_phase) / n_phase
    cos = np.cos(np.multiply.outer(orders, theta))
    sin = np.sin(np.multiply.outer(orders, theta))
    x = te[:, None, :] * te_factor[None]
    dynamic = x.real @ cos - x.imag @ sin
    relative = 1.0 + stiffness.real @ cos - stiffness.imag @ sin
    force = (dynamic[:, :, None, :]
             + np.asarray(static_force, dtype=float)[None, None, :, None]
             * relative[:, None, None, :])
    return _refined_max(force), -_refined_max(-force)


def _refined_max(values):
    """Largest sample along the last (periodic) axis, raised to its parabola's vertex."""
    n = values.shape[-1]
    j = values.argmax(axis=-1)[..., None]
    top = np.take_along_axis(values, j, axis=-1)[..., 0]
    before = np.take_along_axis(values, (j - 1) % n, axis=-1)[..., 0]
    after = np.take_along_axis(values, (j + 1) % n, axis=-1)[..., 0]
    curvature = top - 0.5 * (before + after)
    safe = np.where(curvature > 0.0, curvature, 1.0)
    return top + np.where(curvature > 0.0, (after - before) ** 2 / (16.0 * safe), 0.0)


@dataclasses.dataclass(frozen=True, eq=False)
class Bounds:
    """
    Percentiles PERCENTILES of the cycle extremes over the samples (theory 14.3).

    ``force_max_n`` and ``peak_abs_n`` (3, n_speed, n_torque): F_max and max|F| (the K_v
    numerator: K_v percentiles are these over the node's reference force); ``separating``
    (n_speed, n_torque): the share of samples whose linear minimum force is below zero.
    """

    force_max_n: np.ndarray
    peak_abs_n: np.ndarray
    separating: np.ndarray


class BoundsSolver:
    """
    Samples of one gear pair analysis, and their percentiles per speed chunk (theory 14).

    :param analysis: :class:`~hypoid_ros.dynamics.analysis.GearPairAnalysis`.
    :param samples, damping_levels: see :func:`sample_design`.
    :param n_phase: phase samples per cycle of each sample's extremes.
    """

    def __init__(self, analysis, samples, damping_levels, n_phase):
        self.analysis = analysis
        self.design = sample_design(analysis.config.uncertainty, analysis.excitation.count,
                                    samples, damping_levels)
        self.n_phase = int(n_phase)
        self._models = {}

    def _is_nominal(self, zeta, damping_model):
        return (zeta == self.analysis.config.damping_ratio
                and damping_model == self.analysis.damping_model)

    def model(self, flank, zeta, damping_model):
        """Return the linear model of ``flank`` at damping ratio ``zeta`` (cached)."""
        key = (flank, zeta, damping_model)
        if key not in self._models:
            config = dataclasses.replace(self.analysis.config, damping_ratio=zeta)
            self._models[key] = mdl.build_model(config, flank, self.analysis.dof_model,
                                                damping_model)
        return self._models[key]

    def harmonics(self, flank, speeds_rad_s, zeta, damping_model, nominal=None):
        """
        Mesh-force harmonics of one damping case over pinion speeds.

        The nominal case is the analysis's own (``nominal`` when given); every other case is
        solved directly at each speed (:class:`DirectResponse`).
        """
        if self._is_nominal(zeta, damping_model):
            return nominal if nominal is not None else self.analysis.harmonics(
                speeds_rad_s, flank)
        model = self.model(flank, zeta, damping_model)
        return rsp.mesh_force_harmonics(model, self.analysis.excitation, speeds_rad_s,
                                        DirectResponse(model, speeds_rad_s))

    def bounds(self, flank, speeds_rad_s, static_force, nominal, nominal_peak,
               nominal_minimum):
        """
        Percentiles over the samples at speeds x static forces (theory 14.3).

        :param nominal: the nominal MeshForceHarmonics at these speeds.
        :param nominal_peak, nominal_minimum: the nominal (Newton-refined) cycle extremes,
            (n_speed, n_torque), N.
        """
        static = np.asarray(static_force, dtype=float)
        ones = np.ones((1, nominal.te.shape[-1]), dtype=complex)
        ref_peak, ref_min = (v[:, 0] for v in sample_extremes(
            nominal.te, nominal.stiffness, static, ones, self.n_phase))
        shape = (len(speeds_rad_s), self.design.count, len(static))
        peaks, minima = np.empty(shape), np.empty(shape)
        for (zeta, damping_model), rows in self.design.cases():
            h = self.harmonics(flank, speeds_rad_s, zeta, damping_model, nominal)
            peaks[:, rows], minima[:, rows] = sample_extremes(
                h.te, h.stiffness, static, self.design.te_factor[rows], self.n_phase)
        delta_peak = peaks - ref_peak[:, None]
        delta_abs = np.maximum(peaks, -minima) - np.maximum(ref_peak, -ref_min)[:, None]
        nominal_abs = np.maximum(nominal_peak, -nominal_minimum)
        return Bounds(
            force_max_n=nominal_peak[None] + np.percentile(delta_peak, PERCENTILES, axis=1),
            peak_abs_n=nominal_abs[None] + np.percentile(delta_abs, PERCENTILES, axis=1),
            separating=(minima < 0.0).mean(axis=1))


def kv_bounds(analysis, speeds_rad_s, torque_n_m, samples=DEFAULT_SAMPLES,
              damping_levels=DEFAULT_DAMPING_LEVELS, n_phase=DEFAULT_PHASES, solver=None):
    """
    K_v percentiles at pinion speeds and one torque, as the report prints them (theory 14).

    Returns ``(nominal_kv, kv_percentiles)``: (n_speed,) and (3, n_speed); the reference
    force is max(F_bar, floor) as for the nominal K_v (theory 8.3).
    """
    solver = solver or BoundsSolver(analysis, samples, damping_levels, n_phase)
    speeds = np.atleast_1d(np.asarray(speeds_rad_s, dtype=float))
    flank = 'drive' if torque_n_m >= 0.0 else 'coast'
    static = np.atleast_1d(analysis.static_force(abs(torque_n_m)))
    nominal = analysis.harmonics(speeds, flank)
    extrema = rsp.cycle_extrema(nominal.coefficients(static), static[None, :])
    found = solver.bounds(flank, speeds, static, nominal, extrema.peak, extrema.minimum)
    reference = max(float(static[0]), analysis.floor_force)
    return extrema.max_abs[:, 0] / reference, found.peak_abs_n[:, :, 0] / reference
