"""
One row of the fleet table per bag: who, when, how far, and what the monitor found.

Columns (SI units, times in seconds of bag time):

- ``file``, ``asset_id`` (the ``asset_id`` of the bag's MCAP metadata, else the name of its
  directory) and ``asset_source`` (``metadata`` or ``directory``); ``status`` (``ok`` or
  ``failed``) and ``error`` (the one-line reason of a failure, else empty);
- ``start_time`` (ISO 8601, UTC), ``start_s``, ``duration_s``, ``samples``;
- ``distance_m``: the vehicle distance, the integral of ``|w_p| r / i`` over the samples
  with a speed (r, i: rolling radius and axle ratio of
  ``hypoid_ros.analysis.drive_cycle.VehicleModel``); empty when no sample has one;
- ``kv_max`` and where: ``kv_max_time_s``, ``kv_max_speed_rad_s``, ``kv_max_torque_n_m``;
- ``band_m<mode>_h<harmonic>_s``: time in the raise band of each critical speed (as the
  summary of ``analyze`` counts it, hypoid_ros.analysis.summary);
- ``warnings`` and ``warnings_<state>``: WARN/ERROR spans, in total and by the state that
  raised them (``stress_warn``, ``stress_error``, ``force_amplitude``, ``kv_warn``,
  ``kv_error``, ``critical_band``, ``approaching_critical``, ``light_load``,
  ``contact_loss``; a span can carry several);
- ``separation_events`` and ``separation_s``: contact-loss spans and their total time;
- ``light_load_s`` and the invalid/stale/out-of-range/unpaired sample counts;
- with ``analyze --durability``: ``damage_<mode>`` and ``damage_kv1_<mode>``, the Miner
  sums with the dynamic mesh force and with K_v = 1, for each mode ``pitting_pinion``,
  ``pitting_wheel``, ``bending_pinion``, ``bending_wheel``; ``damage_per_km_<mode>`` and
  ``damage_kv1_per_km_<mode>`` over ``durability_km``, the distance of the pinion's
  revolutions (as ``durability`` reports them, hypoid_ros.cli.durability.file_durability);
- ``read_s``, ``core_s``: reading and monitor-core time of the analysis; ``task_s`` and
  ``task_cpu_s``: wall and CPU time of the whole task in its worker.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import datetime
import math
import os

from hypoid_ros.analysis.drive_cycle import VehicleModel
from hypoid_ros.analysis.summary import sample_durations

ASSET_KEY = 'asset_id'
WARNING_STATES = ('stress_warn', 'stress_error', 'force_amplitude', 'kv_warn', 'kv_error',
                  'critical_band', 'approaching_critical', 'light_load', 'contact_loss')


def _metadata(path: str, summary):
    """Yield the Metadata records of a bag (through ``summary``'s index when given)."""
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader
    with open(path, 'rb') as stream:
        if summary is None:
            yield from make_reader(stream).iter_metadata()
            return
        # What make_reader's iter_metadata does, without reading the summary again (a
        # large bag's chunk indexes take a second).
        for index in summary.metadata_indexes:
            stream.seek(index.offset)
            yield next(StreamReader(stream, skip_magic=True).records)


def asset_of(path: str, summary=None):
    """Return (asset id, source): the MCAP metadata's ``asset_id``, else the directory."""
    try:
        for record in _metadata(path, summary):
            if ASSET_KEY in getattr(record, 'metadata', {}):
                return record.metadata[ASSET_KEY], 'metadata'
    except Exception:  # any unreadable metadata: fall back to the directory
        pass
    directory = os.path.basename(os.path.dirname(os.path.abspath(path)))
    return directory, 'directory'


def band_column(band) -> str:
    """Column name of a critical speed's band time."""
    return f'band_m{band.mode_index}_h{band.harmonic}_s'


def _iso(t_s: float) -> str:
    if not math.isfinite(t_s):
        return ''
    stamp = datetime.datetime.fromtimestamp(t_s, tz=datetime.timezone.utc)
    return stamp.isoformat(timespec='milliseconds')


def distance_m(result, config, model: VehicleModel = VehicleModel()) -> float:
    """Vehicle distance [m] over the samples with a speed; NaN when none has one."""
    speed = result.speed_rad_s
    finite = speed == speed
    if not finite.any():
        return math.nan
    dt = sample_durations(result, config)
    wheel_m_s = abs(speed[finite]) * model.rolling_radius_m / model.axle_ratio
    return float((wheel_m_s * dt[finite]).sum())


def base_row(path: str, summary=None) -> dict:
    """Return the columns every row has, failed or not (``summary``: the bag's, if read)."""
    asset, source = asset_of(path, summary)
    return {'file': path, 'asset_id': asset, 'asset_source': source, 'status': 'ok',
            'error': ''}


def failed_row(path: str, error: str) -> dict:
    """Return the row of a bag whose analysis failed."""
    row = base_row(path)
    row.update(status='failed', error=error)
    return row


def fleet_row(report, config) -> dict:
    """Return the row of an analysed bag (``report``: hypoid_ros.analysis.job.FileReport)."""
    summary, result = report.summary, report.result
    row = base_row(report.path, report.mcap_summary)
    row.update(start_time=_iso(summary.start_s), start_s=summary.start_s,
               duration_s=summary.end_s - summary.start_s, samples=summary.samples,
               distance_m=distance_m(result, config))
    kv = summary.kv_max or (math.nan,) * 4
    row.update(kv_max=kv[0], kv_max_time_s=kv[1], kv_max_speed_rad_s=kv[2],
               kv_max_torque_n_m=kv[3])
    for band in summary.bands:
        row[band_column(band)] = band.seconds
    row['warnings'] = len(summary.warnings)
    for state in WARNING_STATES:
        row[f'warnings_{state}'] = sum(state in w.state for w in summary.warnings)
    row.update(separation_events=len(summary.contact_loss),
               separation_s=float(sum(i.end_s - i.start_s for i in summary.contact_loss)),
               light_load_s=summary.light_load_s, invalid_samples=summary.invalid_samples,
               stale_samples=summary.stale_samples,
               out_of_range_samples=summary.out_of_range_samples,
               unpaired_samples=summary.unpaired_samples,
               read_s=report.read_s, core_s=report.core_s)
    if report.durability is not None:
        row.update(damage_columns(report.durability))
    return row


def damage_columns(durability: dict) -> dict:
    """Return the damage columns of a durability_report result (NaN per km without one)."""
    from hypoid_ros.durability.damage import MODE_NAMES
    km = durability['distance_km']
    out = {'durability_km': km if km else math.nan}
    for key in ('damage', 'damage_kv1', 'damage_per_km', 'damage_kv1_per_km'):
        values = durability[key] or {}
        for mode in MODE_NAMES:
            out[f'{key}_{mode}'] = float(values.get(mode, math.nan))
    return out
