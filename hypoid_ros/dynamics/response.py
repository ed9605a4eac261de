"""
Steady-state harmonic response, mesh-cycle reconstruction and K_v (theory sections 7, 8).

Two building blocks serve both the report and the response surface:

* :func:`mesh_force_harmonics`: for pinion speeds, the complex mesh-force harmonics
  split into a transmission-error part ``te`` (N, independent of torque) and a
  stiffness-variation part ``stiffness`` (per newton of static mesh force), so that
  ``F_dyn(t) = Re sum_n (te_n + F_bar stiffness_n) exp(i n w_m t)``, w_m = z_p * speed.
* :func:`cycle_extrema`: peak and minimum over one mesh cycle of
  ``F_bar + Re sum_n X_n exp(i n theta)`` for arrays of coefficients.

:func:`steady_state` combines them over (speeds x torques).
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

from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import model as mdl
import numpy as np


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """
    Diagonalised receptances of a model's elastic subsystem (theory 7.3).

    With poles ``s_k`` of the first-order form of the elastic equations,
    ``g(w) = h^T G(w) h = sum_k mesh_residues_k / (i w - s_k)`` (m/N) and the bearing
    deflections per unit force along h are ``sum_k bearing_residues[..., k] / (i w - s_k)``
    (shape (2 members, 3 directions), m/N). G(w) = [K_bar - w^2 M + i w (C + G(Omega))]^-1
    restricted to forces with no rigid-body component (h is one: h^T phi_0 = 0).

    Stationary (``speeds_rad_s`` None): one set of poles, shape (2n,), valid for any
    forcing frequency. Speed-dependent (theory 4.8): poles (n_speed, 2n) at the pinion
    speeds ``speeds_rad_s``; the receptance methods then take frequencies with a leading
    speed axis, ``omega[i, ...]`` evaluated at speed ``i``.
    """

    poles: np.ndarray
    mesh_residues: np.ndarray
    bearing_residues: np.ndarray
    speeds_rad_s: np.ndarray = None

    def _per_speed(self, array, omega):
        """Insert axes so ``array`` (speeds..., [trailing...], k) lines up with omega."""
        if self.speeds_rad_s is None:
            return array
        lead = self.poles.ndim - 1
        extra = omega.ndim - lead
        shape = array.shape
        return array.reshape(shape[:lead] + (1,) * extra + shape[lead:])

    def mesh_receptance(self, omega):
        """h^T G(omega) h for an array of angular frequencies (rad/s), m/N."""
        omega = np.asarray(omega, dtype=float)
        poles = self._per_speed(self.poles, omega)
        residues = self._per_speed(self.mesh_residues, omega)
        return (residues / (1j * omega[..., None] - poles)).sum(axis=-1)

    def bearing_receptance(self, omega):
        """Bearing deflections per unit mesh force along h, shape omega.shape + (2, 3)."""
        omega = np.asarray(omega, dtype=float)
        poles = 1.0 / (1j * omega[..., None] - self._per_speed(self.poles, omega))
        residues = self._per_speed(self.bearing_residues, omega)
        if self.speeds_rad_s is None:
            return np.einsum('...k,mdk->...md', poles, residues)
        return np.einsum('...k,...mdk->...md', poles, residues)


def frequency_response(model, speeds_rad_s=None):
    """
    Diagonalise the first-order form of the elastic equations (theory 7.3, 4.8).

    Exact for any damping matrix (proportional or not) and any gyroscopic matrix: the
    state matrix of the elastic subsystem has distinct complex poles, so its eigenvectors
    diagonalise it. Without ``speeds_rad_s`` the stationary (Omega = 0) system is
    decomposed once; with pinion speeds, one decomposition per speed (batched).
    """
    basis = model.elastic_basis
    speeds = None if speeds_rad_s is None else np.abs(np.atleast_1d(
        np.asarray(speeds_rad_s, dtype=float)))
    state, b, n = mdl.elastic_state_system(model, speeds)
    poles, vectors = np.linalg.eig(state)
    load = np.concatenate([np.zeros(n), b])
    forcing = np.linalg.solve(vectors, np.broadcast_to(load, poles.shape)[..., None])[..., 0]
    displacement = vectors[..., :n, :]
    mesh = np.einsum('r,...rk->...k', b, displacement) * forcing
    bearing_map = np.einsum('mdq,qr->mdr', model.bearing_map, basis)
    bearing = (np.einsum('mdr,...rk->...mdk', bearing_map, displacement)
               * forcing[..., None, None, :])
    return FrequencyResponse(poles=poles, mesh_residues=mesh, bearing_residues=bearing,
                             speeds_rad_s=speeds)


def response_at(model, speeds_rad_s, stationary=None):
    """
    Return the receptances that serve ``model`` at these pinion speeds (theory 7.3, 4.8).

    With gyroscopic terms (14dof) one decomposition per speed; otherwise the stationary
    one (``stationary`` when given, solved else) serves every speed.
    """
    if model.has_gyroscopics:
        return frequency_response(model, np.abs(np.atleast_1d(speeds_rad_s)))
    return frequency_response(model) if stationary is None else stationary


def direct_receptance(model, omega, speed_rad_s=0.0):
    """
    Solve [K - w^2 M + i w (C + G(Omega))] x = h densely, batched: the reference (7.2).

    Returns ``(g, bearing)`` like :class:`FrequencyResponse` at one pinion speed
    ``speed_rad_s``; omega must be > 0 (the free-free matrix is singular at 0). Used to
    check the diagonalised form.
    """
    omega = np.asarray(omega, dtype=float)
    flat = omega.reshape(-1)
    w = flat[:, None, None]
    damping = model.damping + model.gyroscopic(abs(speed_rad_s))
    matrix = model.stiffness - w ** 2 * model.mass + 1j * w * damping
    rhs = np.broadcast_to(model.h.astype(complex), (len(flat), model.n_dof))[..., None]
    x = np.linalg.solve(matrix, rhs)[..., 0]
    g = x @ model.h
    bearing = np.einsum('mdq,pq->pmd', model.bearing_map, x)
    return g.reshape(omega.shape), bearing.reshape(omega.shape + (2, 3))


@dataclass(frozen=True, eq=False)
class MeshForceHarmonics:
    """
    Mesh and bearing force harmonics for one flank over pinion speeds (theory 7.4, 7.5).

    Shapes: ``te``, ``stiffness``: (n_speed, n_harm); ``bearing_te``,
    ``bearing_stiffness``: (n_speed, n_harm, 2 members (pinion, gear), 3 directions
    (tangential, radial, axial of that member)). ``te`` and ``bearing_te`` are in N;
    ``stiffness`` and ``bearing_stiffness`` in N per N of static mesh force.
    ``bearing_static`` (2, 3) is the static bearing force per N of static mesh force.
    Dynamic mesh force: ``F_dyn(t) = Re sum_n (te_n + F_bar stiffness_n) exp(i n w_m t)``.
    Bearing forces are the forces each body exerts on its supports (spring plus dashpot;
    spring only with modal damping); None in the contact solution of the physical law
    (:mod:`hypoid_ros.dynamics.contact`), which gives the mesh force only.
    """

    flank: str
    speeds_rad_s: np.ndarray
    orders: np.ndarray
    pinion_teeth: int
    te: np.ndarray
    stiffness: np.ndarray
    bearing_te: np.ndarray = None
    bearing_stiffness: np.ndarray = None
    bearing_static: np.ndarray = None
    # The contact solution's mesh deflection delta = h^T q - e (theory 13.8), orders 0..H
    # (order 0 the mean): TE part (m) and part per N of F_bar (m/N), as te and stiffness.
    deflection_te: np.ndarray = None
    deflection_stiffness: np.ndarray = None

    @property
    def mesh_frequency_hz(self):
        """Mesh frequency z_p |speed| / (2 pi) per speed (Hz)."""
        return self.pinion_teeth * np.abs(self.speeds_rad_s) / (2.0 * math.pi)

    def coefficients(self, static_force):
        """Total harmonic coefficients te + F_bar stiffness, shape (n_speed, n_torque, N)."""
        f = np.atleast_1d(np.asarray(static_force, dtype=float))
        return self.te[:, None, :] + f[None, :, None] * self.stiffness[:, None, :]


def mesh_impedance(model, omega):
    """Return z = k_m + i omega c_f: the mesh's force per deflection at omega (theory 7.7)."""
    return model.mesh_stiffness + 1j * omega * model.mesh_force_damping


def te_deflection(model, omega, receptance, te):
    """
    Return (z g - 1) e: the mesh deflection a TE harmonic e drives in contact (theory 13.3).

    ``omega`` the harmonic's angular frequency (rad/s), ``receptance`` the mesh receptance
    g(omega) there; the linear contact deflection of the linear solution (7.7), of the
    contact solution (13.8), of the harmonic balance and of the march (13.3, 13.9).
    """
    return (mesh_impedance(model, omega) * receptance - 1.0) * te


def mesh_force_harmonics(model, excitation, speeds_rad_s, response=None):
    """
    Mesh-force harmonics for an array of pinion speeds (theory eq. 7.7, 7.8).

    :param model: :class:`~hypoid_ros.dynamics.model.LinearModel` of the loaded flank.
    :param excitation: :class:`~hypoid_ros.dynamics.excitation.Excitation`.
    :param speeds_rad_s: pinion speeds (rad/s); the sign is ignored (w_m = z_p |speed|).
    :param response: a :class:`FrequencyResponse` of ``model`` to reuse (optional; a
        speed-dependent one must be at these speeds). By default the response is solved at
        each speed when the model has gyroscopic terms (theory 4.8), once otherwise.
    """
    speeds = np.atleast_1d(np.asarray(speeds_rad_s, dtype=float))
    if response is None:
        response = response_at(model, speeds)
    z_p = model.config.pinion.teeth
    omega = np.abs(speeds)[:, None] * (z_p * excitation.orders)[None, :]
    g = response.mesh_receptance(omega)
    impedance = mesh_impedance(model, omega)
    te = te_deflection(model, omega, g, excitation.te) * impedance
    stiffness = (1.0 - impedance * g) * excitation.stiffness
    bearing_c = model.bearing_damping if model.damping_model == 'element' else 0.0
    supports = model.bearing_stiffness + 1j * omega[..., None, None] * bearing_c
    deflection = response.bearing_receptance(omega) * supports
    bearing_te = deflection * (impedance * excitation.te)[..., None, None]
    bearing_stiffness = -deflection * excitation.stiffness[:, None, None]
    unit = mdl.static_solution(model, model.geometry.pinion_spin_radius_m)
    bearing_static = model.bearing_stiffness * np.einsum('mdq,q->md', model.bearing_map, unit)
    return MeshForceHarmonics(
        flank=model.flank, speeds_rad_s=speeds, orders=excitation.orders,
        pinion_teeth=z_p, te=te, stiffness=stiffness, bearing_te=bearing_te,
        bearing_stiffness=bearing_stiffness, bearing_static=bearing_static)


@dataclass(frozen=True, eq=False)
class CycleExtrema:
    """
    Peak and minimum of a periodic force over one mesh cycle (theory 8.1), N.

    ``error_bound`` bounds ``true_peak - peak`` and ``minimum - true_minimum`` (both >= 0)
    from the phase sampling alone; with refinement the error is usually at round-off.
    """

    peak: np.ndarray
    minimum: np.ndarray
    error_bound: np.ndarray

    @property
    def max_abs(self):
        """Return max over the cycle of |force|."""
        return np.maximum(self.peak, -self.minimum)


_CHUNK = 4096


def cycle_extrema(coefficients, static_force=0.0, n_phase=None, refine=True):
    """
    Peak and minimum of ``F(theta) = F_bar + Re sum_n X_n exp(i n theta)`` (theory 8.1).

    :param coefficients: complex array (..., N), X_n for n = 1..N.
    :param static_force: F_bar, broadcastable to coefficients.shape[:-1] (N).
    :param n_phase: phase samples per cycle (default 16 N, at least 64).
    :param refine: Newton steps from the best samples (never worse than the samples).
    """
    x = np.asarray(coefficients, dtype=complex)
    lead = x.shape[:-1]
    orders = np.arange(1, x.shape[-1] + 1)
    n_phase = max(64, 16 * len(orders)) if n_phase is None else int(n_phase)
    static = np.broadcast_to(np.asarray(static_force, dtype=float), lead).reshape(-1)
    flat = x.reshape(-1, len(orders))
    phase = 2.0 * math.pi * np.arange(n_phase) / n_phase
    cos = np.cos(np.multiply.outer(orders, phase))
    sin = np.sin(np.multiply.outer(orders, phase))
    peak = np.empty(len(flat))
    low = np.empty(len(flat))
    for start in range(0, len(flat), _CHUNK):
        part = slice(start, start + _CHUNK)
        values = flat[part].real @ cos - flat[part].imag @ sin
        j_hi = values.argmax(axis=1)
        j_lo = values.argmin(axis=1)
        rows = np.arange(len(values))
        hi = values[rows, j_hi]
        lo = values[rows, j_lo]
        if refine:
            hi = np.maximum(hi, _newton(flat[part], orders, phase[j_hi], +1.0, n_phase))
            lo = np.minimum(lo, -_newton(-flat[part], orders, phase[j_lo], +1.0, n_phase))
        peak[part] = hi + static[part]
        low[part] = lo + static[part]
    step = 2.0 * math.pi / n_phase
    bound = step ** 2 / 8.0 * (np.abs(flat) * orders ** 2).sum(axis=1)
    return CycleExtrema(peak=peak.reshape(lead), minimum=low.reshape(lead),
                        error_bound=bound.reshape(lead))


def _newton(x, orders, theta, sign, n_phase, iterations=4):
    """Newton iterations on dF/dtheta = 0 towards a local maximum; returns F there."""
    limit = 2.0 * math.pi / n_phase
    start = theta.copy()
    for _ in range(iterations):
        rotor = np.exp(1j * np.multiply.outer(theta, orders))
        d1 = (1j * orders * x * rotor).real.sum(axis=1)
        d2 = (-(orders ** 2) * x * rotor).real.sum(axis=1)
        delta = np.where(d2 < 0.0, -d1 / np.where(d2 < 0.0, d2, -1.0), 0.0)
        theta = np.clip(theta + delta, start - limit, start + limit)
    rotor = np.exp(1j * np.multiply.outer(theta, orders))
    return (x * rotor).real.sum(axis=1)


def load_factor(extrema, static_force, floor_force=0.0):
    """
    K_v = max|F_bar + F_dyn| / max(F_bar, F_floor) (theory eq. 8.2, 8.3).

    ``floor_force`` keeps K_v finite at light load; it has no effect once F_bar exceeds it.
    """
    reference = np.maximum(np.asarray(static_force, dtype=float), floor_force)
    with np.errstate(divide='ignore', invalid='ignore'):
        kv = extrema.max_abs / reference
    return np.where(reference > 0.0, kv, np.where(extrema.max_abs > 0.0, np.inf, 1.0))


@dataclass(frozen=True, eq=False)
class SteadyState:
    """
    Steady state over (speeds x torques) (theory section 8), arrays (n_speed, n_torque).

    Forces in N; ``pinion_bearing_peak`` and ``gear_bearing_peak`` (n_speed, n_torque, 3)
    hold max over the cycle of |static + dynamic| bearing force per direction
    (tangential, radial, axial of the member); ``pinion_force_at_peak`` the pinion's
    tooth-frame mesh-force components (tangential, radial, axial) at the peak mesh force.
    """

    speeds_rad_s: np.ndarray
    torques_n_m: np.ndarray
    flank: np.ndarray
    static_force: np.ndarray
    peak_force: np.ndarray
    min_force: np.ndarray
    kv: np.ndarray
    contact_loss: np.ndarray
    light_load: np.ndarray
    floor_force: float
    error_bound: np.ndarray
    mesh_frequency_hz: np.ndarray
    pinion_bearing_peak: np.ndarray
    gear_bearing_peak: np.ndarray
    pinion_force_at_peak: np.ndarray


def steady_state(harmonics_by_flank, torques_n_m, static_force, flank, floor_force, config,
                 n_phase=None):
    """
    Combine flank harmonics and static forces into the steady state (theory section 8).

    :param harmonics_by_flank: {'drive': MeshForceHarmonics, 'coast': ...} over the same
        speeds (only the flanks in ``flank`` are needed).
    :param torques_n_m: (n_torque,) pinion torques (N m), recorded in the result.
    :param static_force: (n_speed, n_torque) static mesh force (N, >= 0).
    :param flank: (n_speed, n_torque) array of 'drive', 'coast' or 'none' ('none': zero
        torque, evaluated on the drive flank with F_bar = 0).
    :param floor_force: light-load reference force (N), theory 8.3.
    :param config: the :class:`~hypoid_ros.dynamics.config.GearPairConfig` (for the pinion's
        tooth-frame split of the peak force on each flank).
    """
    any_h = next(iter(harmonics_by_flank.values()))
    shape = static_force.shape
    n_harm = any_h.te.shape[1]
    coeff = np.zeros(shape + (n_harm,), dtype=complex)
    bearing = np.zeros(shape + (n_harm, 2, 3), dtype=complex)
    bearing_static = np.zeros(shape + (2, 3))
    for name, h in harmonics_by_flank.items():
        mask = (flank == name) | ((flank == geo.FLANK_NONE) & (name == geo.FLANK_DRIVE))
        if not mask.any():
            continue
        f = np.where(mask, static_force, 0.0)
        total = h.te[:, None, :] + f[..., None] * h.stiffness[:, None, :]
        coeff = np.where(mask[..., None], total, coeff)
        b_total = (h.bearing_te[:, None] + f[..., None, None, None]
                   * h.bearing_stiffness[:, None])
        bearing = np.where(mask[..., None, None, None], b_total, bearing)
        bearing_static = np.where(mask[..., None, None], f[..., None, None] * h.bearing_static,
                                  bearing_static)
    extrema = cycle_extrema(coeff, static_force, n_phase=n_phase)
    kv = load_factor(extrema, static_force, floor_force)
    b_coeff = np.moveaxis(bearing, -3, -1)
    b_extrema = cycle_extrema(b_coeff, bearing_static, n_phase=n_phase)
    b_peak = b_extrema.max_abs
    # The split of each element's flank (the axial part changes sign on the coast flank).
    split = np.where((flank == geo.FLANK_COAST)[..., None],
                     np.array(geo.pinion_flank_split(config, 1.0, geo.FLANK_COAST)),
                     np.array(geo.pinion_flank_split(config, 1.0, geo.FLANK_DRIVE)))
    return SteadyState(
        speeds_rad_s=any_h.speeds_rad_s,
        torques_n_m=np.asarray(torques_n_m, dtype=float), flank=flank,
        static_force=static_force, peak_force=extrema.peak, min_force=extrema.minimum,
        kv=kv, contact_loss=extrema.minimum < 0.0,
        light_load=static_force < floor_force, floor_force=floor_force,
        error_bound=extrema.error_bound, mesh_frequency_hz=any_h.mesh_frequency_hz,
        pinion_bearing_peak=b_peak[..., 0, :], gear_bearing_peak=b_peak[..., 1, :],
        pinion_force_at_peak=extrema.peak[..., None] * split)
