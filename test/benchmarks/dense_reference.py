"""
The benchmarks' naive reference of the mesh-force harmonics: one dense solve per pair.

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
    damping = model.damping + model.gyroscopic(speed)
    h = model.h.astype(complex)
    te = np.empty(excitation.count, dtype=complex)
    stiffness = np.empty(excitation.count, dtype=complex)
    for k, order in enumerate(excitation.orders):
        w = z_p * order * speed
        matrix = model.stiffness - w ** 2 * model.mass + 1j * w * damping
        g = model.h @ np.linalg.solve(matrix, h)
        z = model.mesh_stiffness + 1j * w * model.mesh_force_damping
        te[k] = (z * g - 1.0) * z * excitation.te[k]
        stiffness[k] = (1.0 - z * g) * excitation.stiffness[k]
    return te, stiffness


def dense_harmonics_over(model, excitation, speeds_rad_s):
    """Return (te, stiffness), shape (n_speed, n_harm), by a Python loop over the speeds."""
    pairs = [dense_harmonics(model, excitation, s) for s in speeds_rad_s]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
