"""
Offline durability outputs: LDD, rainflow matrix and damage as CSV (and Parquet) with plots.

:func:`durability_report` takes the per-sample arrays of an analysis, runs them through
the same :class:`Accumulator` as the live monitor (one chunk) and writes, for a stem S:

- ``S_ldd.csv``: flank, speed bin (rpm), torque bin (N*m), time (s), pinion revolutions,
  and whether the row is the overflow above the last torque edge (up to the largest
  torque seen in it);
- ``S_rainflow.csv``: torque range and mean bins (N*m), cycles (residue at half count);
- ``S_damage.csv``: per mode and flank the Miner sum with the dynamic force and with
  K_v = 1, and the share the dynamics add;
- ``S_damage_by_band.csv``: the same per critical band (``none`` outside every band);
- the same tables as ``.parquet`` when pyarrow is installed;
- ``S_ldd.png`` (revolutions per bin, drive and coast), ``S_damage_bands.png`` and
  ``S_damage_time.png`` (cumulative damage over time, dynamic and K_v = 1).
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

from hypoid_ros.durability.accumulator import Accumulator, FLANK_NAMES, NO_BAND
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.duty_life import duty_lives, reading_models
import numpy as np

LDD_COLUMNS = ('flank', 'speed_lo_rpm', 'speed_hi_rpm', 'torque_lo_n_m', 'torque_hi_n_m',
               'time_s', 'revolutions', 'overflow')


def torque_overflow(config, iv, torque_n_m):
    """
    Return the LDD's share above the last torque edge, per (flank, speed bin).

    The accumulator's last torque bin is open (it holds every larger torque, so the LDD
    sums are the totals); this splits it: ``(time_s, revolutions, largest |T| N*m)``
    arrays [flank, speed bin] of the counted intervals whose |T| exceeds the last edge
    (largest |T| 0 where none does). ``torque_n_m``: the samples' torques (interval k
    holds sample k's).
    """
    shape = (len(FLANK_NAMES), len(config.speed_edges_rpm) - 1)
    torque = np.abs(np.asarray(torque_n_m, dtype=float)[:iv.duration_s.size])
    over = (iv.duration_s > 0.0) & (torque > config.torque_edges_n_m[-1])
    cell = np.ravel_multi_index((iv.flank[over], iv.speed_bin[over]), shape)
    size = shape[0] * shape[1]
    largest = np.zeros(size)
    np.maximum.at(largest, cell, torque[over])
    return (np.bincount(cell, iv.duration_s[over], size).reshape(shape),
            np.bincount(cell, iv.revolutions[over], size).reshape(shape),
            largest.reshape(shape))


def _ldd_rows(acc, overflow):
    cfg = acc.config
    s_edges, q_edges = cfg.speed_edges_rpm, cfg.torque_edges_n_m
    over_time, over_revs, largest = overflow
    top = len(q_edges) - 2
    for f, flank in enumerate(FLANK_NAMES):
        for i in range(len(s_edges) - 1):
            row = dict(flank=flank, speed_lo_rpm=s_edges[i], speed_hi_rpm=s_edges[i + 1])
            for j in range(len(q_edges) - 1):
                time_s = float(acc.ldd_time_s[f, i, j])
                revs = float(acc.ldd_revolutions[f, i, j])
                if j == top:
                    time_s -= float(over_time[f, i])
                    revs -= float(over_revs[f, i])
                yield dict(row, torque_lo_n_m=q_edges[j], torque_hi_n_m=q_edges[j + 1],
                           time_s=time_s, revolutions=revs, overflow=False)
            if over_time[f, i] > 0.0 or over_revs[f, i] > 0.0:
                yield dict(row, torque_lo_n_m=q_edges[-1],
                           torque_hi_n_m=float(largest[f, i]),
                           time_s=float(over_time[f, i]),
                           revolutions=float(over_revs[f, i]), overflow=True)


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
                      plots=True, above_speed_range=None):
    """
    Accumulate the samples and write the durability tables and plots.

    :param model: :class:`~hypoid_ros.durability.damage.DamageModel`; :param config:
        :class:`~hypoid_ros.durability.config.DurabilityConfig`.
    :param time_s, speed_rad_s, torque_n_m, peak_force_n: per-sample arrays (s, rad/s,
        N*m, N; peak force NaN where the surface gives none).
    :param band: critical band index per sample (-1 none), names in ``band_names``.
    :param km_per_revolution: distance per pinion revolution (km), for damage per km
        (None: not a vehicle).
    :param above_speed_range: mask of the samples above the surface's speed range, whose
        peak force is the bound of :mod:`hypoid_ros.durability.speed_bound` (None: none).
    :returns: dict with ``accumulator``, ``files``, ``damage`` and ``damage_kv1`` (per mode),
        ``damage_per_km`` and ``damage_kv1_per_km`` (None without a distance),
        ``distance_km``, ``lives`` (:func:`~hypoid_ros.durability.duty_life.duty_lives`),
        ``above_speed_range`` (samples, running time s, and the damage per mode done
        there, dynamic) and ``torque_overflow`` (time s, revolutions and the largest |T|
        above the last torque edge).
    """
    os.makedirs(output_dir, exist_ok=True)
    acc = Accumulator(model, config)
    iv = acc.update(time_s, speed_rad_s, torque_n_m, peak_force_n, band)
    base = os.path.join(output_dir, stem)
    parquet = _pyarrow()
    files = []
    overflow = torque_overflow(config, iv, torque_n_m) if iv is not None else tuple(
        np.zeros((len(FLANK_NAMES), len(config.speed_edges_rpm) - 1)) for _ in range(3))
    files += _write_table(base + '_ldd', _ldd_rows(acc, overflow), LDD_COLUMNS, parquet)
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
    lives = None
    if iv is not None:
        lives = duty_lives(reading_models(model.data), iv, distance_km,
                           acc.totals['time_s'] / 3600.0)
    return dict(accumulator=acc, files=files, damage=dyn, damage_kv1=static,
                damage_per_km=per_km, damage_kv1_per_km=per_km_kv1, distance_km=distance_km,
                lives=lives, above_speed_range=_above_range(iv, above_speed_range),
                torque_overflow=dict(time_s=float(overflow[0].sum()),
                                     revolutions=float(overflow[1].sum()),
                                     largest_n_m=float(overflow[2].max(initial=0.0))))


def _above_range(iv, above):
    """Return the samples above the speed range, their running time and damage."""
    samples = 0 if above is None else int(np.count_nonzero(above))
    time_s, damage = 0.0, dict.fromkeys(MODE_NAMES, 0.0)
    if samples and iv is not None:
        held = np.asarray(above, dtype=bool)[:iv.duration_s.size]
        time_s = float(iv.duration_s[held].sum())
        damage = dict(zip(MODE_NAMES, iv.damage_dynamic[held].sum(axis=0).tolist()))
    return dict(samples=samples, time_s=time_s, damage=damage)
