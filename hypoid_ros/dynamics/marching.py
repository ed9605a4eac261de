"""
Long-run motion of the nonlinear mesh, many points marched at once (docs/theory.md 13.9).

Where the harmonic balance finds no periodic solution the steady motion is often not
periodic at all (rattle: runs of cycles apart, then impacts). Its peak and minimum force,
the part of the time apart and whether the back flank is hit are then statistics of the
motion over a long run, which this module integrates for a stack of independent
(speed, static force) points: their step coefficients and phase tables in array
operations, the steps themselves in a compiled loop (:mod:`hypoid_ros.dynamics.march_steps`).

It marches the condensed equations of theory 13.2 in the time domain: the mesh deflection
is the linear contact deflection L(t) plus the response of the elastic subsystem to the
remainder R(t) = k_m delta + c_f delta' - F(delta, delta', t),

    delta(t) = L(t) + sum_k w_k(t),    w_k' = s_k w_k + r_k R(t)

over the poles s_k and mesh residues r_k of the receptance g (theory 7.3; one
decomposition per speed with the gyroscopic terms). Each step of dt is exact for the
modes with R linear over the step (first-order hold), which leaves R at the step's end
inside the law 13.1; the law is piecewise affine in (delta, delta') and both are affine in
R there, so R is solved exactly on each branch and the consistent branch is kept: an
implicit step, stable for the stiff mesh at any dt. The motion starts on the linear
contact orbit (w = 0, the exact steady state of the contact mesh without its parametric
term), or on a periodic orbit of the harmonic balance given by the harmonics of its R
(each mode's steady response to them): started there, the motion stays on the orbit if it
is stable and leaves it otherwise.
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
import math

from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics.nonlinear import IMPACT_DOUBLE, IMPACT_NONE, IMPACT_SINGLE
import numpy as np

# Steps per mesh period at least, and per cycle of the fastest mode at least (the mesh mode,
# 2.7 kHz for the bundled pair): in the gap the remainder cancels the mesh spring, so the
# step must follow that mode. The steps per period double until both hold (a phase grid
# shared by the points of a group), up to MAX_STEPS_PER_PERIOD: slower points are not
# marched (at 24 steps per 2.7 kHz cycle, below about 95 rpm for the bundled pair).
STEPS_PER_PERIOD = 64
STEPS_PER_MODE_CYCLE = 24
MAX_STEPS_PER_PERIOD = 4096
# Phase-table samples (the points' steps per period, summed) of one march call: many points
# of many steps per period are marched in chunks, so that the tables stay within 6 x 16 MiB.
_GRID_SAMPLES = 2 ** 21


@dataclass(frozen=True, eq=False)
class LongRun:
    """
    Statistics of the marched motion over the last ``window`` mesh periods, per point.

    ``force_max_n`` / ``force_min_n``: the extremes of the mesh force there (the peak by
    the parabola through the largest sample and its neighbours); ``separation_fraction``:
    the part of the time with delta <= 0; ``impact``: the codes of
    :mod:`hypoid_ros.dynamics.nonlinear` (back-side contact met: IMPACT_DOUBLE);
    ``periodic``: the peak of every period of the window equals the largest within
    ``periodic_tolerance`` (the motion settled on a mesh-period orbit); ``finite`` False
    where the point was not marched (too slow), where the march left the numbers (never
    seen; kept so that no NaN can pass silently), or where the window's peak stays below
    F_bar (the teeth floating in the backlash all the window long: not the steady motion,
    whose mean force is F_bar).
    """

    force_max_n: np.ndarray
    force_min_n: np.ndarray
    separation_fraction: np.ndarray
    impact: np.ndarray
    periodic: np.ndarray
    finite: np.ndarray


class MeshMarch:
    """
    March the condensed nonlinear mesh of one flank for stacks of points (theory 13.9).

    :param model: the flank's :class:`~hypoid_ros.dynamics.model.LinearModel`.
    :param excitation: the :class:`~hypoid_ros.dynamics.excitation.Excitation`.
    :param law: the :class:`~hypoid_ros.dynamics.nonlinear.MeshLaw`.
    :param steps: steps per mesh period at least; ``per_mode_cycle`` steps per cycle of the
        fastest mode at least; ``max_steps`` per period at most.
    """

    def __init__(self, model, excitation, law, steps=STEPS_PER_PERIOD,
                 per_mode_cycle=STEPS_PER_MODE_CYCLE, max_steps=MAX_STEPS_PER_PERIOD):
        self.model = model
        self.excitation = excitation
        self.law = law
        self.steps = int(steps)
        self.per_mode_cycle = float(per_mode_cycle)
        self.max_steps = int(max_steps)
        self.z_p = model.config.pinion.teeth
        self._stationary = None if model.has_gyroscopics else rsp.frequency_response(model)

    def _poles(self, speeds):
        """Poles and mesh residues (n, 2 n_dof) of the receptance at each point's speed."""
        if self._stationary is not None:
            shape = (len(speeds),) + self._stationary.poles.shape
            return (np.broadcast_to(self._stationary.poles, shape),
                    np.broadcast_to(self._stationary.mesh_residues, shape))
        unique, inverse = np.unique(np.abs(speeds), return_inverse=True)
        response = rsp.frequency_response(self.model, unique)
        return response.poles[inverse], response.mesh_residues[inverse]

    def steps_per_period(self, speeds_rad_s, poles):
        """
        Return the steps per mesh period of each point (0: not marched).

        ``steps`` doubled until the fastest mode has ``per_mode_cycle`` steps per cycle;
        0 where that takes more than ``max_steps``.
        """
        rate = self.z_p * np.abs(np.asarray(speeds_rad_s, dtype=float))
        with np.errstate(divide='ignore'):
            needed = self.per_mode_cycle * np.abs(poles.imag).max(axis=-1) / rate
        doublings = np.ceil(np.log2(np.maximum(needed / self.steps, 1.0)))
        steps = self.steps * 2 ** np.minimum(doublings, 60)
        return np.where(steps <= self.max_steps, steps, 0).astype(int)

    def run(self, speeds_rad_s, static_forces, periods, window, periodic_tolerance=1e-3,
            orbits=None):
        """
        March every point; statistics over the last part of its run.

        Every point marches ``periods`` x ``steps`` steps, each of its own dt (a point of
        2^k times the base steps per period, :meth:`steps_per_period`, marches 2^k times
        fewer periods in the same number of steps: about the same time, as the steps follow
        the fastest mode); the statistics are those of the last ``window`` x ``steps``
        steps.

        :param speeds_rad_s: pinion speeds (rad/s) of the points; ``static_forces`` F_bar
            (N), the same length.
        :param orbits: None (start on the linear contact orbit) or, per point, the complex
            harmonics R_0 .. R_H of the periodic orbit to start on
            (:meth:`~hypoid_ros.dynamics.nonlinear.HarmonicBalance.remainder_harmonics`).
        :returns: :class:`LongRun` (NaN and ``finite`` False where not marched).
        """
        speeds = np.asarray(speeds_rad_s, dtype=float)
        static = np.asarray(static_forces, dtype=float)
        poles, residues = self._poles(speeds)
        steps = self.steps_per_period(speeds, poles)
        n = len(speeds)
        out = LongRun(force_max_n=np.full(n, np.nan), force_min_n=np.full(n, np.nan),
                      separation_fraction=np.full(n, np.nan),
                      impact=np.zeros(n, dtype=np.int8), periodic=np.zeros(n, dtype=bool),
                      finite=np.zeros(n, dtype=bool))
        # Ordered by their steps, so that each chunk's phase tables stay within bounds.
        order = np.flatnonzero(steps > 0)
        order = order[np.argsort(steps[order], kind='stable')]
        ends = np.cumsum(steps[order])
        total, kept = periods * self.steps, min(window, periods) * self.steps
        start = 0
        while start < order.size:
            stop = max(start + 1, int(np.searchsorted(ends, ends[start] - steps[order[start]] +
                                                      _GRID_SAMPLES, side='right')))
            rows = order[start:stop]
            part = self._march(speeds[rows], static[rows], poles[rows], residues[rows],
                               steps[rows], total, kept, periodic_tolerance,
                               None if orbits is None else np.asarray(orbits)[rows])
            for field in dataclasses.fields(LongRun):
                getattr(out, field.name)[rows] = getattr(part, field.name)
            start = stop
        return out

    def _tables(self, speeds, static, poles, residues, steps):
        """
        Per point, its phase tables end to end: L, L' and the law's branches at its steps.

        Returns L and L' (flat), the drive side's k and f_0 and the back side's
        (:meth:`~hypoid_ros.dynamics.nonlinear.MeshLaw.branches`, (4, samples)) and each
        point's offset into them (points grouped by their steps, in the order given).
        """
        offsets = np.concatenate([[0], np.cumsum(steps)[:-1]])
        line, line_rate, stiffness = (np.empty(int(steps.sum())) for _ in range(3))
        for count in np.unique(steps):
            rows = np.flatnonzero(steps == count)
            theta = 2.0 * math.pi * np.arange(count) / count
            deflection, velocity = self._linear(speeds[rows], static[rows], poles[rows],
                                                residues[rows], theta)
            at = (offsets[rows][:, None] + np.arange(count)).ravel()
            line[at] = deflection.T.ravel()
            line_rate[at] = velocity.T.ravel()
            stiffness[at] = np.tile(self.excitation.stiffness_at(theta)[0], rows.size)
        static_deflection = np.repeat(static / self.law.stiffness, steps)
        drive, back = self.law.branches(stiffness, static_deflection)
        branches = np.array(np.broadcast_arrays(*drive, *back))
        return line, line_rate, branches, offsets

    def _march(self, speeds, static, poles, residues, steps, total, kept, tolerance, orbits):
        """March points for ``total`` steps each; statistics of the last ``kept``."""
        # Imported here: numba's import takes half a second that a process only querying a
        # surface need not wait for.
        from hypoid_ros.dynamics import march_steps
        line, line_rate, branches, offsets = self._tables(speeds, static, poles, residues,
                                                          steps)
        poles, residues = _one_per_pair(poles, residues)
        period = 2.0 * math.pi / (self.z_p * np.abs(speeds))
        dt = (period / steps)[:, None]
        decay = np.exp(poles * dt)
        hold = residues * (decay - 1.0) / poles
        ramp = residues * (decay - 1.0 - poles * dt) / (poles * poles * dt)
        # delta and delta' at a step's end: A + alpha R, A' + alpha' R.
        alpha = ramp.sum(-1).real
        alpha_rate = (poles * ramp).sum(-1).real + residues.sum(-1).real
        if orbits is None:
            w, remainder = np.zeros(poles.shape, dtype=complex), np.zeros(len(speeds))
        else:
            w, remainder = _on_orbit(poles, residues, orbits, self.z_p * np.abs(speeds))
        out = np.empty((len(march_steps.STATISTICS), len(speeds)))
        march_steps.march_points(
            decay, hold - ramp, ramp, poles, w, remainder, alpha, alpha_rate, line, line_rate,
            branches, offsets, steps, self.law.stiffness, self.model.mesh_force_damping,
            self.law.damping, self.law.backlash, total, kept, out)
        return _long_run(dict(zip(march_steps.STATISTICS, out)), kept, tolerance, static)

    def _linear(self, speeds, static_forces, poles, residues, theta):
        """
        Return L and L' at the step phases ``theta``: the linear contact deflection (13.3).

        Phase-major (steps, n), so that a step reads one contiguous row.
        """
        rate = self.z_p * np.abs(speeds)
        orders = self.excitation.orders
        omega = rate[:, None] * orders
        g = (residues[:, None, :] / (1j * omega[..., None] - poles[:, None, :])).sum(-1)
        te = rsp.te_deflection(self.model, omega, g, self.excitation.te)
        rotor = np.exp(1j * np.outer(theta, orders))
        deflection = (static_forces / self.law.stiffness)[None, :] + (rotor @ te.T).real
        velocity = rate[None, :] * (rotor @ (1j * orders * te).T).real
        return np.ascontiguousarray(deflection), np.ascontiguousarray(velocity)


def _on_orbit(poles, residues, harmonics, rate):
    """
    Return the modal states w and R at phase 0 of the periodic orbit with R's ``harmonics``.

    Each mode's steady response to R = Re sum R_k exp(i k rate t): w' = s w + r R gives
    -r R_0 / s from the mean and r (R_k / 2) / (i k rate - s) with its conjugate's term
    from each harmonic.
    """
    harmonics = np.asarray(harmonics, dtype=complex)
    s = poles[:, None, :]
    omega = (1j * rate[:, None] * np.arange(1, harmonics.shape[1]))[..., None]
    c = harmonics[:, 1:, None]
    forced = 0.5 * (c / (omega - s) + np.conj(c) / (-omega - s)).sum(axis=1)
    w = residues * (forced - harmonics[:, :1].real / poles)
    return w, harmonics[:, 0].real + harmonics[:, 1:].real.sum(axis=1)


def _one_per_pair(poles, residues):
    """
    Return the upper pole of each complex-conjugate pair with twice its residue.

    A real system's poles pair with conjugate residues, so the upper poles alone give the
    same real deflection (Re sum) in half the work; with a real pole all are kept (the
    pairing holds only where every pole has a partner).
    """
    upper = poles.imag > 0.0
    pairs = poles.shape[-1] // 2
    if not (upper.sum(axis=-1) == pairs).all():
        return poles, residues
    order = np.argsort(~upper, axis=-1, kind='stable')[:, :pairs]
    return (np.take_along_axis(poles, order, axis=-1),
            2.0 * np.take_along_axis(residues, order, axis=-1))


def _long_run(statistics, count, tolerance, static):
    """Return the :class:`LongRun` of the step loop's ``statistics`` over ``count`` steps."""
    peak, low = statistics['peak'], statistics['low']
    # In the steady motion the mean force is F_bar (13.2), so its peak is at least F_bar:
    # a window whose peak stays below it (the teeth floating in the backlash all the
    # window long) has not seen the steady motion, and gives no statistic.
    finite = np.isfinite(peak) & np.isfinite(low) & (peak >= static)
    with np.errstate(invalid='ignore'):
        spread = statistics['periods_high'] - statistics['periods_low']
    apart = statistics['apart'] / count
    impact = np.where(statistics['back'] > 0.0, IMPACT_DOUBLE,
                      np.where(apart > 0.0, IMPACT_SINGLE, IMPACT_NONE)).astype(np.int8)
    return LongRun(force_max_n=peak, force_min_n=low, separation_fraction=apart,
                   impact=impact,
                   periodic=finite & (statistics['completed'] >= 2) &
                   (spread <= tolerance * np.abs(peak)),
                   finite=finite)
