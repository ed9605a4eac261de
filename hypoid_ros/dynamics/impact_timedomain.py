"""
Time integration of the nonlinear mesh with backlash: the check of harmonic balance.

Independent of the frequency-domain path (docs/theory.md section 13.5): the equations are
assembled here in the physical coordinates from the model's parts (mass matrix, the
stiffness of the supports, tilts and shafts without the mesh, the mesh direction h and
the mesh force law), not from the elastic state matrix the receptances are built on:

    M dq'' + C_s dq' + K_s dq + h (F(delta, delta', t) - F_bar) = 0,
    delta = delta_bar + h^T dq - e(t)                                              (13.6)

``dq`` is the motion about the static state. The periodic state is found by shooting:
Newton's method on ``y(T; y0) - y0 = 0`` with the monodromy matrix of the variational
equations of the contact state in force (least squares: the free driveline rotation is
a null direction). Each period is integrated with :func:`scipy.integrate.solve_ivp`
(DOP853) and restarted at every contact change (event), so the kinks are resolved.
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

from hypoid_ros.dynamics.timedomain import spinning_bodies
import numpy as np
from scipy.integrate import solve_ivp

_ATOL = 1e-14
_MAX_PIECES = 400


@dataclass(frozen=True, eq=False)
class TimeSolution:
    """
    Periodic solution by shooting; forces in N, phases in rad.

    ``force_max_n`` and ``force_min_n`` are the extremes of the total mesh force over the
    cycle, ``separation_fraction`` the part of the cycle with delta <= 0, ``residual`` the
    relative periodicity residual |y(T) - y0| / max|y| after the last Newton step,
    ``iterations`` the shooting iterations; ``impact`` the code of
    :mod:`hypoid_ros.dynamics.nonlinear` (0 contact throughout, 1 separation, 2 back-side
    contact).
    """

    phase_rad: np.ndarray
    force_n: np.ndarray
    force_max_n: float
    force_min_n: float
    separation_fraction: float
    residual: float
    iterations: int
    impact: int = 0


class ImpactOscillator:
    """
    The full model with the piecewise-linear mesh, in physical coordinates (eq. 13.6).

    :param model: a :class:`~hypoid_ros.dynamics.model.LinearModel` (its parts only).
    :param excitation: the :class:`~hypoid_ros.dynamics.excitation.Excitation`.
    :param law: a :class:`~hypoid_ros.dynamics.nonlinear.MeshLaw`.
    """

    def __init__(self, model, excitation, law):
        self.excitation = excitation
        self.law = law
        self.h = np.asarray(model.h, dtype=float)
        structure = sum(k for name, k in model.group_stiffness.items() if name != 'mesh')
        # The mesh dashpot of the force law is the mesh's own damping; the rest is the
        # structure's (with modal damping the force law has none: c_f = 0, theory 4.6).
        damping = model.damping - law.damping * np.outer(self.h, self.h)
        m_inv = np.linalg.inv(model.mass)
        self.n = len(self.h)
        self._model = model
        self._m_inv = m_inv
        self._stiffness = m_inv @ structure
        self._structure_damping = m_inv @ damping
        self._damping = self._structure_damping
        self._load = m_inv @ self.h
        self.z_p = model.config.pinion.teeth

    def _at_speed(self, speed_rad_s):
        """Add the gyroscopic moments of the spinning bodies at this speed (theory 4.8)."""
        n = self.n
        gyroscopic = np.zeros((n, n))
        for kept, where, momentum, axis in spinning_bodies(self._model, abs(speed_rad_s)):
            # The moment I_p W theta' x a a tilting body needs, from its definition: column
            # by column of the tilt rates (linear in them).
            for column, index in zip(kept, where):
                rate = np.zeros(3)
                rate[column] = 1.0
                moment = momentum * np.cross(rate, axis)
                gyroscopic[where, index] += moment[kept]
        self._damping = self._structure_damping + self._m_inv @ gyroscopic

    def _mesh(self, t, y, rate, static_force):
        n = self.n
        phase = rate * t
        e, de = self.excitation.te_at(phase)
        s = self.excitation.stiffness_at(phase)[0]
        delta = static_force / self.law.stiffness + self.h @ y[:n] - e
        velocity = self.h @ y[n:2 * n] - de * rate
        return delta, velocity, s

    def _state_force(self, contact, delta, velocity, s, static_force):
        """Mesh force of one contact state (0 gap, 1 drive side, -1 back side), eq. 13.1."""
        law = self.law
        if contact == 0:
            return 0.0
        if contact < 0:
            return law.stiffness * (1.0 + s) * (delta + law.backlash) + law.damping * velocity
        if law.parametric:
            return law.stiffness * (1.0 + s) * delta + law.damping * velocity
        return law.stiffness * (delta + s * static_force / law.stiffness) + law.damping * velocity

    def _field(self, rate, static_force, contact):
        """Right-hand side of eq. 13.6 with a fixed contact state."""
        n = self.n

        def rhs(t, y):
            delta, velocity, s = self._mesh(t, y, rate, static_force)
            force = self._state_force(contact, delta, velocity, s, static_force)
            acc = (-self._stiffness @ y[:n] - self._damping @ y[n:]
                   - self._load * (force - static_force))
            return np.concatenate([y[n:], acc])
        return rhs

    def _tangent(self, contact, rate, t):
        """State matrix of the variational equations in one contact state (monodromy)."""
        n = self.n
        k = self._stiffness.copy()
        c = self._damping.copy()
        if contact:
            parametric = self.law.parametric or contact < 0
            s = self.excitation.stiffness_at(rate * t)[0] if parametric else 0.0
            k += self.law.stiffness * (1.0 + s) * np.outer(self._load, self.h)
            c += self.law.damping * np.outer(self._load, self.h)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = -k
        a[n:, n:] = -c
        return a

    def _events(self, rate, static_force, contact):
        """Terminal events leaving the current contact state, with the state entered."""
        b = self.law.backlash

        def to_gap(t, y):
            return self._mesh(t, y, rate, static_force)[0]

        def to_back(t, y):
            return self._mesh(t, y, rate, static_force)[0] + b

        to_gap.terminal = to_back.terminal = True
        if contact == 1:
            to_gap.direction = -1.0
            return [to_gap], [0]
        if contact == -1:
            to_back.direction = 1.0
            return [to_back], [0]
        to_gap.direction = 1.0
        to_back.direction = -1.0
        return [to_gap, to_back], [1, -1]

    def _initial_contact(self, y, rate, static_force):
        delta, velocity, _ = self._mesh(0.0, y, rate, static_force)
        if delta > 0.0 or (delta == 0.0 and velocity > 0.0):
            return 1
        if delta < -self.law.backlash or (delta == -self.law.backlash and velocity < 0.0):
            return -1
        return 0

    def period(self, y0, speed_rad_s, static_force, rtol, with_monodromy, dense=False):
        """
        Integrate one mesh period from ``y0``, restarting at every contact change.

        Returns ``(y_end, monodromy or None, pieces)``; ``pieces`` holds
        ``(t_start, t_end, contact, dense solution)`` when ``dense``.
        """
        self._at_speed(speed_rad_s)
        rate = self.z_p * abs(speed_rad_s)
        period = 2.0 * math.pi / rate
        size = 2 * self.n
        t = 0.0
        y = np.array(y0, dtype=float)
        phi = np.eye(size)
        pieces = []
        contact = self._initial_contact(y, rate, static_force)
        for _ in range(_MAX_PIECES):
            rhs = self._field(rate, static_force, contact)
            events, entered = self._events(rate, static_force, contact)
            if with_monodromy:
                def full(tt, yy, rhs=rhs, contact=contact):
                    mono = yy[size:].reshape(size, size)
                    return np.concatenate([rhs(tt, yy[:size]),
                                           (self._tangent(contact, rate, tt) @ mono).ravel()])
                start = np.concatenate([y, phi.ravel()])
                sol = solve_ivp(full, (t, period), start, method='DOP853', rtol=rtol,
                                atol=_ATOL, events=events, dense_output=dense)
                y = sol.y[:size, -1]
                phi = sol.y[size:, -1].reshape(size, size)
            else:
                sol = solve_ivp(rhs, (t, period), y, method='DOP853', rtol=rtol, atol=_ATOL,
                                events=events, dense_output=dense)
                y = sol.y[:, -1]
            if sol.status < 0:
                raise RuntimeError(sol.message)
            if dense:
                pieces.append((t, float(sol.t[-1]), contact, sol.sol))
            t = float(sol.t[-1])
            if sol.status == 0:
                return y, (phi if with_monodromy else None), pieces
            fired = [k for k, times in enumerate(sol.t_events) if len(times)]
            contact = entered[fired[0]]
        raise RuntimeError('more than {} contact changes in one mesh period'.format(
            _MAX_PIECES))

    def periodic(self, speed_rad_s, static_force, rtol=1e-10, tol=1e-9, max_iterations=40,
                 samples=4096):
        """
        Periodic steady state by shooting from rest (the linear orbit comes first).

        :returns: :class:`TimeSolution`.
        """
        size = 2 * self.n
        y0 = np.zeros(size)
        residual = math.inf
        iterations = 0
        for iterations in range(1, max_iterations + 1):
            y1, phi, _ = self.period(y0, speed_rad_s, static_force, rtol, True)
            res = y1 - y0
            residual = np.abs(res).max() / max(np.abs(y0).max(), np.abs(y1).max(), 1e-300)
            if residual < tol and iterations > 1:
                break
            step = np.linalg.lstsq(phi - np.eye(size), -res, rcond=1e-12)[0]
            y0 = y0 + step
        _, _, pieces = self.period(y0, speed_rad_s, static_force, rtol, False, dense=True)
        return self._sample(pieces, speed_rad_s, static_force, samples, residual,
                            iterations)

    def long_run(self, speed_rad_s, static_force, periods, window, rtol=1e-6, samples=256):
        """
        Statistics of the motion from rest over the last ``window`` of ``periods`` periods.

        The check of the marched motion (theory 13.9) by this independent integrator: the
        largest and smallest mesh force over the window (``samples`` per period), the part
        of it apart, the impact code; ``residual`` the change of the state over the last
        period relative to its size (0: periodic), ``iterations`` the periods run.

        :returns: :class:`TimeSolution` of the window.
        """
        return self.ramp(speed_rad_s, [static_force], periods, window, rtol, samples)

    def ramp(self, speed_rad_s, static_forces, periods, window, rtol=1e-6, samples=256):
        """
        Statistics of the motion from rest through ``static_forces`` in turn, at the last.

        A load ramp: ``periods`` mesh periods at each static force (N), the state carried
        from one to the next; the statistics as :meth:`long_run` over the last ``window``
        periods at the last force. Where two steady motions coexist, the one a rising (or
        falling) load brings the gear to.

        :returns: :class:`TimeSolution` of the window.
        """
        y = np.zeros(2 * self.n)
        for static in static_forces[:-1]:
            for _ in range(periods):
                y, _, _ = self.period(y, speed_rad_s, static, rtol, False)
        static_force = static_forces[-1]
        for _ in range(periods - window):
            y, _, _ = self.period(y, speed_rad_s, static_force, rtol, False)
        cycles = []
        for _ in range(window):
            start = y
            y, _, pieces = self.period(start, speed_rad_s, static_force, rtol, False,
                                       dense=True)
            cycles.append(self._sample(pieces, speed_rad_s, static_force, samples, 0.0, 1))
        residual = np.abs(y - start).max() / max(np.abs(y).max(), 1e-300)
        force = np.concatenate([c.force_n for c in cycles])
        return TimeSolution(
            phase_rad=np.concatenate([c.phase_rad for c in cycles]), force_n=force,
            force_max_n=float(force.max()), force_min_n=float(force.min()),
            separation_fraction=float(np.mean([c.separation_fraction for c in cycles])),
            residual=float(residual), iterations=int(periods * len(static_forces)),
            impact=max(c.impact for c in cycles))

    def _sample(self, pieces, speed_rad_s, static_force, samples, residual, iterations):
        """Return the TimeSolution of one period's dense ``pieces`` (:meth:`period`)."""
        rate = self.z_p * abs(speed_rad_s)
        period = 2.0 * math.pi / rate
        times = period * np.arange(samples) / samples
        force = np.empty(samples)
        apart = np.zeros(samples, dtype=bool)
        # Codes as IMPACT_* of dynamics.nonlinear (that module imports none of this one).
        impact = 2 if any(c < 0 for _, _, c, _ in pieces) else int(
            any(c == 0 for _, _, c, _ in pieces))
        for start, end, contact, sol in pieces:
            inside = np.flatnonzero((times >= start) & (times <= end))
            for k in inside:
                y = sol(times[k])
                delta, velocity, s = self._mesh(times[k], y, rate, static_force)
                force[k] = self._state_force(contact, delta, velocity, s, static_force)
                apart[k] = contact != 1
        return TimeSolution(
            phase_rad=rate * times, force_n=force, force_max_n=float(force.max()),
            force_min_n=float(force.min()), separation_fraction=float(apart.mean()),
            residual=float(residual), iterations=int(iterations), impact=impact)
