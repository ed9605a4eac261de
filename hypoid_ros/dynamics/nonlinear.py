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
analytic Jacobian; :func:`sweep` continues the solution in speed (natural parameter, the
previous speed's solution as the start), up or down, so jumps and coexisting solutions
show.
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
        k_m, c = self.stiffness, self.damping
        k_t = k_m * (1.0 + relative_stiffness)
        drive = delta > 0.0
        back = delta < -self.backlash
        if self.parametric:
            f_drive = k_t * delta + c * rate
            k_drive = k_t
        else:
            f_drive = k_m * delta + c * rate + k_m * relative_stiffness * static_deflection
            k_drive = np.full_like(delta, k_m)
        f_back = k_t * (delta + self.backlash) + c * rate
        force = np.where(drive, f_drive, np.where(back, f_back, 0.0))
        tangent = np.where(drive, k_drive, np.where(back, k_t, 0.0))
        damping = np.where(drive | back, c, 0.0)
        return force, tangent, damping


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


class HarmonicBalance:
    """
    Harmonic balance with AFT on the mesh coordinate of one linear model (theory 13.2).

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
        # Index tables of the local Jacobian from the Fourier coefficients (see _local).
        rows = np.arange(h + 1)[:, None]
        cols = orders[None, :]
        self._sum_at = (rows + cols) % n
        self._difference_at = (rows - cols) % n
        self._fine = None
        self._receptances = {}

    def _operators(self, speed_rad_s, static_force):
        """Linear part L (real vector) and the real block operator of g(n w_m)."""
        rate = self.z_p * abs(speed_rad_s)
        omega = rate * self._orders
        g = self._receptance(abs(speed_rad_s), omega)
        # At zero frequency the gyroscopic term (i w G) vanishes: the stationary value holds.
        g0 = float(self.response.mesh_receptance(np.array([0.0]))[0].real)
        k_m = self.model.mesh_stiffness
        z = k_m + 1j * omega[:self.excitation.count] * self.model.mesh_force_damping
        linear = np.zeros(2 * self.harmonics + 1)
        linear[0] = static_force / k_m
        te = (z * g[:self.excitation.count] - 1.0) * self.excitation.te
        linear[1:2 * self.excitation.count:2] = te.real
        linear[2:2 * self.excitation.count + 1:2] = te.imag
        operator = np.zeros((2 * self.harmonics + 1,) * 2)
        operator[0, 0] = g0
        idx = np.arange(self.harmonics)
        re, im = 1 + 2 * idx, 2 + 2 * idx
        operator[re, re] = g.real
        operator[re, im] = -g.imag
        operator[im, re] = g.imag
        operator[im, im] = g.real
        return rate, linear, operator

    def _receptance(self, speed, omega):
        """
        Mesh receptance g(n w_m) at one speed, kept per speed.

        With gyroscopic coupling the receptance needs the model's eigenproblem at that
        speed, the larger part of a solve; the sweeps up and down and every torque node
        of a surface solve the same speeds again.
        """
        if not getattr(self.model, 'has_gyroscopics', False):
            return self.response.mesh_receptance(omega)
        cached = self._receptances.get(speed)
        if cached is None:
            # The receptance at this speed (theory 4.8): G(Omega) moves the tilt modes.
            at_speed = rsp.frequency_response(self.model, np.array([speed]))
            cached = at_speed.mesh_receptance(omega[None, :])[0]
            self._receptances[speed] = cached
        return cached

    def _remainder(self, x, rate, static_force):
        """R samples, delta, delta', force and the R derivatives (theory eq. 13.3)."""
        law = self.law
        delta = self._basis @ x
        velocity = rate * (self._slope @ x)
        force, tangent, damping = law.force(delta, velocity, self._relative_stiffness,
                                            static_force / law.stiffness)
        remainder = law.stiffness * delta + self.model.mesh_force_damping * velocity - force
        d_delta = law.stiffness - tangent
        d_rate = self.model.mesh_force_damping - damping
        return remainder, d_delta, d_rate

    def _multiplication(self, samples):
        """
        Return P diag(samples) B: the harmonics of ``samples * delta`` per unknown of x.

        Exact for the sampled cycle (the discrete transform of ``samples``, indices modulo
        the sample count), O(H^2) where the product of the sampled matrices is O(N H^2):
        with c the transform, the product of ``samples`` with the mean has harmonics
        2 c_n, with ``cos k theta`` the coefficients c_{n-k} + c_{n+k}, with
        ``-sin k theta`` i (c_{n-k} - c_{n+k}) (mean: half of harmonic 0).
        """
        c = np.fft.fft(samples) / self.samples
        plus, minus = c[self._sum_at], c[self._difference_at]
        cos_column, sin_column = minus + plus, 1j * (minus - plus)
        size = 2 * self.harmonics + 1
        out = np.empty((size, size))
        out[0, 0] = c[0].real
        out[1::2, 0] = 2.0 * c[1:self.harmonics + 1].real
        out[2::2, 0] = 2.0 * c[1:self.harmonics + 1].imag
        out[0, 1::2] = 0.5 * cos_column[0].real
        out[0, 2::2] = 0.5 * sin_column[0].real
        out[1::2, 1::2] = cos_column[1:].real
        out[2::2, 1::2] = cos_column[1:].imag
        out[1::2, 2::2] = sin_column[1:].real
        out[2::2, 2::2] = sin_column[1:].imag
        return out

    def _local(self, d_delta, d_rate_scaled):
        """P [diag(d_delta) B + diag(d_rate_scaled) B']: the remainder's Jacobian (13.4)."""
        local = self._multiplication(d_delta)
        rate_part = self._multiplication(d_rate_scaled)
        # B' = B D: d/d theta of cos k theta is k (-sin k theta), of -sin k theta -k cos.
        local[:, 1::2] += self._orders * rate_part[:, 2::2]
        local[:, 2::2] -= self._orders * rate_part[:, 1::2]
        return local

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

    def solve(self, speed_rad_s, static_force, start=None, tol=1e-10, max_iterations=40):
        """
        Periodic solution at one pinion speed (rad/s) and static mesh force (N).

        :param start: initial coefficients (default: the linear solution).
        :returns: :class:`PeriodicSolution` (``converged`` False when Newton fails).
        """
        # Imported here: scipy.optimize costs a start-up that only queries a surface.
        import scipy.optimize
        rate, linear, operator = self._operators(speed_rad_s, static_force)
        x = linear.copy() if start is None else np.array(start, dtype=float)
        scale = max(np.abs(linear).max(), 1e-30)

        def residual(trial):
            rem = self._remainder(trial, rate, static_force)[0]
            return (trial - linear - operator @ (self._projection @ rem)) / scale

        def residual_and_jacobian(trial):
            rem, d_delta, d_rate = self._remainder(trial, rate, static_force)
            res = trial - linear - operator @ (self._projection @ rem)
            jacobian = np.eye(len(trial)) - operator @ self._local(d_delta, rate * d_rate)
            return res / scale, jacobian / scale

        x, residual, iterations = _newton(residual_and_jacobian, x, tol, max_iterations,
                                          residual)
        if residual >= tol:
            # Plain Newton can cycle between contact patterns of the sampled cycle; MINPACK's
            # trust-region (Powell hybrid) method with the same Jacobian is the fallback.
            found = scipy.optimize.root(residual_and_jacobian, x, jac=True, method='hybr',
                                        options={'xtol': 1e-13})
            res = np.abs(residual_and_jacobian(found.x)[0]).max()
            if res < residual:
                x, residual = found.x, res
                iterations += int(found.nfev)
        if residual >= tol and self._alternate is not False:
            # A contact instant that sits on a sample can make the sampled residual cycle;
            # the same coefficients on a shifted, finer grid usually settle it.
            if self._alternate is None:
                self._alternate = HarmonicBalance(
                    self.model, self.excitation, self.law, self.harmonics,
                    self.samples * 3 // 2 + 1, self.response, alternate=False)
            other = self._alternate.solve(speed_rad_s, static_force, x, tol, max_iterations)
            if other.residual < residual:
                return other
        return self._solution(speed_rad_s, static_force, x, residual < tol, residual,
                              iterations)

    def _solution(self, speed_rad_s, static_force, x, converged, residual, iterations):
        """Evaluate the force on a 4x finer phase grid from the deflection harmonics."""
        if self._fine is None:
            # The same grid for every solution: built once.
            fine = 4 * self.samples
            theta = 2.0 * math.pi * np.arange(fine) / fine
            self._fine = (theta, np.exp(1j * np.outer(theta, self._orders)),
                          self.excitation.stiffness_at(theta)[0])
        theta, rotor, relative = self._fine
        fine = theta.size
        coeff = x[1::2] + 1j * x[2::2]
        rate = self.z_p * abs(speed_rad_s)
        delta = x[0] + (rotor @ coeff).real
        velocity = rate * (rotor @ (1j * self._orders * coeff)).real
        force = self.law.force(delta, velocity, relative, static_force / self.law.stiffness)[0]
        apart = delta <= 0.0
        if (delta < -self.law.backlash).any():
            impact = IMPACT_DOUBLE
        elif apart.any():
            impact = IMPACT_SINGLE
        else:
            impact = IMPACT_NONE
        high, low = float(force.max()), float(force.min())
        if impact == IMPACT_NONE:
            # In contact throughout the force is a smooth series of at most H + N harmonics
            # (the product k(t) delta): its extremes to round-off as in theory 8.1.
            orders = self.harmonics + self.excitation.count
            series = np.fft.rfft(force)[1:orders + 1] * (2.0 / fine)
            extrema = rsp.cycle_extrema(series, force.mean())
            high, low = float(extrema.peak), float(extrema.minimum)
        return PeriodicSolution(
            speed_rad_s=float(speed_rad_s), static_force_n=float(static_force),
            coefficients=x.copy(), phase_rad=theta, force_n=force,
            force_max_n=high, force_min_n=low,
            separation_fraction=float(apart.mean()), impact=impact,
            converged=bool(converged), residual=float(residual), iterations=int(iterations))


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


def _newton(function, x, tol, max_iterations, residual_only):
    """
    Newton's method with backtracking on max|residual|; returns (x, residual, steps).

    ``function`` returns the residual and its Jacobian, ``residual_only`` the residual
    (the trial steps of the backtracking need no Jacobian).
    """
    residual = math.inf
    iterations = 0
    for iterations in range(1, max_iterations + 1):
        res, jacobian = function(x)
        residual = np.abs(res).max()
        if residual < tol:
            break
        try:
            step = np.linalg.solve(jacobian, -res)
        except np.linalg.LinAlgError:
            break
        # Accept the first step fraction that lowers the residual.
        for fraction in (1.0, 0.5, 0.25, 0.125, 0.0625):
            trial = x + fraction * step
            if np.abs(residual_only(trial)).max() < residual:
                break
        x = trial
    else:
        residual = np.abs(residual_only(x)).max()
    return x, residual, iterations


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
