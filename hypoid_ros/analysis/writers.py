"""
The per-sample table of an offline analysis (CSV and Parquet) and its plot (PNG).

One row per output sample: what the monitor published (K_v, peak force, level, state) and
what it judged by (the force's swing, the safety factors, the surface's validity, the
flank, the critical band), named with their units. The table is built once
(:func:`sample_table`) and written in both formats from it.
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
from hypoid_ros.common.levels import Level
from hypoid_ros.durability.bands import band_per_sample
from hypoid_ros.monitor.conditions import force_amplitude
from hypoid_ros.surface.nonlinear_nodes import VALIDITY_NAMES
from hypoid_ros.surface.table import FLANK_OF_CODE, STATUS_OF_CODE
import numpy as np

# The columns: name, unit ('-' dimensionless, '' text) and meaning (README, "analyze").
COLUMNS = (
    ('time_s', 's', "the sample's time: the bag's log time, as the node receives a replay"),
    ('speed_rad_s', 'rad/s', 'pinion speed (empty: not paired with a torque)'),
    ('torque_n_m', 'N*m', 'pinion torque'),
    ('kv', '-', 'dynamic load factor K_v = peak / mean mesh force (empty: not defined)'),
    ('peak_force_n', 'N', 'peak dynamic mesh force over a mesh cycle'),
    ('level', '', 'OK, WARN, ERROR or STALE after the sample'),
    ('state', '', 'the active conditions, comma-separated'),
    ('min_force_n', 'N', 'least mesh force over a mesh cycle (at 0 the teeth separate)'),
    ('force_amplitude_n', 'N', 'half the swing of the mesh force over a cycle'),
    ('s_h', '-', 'contact safety factor S_H at the peak force (empty: not judged)'),
    ('s_f1', '-', 'pinion root safety factor S_F1 at the peak force'),
    ('s_f2', '-', 'wheel root safety factor S_F2 at the peak force'),
    ('validity', '', "the surface's answer: linear, nonlinear (teeth separating), undefined, "
                     'beyond_range_bound, out_of_range or invalid'),
    ('two_motions', '-', 'true where two steady motions coexist (a rattle beside a periodic '
                         'orbit, or above the separation torque the upper orbit of a jump '
                         'region beside contact): the forces are the larger motion'),
    ('flank', '', 'drive, coast or none (zero torque)'),
    ('band', '', 'the critical band the speed is in (mode, harmonic, speed); empty outside'),
)
CSV_COLUMNS = tuple(name for name, _, _ in COLUMNS)


def sample_table(result, surface):
    """
    Return the per-sample table of ``result`` (an AnalysisResult) as a pyarrow Table.

    The columns the offline pass does not keep are the surface's answers at the same
    (speed, torque), the arithmetic the monitor judged by; NaN where a value is not
    defined (as in ``result``), text columns dictionary-encoded.
    """
    import pyarrow as pa
    level_names = np.array([Level(v).name for v in sorted(Level)], dtype=object)
    answer = surface.query_arrays(result.speed_rad_s, result.torque_n_m, nearest=False,
                                  bounds=False)
    defined = np.isfinite(result.peak_force_n)
    min_force = np.where(defined, answer.min_force_n, np.nan)
    safety = (result.safety if result.safety is not None
              else np.full((len(result), 3), np.nan))
    validity = np.array(VALIDITY_NAMES, dtype=object)[answer.validity]
    status = np.array(STATUS_OF_CODE, dtype=object)[answer.status]
    validity = np.where(status == 'ok', validity, status)
    band, names = band_per_sample(surface, result.speed_rad_s)
    band_text = np.array(list(names) + [''], dtype=object)[np.where(band < 0, len(names),
                                                                    band)]
    states = np.array([','.join(s) for s in result.states], dtype=object)

    def text(values):
        return pa.array(values.tolist(), type=pa.string()).dictionary_encode()
    return pa.table({
        'time_s': result.t_s, 'speed_rad_s': result.speed_rad_s,
        'torque_n_m': result.torque_n_m, 'kv': result.kv,
        'peak_force_n': result.peak_force_n,
        'level': text(level_names[result.level.astype(np.int64)]),
        'state': text(states[result.state_index]),
        'min_force_n': min_force,
        'force_amplitude_n': force_amplitude(result.peak_force_n, min_force),
        's_h': safety[:, 0], 's_f1': safety[:, 1], 's_f2': safety[:, 2],
        'validity': text(validity),
        'two_motions': answer.two_motions,
        'flank': text(np.array(FLANK_OF_CODE, dtype=object)[answer.flank]),
        'band': text(band_text)})


def write_csv(path: str, table) -> None:
    """Write the table as CSV: one row per sample, an empty cell where a value is undefined."""
    import pyarrow as pa
    import pyarrow.csv as pa_csv
    # NaN as an empty cell (null); the floats as Python's shortest round-trip repr.
    cells = pa.table({name: (pa.array(column.to_numpy(), from_pandas=True)
                             if pa.types.is_floating(column.type) else column)
                      for name, column in zip(table.column_names, table.columns)})
    pa_csv.write_csv(cells, path)


def write_parquet(path: str, table) -> None:
    """Write the table as Parquet, typed (NaN where a value is undefined)."""
    import pyarrow.parquet as pq
    pq.write_table(table, path)


def write_plot(path: str, table, config, title: str) -> None:
    """
    Plot a sample table over time: what was judged and what was raised.

    Panels: pinion speed [rpm] with the spans in a critical band shaded; torque [N*m]; K_v;
    the safety factors S_H, S_F1, S_F2 at the peak force with the WARN and ERROR thresholds
    of ``config`` (a MonitorConfig); the alert level. WARN spans are yellow, ERROR red, on
    every panel.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    column = {name: table.column(name) for name in table.column_names}
    t = column['time_s'].to_numpy()
    t = t - (t[0] if t.size else 0.0)
    levels = np.array([Level[name].value for name in column['level'].to_pylist()], np.int8)
    in_band = np.array([bool(b) for b in column['band'].to_pylist()])
    fig, axes = plt.subplots(5, 1, sharex=True, figsize=(11, 11),
                             gridspec_kw={'height_ratios': (2, 2, 2, 2, 1)})
    speed, torque, kv, safety, level = axes
    speed.plot(t, column['speed_rad_s'].to_numpy() / RPM_TO_RAD_S, lw=0.7)
    speed.fill_between(t, 0, 1, where=in_band, step='post', color='tab:blue', alpha=0.12,
                       lw=0, transform=speed.get_xaxis_transform(), label='in a critical band')
    speed.set_ylabel('pinion speed [rpm]')
    torque.plot(t, column['torque_n_m'].to_numpy(), lw=0.7)
    torque.set_ylabel('pinion torque [N*m]')
    kv.plot(t, column['kv'].to_numpy(), lw=0.7)
    kv.set_ylabel('K_v [-]')
    for name, color in (('s_h', 'tab:green'), ('s_f1', 'tab:purple'), ('s_f2', 'tab:brown')):
        safety.plot(t, column[name].to_numpy(), lw=0.7, color=color, label=name.upper())
    for value, style, label in ((config.s_h_warn, ':', 'S_H WARN'),
                                (config.s_h_error, '-', 'S_H ERROR'),
                                (config.s_f_warn, ':', 'S_F WARN'),
                                (config.s_f_error, '-', 'S_F ERROR')):
        if value > 0.0:
            color = 'tab:green' if label.startswith('S_H') else 'tab:purple'
            safety.axhline(value, ls=style, lw=0.9, color=color, alpha=0.8, label=label)
    if np.isfinite(column['s_h'].to_numpy()).any():
        safety.set_yscale('log')
    safety.set_ylabel('S as judged [-] (cycles run)')
    safety.legend(loc='center right', fontsize='small', ncol=4)
    level.step(t, levels, where='post', lw=0.9, color='black')
    level.set_yticks([int(v) for v in Level], [v.name for v in Level])
    level.set_ylabel('level')
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for lv, color in ((Level.WARN, 'gold'), (Level.ERROR, 'red')):
            mask = levels == int(lv)
            if mask.any():
                ax.fill_between(t, 0, 1, where=mask, step='post', color=color, alpha=0.3,
                                lw=0, transform=ax.get_xaxis_transform(),
                                label=lv.name if ax is speed else None)
    speed.legend(loc='upper left', fontsize='small')
    speed.set_title(title)
    level.set_xlabel('bag time [s]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
