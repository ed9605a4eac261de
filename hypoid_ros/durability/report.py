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

"""
Offline durability outputs: LDD, rainflow matrix and damage as CSV (and Parquet) with plots.

:func:`durability_report` takes the per-sample arrays of an analysis, runs them through
the same :class:`Accumulator` as the live monitor (one chunk) and writes, for a stem S:

- ``S_ldd.csv``: flank, speed bin (rpm), torque bin (N*m), time (s), pinion revolutions;
- ``S_rainflow.csv``: torque range and mean bins (N*m), cycles (residue at half count);
- ``S_damage.csv``: per mode and flank the Miner sum with the dynamic force and with
  K_v = 1, and the share the dynamics add;
- ``S_damage_by_band.csv``: the same per critical band (``none`` outside every band);
- the same tables as ``.parquet`` when pyarrow is installed;
- ``S_ldd.png`` (revolutions per bin, drive and coast), ``S_damage_bands.png`` and
  ``S_damage_time.png`` (cumulative damage over time, dynamic and K_v = 1).
"""

import csv
import os

from hypoid_ros.durability.accumulator import Accumulator, FLANK_NAMES, NO_BAND
from hypoid_ros.durability.damage import MODE_NAMES


def _ldd_rows(acc):
    cfg = acc.config
    s_edges, q_edges = cfg.speed_edges_rpm, cfg.torque_edges_n_m
    for f, flank in enumerate(FLANK_NAMES):
        for i in range(len(s_edges) - 1):
            for j in range(len(q_edges) - 1):
                yield dict(flank=flank, speed_lo_rpm=s_edges[i], speed_hi_rpm=s_edges[i + 1],
                           torque_lo_n_m=q_edges[j], torque_hi_n_m=q_edges[j + 1],
                           time_s=float(acc.ldd_time_s[f, i, j]),
                           revolutions=float(acc.ldd_revolutions[f, i, j]))


def _rainflow_rows(acc):
    cfg = acc.config
    r_edges, m_edges = cfg.rainflow_range_edges_n_m, cfg.rainflow_mean_edges_n_m
    counts = acc.rainflow.cycles()
    for i in range(len(r_edges) - 1):
        for j in range(len(m_edges) - 1):
            if counts[i, j]:
                yield dict(range_lo_n_m=r_edges[i], range_hi_n_m=r_edges[i + 1],
                           mean_lo_n_m=m_edges[j], mean_hi_n_m=m_edges[j + 1],
                           cycles=float(counts[i, j]))


def _share(dynamic, static):
    return (dynamic - static) / dynamic if dynamic > 0.0 else 0.0


def _damage_rows(acc):
    for m, mode in enumerate(MODE_NAMES):
        for f, flank in enumerate(FLANK_NAMES + ('both',)):
            dyn = float(acc.damage_dynamic[m].sum() if f == 2 else acc.damage_dynamic[m, f])
            static = float(acc.damage_static[m].sum() if f == 2 else acc.damage_static[m, f])
            yield dict(mode=mode, flank=flank, damage_dynamic=dyn, damage_kv1=static,
                       dynamic_share=_share(dyn, static))


def _band_rows(acc, band_names):
    for band in sorted(acc.band_damage_dynamic):
        name = 'none' if band == NO_BAND else band_names[band]
        for m, mode in enumerate(MODE_NAMES):
            dyn = float(acc.band_damage_dynamic[band][m])
            static = float(acc.band_damage_static[band][m])
            yield dict(band=name, mode=mode, damage_dynamic=dyn, damage_kv1=static,
                       dynamic_share=_share(dyn, static))


def _write_table(path_stem, rows, columns, parquet):
    rows = list(rows)
    with open(path_stem + '.csv', 'w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=columns)
        writer.writeheader()
        writer.writerows({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()}
                         for r in rows)
    written = [path_stem + '.csv']
    if parquet is not None:
        pa, pq = parquet
        table = pa.table({c: [r[c] for r in rows] for c in columns})
        pq.write_table(table, path_stem + '.parquet')
        written.append(path_stem + '.parquet')
    return written


def _pyarrow():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    return pa, pq


def durability_report(output_dir, stem, model, config, time_s, speed_rad_s, torque_n_m,
                      peak_force_n, band=None, band_names=(), km_per_revolution=None,
                      plots=True):
    """
    Accumulate the samples and write the durability tables and plots.

    :param model: :class:`~hypoid_ros.durability.damage.DamageModel`; :param config:
        :class:`~hypoid_ros.durability.config.DurabilityConfig`.
    :param time_s, speed_rad_s, torque_n_m, peak_force_n: per-sample arrays (s, rad/s,
        N*m, N; peak force NaN where the surface gives none).
    :param band: critical band index per sample (-1 none), names in ``band_names``.
    :param km_per_revolution: distance per pinion revolution (km), for damage per km
        (None: not a vehicle).
    :returns: dict with ``accumulator``, ``files``, ``damage`` and ``damage_kv1`` (per mode),
        ``damage_per_km`` and ``damage_kv1_per_km`` (None without a distance).
    """
    os.makedirs(output_dir, exist_ok=True)
    acc = Accumulator(model, config)
    iv = acc.update(time_s, speed_rad_s, torque_n_m, peak_force_n, band)
    base = os.path.join(output_dir, stem)
    parquet = _pyarrow()
    files = []
    files += _write_table(base + '_ldd', _ldd_rows(acc), (
        'flank', 'speed_lo_rpm', 'speed_hi_rpm', 'torque_lo_n_m', 'torque_hi_n_m', 'time_s',
        'revolutions'), parquet)
    files += _write_table(base + '_rainflow', _rainflow_rows(acc), (
        'range_lo_n_m', 'range_hi_n_m', 'mean_lo_n_m', 'mean_hi_n_m', 'cycles'), parquet)
    damage_columns = ('mode', 'flank', 'damage_dynamic', 'damage_kv1', 'dynamic_share')
    files += _write_table(base + '_damage', _damage_rows(acc), damage_columns, parquet)
    files += _write_table(base + '_damage_by_band', _band_rows(acc, band_names),
                          ('band',) + damage_columns[:1] + damage_columns[2:], parquet)
    if plots:
        from hypoid_ros.durability import plots as durability_plots
        files += durability_plots.write_all(base, acc, iv, band_names)
    dyn, static = acc.damage(True), acc.damage(False)
    per_km = per_km_kv1 = distance_km = None
    if km_per_revolution:
        distance_km = acc.totals['revolutions'] * km_per_revolution
    if distance_km:
        per_km = {k: v / distance_km for k, v in dyn.items()}
        per_km_kv1 = {k: v / distance_km for k, v in static.items()}
    return dict(accumulator=acc, files=files, damage=dyn, damage_kv1=static,
                damage_per_km=per_km, damage_kv1_per_km=per_km_kv1, distance_km=distance_km)
