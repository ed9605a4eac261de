"""
The nonlinear-mesh section of the validation report (docs/theory.md sections 12.4, 13).

Separation torque against speed, nonlinear against linear F_max at three points of the
example pair, the validity counts of the surface nodes, and two plots: the sweep up and
down with its jump, and the separation torque per flank.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM
from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.validation import nonlinear as nv
from hypoid_ros.validation.separating_accuracy import time_integration_between_nodes
import numpy as np

PLOT_FILES = ('nonlinear_sweep.png', 'separation_torque.png')
# (flank, rpm, N m): the mesh mode's second harmonic at light drive and coast load, and a
# mid speed; all below the separation torque of their speed.
POINTS = (('drive', 7876.0, 10.0), ('coast', 7876.0, 7.8), ('drive', 5000.0, 3.0))
IMPACT_NAMES = ('none', 'single-sided', 'double-sided')


def compare_points(analysis):
    """Rows (flank, rpm, N m, linear F_max, F_min, nonlinear F_max, F_min, apart, impact)."""
    rows = []
    for flank, rpm, torque in POINTS:
        model = analysis.model(flank)
        balance = nl.HarmonicBalance(model, analysis.excitation,
                                     nl.mesh_law(model, analysis.config.backlash_m),
                                     response=analysis.response(flank))
        static = float(analysis.static_force(torque))
        harmonics = analysis.harmonics([rpm * RPM], flank)
        linear = rsp.cycle_extrema(harmonics.coefficients([static]), static)
        # Approach the point from the contact side (speed continuation from 0.9 x, where
        # the linear solution is the start), as a run-up would.
        path = np.linspace(0.9, 1.0, 11) * rpm * RPM
        solution = nl.sweep(balance, path, static, 'up')[-1]
        rows.append((flank, rpm, torque, float(linear.peak[0, 0]), float(linear.minimum[0, 0]),
                     solution))
    return rows


def _table(header, rows):
    lines = ['| ' + ' | '.join(header) + ' |', '|' + '|'.join('---' for _ in header) + '|']
    return lines + ['| ' + ' | '.join(str(c) for c in row) + ' |' for row in rows]


def section(analysis, surface, plot_link):
    """Return the markdown lines; ``plot_link(name)`` gives the relative link of a plot."""
    lines = ['## Nonlinear mesh with backlash', '',
             'Where the linear solution separates (F_min < 0) the surface holds the periodic '
             'solution of the mesh with backlash (harmonic balance, docs/theory.md section '
             '13); its validity code says which model a number comes from (section 12.4). '
             'Backlash {:.0f} um along the line of action (assumed, '
             '`assumed.backlash_normal_um`).'.format(analysis.config.backlash_m * 1e6), '']
    rows = []
    for flank, table in surface.tables.items():
        counts = [int((table.validity == code).sum()) for code in range(3)]
        k = int(np.argmax(table.separation_torque_n_m))
        rows.append((flank, '{:.1f} N*m at {:.0f} rpm'.format(
            table.separation_torque_n_m[k], surface.speeds_rad_s[k] / RPM), *counts))
    lines += _table(('flank', 'largest separation torque', 'linear-valid nodes',
                     'nonlinear nodes (zero torque: the teeth float)', 'undefined nodes'),
                    rows)
    lines += ['', 'Nonlinear against linear at three points (forces in N; the nonlinear '
              'solution reached by a speed sweep from 0.9 x the speed):', '']
    rows = []
    for flank, rpm, torque, peak, low, s in compare_points(analysis):
        rows.append((flank, '{:.0f}'.format(rpm), '{:g}'.format(torque), '{:.0f}'.format(peak),
                     '{:.0f}'.format(low), '{:.0f}'.format(s.force_max_n) if s.converged
                     else 'not converged', '{:.0f}'.format(s.force_min_n),
                     '{:.3f}'.format(s.separation_fraction), IMPACT_NAMES[s.impact],
                     '{:+.1f} %'.format(100.0 * (s.force_max_n / peak - 1.0))))
    lines += _table(('flank', 'rpm', 'N*m', 'linear F_max', 'linear F_min', 'nonlinear F_max',
                     'nonlinear F_min', 'separated part of cycle', 'impact',
                     'F_max change'), rows)
    lines += ['', 'The surface between separating nodes (between speed nodes and between '
              'levels of T_sep, section 12.4) against the time integration from rest '
              '(section 13.5), drive, at the main resonance; tolerance max(0.5 % of F_max, '
              '22 N):', '']
    rows = [('{:.0f}'.format(rpm), '{:.2f}'.format(torque), '{:.1f}'.format(peak),
             '{:.1f}'.format(shot), '{:.3f}'.format(apart), '{:.3f}'.format(shot_apart),
             '{:.2f}'.format(ratio), '{:.1e}'.format(residual), validity)
            for rpm, torque, peak, shot, apart, shot_apart, ratio, residual, validity
            in time_integration_between_nodes(surface, analysis)]
    lines += _table(('rpm', 'N*m', 'surface F_max', 'time F_max', 'surface apart',
                     'time apart', 'error / tolerance', 'periodicity residual',
                     'surface validity'), rows)
    lines += ['', 'Separation torque against speed (the light-load threshold of the '
              'surface):', '', '![separation_torque]({})'.format(
                  plot_link(PLOT_FILES[1])), '',
              'Sweep up and down through the 2dof mesh mode (one TE harmonic of 1 um, '
              '{:g} N*m): the two sweeps follow different branches over a speed range, '
              'and the sweep up jumps where its branch ends:'.format(nv.JUMP_TORQUE), '',
              '![nonlinear_sweep]({})'.format(plot_link(PLOT_FILES[0]))]
    return lines


def write_plots(directory, surface, save):
    """Write the two plots with ``save(fig, path)``; return their paths."""
    import os
    from matplotlib import pyplot as plt
    sweeps = nv.jump_sweeps()
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for results, label, style in ((sweeps.up, 'sweep up', 'o-'),
                                  (sweeps.down, 'sweep down', 's--')):
        good = np.array([s.converged for s in results])
        peak = np.array([s.force_max_n for s in results])
        ax.plot(sweeps.speeds_rpm[good], peak[good] / 1e3, style, ms=3, lw=1, label=label)
    ax.axhline(sweeps.static_force_n / 1e3, color='0.5', lw=0.8, ls=':', label='static F_bar')
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('peak mesh force F_max (kN)')
    ax.set_title('Harmonic balance with backlash, 2dof pair: sweep up and down')
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    paths = [os.path.join(directory, PLOT_FILES[0]), os.path.join(directory, PLOT_FILES[1])]
    save(fig, paths[0])
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    rpm = surface.speeds_rad_s / RPM
    for flank, table in surface.tables.items():
        ax.plot(rpm, table.separation_torque_n_m, lw=1, label=flank)
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('separation torque (N*m)')
    ax.set_title('Torque below which the linear solution loses contact')
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, paths[1])
    plt.close(fig)
    return paths
