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

"""The per-sample table of an offline analysis as CSV and Parquet, and its plot as PNG."""

import csv

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.levels import Level

CSV_COLUMNS = ('time_s', 'speed_rad_s', 'torque_n_m', 'kv', 'peak_force_n', 'level', 'state')


def _num(x: float) -> str:
    return '' if x != x else repr(float(x))


def write_csv(path: str, result) -> None:
    """One row per output sample; empty cells where a value is not defined."""
    names = {int(v): Level(v).name for v in Level}
    state_text = [','.join(s) for s in result.states]
    with open(path, 'w', newline='', encoding='utf-8') as stream:
        writer = csv.writer(stream)
        writer.writerow(CSV_COLUMNS)
        writer.writerows(
            (repr(t), _num(w), _num(q), _num(k), _num(f), names[lv], state_text[si])
            for t, w, q, k, f, lv, si in zip(
                result.t_s.tolist(), result.speed_rad_s.tolist(), result.torque_n_m.tolist(),
                result.kv.tolist(), result.peak_force_n.tolist(), result.level.tolist(),
                result.state_index.tolist()))


def write_plot(path: str, result, title: str) -> None:
    """Speed [rpm], torque [N*m] and K_v over time; WARN spans yellow, ERROR red."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t = result.t_s - (result.t_s[0] if len(result) else 0.0)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(11, 7.5))
    series = ((result.speed_rad_s / RPM_TO_RAD_S, 'pinion speed [rpm]'),
              (result.torque_n_m, 'pinion torque [N*m]'),
              (result.kv, 'K_v [-]'))
    for ax, (y, label) in zip(axes, series):
        ax.plot(t, y, lw=0.7, color='tab:blue')
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        for level, color in ((Level.WARN, 'gold'), (Level.ERROR, 'red')):
            mask = result.level == int(level)
            if mask.any():
                ax.fill_between(t, 0, 1, where=mask, step='post', color=color, alpha=0.3,
                                lw=0, transform=ax.get_xaxis_transform(),
                                label=level.name)
    axes[0].set_title(title)
    handles, labels = axes[2].get_legend_handles_labels()
    if handles:
        axes[2].legend(loc='upper right')
    axes[-1].set_xlabel('bag time [s]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_parquet(path: str, result) -> None:
    """Write the per-sample table of write_csv, typed (NaN where a value is undefined)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    names = {int(v): Level(v).name for v in Level}
    state_text = [','.join(s) for s in result.states]
    table = pa.table({
        'time_s': result.t_s, 'speed_rad_s': result.speed_rad_s,
        'torque_n_m': result.torque_n_m, 'kv': result.kv, 'peak_force_n': result.peak_force_n,
        'level': pa.array([names[v] for v in result.level.tolist()]).dictionary_encode(),
        'state': pa.array([state_text[i] for i in result.state_index.tolist()]
                          ).dictionary_encode()})
    pq.write_table(table, path)
