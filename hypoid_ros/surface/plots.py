"""PNG plots of a response surface: K_v heatmap over speed x torque, K_v curves."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

from hypoid_ros.common.conventions import RPM_TO_RAD_S
import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402  (the backend is chosen first)
import numpy as np  # noqa: E402


def _kv_grid(surface, speeds, torques):
    s, t = np.meshgrid(speeds, torques, indexing='ij')
    result = surface.query_arrays(s, t)
    return np.where(result.status == 0, result.kv, np.nan), result


def write_surface_plots(surface, directory, torques_n_m=(25.0, 100.0, 250.0, -100.0)):
    """Write ``surface_kv_heatmap.png`` and ``surface_kv_curves.png``; return the paths."""
    os.makedirs(directory, exist_ok=True)
    lo, hi = surface.torque_range_n_m
    speeds = np.linspace(0.0, surface.speed_range_rad_s[1], 1200)
    torques = np.linspace(lo, hi, 161)
    kv, _ = _kv_grid(surface, speeds, torques)
    rpm = speeds / RPM_TO_RAD_S
    paths = []

    fig, ax = plt.subplots(figsize=(10, 5.5))
    mesh = ax.pcolormesh(rpm, torques, kv.T, shading='auto', cmap='viridis',
                         vmin=1.0, vmax=max(1.5, float(np.nanpercentile(kv, 99.5))))
    fig.colorbar(mesh, ax=ax, label='K_v')
    for c in surface.critical_speeds:
        ax.axvline(c.speed_rad_s / RPM_TO_RAD_S, color='w', lw=0.6, alpha=0.5)
    # Below the separation torque (drive up, coast down) the linear solution separates.
    ax.plot(surface.speeds_rad_s / RPM_TO_RAD_S, surface.tables['drive'].separation_torque_n_m,
            color='r', lw=0.8, label='separation torque (light load below)')
    ax.plot(surface.speeds_rad_s / RPM_TO_RAD_S, -surface.tables['coast'].separation_torque_n_m,
            color='r', lw=0.8)
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('pinion torque (N*m), drive > 0 > coast')
    ax.set_title('Dynamic load factor K_v (white lines: critical speeds)')
    ax.legend(loc='upper right', fontsize=8)
    path = os.path.join(directory, 'surface_kv_heatmap.png')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)

    fig, ax = plt.subplots(figsize=(10, 5))
    for torque in torques_n_m:
        if lo <= torque <= hi:
            curve, _ = _kv_grid(surface, speeds, [torque])
            ax.plot(rpm, curve[:, 0], label='{:g} N*m'.format(torque))
    for c in surface.critical_speeds:
        ax.axvline(c.speed_rad_s / RPM_TO_RAD_S, color='k', lw=0.5, alpha=0.3)
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('K_v')
    ax.set_title('K_v at constant torque (grey lines: critical speeds)')
    ax.grid(alpha=0.3)
    ax.legend()
    path = os.path.join(directory, 'surface_kv_curves.png')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)
    return paths
