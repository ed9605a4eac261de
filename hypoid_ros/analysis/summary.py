"""
Summary of an offline analysis: warning spans, time in resonance bands, maximum K_v.

With the gear pair's rating (a ToothSafety) also the smallest safety factors S_H, S_F1, S_F2
as the monitor judged them (the configured statistic's force, the load cycles run,
docs/rating.md section 14) and where, and ISO 10300-1 Method B's K_v beside the model's: at
the speed of the model's K_v maximum and over the bag's speed range, both for the torque of
that maximum (docs/rating.md section 13).

Works on the per-sample arrays of :class:`~hypoid_ros.analysis.offline.AnalysisResult`;
``format_summary`` gives the text the ``analyze`` command prints.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import math
from typing import List, Optional, Tuple

from hypoid_ros.analysis.band_risk import band_risk, flank_torques, margin_order
from hypoid_ros.analysis.offline import AnalysisResult
from hypoid_ros.common.conventions import flank_code, LOADED_FLANKS, RPM_TO_RAD_S
from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.conditions import band_half_width
from hypoid_ros.monitor.config import MonitorConfig
import numpy as np


@dataclass(frozen=True)
class Interval:
    """A span of one monitor state (bag time, seconds)."""

    start_s: float
    end_s: float
    level: Level
    state: Tuple[str, ...]
    message: str


@dataclass(frozen=True)
class BandTime:
    """Time the pinion speed spent inside the (raise) band of one critical speed."""

    speed_rad_s: float
    mode_label: str
    mode_index: int
    harmonic: int
    # Whether the bag's torques on the band's flank breach a WARN threshold there
    # (hypoid_ros.analysis.band_risk), the smallest margin over them and its torque.
    dangerous: bool
    seconds: float
    margin: Optional[float] = None
    margin_torque_n_m: Optional[float] = None


@dataclass(frozen=True)
class Summary:
    """What an analysis found, in numbers."""

    start_s: float
    end_s: float
    samples: int
    paired: int
    bands: List[BandTime]
    # The largest K_v where the mesh is loaded (a torque above separation): K_v, time,
    # speed, torque; below it K_v is a ratio of small forces, reported apart (kv_max_light).
    kv_max: Optional[Tuple[float, float, float, float]]
    warnings: List[Interval]
    contact_loss: List[Interval]
    light_load_s: float
    invalid_samples: int
    stale_samples: int
    out_of_range_samples: int
    unpaired_samples: int
    invalid_speed_messages: int
    invalid_torque_messages: int
    # Samples whose torque lay beyond the surface's range: K_v and forces are bounds.
    beyond_range_samples: int = 0
    # Smallest S_H, S_F1, S_F2 each with (value, time, speed, torque); empty without rating.
    safety_min: Tuple[Tuple[str, Tuple[float, float, float, float]], ...] = ()
    # ISO 10300-1 Method B (solid blanks) K_v for the torque of the model's K_v maximum:
    # (K_v at that speed, smallest and largest over the bag's speeds, torque); None without
    # rating or K_v maximum.
    iso_kv: Optional[Tuple[float, float, float, float]] = None
    kv_max_light: Optional[Tuple[float, float, float, float]] = None


def sample_durations(result: AnalysisResult, config: MonitorConfig) -> np.ndarray:
    """Time each sample stands for: up to the next one (gaps beyond the timeout count 0)."""
    t = result.t_s
    if t.size == 0:
        return np.zeros(0)
    dt = np.diff(t, append=t[-1])
    dt[dt > config.input_timeout_s] = 0.0
    return dt


def _runs(mask: np.ndarray):
    """(first, last) index pairs of the runs of True in ``mask``."""
    if mask.size == 0:
        return []
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1).tolist(),
                    (np.flatnonzero(edges == -1) - 1).tolist()))


def _safety_min(result: AnalysisResult):
    """Smallest S_H, S_F1, S_F2 over the judged samples, each with where it is."""
    s = result.safety
    if s is None or not np.isfinite(s).any():
        return ()
    out = []
    for j, name in enumerate(('S_H', 'S_F1', 'S_F2')):
        k = int(np.nanargmin(s[:, j]))
        out.append((name, (float(s[k, j]), float(result.t_s[k]),
                           float(result.speed_rad_s[k]), float(result.torque_n_m[k]))))
    return tuple(out)


def iso_method_b_kv(data, speeds_rad_s: np.ndarray, at_rad_s: float, torque_n_m: float):
    """
    ISO 10300-1 Method B K_v (solid blanks, docs/rating.md section 4) for one torque [N*m].

    Returns (K_v at |at_rad_s|, smallest and largest over |speeds_rad_s|, the torque).
    """
    from hypoid_ros.rating.speed_curves import ISO_B_SOLID, kv_over_speed
    speeds = np.abs(np.asarray(speeds_rad_s, dtype=float))
    rpm = np.concatenate([[abs(at_rad_s)], speeds[np.isfinite(speeds)]]) / RPM_TO_RAD_S
    kv = kv_over_speed(data, rpm, torque_n_m)[ISO_B_SOLID]
    return float(kv[0]), float(kv.min()), float(kv.max()), float(torque_n_m)


def summarize(result: AnalysisResult, surface, config: MonitorConfig,
              safety=None) -> Summary:
    """
    Time in each band, the K_v maximum, warning and contact-loss spans, and counts.

    ``safety``: the ToothSafety the analysis ran with (its rating data give ISO's K_v).
    """
    t = result.t_s
    n = len(result)
    start = float(t[0]) if n else math.nan
    end = float(t[-1]) if n else math.nan
    dt = sample_durations(result, config)
    speed_abs = np.abs(result.speed_rad_s)
    # The core's index: the critical speeds with their band figures (what makes them
    # dangerous), judged by the core's limits.
    index = result.core.index
    loads = flank_torques(result.speed_rad_s, result.torque_n_m)
    bands = []
    for c in index.criticals:
        hw = band_half_width(c, index.zeta, config.band_set_zeta_multiple)
        with np.errstate(invalid='ignore'):
            inside = (speed_abs >= c.speed_rad_s - hw) & (speed_abs <= c.speed_rad_s + hw)
        dangerous, margin, at = band_risk(c, loads, result.core, safety)
        bands.append(BandTime(c.speed_rad_s, c.mode_label, c.mode_index, c.harmonic,
                              dangerous, float(dt[inside].sum()), margin, at))
    above = _above_separation(result, surface)
    kv_max = _kv_max(result, above & ~result.has_state('light_load'))
    kv_max_light = _kv_max(result, ~above)
    changes = [w for w in result.warnings if not w.periodic]
    warnings = []
    for i, w in enumerate(changes):
        if w.level in (Level.WARN, Level.ERROR):
            stop = changes[i + 1].t_s if i + 1 < len(changes) else end
            warnings.append(Interval(w.t_s, stop, w.level, w.state, w.message))
    contact = []
    loss = result.has_state('contact_loss')
    for a, b in _runs(loss):
        stop = float(t[b + 1]) if b + 1 < n else end
        message = next((w.message for w in changes if w.t_s == t[a]), '')
        contact.append(Interval(float(t[a]), stop, Level.ERROR, result.state(a), message))
    pairing = result.core.pairing
    iso_kv = None
    if safety is not None and kv_max is not None and kv_max[3] != 0.0:
        iso_kv = iso_method_b_kv(safety.data, result.speed_rad_s, kv_max[2], kv_max[3])
    return Summary(
        start_s=start, end_s=end, samples=n, paired=int(np.isfinite(result.speed_rad_s).sum()),
        bands=bands, kv_max=kv_max, warnings=warnings, contact_loss=contact,
        light_load_s=float(dt[result.has_state('light_load')].sum()),
        invalid_samples=int(result.has_state('invalid_input').sum()),
        stale_samples=int((result.has_state('stale') | result.has_state('no_input')).sum()),
        out_of_range_samples=int(result.has_state('out_of_range').sum()),
        unpaired_samples=int(result.core.unpaired),
        invalid_speed_messages=int(pairing.speed.invalid_count),
        invalid_torque_messages=int(pairing.torque.invalid_count),
        beyond_range_samples=int(result.has_state('beyond_range_bound').sum()),
        safety_min=_safety_min(result), iso_kv=iso_kv, kv_max_light=kv_max_light)


def _above_separation(result: AnalysisResult, surface) -> np.ndarray:
    """
    Return the samples whose torque is above separation on their flank (the mesh loaded).

    Above separation: beyond the largest torque at which the teeth separate at any speed of
    the flank (the surface's linear contact-loss torque); below it K_v is a ratio of small
    forces. A surface without tables (a test double): above the light-load state.
    """
    tables = getattr(surface, 'tables', None)
    if not tables:
        return ~result.has_state('light_load')
    code = flank_code(np.nan_to_num(result.speed_rad_s), np.nan_to_num(result.torque_n_m))
    above = np.zeros(len(result), bool)
    for flank, wanted in LOADED_FLANKS:
        separation = float(np.max(tables[flank].separation_torque_n_m))
        above |= (code == wanted) & (np.abs(result.torque_n_m) > separation)
    return above


def _kv_max(result: AnalysisResult, mask: np.ndarray):
    """(K_v, time, speed, torque) of the largest K_v among ``mask``'s samples, or None."""
    kv = np.where(mask, result.kv, np.nan)
    if not np.isfinite(kv).any():
        return None
    k = int(np.nanargmax(kv))
    return (float(kv[k]), float(result.t_s[k]), float(result.speed_rad_s[k]),
            float(result.torque_n_m[k]))


def _clock(t_s: float, start_s: float) -> str:
    import datetime
    stamp = datetime.datetime.fromtimestamp(t_s, tz=datetime.timezone.utc)
    return f'{t_s - start_s:10.3f} s ({stamp.isoformat(timespec="milliseconds")})'


# Bands the printed summary lists at most, unless all are asked for.
LISTED_BANDS = 15


def listed_bands(summary: Summary, all_bands: bool = False) -> List[BandTime]:
    """Return the bands the bag visited or could breach (all: every band), by margin."""
    bands = summary.bands if all_bands else [b for b in summary.bands
                                             if b.seconds > 0.0 or b.dangerous]
    ranked = sorted(bands, key=lambda b: (not b.dangerous, margin_order(b.margin),
                                          b.speed_rad_s))
    return ranked if all_bands else ranked[:LISTED_BANDS]


def _band_line(b: BandTime) -> str:
    margin = ('' if b.margin is None else
              f', margin {b.margin:.3f} at {b.margin_torque_n_m:.1f} N*m')
    return (f'  {"*" if b.dangerous else " "} {b.speed_rad_s:9.2f} rad/s '
            f'{b.speed_rad_s / RPM_TO_RAD_S:8.1f} rpm  mode {b.mode_index + 1} '
            f'"{b.mode_label}" harmonic {b.harmonic}: {b.seconds:.2f} s{margin}')


def format_summary(summary: Summary, title: str = '', all_bands: bool = False) -> str:
    """Plain-text report of a Summary (``all_bands``: list every critical band)."""
    s = summary
    lines = []
    if title:
        lines.append(title)
    if not s.samples:
        lines.append('no samples')
        return '\n'.join(lines)
    lines.append(f'samples: {s.samples} ({s.paired} paired), bag time {s.end_s - s.start_s:.3f} '
                 f's from {_clock(s.start_s, s.start_s).split("(")[1][:-1]}')
    shown = listed_bands(s, all_bands)
    visited = sum(b.seconds > 0.0 for b in s.bands)
    breached = sum(b.dangerous for b in s.bands)
    lines.append(f'time in resonance bands (raise band): {visited} of {len(s.bands)} visited, '
                 f"{breached} * dangerous at the bag's torques (a WARN breach predicted); "
                 f'{len(shown)} listed, smallest margin first'
                 + ('' if all_bands else ' (--all-bands: every band)') + ':')
    lines.extend(_band_line(b) for b in shown)
    for label, peak in (('maximum K_v (mesh loaded)', s.kv_max),
                        ('maximum K_v below separation (light load)', s.kv_max_light)):
        if peak is None:
            lines.append(f'{label}: none defined')
            continue
        kv, t, w, q = peak
        lines.append(f'{label}: {kv:.4f} at {_clock(t, s.start_s)}, speed {w:.2f} rad/s '
                     f'({w / RPM_TO_RAD_S:.1f} rpm), torque {q:.2f} N*m')
    if s.iso_kv is not None:
        at, lo, hi, q = s.iso_kv
        lines.append(f'ISO 10300-1 Method B K_v at {q:.2f} N*m: {at:.4f} at the speed of the '
                     f"maximum, {lo:.4f} to {hi:.4f} over the bag's speeds")
    for name, (value, t, w, q) in s.safety_min:
        lines.append(f'minimum {name}: {value:.3f} at {_clock(t, s.start_s)}, speed {w:.2f} '
                     f'rad/s ({w / RPM_TO_RAD_S:.1f} rpm), torque {q:.2f} N*m')
    lines.append(f'warnings: {len(s.warnings)}')
    for i in s.warnings:
        lines.append(f'  {i.level.name:5} {_clock(i.start_s, s.start_s)} to '
                     f'{i.end_s - s.start_s:.3f} s ({i.end_s - i.start_s:.3f} s): {i.message}')
    lines.append(f'contact-loss events: {len(s.contact_loss)}')
    for i in s.contact_loss:
        lines.append(f'  {_clock(i.start_s, s.start_s)} to {i.end_s - s.start_s:.3f} s '
                     f'({i.end_s - i.start_s:.3f} s)')
    lines.append(f'light load: {s.light_load_s:.2f} s')
    lines.append(f'samples invalid: {s.invalid_samples}, stale or no input: {s.stale_samples}, '
                 f'out of range: {s.out_of_range_samples}, unpaired: {s.unpaired_samples}')
    lines.append(f'beyond the torque range (K_v and forces are bounds): '
                 f'{s.beyond_range_samples}')
    lines.append(f'invalid messages: speed {s.invalid_speed_messages}, torque '
                 f'{s.invalid_torque_messages}')
    return '\n'.join(lines)
