"""
The benchmarks' naive reference of the mesh-force harmonics: one dense solve per pair.

:func:`dense_contact_harmonics` adds the contact solution of the physical law (theory
13.8) on top of the same dense receptances, its Hill system assembled term by term.

At pinion speed Omega and mesh harmonic n (w = n z_p |Omega|) it solves
``[K_bar - w^2 M + i w (C + G(Omega))] x = h`` with numpy from the model's public matrices
(mass, stiffness, damping, gyroscopic(Omega), h), so the receptance ``g = h^T x`` has the
same physics as the package's diagonalised path (theory 7.3, 4.8) without its eigen-
decomposition; the mesh impedance and excitation then give the TE and stiffness parts
(theory 7.4). The free-free matrix is singular at w = 0: speeds must be > 0.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import numpy as np


def dense_harmonics(model, excitation, speed_rad_s):
    """Return (te, stiffness) per harmonic at one pinion speed, by a solve per harmonic."""
    z_p = model.config.pinion.teeth
    speed = abs(float(speed_rad_s))
    te = np.empty(excitation.count, dtype=complex)
    stiffness = np.empty(excitation.count, dtype=complex)
    for k, order in enumerate(excitation.orders):
        w = z_p * order * speed
        g = dense_receptance(model, w, speed)
        z = model.mesh_stiffness + 1j * w * model.mesh_force_damping
        te[k] = (z * g - 1.0) * z * excitation.te[k]
        stiffness[k] = (1.0 - z * g) * excitation.stiffness[k]
    return te, stiffness


def dense_harmonics_over(model, excitation, speeds_rad_s):
    """Return (te, stiffness), shape (n_speed, n_harm), by a Python loop over the speeds."""
    pairs = [dense_harmonics(model, excitation, s) for s in speeds_rad_s]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def dense_receptance(model, omega, speed_rad_s):
    """Return h^T [K_bar - w^2 M + i w (C + G(Omega))]^-1 h by one dense solve (w > 0)."""
    damping = model.damping + model.gyroscopic(abs(float(speed_rad_s)))
    matrix = model.stiffness - omega ** 2 * model.mass + 1j * omega * damping
    return model.h @ np.linalg.solve(matrix, model.h.astype(complex))


def dense_contact_harmonics(model, excitation, speed_rad_s, harmonics=32):
    """
    Return (te, stiffness) of the contact solution, orders 1 .. H + N, at one speed > 0.

    Two-sided unknowns delta_-H .. delta_H; g(0) = 1 / k_m (theory 13.7); the matrix of
    eq. 13.8 is filled entry by entry.
    """
    k_m, c_f = model.mesh_stiffness, model.mesh_force_damping
    rate = model.config.pinion.teeth * abs(float(speed_rad_s))
    count = excitation.count

    def two_sided(one_sided, n):
        if n == 0 or abs(n) > count:
            return 0.0
        value = 0.5 * one_sided[abs(n) - 1]
        return value if n > 0 else np.conj(value)

    orders = range(-harmonics, harmonics + 1)
    g = {}
    for n in orders:
        if n == 0:
            g[n] = 1.0 / k_m
        elif n > 0:
            g[n] = dense_receptance(model, n * rate, speed_rad_s)
    for n in range(1, harmonics + 1):
        g[-n] = np.conj(g[n])
    size = 2 * harmonics + 1
    matrix = np.eye(size, dtype=complex)
    rhs = np.zeros((size, 2), dtype=complex)
    for row, n in enumerate(orders):
        for col, m in enumerate(orders):
            matrix[row, col] += g[n] * k_m * two_sided(excitation.stiffness, n - m)
        z = k_m + 1j * n * rate * c_f
        rhs[row, 0] = (z * g[n] - 1.0) * two_sided(excitation.te, n)
    rhs[harmonics, 1] = 1.0 / k_m
    delta = np.linalg.solve(matrix, rhs)
    force = np.zeros((harmonics + count, 2), dtype=complex)
    for k in range(1, harmonics + count + 1):
        if k <= harmonics:
            force[k - 1] += (k_m + 1j * k * rate * c_f) * delta[harmonics + k]
        for col, m in enumerate(orders):
            force[k - 1] += k_m * two_sided(excitation.stiffness, k - m) * delta[col]
    return 2.0 * force[:, 0], 2.0 * force[:, 1]
