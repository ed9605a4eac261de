# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Time integration of the linearised equations (docs/theory.md section 9.4).

An independent check of the harmonic solution.

The same equations ``M q'' + C q' + K_bar q = h u(t)``, with
``u = k_m e + c_f e' - dk(t) delta_bar`` (theory eq. 7.1), are integrated with
:func:`scipy.integrate.solve_ivp`. Two routes to the periodic steady state:

* :func:`periodic_steady_state` (shooting): integrate one mesh period for the forced
  response and the monodromy matrix, solve ``x0 = Phi x0 + x_p`` for the periodic initial
  state, then integrate one more period from it;
* :func:`march` (plain marching from rest until the transient has decayed).
"""

import math

from hypoid_ros.dynamics import model as mdl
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


def _mesh_force(model, b, n, y, e, e_dot, parametric):
    """Dynamic mesh force from states y (2n, m) (theory eq. 7.2)."""
    delta = b @ y[:n] - e
    rate = b @ y[n:] - e_dot
    return model.mesh_stiffness * delta + model.mesh_force_damping * rate + parametric


def periodic_steady_state(model, excitation, speed_rad_s, static_force, samples=2048,
                          rtol=1e-10, atol=1e-16):
    """
    Periodic steady state by shooting over one mesh period (theory 9.4).

    :returns: ``(phase, force, residual)``: mesh phase samples (rad) over one cycle, the
        dynamic mesh force there (N), and the relative periodicity residual
        |x(T) - x(0)| / |x(0)| of the final integration.
    """
    state, b, n = mdl.elastic_state_system(model)
    rate = model.config.pinion.teeth * abs(speed_rad_s)
    period = 2.0 * math.pi / rate
    parts = _forcing(model, excitation, rate, static_force)
    size = 2 * n
    load = np.concatenate([np.zeros(n), b])

    def rhs(t, y):
        x = y[:size]
        monodromy = y[size:].reshape(size, size)
        dx = state @ x + load * parts(t)[0]
        return np.concatenate([dx, (state @ monodromy).ravel()])

    y0 = np.concatenate([np.zeros(size), np.eye(size).ravel()])
    sol = solve_ivp(rhs, (0.0, period), y0, method='DOP853', rtol=rtol, atol=atol)
    x_p = sol.y[:size, -1]
    monodromy = sol.y[size:, -1].reshape(size, size)
    x0 = np.linalg.solve(np.eye(size) - monodromy, x_p)
    t = np.linspace(0.0, period, samples, endpoint=False)
    sol = solve_ivp(lambda tt, x: state @ x + load * parts(tt)[0], (0.0, period), x0,
                    method='DOP853', rtol=rtol, atol=atol, dense_output=True)
    y = sol.sol(t)
    _, e, e_dot, parametric = parts(t)
    force = _mesh_force(model, b, n, y, e, e_dot, parametric)
    residual = np.linalg.norm(sol.y[:, -1] - x0) / np.linalg.norm(x0)
    return rate * t, force, residual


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
    m_inv = np.linalg.inv(model.mass)
    stiffness = m_inv @ model.stiffness
    damping = m_inv @ model.damping
    load = m_inv @ model.h

    def rhs(t, y):
        q, v = y[:n], y[n:]
        return np.concatenate([v, load * parts(t)[0] - stiffness @ q - damping @ v])

    t_end = cycles * period
    t = t_end - period + period * np.arange(samples) / samples
    sol = solve_ivp(rhs, (0.0, t_end), np.zeros(2 * n), method='DOP853', rtol=rtol,
                    atol=atol, t_eval=t)
    _, e, e_dot, parametric = parts(sol.t)
    force = _mesh_force(model, model.h, n, sol.y, e, e_dot, parametric)
    return rate * sol.t, force
