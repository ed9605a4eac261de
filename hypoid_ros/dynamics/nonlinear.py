"""
Nonlinear mesh with backlash: periodic response by harmonic balance (theory section 13).

The mesh force acts only while the teeth touch (docs/theory.md eq. 13.1): drive-side
contact ``k(t) delta + c delta'`` for ``delta > 0``, nothing in the backlash gap
``-b <= delta <= 0``, back-side contact ``k(t) (delta + b) + c delta'`` for
``delta < -b``. The nonlinearity is scalar, so the linear model condenses onto the mesh
deflection through its receptance g(w) = h^T G(w) h (theory 13.2): per harmonic n,

    D_n = L_n + g(n w_m) R_n,    R(t) = k_m delta + c_f delta' - F(delta, delta', t)

with ``L`` the linear deflection (static plus transmission error) and R the part of the
linear mesh force that the real mesh does not deliver. The harmonic coefficients D are
found by Newton's method with the alternating frequency/time (AFT) evaluation of R and its
analytic Jacobian, at one point or at many independent points at once
(:meth:`HarmonicBalance.solve_batch`: the same iteration on stacked points, of which one
point is :meth:`HarmonicBalance.solve`); :func:`sweep` continues the solution in speed
(natural parameter, the previous speed's solution as the start), up or down, so jumps and
coexisting solutions show.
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

from hypoid_ros.dynamics import response as rsp
import numpy as np

# Impact codes of a periodic solution (Wang & Lim's classification).
IMPACT_NONE, IMPACT_SINGLE, IMPACT_DOUBLE = 0, 1, 2
DEFAULT_HARMONICS = 32
# Points per batched Newton: each holds a (2H + 1)^2 Jacobian, 34 kB at H = 32.
_CHUNK = 128
# Step fractions of the backtracking, tried in order.
_FRACTIONS = (1.0, 0.5, 0.25, 0.125, 0.0625)


@dataclass(frozen=True)
class MeshLaw:
    """
    Piecewise-linear mesh force law (theory eq. 13.1); SI units.

    ``stiffness`` k_m (N/m), ``damping`` the mesh dashpot c (N s/m), ``backlash`` b (m,
    along the line of action). ``parametric``: the stiffness variation multiplies the
    actual deflection (k(t) delta, the physical law); False keeps the linearised form of
    theory eq. 7.1 on the drive side (``k_m delta + dk delta_bar``), which makes the
    nonlinear solution equal the linear one while contact holds.
    """

    stiffness: float
    damping: float
    backlash: float
    parametric: bool = True

    def force(self, delta, rate, relative_stiffness, static_deflection):
        """
        Return the mesh force in N with its slopes by delta (N/m) and by delta' (N s/m).

        :param delta: total mesh deflection (m), compression positive.
        :param rate: its time derivative (m/s).
        :param relative_stiffness: (k(t) - k_m) / k_m at the same instants.
        :param static_deflection: delta_bar = F_bar / k_m (m), used by the linearised law.
        """
        (k_drive, f_drive), (k_back, f_back) = self.branches(
            relative_stiffness, static_deflection)
        c = self.damping
        drive = delta > 0.0
        back = delta < -self.backlash
        force = np.where(drive, k_drive * delta + c * rate + f_drive,
                         np.where(back, k_back * delta + c * rate + f_back, 0.0))
        tangent = np.where(drive, k_drive, np.where(back, k_back, 0.0))
        damping = np.where(drive | back, c, 0.0)
        return force, tangent, damping

    def branches(self, relative_stiffness, static_deflection):
        """
        Return the law's contact branches: ((k, f_0) drive side, (k, f_0) back side).

        On each the force is affine, F = k delta + c delta' + f_0 (c the ``damping``):
        the drive side for delta > 0, the back side for delta < -b; in the gap F = 0. The
        march (theory 13.9) solves each branch for its remainder with these coefficients.
        """
        k_m = self.stiffness
        k_t = k_m * (1.0 + np.asarray(relative_stiffness, dtype=float))
        if self.parametric:
            drive = (k_t, 0.0)
        else:
            drive = (np.full_like(k_t, k_m), k_m * relative_stiffness * static_deflection)
        return drive, (k_t, k_t * self.backlash)


def mesh_law(model, backlash_m, parametric=True):
    """Return the mesh law of ``model`` (k_m and the force-law dashpot c_f, theory 4.6)."""
    return MeshLaw(stiffness=model.mesh_stiffness, damping=model.mesh_force_damping,
                   backlash=float(backlash_m), parametric=parametric)


@dataclass(frozen=True, eq=False)
class PeriodicSolution:
    """
    One periodic (mesh-period) solution of the nonlinear mesh (theory 13).

    ``coefficients``: harmonics D_0 (real mean) .. D_H of the mesh deflection (m);
    ``phase_rad``, ``force_n``: the total mesh force over one cycle on a fine phase grid;
    ``force_max_n``, ``force_min_n`` its extremes; ``separation_fraction``: the part of the
    cycle with the teeth apart (delta <= 0); ``impact``: IMPACT_NONE (contact throughout),
    IMPACT_SINGLE (separation, drive side only), IMPACT_DOUBLE (back-side contact);
    ``converged`` with ``residual`` (relative) and ``iterations`` of Newton's method.
    """

    speed_rad_s: float
    static_force_n: float
    coefficients: np.ndarray
    phase_rad: np.ndarray
    force_n: np.ndarray
    force_max_n: float
    force_min_n: float
    separation_fraction: float
    impact: int
    converged: bool
    residual: float
    iterations: int


@dataclass(frozen=True, eq=False)
class PeriodicBatch:
    """
    Periodic solutions of many independent points, as arrays (theory 13.3).

    Per point ``i``: the pinion speed and static force solved, ``coefficients[i]`` (the
    D_0 .. D_H of :class:`PeriodicSolution`), the force extremes, separation fraction and
    impact code evaluated exactly as there, ``converged``, ``residual`` and ``iterations``
    of the solve, and ``alternate_grid`` where the shifted-grid solver gave the answer (its
    own phase grid evaluated it). :meth:`solution` gives one point as a
    :class:`PeriodicSolution` with its force over the cycle.
    """

    balance: object
    speeds_rad_s: np.ndarray
    static_forces_n: np.ndarray
    coefficients: np.ndarray
    force_max_n: np.ndarray
    force_min_n: np.ndarray
    separation_fraction: np.ndarray
    impact: np.ndarray
    converged: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    alternate_grid: np.ndarray

    def __len__(self):
        """Return the number of points."""
        return len(self.speeds_rad_s)

    def solution(self, index):
        """Return point ``index`` as a :class:`PeriodicSolution` (force on the fine grid)."""
        i = int(index)
        grid = self.balance._alternate if self.alternate_grid[i] else self.balance
        return grid._solution(self.speeds_rad_s[i], self.static_forces_n[i],
                              self.coefficients[i], self.converged[i], self.residual[i],
                              self.iterations[i])


class HarmonicBalance:
    """
    Harmonic balance with AFT on the mesh coordinate of one linear model (theory 13.2).

    Every operation works on a leading axis of points: :meth:`solve_batch` runs Newton's
    method on many independent (speed, static force) points at once, and :meth:`solve` is
    the batch of one point (one Newton, one set of fallbacks, theory 13.3).

    :param model: the :class:`~hypoid_ros.dynamics.model.LinearModel` of the loaded flank.
    :param excitation: the :class:`~hypoid_ros.dynamics.excitation.Excitation`.
    :param law: the :class:`MeshLaw`.
    :param harmonics: H, harmonics of the mesh frequency kept in the deflection.
    :param samples: time samples per cycle of the AFT (>= 4 H).
    :param response: the model's :class:`~hypoid_ros.dynamics.response.FrequencyResponse`.
    :param alternate: the solver on a shifted grid tried when Newton fails (built on first
        use); False for none.
    """

    def __init__(self, model, excitation, law, harmonics=DEFAULT_HARMONICS, samples=None,
                 response=None, alternate=None):
        self.model = model
        self._alternate = alternate
        self.excitation = excitation
        self.law = law
        self.harmonics = int(harmonics)
        if self.harmonics < excitation.count:
            raise ValueError('harmonics must be >= the excitation harmonics {}, got {}'.format(
                excitation.count, harmonics))
        self.samples = int(samples) if samples else 8 * self.harmonics
        self.response = rsp.frequency_response(model) if response is None else response
        self.z_p = model.config.pinion.teeth
        n, h = self.samples, self.harmonics
        # Odd sample counts work as well: the projection below is exact for |order| < n / 2.
        theta = 2.0 * math.pi * np.arange(n) / n
        orders = np.arange(1, h + 1)
        cos = np.cos(np.outer(theta, orders))
        sin = np.sin(np.outer(theta, orders))
        size = 2 * h + 1
        # Real unknowns x = [D_0, Re D_1, Im D_1, ...]: delta = basis @ x and
        # d delta / d theta = slope @ x; coefficients of samples = projection @ samples.
        self._basis = np.zeros((n, size))
        self._basis[:, 0] = 1.0
        self._basis[:, 1::2] = cos
        self._basis[:, 2::2] = -sin
        self._slope = np.zeros((n, size))
        self._slope[:, 1::2] = -sin * orders
        self._slope[:, 2::2] = -cos * orders
        self._projection = np.zeros((size, n))
        self._projection[0] = 1.0 / n
        self._projection[1::2] = 2.0 / n * cos.T
        self._projection[2::2] = -2.0 / n * sin.T
        self._orders = orders
        self._theta = theta
        self._relative_stiffness = excitation.stiffness_at(theta)[0]
        self._local_map = _local_map(h)
        # At zero frequency the gyroscopic term (i w G) vanishes: the stationary value holds.
        self._g0 = float(self.response.mesh_receptance(np.array([0.0]))[0].real)
        self._fine = None
        self._receptances = {}

    @property
    def size(self):
        """2 H + 1, the real unknowns of one point."""
        return 2 * self.harmonics + 1

    def _operators(self, speeds, static_forces):
        """Mesh rates w_m (n,), linear parts L (n, 2H + 1) and g(k w_m) (n, H) of points."""
        rate = self.z_p * speeds
        g = self._receptance(speeds)
        count = self.excitation.count
        linear = np.zeros((len(speeds), self.size))
        linear[:, 0] = static_forces / self.model.mesh_stiffness
        te = rsp.te_deflection(self.model, rate[:, None] * self._orders[:count], g[:, :count],
                               self.excitation.te)
        linear[:, 1:2 * count:2] = te.real
        linear[:, 2:2 * count + 1:2] = te.imag
        return rate, linear, g

    def _receptance(self, speeds):
        """
        Mesh receptance g(k w_m), k = 1 .. H, per point (speeds >= 0), shape (n, H).

        With gyroscopic coupling the receptance needs the model's eigenproblem at each
        speed, the larger part of a solve; the speeds not seen before are decomposed in one
        batch and kept per speed, since the sweeps up and down and every torque node of a
        surface solve the same speeds again.
        """
        if not getattr(self.model, 'has_gyroscopics', False):
            return self.response.mesh_receptance((self.z_p * speeds)[:, None] * self._orders)
        cache = self._receptances
        missing = np.array(sorted({float(s) for s in speeds} - set(cache)))
        for part in range(0, len(missing), _CHUNK):
            new = missing[part:part + _CHUNK]
            # The receptance at these speeds (theory 4.8): G(Omega) moves the tilt modes.
            at_speed = rsp.frequency_response(self.model, new)
            values = at_speed.mesh_receptance((self.z_p * new)[:, None] * self._orders)
            cache.update(zip(new.tolist(), values))
        return np.array([cache[s] for s in speeds.tolist()]).reshape(len(speeds), -1)

    def _apply_receptance(self, g, values, g0=None):
        """
        G v: the real 2x2 blocks of g(k w_m) (and g(0)) on the harmonic axis of ``values``.

        ``values`` (2H + 1, ..., n): the harmonic axis first, the points last; g (n, H);
        ``g0`` the mean's factor (default g(0)).
        """
        g = g.T.reshape((self.harmonics,) + (1,) * (values.ndim - 2) + (-1,))
        out = np.empty_like(values)
        out[0] = (self._g0 if g0 is None else g0) * values[0]
        re, im = values[1::2], values[2::2]
        out[1::2] = g.real * re - g.imag * im
        out[2::2] = g.imag * re + g.real * im
        return out

    def remainder_harmonics(self, speeds_rad_s, static_forces, x):
        """
        Return the harmonics R_0 .. R_H of the remainder R (13.3) on the orbits ``x``.

        ``x``: the orbits' coefficients (n, 2H + 1).

        Complex (n, H + 1): R(theta) = Re sum R_k exp(i k theta), the harmonics the balance
        equates (its own samples and projection). A march started on the orbit
        (:class:`~hypoid_ros.dynamics.marching.MeshMarch`, theory 13.9) takes them.
        """
        speeds = np.abs(np.asarray(speeds_rad_s, dtype=float))
        remainder = self._remainder(np.asarray(x, dtype=float), self.z_p * speeds,
                                    np.asarray(static_forces, dtype=float))[0]
        real = remainder @ self._projection.T
        out = np.empty((len(real), self.harmonics + 1), dtype=complex)
        out[:, 0] = real[:, 0]
        out[:, 1:] = real[:, 1::2] + 1j * real[:, 2::2]
        return out

    def _remainder(self, x, rate, static_forces):
        """R samples (n, N) at points x (n, 2H + 1) and R's slopes (theory eq. 13.3)."""
        law = self.law
        delta = x @ self._basis.T
        velocity = rate[:, None] * (x @ self._slope.T)
        force, tangent, damping = law.force(delta, velocity, self._relative_stiffness,
                                            (static_forces / law.stiffness)[:, None])
        remainder = law.stiffness * delta + self.model.mesh_force_damping * velocity - force
        d_delta = law.stiffness - tangent
        d_rate = self.model.mesh_force_damping - damping
        return remainder, d_delta, d_rate

    def _local(self, d_delta, d_rate_scaled):
        """
        P [diag(d_delta) B + diag(d_rate_scaled) B']: the remainder's Jacobian (13.4).

        The slopes (..., N) give (..., 2H + 1, 2H + 1), from their discrete transforms
        (:func:`_local_map`).
        """
        h = self.harmonics
        lead = np.shape(d_delta)[:-1]
        slopes = np.stack([np.reshape(d_delta, (-1, self.samples)),
                           np.reshape(d_rate_scaled, (-1, self.samples))])
        # c_0 .. c_2H of the real samples; c_-n is the conjugate of c_n.
        c = np.fft.rfft(slopes, axis=-1)[..., :2 * h + 1] / self.samples
        real = np.concatenate([c.real[..., h:0:-1], c.real], axis=-1)
        imag = np.concatenate([-c.imag[..., h:0:-1], c.imag], axis=-1)
        transforms = np.concatenate([real[0], imag[0], real[1], imag[1]], axis=-1)
        # Point axis last (rows, columns, points): the layout the receptance's rows take.
        local = (self._local_map @ transforms.T).reshape(self.size, self.size, -1)
        return np.moveaxis(local, -1, 0).reshape(lead + (self.size, self.size))

    def _residual(self, x, point, remainder=None):
        """Return the residual r(x) = x - L - G P R(x) of points (theory 13.3), unscaled."""
        rate, linear, g, static, _ = point
        if remainder is None:
            remainder = self._remainder(x, rate, static)[0]
        return x - linear - self._apply_receptance(g, self._projection @ remainder.T).T

    def _residual_and_local(self, x, point, evaluated=None):
        """
        Return the residual and the remainder's Jacobian P [..] of points, stacked.

        ``evaluated``: :meth:`_remainder` at ``x`` where already known (None: evaluated).
        """
        rate, static = point[0], point[3]
        if evaluated is None:
            evaluated = self._remainder(x, rate, static)
        remainder, d_delta, d_rate = evaluated
        return (self._residual(x, point, remainder),
                self._local(d_delta, rate[:, None] * d_rate))

    def _residual_and_jacobian(self, x, point):
        """Return the residual and its Jacobian I - G P [..] (eq. 13.4), stacked, unscaled."""
        residual, local = self._residual_and_local(x, point)
        jacobian = self._apply_receptance(point[2], np.moveaxis(local, 0, -1))
        np.negative(jacobian, out=jacobian)
        diagonal = np.arange(self.size)
        jacobian[diagonal, diagonal] += 1.0
        return residual, np.moveaxis(jacobian, -1, 0)

    def _newton_system(self, x, point, evaluated=None):
        """
        Return the residual r and the Newton system A s = b of points, stacked.

        ``(I - G P [..]) s = -r`` multiplied by G^-1 (2x2 blocks): ``A = G^-1 - P [..]``,
        ``b = -G^-1 r``, the same step without the product of G with every Jacobian, which
        would cost as much as the rest of an iteration. ``evaluated`` as in
        :meth:`_residual_and_local`.
        """
        residual, matrix = self._residual_and_local(x, point, evaluated)
        np.negative(matrix, out=matrix)
        inverse = 1.0 / point[2]
        re, im = np.arange(1, self.size, 2), np.arange(2, self.size, 2)
        matrix[:, 0, 0] += 1.0 / self._g0
        matrix[:, re, re] += inverse.real
        matrix[:, re, im] -= inverse.imag
        matrix[:, im, re] += inverse.imag
        matrix[:, im, im] += inverse.real
        rhs = -self._apply_receptance(inverse, residual.T, 1.0 / self._g0).T
        return residual, matrix, rhs

    def _newton(self, x, point, tol, max_iterations):
        """
        Newton's method with backtracking on max|residual|, per point of a batch.

        Each point follows its own iteration: the first of the step fractions 1, 1/2 ..
        1/16 that lowers its residual is taken (the last one if none does); a point stops
        when its residual is below ``tol``, its Jacobian is singular or it has taken
        ``max_iterations`` steps (its residual then evaluated where it ended). At most
        ``_CHUNK`` points iterate together; a point that stops makes room for the next, so
        the few that need many iterations share their steps with fresh ones. The remainder
        evaluated at an accepted trial is kept for the point's next iteration (its residual
        and Jacobian there), so a step costs one evaluation where it is taken whole. Returns
        (x, residual, iterations) per point.
        """
        x = x.copy()
        count = len(x)
        residual = np.full(count, np.inf)
        iterations = np.zeros(count, dtype=int)
        queue = np.arange(count)
        if max_iterations < 1:
            queue = queue[:0]
            residual = np.abs(self._residual(x, point)).max(axis=1) / point[4]
        pool = queue[:0]
        known = _Evaluations(self.samples)
        while pool.size or queue.size:
            if queue.size and pool.size < _CHUNK:
                room = _CHUNK - pool.size
                known.extend(min(room, queue.size))
                pool, queue = np.concatenate([pool, queue[:room]]), queue[room:]
                sub = _rows(point, pool)
            iterations[pool] += 1
            res, matrix, rhs = self._newton_system(x[pool], sub, known.at(self, x[pool], sub))
            now = np.abs(res).max(axis=1) / sub[4]
            residual[pool] = now
            going = ~(now < tol)
            if not going.all():
                matrix, rhs = matrix[going], rhs[going]
            step, solvable = _steps(matrix, rhs)
            going[going] = solvable
            if not going.all():
                pool, now, step, sub = pool[going], now[going], step[solvable], _rows(sub, going)
                known.keep(going)
            # Accept the first step fraction that lowers the residual.
            known.forget()
            pending = np.arange(len(pool))
            for fraction in _FRACTIONS:
                trial = x[pool[pending]] + fraction * step[pending]
                if fraction == _FRACTIONS[-1]:
                    x[pool[pending]] = trial
                    break
                part = sub if len(pending) == len(pool) else _rows(sub, pending)
                evaluated = self._remainder(trial, part[0], part[3])
                lower = np.abs(self._residual(trial, part, evaluated[0])).max(axis=1) / \
                    part[4] < now[pending]
                x[pool[pending[lower]]] = trial[lower]
                known.store(pending[lower], [values[lower] for values in evaluated])
                pending = pending[~lower]
                if not pending.size:
                    break
            done = iterations[pool] >= max_iterations
            if done.any():
                last, part = pool[done], _rows(sub, done)
                known.keep(done)
                remainder = known.at(self, x[last], part)[0]
                residual[last] = np.abs(self._residual(x[last], part, remainder)).max(
                    axis=1) / part[4]
                known.keep_complement()
                pool, sub = pool[~done], _rows(sub, ~done)
        return x, residual, iterations

    def _hybrid(self, x, point):
        """Run MINPACK's hybrid method from ``x`` at one point: (x, max|residual|, calls)."""
        # Imported here: scipy.optimize costs a start-up that only queries a surface.
        import scipy.optimize
        scale = point[4][0]

        def function(trial):
            return self._residual(trial[None], point)[0] / scale

        def jacobian(trial):
            # Asked for only now and then: most of MINPACK's evaluations are residuals.
            return self._residual_and_jacobian(trial[None], point)[1][0] / scale

        found = scipy.optimize.root(function, x, jac=jacobian, method='hybr',
                                    options={'xtol': 1e-13})
        return found.x, np.abs(function(found.x)).max(), int(found.nfev)

    def _solve_points(self, speeds, static_forces, starts, tol, max_iterations,
                      fallbacks=True):
        """
        Newton on the batch, then the fallbacks per failed point (theory 13.3).

        Returns (x, residual, iterations, alternate_grid) per point; speeds >= 0.
        """
        rate, linear, g = self._operators(speeds, static_forces)
        x = linear.copy() if starts is None else starts.copy()
        scale = np.maximum(np.abs(linear).max(axis=1), 1e-30)
        point = (rate, linear, g, static_forces, scale)
        x, residual, iterations = self._newton(x, point, tol, max_iterations)
        if not fallbacks:
            return x, residual, iterations, np.zeros(len(x), dtype=bool)
        for i in np.flatnonzero(residual >= tol):
            # Plain Newton can cycle between contact patterns of the sampled cycle; MINPACK's
            # trust-region (Powell hybrid) method with the same Jacobian is the fallback.
            found, res, evaluations = self._hybrid(x[i], tuple(p[i:i + 1] for p in point))
            if res < residual[i]:
                x[i], residual[i] = found, res
                iterations[i] += evaluations
        alternate = np.zeros(len(x), dtype=bool)
        failed = np.flatnonzero(residual >= tol)
        if failed.size and self._alternate is not False:
            # A contact instant that sits on a sample can make the sampled residual cycle;
            # the same coefficients on a shifted, finer grid usually settle it.
            if self._alternate is None:
                self._alternate = HarmonicBalance(
                    self.model, self.excitation, self.law, self.harmonics,
                    self.samples * 3 // 2 + 1, self.response, alternate=False)
                self._alternate._receptances = self._receptances
            other = self._alternate._solve_points(speeds[failed], static_forces[failed],
                                                  x[failed], tol, max_iterations)
            better = other[1] < residual[failed]
            taken = failed[better]
            x[taken], residual[taken], iterations[taken] = (part[better] for part in other[:3])
            alternate[taken] = True
        return x, residual, iterations, alternate

    def _points(self, speeds_rad_s, static_forces, starts):
        """Validate a batch: (signed speeds, static forces, starts or None) as float arrays."""
        speeds, static = np.broadcast_arrays(
            np.atleast_1d(np.asarray(speeds_rad_s, dtype=float)),
            np.atleast_1d(np.asarray(static_forces, dtype=float)))
        if speeds.ndim != 1:
            raise ValueError('speeds_rad_s and static_forces must be 1-D, got shape {}'.format(
                speeds.shape))
        if starts is not None:
            starts = np.array(starts, dtype=float)
            if starts.shape != (len(speeds), self.size):
                raise ValueError('starts must have shape ({}, {}), got {}'.format(
                    len(speeds), self.size, starts.shape))
        return speeds.copy(), static.copy(), starts

    def solve(self, speed_rad_s, static_force, start=None, tol=1e-10, max_iterations=40):
        """
        Periodic solution at one pinion speed (rad/s) and static mesh force (N).

        :param start: initial coefficients (default: the linear solution).
        :returns: :class:`PeriodicSolution` (``converged`` False when Newton fails).
        """
        speeds, static, starts = self._points([speed_rad_s], [static_force],
                                              None if start is None else [start])
        x, residual, iterations, alternate = self._solve_points(np.abs(speeds), static, starts,
                                                                tol, max_iterations)
        grid = self._alternate if alternate[0] else self
        return grid._solution(speed_rad_s, static_force, x[0], residual[0] < tol, residual[0],
                              iterations[0])

    def solve_batch(self, speeds_rad_s, static_forces, starts=None, tol=1e-10,
                    max_iterations=40, fallbacks=True):
        """
        Periodic solutions at many independent points at once (theory 13.3).

        The same Newton iteration, backtracking and fallbacks as :meth:`solve`, per point:
        Newton runs on chunks of points with stacked operators and Jacobians; the points it
        leaves above ``tol`` go through the hybrid method and the shifted grid one by one,
        so each answer is the one :meth:`solve` gives from the same start.

        :param speeds_rad_s: pinion speeds (rad/s), 1-D, broadcast with ``static_forces``.
        :param static_forces: static mesh forces F_bar (N).
        :param starts: initial coefficients, (n, 2H + 1) (default: the linear solutions).
        :param fallbacks: False leaves a point Newton does not settle unconverged (a
            continuation from a near start, where the fallbacks' cost buys little).
        :returns: :class:`PeriodicBatch`.
        """
        speeds, static, starts = self._points(speeds_rad_s, static_forces, starts)
        x, residual, iterations, alternate = self._solve_points(np.abs(speeds), static, starts,
                                                                tol, max_iterations, fallbacks)
        values = [np.empty(len(x)) for _ in range(3)] + [np.empty(len(x), dtype=np.int8)]
        for grid, mask in ((self, ~alternate), (self._alternate, alternate)):
            chosen = np.flatnonzero(mask)
            for begin in range(0, len(chosen), _CHUNK):
                part = chosen[begin:begin + _CHUNK]
                found = grid._evaluate(speeds[part], static[part], x[part])[1:]
                for out, value in zip(values, found):
                    out[part] = value
        return PeriodicBatch(
            balance=self, speeds_rad_s=speeds, static_forces_n=static, coefficients=x,
            force_max_n=values[0], force_min_n=values[1], separation_fraction=values[2],
            impact=values[3], converged=residual < tol, residual=residual,
            iterations=iterations, alternate_grid=alternate)

    def _evaluate(self, speeds, static_forces, x):
        """
        Evaluate the force on a 4x finer phase grid from the deflection harmonics, per point.

        Returns (force (n, 4N), F_max, F_min, separation fraction, impact code).
        """
        if self._fine is None:
            # The same grid for every solution: built once.
            fine = 4 * self.samples
            theta = 2.0 * math.pi * np.arange(fine) / fine
            self._fine = (theta, self.excitation.stiffness_at(theta)[0])
        theta, relative = self._fine
        fine = theta.size
        h = self.harmonics
        # delta = D_0 + Re sum D_n exp(i n theta) and its slope, by inverse transforms.
        spectrum = np.zeros((len(x), fine // 2 + 1), dtype=complex)
        spectrum[:, 0] = fine * x[:, 0]
        spectrum[:, 1:h + 1] = 0.5 * fine * (x[:, 1::2] + 1j * x[:, 2::2])
        delta = np.fft.irfft(spectrum, n=fine, axis=1)
        spectrum[:, 0] = 0.0
        spectrum[:, 1:h + 1] *= 1j * self._orders
        velocity = self.z_p * np.abs(speeds)[:, None] * np.fft.irfft(spectrum, n=fine, axis=1)
        force = self.law.force(delta, velocity, relative,
                               (static_forces / self.law.stiffness)[:, None])[0]
        apart = delta <= 0.0
        impact = np.where((delta < -self.law.backlash).any(axis=1), IMPACT_DOUBLE,
                          np.where(apart.any(axis=1), IMPACT_SINGLE, IMPACT_NONE))
        high, low = force.max(axis=1), force.min(axis=1)
        contact = np.flatnonzero(impact == IMPACT_NONE)
        if contact.size:
            # In contact throughout the force is a smooth series of at most H + N harmonics
            # (the product k(t) delta): its extremes to round-off as in theory 8.1.
            orders = self.harmonics + self.excitation.count
            series = np.fft.rfft(force[contact], axis=1)[:, 1:orders + 1] * (2.0 / fine)
            extrema = rsp.cycle_extrema(series, force[contact].mean(axis=1))
            high[contact], low[contact] = extrema.peak, extrema.minimum
        return force, high, low, apart.mean(axis=1), impact.astype(np.int8)

    def _solution(self, speed_rad_s, static_force, x, converged, residual, iterations):
        """One point's :class:`PeriodicSolution`, evaluated as :meth:`_evaluate` does."""
        force, high, low, separation, impact = self._evaluate(
            np.array([float(speed_rad_s)]), np.array([float(static_force)]), x[None])
        return PeriodicSolution(
            speed_rad_s=float(speed_rad_s), static_force_n=float(static_force),
            coefficients=np.array(x, dtype=float), phase_rad=self._fine[0], force_n=force[0],
            force_max_n=float(high[0]), force_min_n=float(low[0]),
            separation_fraction=float(separation[0]), impact=int(impact[0]),
            converged=bool(converged), residual=float(residual), iterations=int(iterations))

    def free_orbit(self):
        """
        Coefficients of the force-free orbit touching the drive flank (theory 13.7).

        ``delta = min(e) - e(t)``: apart except at the one instant of the least TE. It is
        the solution at zero torque and the start of a continuation in torque from there:
        at light load the contacts are short and the linear solution a poor start.
        """
        te = self.excitation.te
        fine = 2.0 * math.pi * np.arange(16 * self.samples) / (16 * self.samples)
        x = np.zeros(2 * self.harmonics + 1)
        x[0] = float(self.excitation.te_at(fine)[0].min())
        x[1:2 * te.size:2] = -te.real
        x[2:2 * te.size + 1:2] = -te.imag
        return x


class _Evaluations:
    """
    The remainder's samples and slopes (:meth:`HarmonicBalance._remainder`) per pool row.

    Rows of the Newton pool in its order; ``known`` marks the rows evaluated at their
    current x (an accepted trial), the others are evaluated when asked for.
    """

    def __init__(self, samples):
        self.values = [np.empty((0, samples)) for _ in range(3)]
        self.known = np.zeros(0, dtype=bool)
        self._kept = None

    def extend(self, count):
        """Append ``count`` rows, not known (points joining the pool)."""
        self.values = [np.concatenate([v, np.empty((count, v.shape[1]))]) for v in self.values]
        self.known = np.concatenate([self.known, np.zeros(count, dtype=bool)])

    def keep(self, rows):
        """Keep only the rows selected by the mask ``rows`` (the rest saved for later)."""
        self._kept = (self.values, self.known, rows)
        self.values = [v[rows] for v in self.values]
        self.known = self.known[rows]

    def keep_complement(self):
        """Return to the rows the last :meth:`keep` left out."""
        values, known, rows = self._kept
        self.values = [v[~rows] for v in values]
        self.known = known[~rows]

    def forget(self):
        """Mark every row unknown (their x are about to move)."""
        self.known[:] = False

    def store(self, rows, values):
        """Record ``values`` (remainder, d_delta, d_rate) at the row indices ``rows``."""
        for into, value in zip(self.values, values):
            into[rows] = value
        self.known[rows] = True

    def at(self, balance, x, point):
        """Return (remainder, d_delta, d_rate) at ``x``, evaluating the rows not known."""
        if not self.known.all():
            fresh = ~self.known
            found = balance._remainder(x[fresh], point[0][fresh], point[3][fresh])
            self.store(np.flatnonzero(fresh), found)
        return self.values


def _local_map(harmonics):
    """
    Return the local Jacobian of theory 13.4 as a sparse map of the slopes' transforms.

    ``P diag(a) B`` is exact for the sampled cycle from the discrete transform c of ``a``
    (indices modulo the sample count), O(H^2) where the product of the sampled matrices is
    O(N H^2): the product of ``a`` with the mean has harmonics 2 c_n, with ``cos k theta``
    the coefficients c_{n-k} + c_{n+k}, with ``-sin k theta`` i (c_{n-k} - c_{n+k}) (the
    mean: half of harmonic 0). B' = B D: d/d theta of cos k theta is k (-sin k theta), of
    -sin k theta -k cos k theta, so the rate slope b enters the column of cos k theta as k
    times ``P diag(b)`` of -sin k theta and that of -sin k theta as -k times that of
    cos k theta. Returns the (2H + 1)^2 x 4 (3H + 1) matrix from [Re c, Im c] of a then of
    b, c_-H .. c_2H each (c_-n the conjugate of c_n), to the flattened Jacobian.
    """
    h = harmonics
    size, span = 2 * h + 1, 3 * h + 1
    re_a, im_a, re_b, im_b = (part * span for part in range(4))
    n = np.arange(h + 1)[:, None]
    k = np.arange(1, h + 1)[None, :]
    plus, minus = n + k + h, n - k + h
    one = np.ones_like(plus)
    # Per block (row of Re D_n or Im D_n, column of cos or -sin): (column of c, weight).
    blocks = {
        ('re', 'cos'): ((re_a + minus, one), (re_a + plus, one),
                        (im_b + plus, k * one), (im_b + minus, -k * one)),
        ('re', 'sin'): ((im_a + plus, one), (im_a + minus, -one),
                        (re_b + minus, -k * one), (re_b + plus, -k * one)),
        ('im', 'cos'): ((im_a + minus, one), (im_a + plus, one),
                        (re_b + minus, k * one), (re_b + plus, -k * one)),
        ('im', 'sin'): ((re_a + minus, one), (re_a + plus, -one),
                        (im_b + minus, -k * one), (im_b + plus, -k * one)),
    }
    rows, cols, weights = [], [], []
    for (row_part, col_part), terms in blocks.items():
        # Re D_n at 2n - 1 (the mean at 0, with half the weight), Im D_n at 2n (n >= 1).
        row = np.maximum(2 * n - 1, 0) if row_part == 're' else 2 * n
        scale = np.where(n == 0, 0.5, 1.0) if row_part == 're' else np.where(n == 0, 0.0, 1.0)
        column = 2 * k - 1 if col_part == 'cos' else 2 * k
        for at, weight in terms:
            rows.append(np.broadcast_to(row * size + column, at.shape).ravel())
            cols.append(at.ravel())
            weights.append((weight * scale).ravel())
    # The mean's column: c_0 for the mean, 2 Re c_n and 2 Im c_n for the harmonics.
    m = np.arange(1, h + 1)
    rows += [np.array([0]), (2 * m - 1) * size, 2 * m * size]
    cols += [np.array([re_a + h]), re_a + m + h, im_a + m + h]
    weights += [np.array([1.0]), np.full(h, 2.0), np.full(h, 2.0)]
    import scipy.sparse
    weights = np.concatenate(weights)
    keep = weights != 0.0
    return scipy.sparse.csr_matrix(
        (weights[keep], (np.concatenate(rows)[keep], np.concatenate(cols)[keep])),
        shape=(size * size, 4 * span))


def _rows(point, rows):
    """Return the per-point arrays of ``point`` at ``rows`` (an index or mask array)."""
    return tuple(part[rows] for part in point)


def _steps(jacobian, rhs):
    """
    Newton steps of stacked systems and whether each was solvable (not singular).

    One LAPACK solve per matrix either way; a singular one stops only its own point.
    """
    try:
        return np.linalg.solve(jacobian, rhs[..., None])[..., 0], np.ones(len(rhs), bool)
    except np.linalg.LinAlgError:
        step = np.zeros_like(rhs)
        solvable = np.ones(len(rhs), dtype=bool)
        for i in range(len(rhs)):
            try:
                step[i] = np.linalg.solve(jacobian[i], rhs[i])
            except np.linalg.LinAlgError:
                solvable[i] = False
        return step, solvable


def unloaded_orbit_fits(excitation, backlash_m, phases=4096):
    """
    Whether the teeth can float in the backlash without contact at zero load (theory 13.7).

    With no static force and no contact there is no mesh force, the structure stays at
    rest and the deflection is ``delta = c - e(t)``: a periodic solution of eq. 13.6 for
    some offset c exactly when the peak-to-peak transmission error fits in the backlash.
    """
    theta = 2.0 * math.pi * np.arange(int(phases)) / int(phases)
    e = excitation.te_at(theta)[0]
    return float(e.max() - e.min()) <= float(backlash_m)


def sweep(balance, speeds_rad_s, static_force, direction='up'):
    """
    Continue the periodic solution in speed (natural parameter, theory 13.4).

    ``direction`` 'up' visits the speeds in ascending order, 'down' in descending order;
    each solve starts from the previous converged solution, so a branch is followed until
    it ends (a fold), where the solution jumps. When Newton fails from the previous
    solution it is retried from the linear solution; if that fails too, the point is
    returned unconverged. Returns the solutions in ascending speed order.
    """
    if direction not in ('up', 'down'):
        raise ValueError("direction must be 'up' or 'down', got {!r}".format(direction))
    speeds = np.sort(np.asarray(speeds_rad_s, dtype=float))
    order = speeds if direction == 'up' else speeds[::-1]
    results = []
    start = None
    for speed in order:
        solution = balance.solve(speed, static_force, start=start)
        if not solution.converged and start is not None:
            solution = balance.solve(speed, static_force)
        results.append(solution)
        start = solution.coefficients if solution.converged else None
    return results if direction == 'up' else results[::-1]
