"""
The risk map of a gear pair: where in speed x torque the teeth are judged at risk.

Over the surface's speed and torque ranges (both flanks: coast torque negative), the
contact safety S_H at the P95 peak force of the assumed ranges (what the monitor's band
statistic P95 judges) is drawn as contours at the WARN and ERROR thresholds and above; the
region where S_H falls below its WARN threshold while the static load (K_v = 1) is above
it is hatched: there the dynamics, not the load, make the breach. The critical bands are
shaded, and a bag's samples, when given, are drawn as their density (time spent).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import RAD_S_TO_RPM
from hypoid_ros.monitor.margins import breached_by_dynamics
import numpy as np

# Grid of the map: speed and torque nodes.
SPEED_POINTS = 241
TORQUE_POINTS = 161
# Contour levels of S_H besides the thresholds.
EXTRA_LEVELS = (1.5, 2.0, 3.0)


def risk_grid(surface, safety, speed_points=SPEED_POINTS, torque_points=TORQUE_POINTS):
    """
    Return (speeds [rpm], torques [N*m], S_H at the P95 peak force, S_H static) on a grid.

    S_H is the design-life contact safety of safety (a ToothSafety) with Z_v at each
    speed; NaN where the surface gives no force (zero torque, outside its ranges).
    """
    lo, hi = surface.speed_range_rad_s
    t_lo, t_hi = surface.torque_range_n_m
    speeds = np.linspace(lo, hi, speed_points)
    torques = np.linspace(t_lo, t_hi, torque_points)
    w, t = np.meshgrid(speeds, torques)
    answer = surface.query_arrays(w, t, nearest=False, bounds=True)
    peak = np.where(np.isfinite(answer.peak_force_p95_n), answer.peak_force_p95_n, np.nan)
    dynamic = safety.safety_array(peak.ravel(), w.ravel())[:, 0].reshape(w.shape)
    static = safety.safety_array(answer.static_force_n.ravel(), w.ravel())[:, 0].reshape(
        w.shape)
    return speeds * RAD_S_TO_RPM, torques, dynamic, static


def write_risk_map(path, surface, safety, config, samples=None, title='risk map'):
    """
    Write the risk map PNG; samples = (speeds [rad/s], torques [N*m]) of a bag, or None.

    config: the MonitorConfig whose S_H thresholds are drawn.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rpm, torque, dynamic, static = risk_grid(surface, safety)
    fig, ax = plt.subplots(figsize=(11, 7))
    if samples is not None:
        speeds, torques = (np.asarray(v, dtype=float) for v in samples)
        keep = np.isfinite(speeds) & np.isfinite(torques)
        counts, xe, ye = np.histogram2d(np.abs(speeds[keep]) * RAD_S_TO_RPM, torques[keep],
                                        bins=(80, 60), range=((rpm[0], rpm[-1]),
                                                              (torque[0], torque[-1])))
        shown = np.where(counts > 0, counts, np.nan).T
        density = ax.pcolormesh(xe, ye, shown, cmap='Blues', norm=matplotlib.colors.LogNorm(),
                                alpha=0.8)
        fig.colorbar(density, ax=ax, label='samples of the bag')
    thresholds = sorted({v for v in (config.s_h_error, config.s_h_warn) if v > 0.0})
    levels = sorted(set(thresholds) | set(EXTRA_LEVELS))
    lines = ax.contour(rpm, torque, dynamic, levels=levels, colors='tab:red',
                       linewidths=[1.6 if v in thresholds else 0.7 for v in levels])
    ax.clabel(lines, fmt='S_H %.2g', fontsize='small')
    if config.s_h_warn > 0.0:
        by_dynamics = breached_by_dynamics(dynamic / config.s_h_warn, static / config.s_h_warn)
        ax.contourf(rpm, torque, by_dynamics.astype(float), levels=(0.5, 1.5),
                    colors='none', hatches=('//',))
        ax.plot([], [], color='black', lw=0, marker='s', markerfacecolor='none',
                label='S_H below WARN by the dynamics (static load above it)')
    # The bands in one collection (an artist per band makes the layout slow).
    ax.broken_barh([(c.speed_rad_s * RAD_S_TO_RPM * (1.0 - surface.zeta),
                     2.0 * surface.zeta * c.speed_rad_s * RAD_S_TO_RPM)
                    for c in surface.critical_speeds],
                   (torque[0], torque[-1] - torque[0]), color='tab:orange', alpha=0.08, lw=0)
    ax.axhline(0.0, color='black', lw=0.5)
    ax.set_xlabel('pinion speed [rpm]')
    ax.set_ylabel('pinion torque [N*m] (coast < 0)')
    ax.set_title(f'{title}: S_H at the P95 peak force (red), critical bands (orange)')
    ax.legend(loc='upper right', fontsize='small')
    ax.set_xlim(rpm[0], rpm[-1])
    ax.set_ylim(torque[0], torque[-1])
    fig.subplots_adjust(left=0.08, right=0.97 if samples is None else 1.0, top=0.94,
                        bottom=0.08)
    fig.savefig(path, dpi=110)
    plt.close(fig)
