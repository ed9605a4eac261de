"""
Steady state of the physical mesh law while the teeth stay in contact (theory section 13.8).

While contact holds, the mesh force of eq. 13.1 is ``k(t) delta + c_f delta'``: linear in the
deflection with a periodic coefficient, so the periodic solution is found by one linear
solve per speed (Hill's method) instead of Newton's iterations, and it is affine in the
static force. It keeps the parametric product ``dk (h^T dq - e)`` that the linearisation of
section 7 drops (up to 1 % of F_max near the mesh mode), and equals the harmonic balance of
:mod:`hypoid_ros.dynamics.nonlinear` with the same harmonics wherever that one stays in
contact: the response surface uses it, so that its contact values and its separation
torque are those of the same law as its separating nodes.

In two-sided coefficients (``x(t) = sum_n x_n exp(i n theta)``, |n| <= H) the condensed
equation of theory 13.2 with the contact remainder ``R = -k_m s(t) delta`` is

    delta_n + g_n k_m sum_m s_(n-m) delta_m = l_n,     l_0 = F_bar / k_m,  l_n = (z_n g_n - 1) e_n

and the mesh force ``F_n = z_n delta_n + k_m (s * delta)_n`` (orders up to H + N, the product).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics.nonlinear import DEFAULT_HARMONICS
import numpy as np

# Speeds per batched solve: (2H + 1)^2 complex numbers each, 1 MB at H = 32.
_CHUNK = 256


def _two_sided(one_sided, size):
    """Two-sided coefficients c_-size..c_size of ``Re sum_n X_n exp(i n theta)`` (n >= 1)."""
    out = np.zeros(2 * size + 1, dtype=complex)
    count = len(one_sided)
    out[size + 1:size + 1 + count] = 0.5 * np.asarray(one_sided)
    out[size - count:size] = 0.5 * np.conj(np.asarray(one_sided))[::-1]
    return out


def contact_harmonics(model, excitation, speeds_rad_s, harmonics=DEFAULT_HARMONICS,
                      stationary=None, response=None):
    """
    Mesh-force harmonics of the physical law in contact, over pinion speeds (theory 13.8).

    :param model: :class:`~hypoid_ros.dynamics.model.LinearModel` of the loaded flank.
    :param excitation: the :class:`~hypoid_ros.dynamics.excitation.Excitation`.
    :param speeds_rad_s: pinion speeds (rad/s); the sign is ignored.
    :param harmonics: H, harmonics of the mesh deflection kept (the harmonic balance's).
    :param stationary: the model's stationary
        :class:`~hypoid_ros.dynamics.response.FrequencyResponse` (solved when None).
    :param response: the receptances at these speeds (a speed-dependent one with
        gyroscopic terms, theory 4.8); solved when None.
    :returns: :class:`~hypoid_ros.dynamics.response.MeshForceHarmonics` of orders
        1 .. H + N without bearing forces: ``te`` (N) and ``stiffness`` (per N of F_bar),
        ``F(t) = F_bar + Re sum_n (te_n + F_bar stiffness_n) exp(i n w_m t)``.
    """
    speeds = np.abs(np.atleast_1d(np.asarray(speeds_rad_s, dtype=float)))
    size = int(harmonics)
    count = excitation.count
    if size < count:
        raise ValueError(f'harmonics must be >= the excitation harmonics {count}, got {size}')
    stationary = rsp.frequency_response(model) if stationary is None else stationary
    if response is None:
        response = rsp.response_at(model, speeds, stationary)
    positive = response.mesh_receptance(
        model.config.pinion.teeth * speeds[:, None] * np.arange(1, size + 1)[None, :])
    parts = [_solve(model, excitation, speeds[i:i + _CHUNK], positive[i:i + _CHUNK], size,
                    stationary) for i in range(0, max(len(speeds), 1), _CHUNK)]
    force = np.concatenate([p[0] for p in parts])
    deflection = np.concatenate([p[1] for p in parts])
    return rsp.MeshForceHarmonics(
        flank=model.flank, speeds_rad_s=speeds, orders=np.arange(1, size + count + 1),
        pinion_teeth=model.config.pinion.teeth, te=force[..., 0], stiffness=force[..., 1],
        deflection_te=deflection[..., 0], deflection_stiffness=deflection[..., 1])


def _solve(model, excitation, speeds, positive, size, stationary):
    """
    One-sided harmonics [..., (TE part, part per N of F_bar)] of one chunk of speeds.

    ``positive``: the mesh receptance g(n w_m), n = 1 .. H, at each speed of the chunk.

    Returns the mesh force's orders 1 .. H + N and the deflection's orders 0 .. H (order 0
    the mean, real).
    """
    count = excitation.count
    rate = model.config.pinion.teeth * speeds
    orders = np.arange(-size, size + 1)
    g = np.concatenate([np.conj(positive[:, ::-1]),
                        np.broadcast_to(stationary.mesh_receptance(np.zeros(1)).real,
                                        (len(speeds), 1)), positive], axis=1)
    k_m = model.mesh_stiffness
    omega = rate[:, None] * orders[None, :]
    z = rsp.mesh_impedance(model, omega)
    # s_(n-m) for |n|, |m| <= H (zero beyond the excitation's N harmonics).
    s = _two_sided(excitation.stiffness, 2 * size)
    hill = (np.eye(2 * size + 1) + (g * k_m)[:, :, None]
            * s[(orders[:, None] - orders[None, :]) + 2 * size][None])
    rhs = np.zeros((len(speeds), 2 * size + 1, 2), dtype=complex)
    rhs[:, :, 0] = rsp.te_deflection(model, omega, g, _two_sided(excitation.te, size))
    rhs[:, size, 1] = 1.0 / k_m
    delta = np.linalg.solve(hill, rhs)
    # Force orders 1 .. H + N: the product k_m s(t) delta reaches N orders beyond H.
    force_orders = np.arange(1, size + count + 1)
    lag = force_orders[:, None] - orders[None, :]
    product = np.where(np.abs(lag) <= count, s[np.clip(lag, -2 * size, 2 * size) + 2 * size],
                       0.0)
    force = k_m * np.einsum('nm,smk->snk', product, delta)
    force[:, :size] += z[:, size + 1:, None] * delta[:, size + 1:, :]
    one_sided = np.concatenate([delta[:, size:size + 1].real, 2.0 * delta[:, size + 1:]], axis=1)
    return 2.0 * force, one_sided
