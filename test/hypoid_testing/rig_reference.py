"""
An independent reference for the rig's synthesis: time integration through a speed sweep.

The true pair's elastic equations (state form, theory 7.3) and the housing mode's
(H = gain (w_h^2 + 2 zeta w_h s) / (s^2 + 2 zeta w_h s + w_h^2), the records' H(f)) are one
linear system forced by the mesh excitation u(t) = Re sum_n U_n exp(i n z_p theta(t)),
U_n = (k_m + i w_n c_f) TE_n - dK_n F_bar (theory eq. 7.1). It is integrated sample by
sample, exactly for a forcing of constant frequency within a sample (exponential
integrator, per mode of the system frozen at each 10 ms block's speed), from the steady
state at the start: nothing in it assumes the response is quasi-stationary.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.dynamics import model as mdl
from hypoid_ros.vibration.rig import rig_analysis
import numpy as np
from scipy.signal import lfilter


def _system(model, setup, speed_rad_s):
    """Return (A, B, C) of gear pair + housing mode at one pinion speed (output m/s^2)."""
    state, b, n = mdl.elastic_state_system(model, np.array([speed_rad_s]))
    state = state[0]
    basis = model.elastic_basis
    w = np.asarray(setup.sensor_weights, dtype=float)
    to_bearing = model.bearing_map[0] @ basis  # (3 directions, n)
    force_q = (w * model.bearing_stiffness[0]) @ to_bearing
    force_v = ((w * model.bearing_damping[0]) @ to_bearing
               if model.damping_model == 'element' else np.zeros(n))
    path = setup.housing
    omega_h = 2.0 * np.pi * path.mode_hz
    zeta_h = path.damping_ratio
    size = 2 * n + 2
    a = np.zeros((size, size))
    a[:2 * n, :2 * n] = state
    a[2 * n, 2 * n + 1] = 1.0
    a[2 * n + 1, :n] = force_q
    a[2 * n + 1, n:2 * n] = force_v
    a[2 * n + 1, 2 * n] = -omega_h ** 2
    a[2 * n + 1, 2 * n + 1] = -2.0 * zeta_h * omega_h
    load = np.zeros(size)
    load[n:2 * n] = b
    out = np.zeros(size)
    out[2 * n] = path.gain * omega_h ** 2
    out[2 * n + 1] = path.gain * 2.0 * zeta_h * omega_h
    return a, load, out


def swept_acceleration(setup, profile, t0_s, t1_s):
    """Return (t [s], housing acceleration [m/s^2]) integrated from t0_s to t1_s."""
    analysis = rig_analysis(setup)
    model = analysis.model(profile.flank)
    count = setup.mesh_harmonics
    z_p = analysis.pinion_teeth
    force = float(analysis.static_force(profile.torque_n_m))
    te = analysis.excitation.te[:count]
    dk = analysis.excitation.stiffness[:count]
    orders = z_p * np.arange(1, count + 1)
    h = 1.0 / setup.sample_rate_hz
    per_block = setup.block_samples
    first = int(round(t0_s * setup.sample_rate_hz))
    blocks = int(round((t1_s - t0_s) * setup.sample_rate_hz)) // per_block
    t_all = (first + np.arange(blocks * per_block)) * h
    out_all = np.empty(len(t_all))
    z = None
    x = None
    for k in range(blocks):
        t = t_all[k * per_block:(k + 1) * per_block]
        mid = t[0] + 0.5 * per_block * h
        a, load, out = _system(model, setup, profile.speed_rpm(mid) * RPM_TO_RAD_S)
        poles, vectors = np.linalg.eig(a)
        beta = np.linalg.solve(vectors, load)
        row = out @ vectors
        omega = orders[None, :] * (profile.speed_rpm(t) * RPM_TO_RAD_S)[:, None]
        phase = orders[None, :] * profile.angle_rad(t)[:, None]
        u = ((model.mesh_stiffness + 1j * omega * model.mesh_force_damping) * te
             - dk * force) * np.exp(1j * phase)
        if x is None:
            # The steady state of the first sample's forcing.
            steady = (0.5 * u[0] / (1j * omega[0] - poles[:, None])
                      + 0.5 * u[0].conj() / (-1j * omega[0] - poles[:, None]))
            z = beta * steady.sum(axis=1)
        else:
            z = np.linalg.solve(vectors, x)
        decay = np.exp(poles * h)
        gain_p = (np.exp(1j * omega[..., None] * h) - decay) / (
            1j * omega[..., None] - poles)
        gain_m = (np.exp(-1j * omega[..., None] * h) - decay) / (
            -1j * omega[..., None] - poles)
        step = beta * (0.5 * (u[..., None] * gain_p + u.conj()[..., None] * gain_m)).sum(
            axis=1)
        states = np.empty((per_block, len(poles)), dtype=complex)
        for m in range(len(poles)):
            # z[j] for j = 0..: z[0] given, z[j + 1] = decay z[j] + step[j].
            history, _ = lfilter([1.0], [1.0, -decay[m]], step[:-1, m],
                                 zi=[decay[m] * z[m]])
            states[0, m] = z[m]
            states[1:, m] = history
        out_all[k * per_block:(k + 1) * per_block] = (states @ row).real
        last = decay * states[-1] + step[-1]
        x = (vectors @ last).real
    return t_all, out_all
