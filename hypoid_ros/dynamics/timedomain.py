"""
Time integration of the linearised equations (docs/theory.md section 9.4).

An independent check of the harmonic solution, with its own assembly of the equations.

The equations ``M q'' + C q' + K_bar q + g(q') = h u(t)``, with
``u = k_m e + c_f e' - dk(t) delta_bar`` (theory eq. 7.1), are integrated with
:func:`scipy.integrate.solve_ivp` in the physical coordinates q (not the elastic basis of
the frequency-domain path). The gyroscopic moments ``g`` are evaluated from their
definition, ``I_p Omega theta' x a`` on each spinning body (theory 4.8), not from the
gyroscopic matrix. Two routes to the periodic steady state:

* :func:`periodic_steady_state` (shooting): integrate one mesh period for the forced
  response and the monodromy matrix, solve ``x0 = Phi x0 + x_p`` for the periodic initial
  state, then integrate one more period from it;
* :func:`march` (plain marching from rest until the transient has decayed).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

import numpy as np
from scipy.integrate import solve_ivp


def _forcing(model, excitation, mesh_rate, static_force):
    """u(t) and the parts of the mesh force that do not depend on q (theory eq. 7.1)."""
    k_m, c_f = model.mesh_stiffness, model.mesh_force_damping
    delta = static_force / k_m

    def parts(t):
        phase = mesh_rate * t
        e, de = excitation.te_at(phase)
        dk, _ = excitation.stiffness_at(phase)
        e_dot = de * mesh_rate
        u = k_m * e + c_f * e_dot - dk * k_m * delta
        return u, e, e_dot, dk * k_m * delta
    return parts


def _mesh_force(model, y, e, e_dot, parametric):
    """Dynamic mesh force from physical states y = [q, q'] (2n, m) (theory eq. 7.2)."""
    n = model.n_dof
    delta = model.h @ y[:n] - e
    rate = model.h @ y[n:] - e_dot
    return model.mesh_stiffness * delta + model.mesh_force_damping * rate + parametric


def spinning_bodies(model, speed_rad_s):
    """(kept indices of theta, polar inertia x spin rate, spin axis) of each body."""
    config, geometry = model.config, model.geometry
    spin_gear = speed_rad_s * config.pinion.teeth / config.gear.teeth
    bodies = []
    for prefix, data, axis, rate in (
            ('theta_p', config.pinion, geometry.frame_pinion[2], speed_rad_s),
            ('theta_g', config.gear, geometry.frame_gear[2], spin_gear)):
        names = ['{}_{}'.format(prefix, c) for c in 'xyz']
        kept = [i for i, name in enumerate(names) if name in model.dof_names]
        where = [model.index(names[i]) for i in kept]
        bodies.append((kept, where, data.polar_inertia_kg_m2 * rate, axis))
    return bodies


def _dynamics(model, speed_rad_s):
    """
    Right-hand side operator of the physical first-order system, on (2n, m) states.

    Linear in the state, so it serves the states and the monodromy columns alike.
    """
    n = model.n_dof
    m_inv = np.linalg.inv(model.mass)
    bodies = spinning_bodies(model, abs(speed_rad_s))

    def apply(y):
        q, v = y[:n], y[n:]
        force = -(model.stiffness @ q) - model.damping @ v
        for kept, where, momentum, axis in bodies:
            # Rate of change of the tilted spin momentum I_p W (a + theta x a): the body
            # needs a moment I_p W theta' x a, so its equation gains -I_p W theta' x a on
            # the right (only the kept components of the moment act on the kept DOFs).
            rate = np.zeros((3,) + v.shape[1:])
            rate[kept] = v[where]
            moment = momentum * np.cross(rate, axis, axis=0)
            force[where] -= moment[kept]
        return np.concatenate([v, m_inv @ force])
    return apply, m_inv @ model.h


def _periodic_states(model, excitation, speed_rad_s, static_force, samples, rtol, atol):
    """Shooting over one mesh period: (times, states (2n, samples), forcing, residual, rate)."""
    n = model.n_dof
    size = 2 * n
    apply, load_q = _dynamics(model, speed_rad_s)
    rate = model.config.pinion.teeth * abs(speed_rad_s)
    period = 2.0 * math.pi / rate
    parts = _forcing(model, excitation, rate, static_force)
    load = np.concatenate([np.zeros(n), load_q])

    def rhs(t, y):
        block = y.reshape(size, size + 1, order='F')
        out = apply(block)
        out[:, 0] += load * parts(t)[0]
        return out.ravel(order='F')

    y0 = np.concatenate([np.zeros(size), np.eye(size).ravel(order='F')])
    sol = solve_ivp(rhs, (0.0, period), y0, method='DOP853', rtol=rtol, atol=atol)
    final = sol.y[:, -1].reshape(size, size + 1, order='F')
    x_p, monodromy = final[:, 0], final[:, 1:]
    x0 = np.linalg.lstsq(np.eye(size) - monodromy, x_p, rcond=1e-9)[0]
    t = np.linspace(0.0, period, samples, endpoint=False)
    sol = solve_ivp(lambda tt, x: apply(x[:, None])[:, 0] + load * parts(tt)[0],
                    (0.0, period), x0, method='DOP853', rtol=rtol, atol=atol,
                    dense_output=True)
    residual = np.linalg.norm(sol.y[:, -1] - x0) / np.linalg.norm(x0)
    return t, sol.sol(t), parts, residual, rate


def periodic_steady_state(model, excitation, speed_rad_s, static_force, samples=2048,
                          rtol=1e-10, atol=1e-16):
    """
    Periodic steady state by shooting over one mesh period (theory 9.4).

    The free-free driveline rotation is a double eigenvalue 1 of the monodromy matrix; the
    mesh forcing has no component along it (h^T phi_0 = 0), so the least-squares solution
    of the shooting equation is the periodic state with that rotation at rest.

    :returns: ``(phase, force, residual)``: mesh phase samples (rad) over one cycle, the
        dynamic mesh force there (N), and the relative periodicity residual
        |x(T) - x(0)| / |x(0)| of the final integration.
    """
    t, y, parts, residual, rate = _periodic_states(model, excitation, speed_rad_s,
                                                   static_force, samples, rtol, atol)
    _, e, e_dot, parametric = parts(t)
    return rate * t, _mesh_force(model, y, e, e_dot, parametric), residual


def bearing_forces(model, y):
    """
    Dynamic forces the bodies exert on their supports from physical states y = [q, q'].

    Spring plus dashpot per member direction (spring only with modal damping, whose
    dashpots are not elements), shape (2 members, 3 directions, m); the same definition as
    the frequency-domain bearing harmonics (theory 7.5).
    """
    n = model.n_dof
    deflection = np.einsum('mdq,qs->mds', model.bearing_map, y[:n])
    force = model.bearing_stiffness[..., None] * deflection
    if model.damping_model == 'element':
        rate = np.einsum('mdq,qs->mds', model.bearing_map, y[n:])
        force = force + model.bearing_damping[..., None] * rate
    return force


def periodic_bearing_forces(model, excitation, speed_rad_s, static_force, samples=2048,
                            rtol=1e-10, atol=1e-16):
    """
    Bearing forces of the periodic steady state (shooting, as periodic_steady_state).

    :returns: ``(phase, forces, residual)``: mesh phase samples (rad), the dynamic bearing
        forces (2 members, 3 directions, samples) [N], the periodicity residual.
    """
    t, y, _, residual, rate = _periodic_states(model, excitation, speed_rad_s,
                                               static_force, samples, rtol, atol)
    return rate * t, bearing_forces(model, y), residual


def march(model, excitation, speed_rad_s, static_force, cycles, samples=512, rtol=1e-9,
          atol=1e-15):
    """
    Integrate the full model from rest for ``cycles`` mesh periods (theory 9.4).

    :returns: ``(phase, force)`` over the last cycle (mesh phase in rad, force in N).
    """
    rate = model.config.pinion.teeth * abs(speed_rad_s)
    period = 2.0 * math.pi / rate
    parts = _forcing(model, excitation, rate, static_force)
    n = model.n_dof
    apply, load_q = _dynamics(model, speed_rad_s)
    load = np.concatenate([np.zeros(n), load_q])

    def rhs(t, y):
        return apply(y[:, None])[:, 0] + load * parts(t)[0]

    t_end = cycles * period
    t = t_end - period + period * np.arange(samples) / samples
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(2 * n), method='DOP853', rtol=rtol,
                    atol=atol, t_eval=t)
    _, e, e_dot, parametric = parts(sol.t)
    force = _mesh_force(model, sol.y, e, e_dot, parametric)
    return rate * sol.t, force
