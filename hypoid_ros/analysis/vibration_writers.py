"""
A bag's housing vibration written: order amplitudes, resonances (CSV), order map, cuts (PNG).

- ``<stem>_orders.csv``: one row per revolution block (the tracker's OrderAmplitudes);
- ``<stem>_resonances.csv``: one row per identified resonance, with its match;
- ``<stem>_order_map.png``: mean amplitude over |speed| x order (colour, log scale) with
  the model's critical speeds: the line order = 60 f / speed of each mode that has one in
  the run's speed range, a marker at each (critical speed, mesh order), the identified
  resonances as crosses;
- ``<stem>_order_cuts.png``: each mesh harmonic's amplitude against speed, the identified
  peaks with their 95 % speed intervals and the model's critical speeds of that harmonic.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv
import os

from hypoid_ros.vibration.order_map import order_cut, order_map
from hypoid_ros.vibration.records import order_of, SOURCE_GEAR
import numpy as np

ORDER_COLUMNS = ('time_s', 'speed_rpm', 'speed_spread_rpm', 'torque_n_m', 'flank')
RESONANCE_COLUMNS = (
    'order', 'flank', 'speed_rpm', 'speed_ci_low_rpm', 'speed_ci_high_rpm', 'frequency_hz',
    'damping_ratio', 'damping_ci_low', 'damping_ci_high', 'peak_amplitude_m_s2', 'source',
    'mode', 'mode_label', 'model_speed_rpm', 'shift_percent', 'also_on_orders')
MAP_STEP_RPM = 50.0
FLANK_COLOURS = {'drive': 'tab:blue', 'coast': 'tab:orange'}


def order_column(order) -> str:
    """Return the CSV column of one order's amplitude [m/s^2]."""
    return 'order_{:g}_m_s2'.format(order)


def _number(value) -> str:
    return '' if value is None or not np.isfinite(value) else repr(float(value))


def _seconds(t_ns: int) -> str:
    # Exact from the integer stamp: a float of seconds since 1970 keeps only ~0.2 us.
    sign = '-' if t_ns < 0 else ''
    whole, fraction = divmod(abs(int(t_ns)), 10**9)
    return f'{sign}{whole}.{fraction:09d}'


def write_orders_csv(path: str, result) -> str:
    """Write one row per revolution block: time, speed, spread, torque, flank, amplitudes."""
    orders = result.amplitudes[0].orders
    with open(path, 'w', newline='') as stream:
        out = csv.writer(stream)
        out.writerow(ORDER_COLUMNS + tuple(order_column(q) for q in orders))
        for item in result.amplitudes:
            out.writerow([_seconds(item.t_ns), _number(item.speed_rpm),
                          _number(item.speed_spread_rpm), _number(item.torque_n_m),
                          item.flank] + [_number(v) for v in item.amplitude])
    return path


def write_resonances_csv(path: str, result) -> str:
    """Write one row per identified resonance (an empty cell where a value does not apply)."""
    with open(path, 'w', newline='') as stream:
        out = csv.writer(stream)
        out.writerow(RESONANCE_COLUMNS)
        for r in result.resonances:
            matched = r.matched if r.source == SOURCE_GEAR else None
            out.writerow([
                '{:g}'.format(r.order), r.flank, _number(r.speed_rpm),
                _number(r.speed_ci_rpm[0]), _number(r.speed_ci_rpm[1]),
                _number(r.frequency_hz), _number(r.damping_ratio),
                _number(r.damping_ci[0]), _number(r.damping_ci[1]),
                _number(r.peak_amplitude), r.source,
                '' if matched is None else matched.mode_index + 1,
                '' if matched is None else matched.mode_label,
                '' if matched is None else _number(matched.speed_rpm),
                _number(r.shift_percent),
                ' '.join('{:g}'.format(q) for q in r.also_on_orders)])
    return path


def _in_range(result, critical):
    lo, hi = result.speed_range_rpm
    return [c for c in critical if lo <= c.speed_rpm <= hi]


def plot_order_map(path: str, result, title: str, critical_speeds=None) -> str:
    """
    Write the |speed| x order map of mean amplitudes with the model's critical speeds.

    ``critical_speeds``: the ones drawn (default: the result's, the nominal model's).
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import colors, pyplot
    critical = result.critical_speeds if critical_speeds is None else critical_speeds
    grid = order_map(list(result.amplitudes), MAP_STEP_RPM)
    edges_speed = np.append(grid.speed_rpm - MAP_STEP_RPM / 2.0,
                            grid.speed_rpm[-1] + MAP_STEP_RPM / 2.0)
    # Each tracked order a cell one order high; untracked orders stay blank.
    top = int(np.ceil(grid.orders.max())) + 1
    rows = np.arange(0, top + 1)
    cells = np.full((len(rows) - 1, len(grid.speed_rpm)), np.nan)
    for j, order in enumerate(grid.orders):
        cells[int(round(order)), :] = grid.amplitude[:, j]
    positive = cells[np.isfinite(cells) & (cells > 0)]
    # Four decades below the largest amplitude; an input that observed nothing (an IMU
    # above its band) draws an empty map.
    top_value = float(positive.max()) if positive.size else 1.0
    low_value = max(float(positive.min()), top_value * 1e-4) if positive.size else 1e-4
    figure, axes = pyplot.subplots(figsize=(10, 6))
    mesh = axes.pcolormesh(edges_speed, rows - 0.5, cells, shading='flat', cmap='viridis',
                           norm=colors.LogNorm(vmin=low_value, vmax=top_value))
    figure.colorbar(mesh, ax=axes, label='amplitude [m/s^2] (log scale)')
    speed = np.linspace(*result.speed_range_rpm, 200)
    shown = _in_range(result, critical)
    modes = {}
    for c in shown:
        modes.setdefault((c.mode_index, c.flank), c)
    for k, ((mode, flank), c) in enumerate(sorted(modes.items(), key=lambda kv: kv[0])):
        axes.plot(speed, order_of(c.frequency_hz, speed), ls='--', lw=1.0, color='white',
                  alpha=0.9, label=None if k else 'model mode: order = 60 f / speed')
        # The label where the line enters the drawn orders from above.
        at = speed[np.argmax(order_of(c.frequency_hz, speed) <= top - 1.0)]
        axes.annotate('mode {} ({}, {:.0f} Hz)'.format(mode + 1, flank, c.frequency_hz),
                      (at, order_of(c.frequency_hz, at)), color='white', fontsize='x-small',
                      ha='left', va='bottom')
    if shown:
        axes.plot([c.speed_rpm for c in shown],
                  [c.harmonic * result.settings.pinion_teeth for c in shown], 'o', ms=7,
                  mfc='none', mec='white', mew=1.5, label="model's critical speeds")
    if result.resonances:
        axes.plot([r.speed_rpm for r in result.resonances],
                  [r.order for r in result.resonances], 'x', ms=8, mew=2, color='red',
                  label='identified resonances')
    axes.set_xlim(edges_speed[0], edges_speed[-1])
    axes.set_ylim(rows[0] - 0.5, top - 0.5)
    axes.set_xlabel('|pinion speed| [rpm]')
    axes.set_ylabel('pinion order')
    axes.set_title(title)
    if shown or result.resonances:
        axes.legend(loc='upper right', fontsize='small', framealpha=0.6)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    pyplot.close(figure)
    return path


def plot_order_cuts(path: str, result, title: str, critical_speeds=None) -> str:
    """Write each mesh harmonic's order cut with the identified peaks and critical speeds."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    critical = result.critical_speeds if critical_speeds is None else critical_speeds
    teeth = result.settings.pinion_teeth
    orders = result.mesh_orders
    figure, panels = pyplot.subplots(len(orders), 1, figsize=(10, 3.0 * len(orders)),
                                     sharex=True, squeeze=False)
    blocks = list(result.amplitudes)
    for axes, order in zip(panels[:, 0], orders):
        for flank in result.flanks or ('none',):
            mine = [item for item in blocks if item.flank == flank] or blocks
            speed, amplitude = order_cut(mine, order)
            axes.semilogy(np.abs(speed), amplitude, '.', ms=2.5,
                          color=FLANK_COLOURS.get(flank, 'tab:gray'),
                          label='measured ({})'.format(flank))
        for c in _in_range(result, critical):
            if c.harmonic * teeth == order:
                axes.axvline(c.speed_rpm, ls='--', lw=1.0,
                             color=FLANK_COLOURS.get(c.flank, 'k'), alpha=0.8)
                axes.annotate('mode {}'.format(c.mode_index + 1), (c.speed_rpm, 1.0),
                              xycoords=('data', 'axes fraction'), fontsize='x-small',
                              rotation=90, va='top', ha='right')
        for r in result.resonances:
            if r.order == order:
                axes.axvspan(*r.speed_ci_rpm, color='red', alpha=0.25, lw=0)
                axes.plot(r.speed_rpm, r.peak_amplitude, 'v', color='red', ms=7)
                axes.annotate('{:.0f} rpm, zeta {:.3f}{}'.format(
                    r.speed_rpm, r.damping_ratio,
                    '' if r.source == SOURCE_GEAR else ' (transfer path)'),
                    (r.speed_rpm, r.peak_amplitude), textcoords='offset points',
                    xytext=(4, 4), fontsize='x-small', color='darkred')
        axes.set_ylabel('order {:g} [m/s^2]'.format(order))
        axes.grid(True, which='both', alpha=0.3)
    panels[0, 0].plot([], [], ls='--', color='k', label="model's critical speed")
    panels[0, 0].plot([], [], 'v', color='red', label='identified peak (95 % speed interval)')
    panels[0, 0].legend(loc='best', fontsize='small')
    panels[0, 0].set_title(title)
    panels[-1, 0].set_xlabel('|pinion speed| [rpm]')
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    pyplot.close(figure)
    return path


def write_vibration(output_dir: str, stem: str, result, title: str, plot: bool = True) -> list:
    """Write the CSVs (and the PNGs when ``plot``) of a bag's vibration; return the paths."""
    base = os.path.join(output_dir, stem)
    written = [write_orders_csv(base + '_orders.csv', result),
               write_resonances_csv(base + '_resonances.csv', result)]
    if plot:
        written.append(plot_order_map(base + '_order_map.png', result, title))
        written.append(plot_order_cuts(base + '_order_cuts.png', result, title))
    return written
