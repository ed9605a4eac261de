"""
The load spectrum and damage sums of a sample stream, docs/durability.md sections 1-5.

One definition serves the live monitor and the offline analysis: sample k's values hold
from its time t_k to the next sample's t_{k+1} (zero-order hold of the earlier sample),
so the interval is known when the later sample arrives. :meth:`Accumulator.update` takes
a chunk of any length (1 for the live node, the whole bag offline) and keeps the last
sample, so any split of a stream into chunks gives the same sums; :func:`intervals` is
the per-interval arithmetic both use.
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

from hypoid_ros.common.conventions import CODE_COAST, flank_code, RAD_S_TO_RPM
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.rainflow_count import RainflowCounter
import numpy as np

FLANK_NAMES = ('drive', 'coast')
NO_BAND = -1
# Band indices a restored state may hold without a surface to say how many there are: far
# more critical speeds than any surface lists (the bundled one has 58).
MAX_BANDS = 4096


@dataclass
class Intervals:
    """Per-interval contributions (interval k runs from sample k to sample k + 1)."""

    end_time_s: np.ndarray
    duration_s: np.ndarray       # counted running time (0 for gaps and invalid samples)
    gap_s: np.ndarray
    invalid_s: np.ndarray
    uncovered_s: np.ndarray      # counted in the LDD, without a dynamic force for damage
    revolutions: np.ndarray
    flank: np.ndarray            # 0 drive, 1 coast
    speed_bin: np.ndarray
    torque_bin: np.ndarray
    band: np.ndarray
    damage_dynamic: np.ndarray   # [interval, mode]
    damage_static: np.ndarray    # [interval, mode]
    # Tooth load cycles [interval, mode] and the pinion tangential forces F_mt1 (N), dynamic
    # and with K_v = 1, the damage was evaluated at (0 where an interval adds none).
    cycles: np.ndarray
    force_dynamic_n: np.ndarray
    force_static_n: np.ndarray


def _bin(edges, values):
    return np.clip(np.searchsorted(edges, values, side='right') - 1, 0, edges.size - 2)


def _coast(speed, torque):
    """Coast flank: power from gear to pinion (conventions.flank_code)."""
    return flank_code(speed, torque) == CODE_COAST


def intervals(model, config, t, speed, torque, peak_force, band):
    """
    Return the :class:`Intervals` between consecutive samples of the arrays.

    :param model: :class:`hypoid_ros.durability.damage.DamageModel`.
    :param t: times (s); speed: pinion speed (rad/s); torque: pinion torque (N*m), on the
        drive flank when of the speed's sign (as the surface reads it); peak_force: the
        dynamic peak normal mesh force of the sample (N, NaN where undefined); band:
        critical band index per sample (-1 none).
    """
    t0, t1 = t[:-1], t[1:]
    dt = t1 - t0
    w, q, f = speed[:-1], torque[:-1], peak_force[:-1]
    valid = np.isfinite(w) & np.isfinite(q)
    forward = np.isfinite(dt) & (dt > 0.0)
    gap = forward & (dt > config.max_gap_s)
    counted = forward & ~gap & valid
    duration = np.where(counted, dt, 0.0)
    # Speed and torque where valid, else 0 (they count in no bin of time).
    w_valid, q_valid = np.where(valid, w, 0.0), np.where(valid, q, 0.0)
    w_abs, q_abs = np.abs(w_valid), np.abs(q_valid)
    revolutions = np.where(counted, w_abs, 0.0) * duration / (2.0 * math.pi)
    with_force = counted & np.isfinite(f)
    # An interval without revolutions or without a dynamic force adds no damage. Its cycles
    # and its force are set to 0 (1 / N_f <= 1 is finite, and 0 at zero force), so all
    # intervals are evaluated alike: a gather of the others costs more than a few values.
    turning = with_force & (revolutions > 0.0)
    cycles = np.where(turning, revolutions, 0.0)[:, None] * np.asarray(
        model.cycles_per_revolution)[None, :]
    # One evaluation for both forces: its cost is mostly per call on short chunks.
    k = cycles.shape[0]
    forces = np.concatenate([np.where(turning, f, 0.0) * model.tangential_per_normal,
                             np.where(turning, q_abs, 0.0) * model.tangential_per_torque])
    per_cycle = model.damage_per_cycle(forces)
    dyn, static = cycles * per_cycle[:k], cycles * per_cycle[k:]
    return Intervals(
        end_time_s=t1, duration_s=duration, gap_s=np.where(gap, dt, 0.0),
        invalid_s=np.where(forward & ~gap & ~valid, dt, 0.0),
        uncovered_s=np.where(counted & ~with_force, dt, 0.0), revolutions=revolutions,
        flank=_coast(w_valid, q_valid).astype(np.int64),
        speed_bin=_bin(np.asarray(config.speed_edges_rpm), w_abs * RAD_S_TO_RPM),
        torque_bin=_bin(np.asarray(config.torque_edges_n_m), q_abs),
        band=np.asarray(band[:-1], dtype=np.int64), damage_dynamic=dyn, damage_static=static,
        cycles=cycles, force_dynamic_n=forces[:k], force_static_n=forces[k:])


class Accumulator:
    """
    Cumulative load spectrum, rainflow counts and damage of one asset.

    :param model: the damage model; :param config: :class:`DurabilityConfig`.
    """

    def __init__(self, model, config):
        self.model, self.config = model, config
        shape = (2, len(config.speed_edges_rpm) - 1, len(config.torque_edges_n_m) - 1)
        self.ldd_time_s = np.zeros(shape)
        self.ldd_revolutions = np.zeros(shape)
        self.damage_dynamic = np.zeros((len(MODE_NAMES), 2))    # [mode, flank]
        self.damage_static = np.zeros((len(MODE_NAMES), 2))
        # Damage per band: [dynamic / K_v = 1, band - NO_BAND, mode], and which bands have
        # had an interval (those the band_damage_* dicts list).
        self._band_damage = np.zeros((2, 0, len(MODE_NAMES)))
        self._band_seen = np.zeros(0, dtype=bool)
        self.rainflow = RainflowCounter(config.rainflow_range_edges_n_m,
                                        config.rainflow_mean_edges_n_m)
        self.totals = dict(samples=0, time_s=0.0, gap_s=0.0, invalid_s=0.0, uncovered_s=0.0,
                           revolutions=0.0)
        self.last = None            # (t, speed, torque, peak_force, band) of the last sample

    def update(self, t, speed, torque, peak_force, band=None):
        """
        Add a chunk of samples (arrays of equal length, time order); return its Intervals.

        The interval from the previous chunk's last sample to this chunk's first is added
        too. ``band`` defaults to no band.
        """
        arrays = [np.atleast_1d(np.asarray(a, dtype=float))
                  for a in (t, speed, torque, peak_force)]
        n = arrays[0].size
        if band is None:
            band = np.full(n, NO_BAND)
        band = np.atleast_1d(np.asarray(band, dtype=np.int64))
        if n == 0:
            return None
        if self.last is not None:
            arrays = [np.concatenate([[v], a]) for v, a in zip(self.last[:4], arrays)]
            band = np.concatenate([[self.last[4]], band])
        self.totals['samples'] += n
        finite_torque = arrays[2][np.isfinite(arrays[2])]
        if self.last is not None and np.isfinite(self.last[2]):
            finite_torque = finite_torque[1:]
        self.rainflow.update(finite_torque)
        self.last = tuple(float(a[-1]) for a in arrays) + (int(band[-1]),)
        if arrays[0].size < 2:
            return None
        iv = intervals(self.model, self.config, *arrays, band)
        self._add(iv)
        return iv

    def _add(self, iv):
        shape = self.ldd_time_s.shape
        flat = np.ravel_multi_index((iv.flank, iv.speed_bin, iv.torque_bin), shape)
        size = self.ldd_time_s.size
        self.ldd_time_s += np.bincount(flat, iv.duration_s, size).reshape(shape)
        self.ldd_revolutions += np.bincount(flat, iv.revolutions, size).reshape(shape)
        # Band indices are small integers from NO_BAND (-1) up: bins of band + 1. Each
        # damage matrix is summed in one bincount over (flank, band, mode) cells.
        codes = iv.band - NO_BAND
        n_codes = max(int(codes.max()) + 1 if codes.size else 1, self._band_seen.size)
        modes = len(MODE_NAMES)
        cell = ((iv.flank * n_codes + codes) * modes)[:, None] + np.arange(modes)
        self._grow_bands(n_codes)
        for which, (sums, values) in enumerate(((self.damage_dynamic, iv.damage_dynamic),
                                                (self.damage_static, iv.damage_static))):
            cells = np.bincount(cell.ravel(), values.ravel(), 2 * n_codes * modes).reshape(
                2, n_codes, modes)
            sums += cells.sum(axis=1).T
            self._band_damage[which] += cells.sum(axis=0)
        self._band_seen |= np.bincount(codes, minlength=n_codes) > 0
        for key, values in (('time_s', iv.duration_s), ('gap_s', iv.gap_s),
                            ('invalid_s', iv.invalid_s), ('uncovered_s', iv.uncovered_s),
                            ('revolutions', iv.revolutions)):
            self.totals[key] += float(values.sum())

    def _grow_bands(self, n_codes):
        """Make room in the band sums for band codes below ``n_codes``."""
        more = n_codes - self._band_seen.size
        if more > 0:
            self._band_damage = np.concatenate(
                [self._band_damage, np.zeros((2, more, len(MODE_NAMES)))], axis=1)
            self._band_seen = np.concatenate([self._band_seen, np.zeros(more, dtype=bool)])

    def _bands(self, which):
        """Return {band: damage per mode} of the bands that have had an interval."""
        return {code + NO_BAND: self._band_damage[which, code].copy()
                for code in np.flatnonzero(self._band_seen).tolist()}

    @property
    def band_damage_dynamic(self):
        """Dynamic damage per band: {band index (NO_BAND: none): [mode]}."""
        return self._bands(0)

    @property
    def band_damage_static(self):
        """Damage with K_v = 1 per band: {band index (NO_BAND: none): [mode]}."""
        return self._bands(1)

    def damage(self, dynamic=True):
        """Miner sums per mode (drive + coast flank), dict by mode name."""
        d = self.damage_dynamic if dynamic else self.damage_static
        return dict(zip(MODE_NAMES, d.sum(axis=1).tolist()))

    def to_dict(self):
        """Return the whole state as plain Python values (for the persistent state)."""
        return {
            'config': self.config.to_mapping(),
            'model': self.model.fingerprint(),
            'ldd_time_s': self.ldd_time_s.tolist(),
            'ldd_revolutions': self.ldd_revolutions.tolist(),
            'damage_dynamic': self.damage_dynamic.tolist(),
            'damage_static': self.damage_static.tolist(),
            'band_damage_dynamic': {str(k): np.asarray(v).tolist()
                                    for k, v in self.band_damage_dynamic.items()},
            'band_damage_static': {str(k): np.asarray(v).tolist()
                                   for k, v in self.band_damage_static.items()},
            'rainflow': self.rainflow.to_dict(),
            'totals': dict(self.totals),
            'last': list(self.last) if self.last is not None else None,
        }

    def load_dict(self, state, band_count=MAX_BANDS):
        """
        Restore :meth:`to_dict`'s state; ValueError names what does not fit the config.

        The bins and damage options must equal this accumulator's configuration, and the
        S-N curves and tooth numbers its damage model's: sums over other bins or another
        material cannot be continued. Every value is checked before any is taken: times,
        revolutions, counts and damage finite and not negative, band indices below
        ``band_count`` (the surface's critical speeds), so a file with a valid checksum but
        impossible content is refused like a corrupt one.
        """
        state = _with_widened_torque_bins(state, self.config.to_mapping())
        if state.get('config') != self.config.to_mapping():
            raise ValueError('the state was accumulated with another durability '
                             'configuration')
        if state.get('model') != self.model.fingerprint():
            raise ValueError('the state was accumulated with other rating data (S-N curves '
                             'or gear teeth)')
        sums = {name: _amounts(name, state[name], getattr(self, name).shape)
                for name in ('ldd_time_s', 'ldd_revolutions', 'damage_dynamic',
                             'damage_static')}
        names = ('band_damage_dynamic', 'band_damage_static')
        bands = [{_band_code(name, k, band_count): _amounts(f'{name} of band {k}', v,
                                                            (len(MODE_NAMES),))
                  for k, v in _mapping(name, state[name]).items()} for name in names]
        totals = _mapping('totals', state['totals'])
        if set(totals) != set(self.totals):
            raise ValueError(f'totals: keys {sorted(totals)}, expected {sorted(self.totals)}')
        totals = {k: float(_amounts(f'totals {k}', v, ())) for k, v in totals.items()}
        if totals['samples'] != int(totals['samples']):
            raise ValueError(f"totals samples: {totals['samples']!r}: expected a whole number")
        last = state['last']
        if last is not None:
            if not isinstance(last, list) or len(last) != 5:
                raise ValueError(f'last: {last!r}: expected [t, speed, torque, force, band]')
            t_last = float(last[0])
            if not math.isfinite(t_last):
                raise ValueError(f'last: time {t_last!r}: expected a finite number')
            last = (t_last,) + tuple(float(v) for v in last[1:4]) + (
                _band_code('last', last[4], band_count),)
        self.rainflow.load_dict(state['rainflow'])
        for name, value in sums.items():
            setattr(self, name, value)
        codes = sorted(set(bands[0]) | set(bands[1]))
        self._band_damage = np.zeros((2, 0, len(MODE_NAMES)))
        self._band_seen = np.zeros(0, dtype=bool)
        self._grow_bands(codes[-1] - NO_BAND + 1 if codes else 0)
        for which, per_band in enumerate(bands):
            for band, value in per_band.items():
                self._band_damage[which, band - NO_BAND] = value
                self._band_seen[band - NO_BAND] = True
        self.totals = {k: (int(v) if k == 'samples' else v) for k, v in totals.items()}
        self.last = last


def _mapping(name, value):
    if not isinstance(value, dict):
        raise ValueError(f'{name}: a {type(value).__name__}, expected an object')
    return value


def _amounts(name, value, shape):
    """Return ``value`` as floats of ``shape``; ValueError unless finite and >= 0."""
    if isinstance(value, (str, bytes, dict)):
        raise ValueError(f'{name}: a {type(value).__name__}, expected numbers')
    array = np.asarray(value, dtype=float)
    if array.shape != tuple(shape):
        raise ValueError(f'{name}: shape {array.shape}, expected {tuple(shape)}')
    bad = ~(np.isfinite(array) & (array >= 0.0))
    if bad.any():
        raise ValueError(f'{name}: {array[bad].flat[0]!r}: expected finite values >= 0')
    return array


def _band_code(name, value, band_count):
    """Return a band index from a state file; ValueError outside NO_BAND .. band_count - 1."""
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise ValueError(f'{name}: band {value!r}: expected a whole number')
    try:
        code = int(value)
    except ValueError:
        raise ValueError(f'{name}: band {value!r}: expected a whole number') from None
    if not NO_BAND <= code < band_count:
        raise ValueError(f'{name}: band {code} outside {NO_BAND} .. {band_count - 1}')
    return code


def _with_widened_torque_bins(state, config):
    """
    Return ``state`` carried over to torque bins that extend its own, else ``state`` as is.

    A state accumulated over fewer torque bins (the former default ended at 400 N m) whose
    configuration is otherwise this one continues: its LDD gets zero columns for the new
    bins. What it counted above its last edge stays in its last bin (the outer bins are
    open), so the carried LDD is that of the old bins; the damage sums do not depend on the
    bins at all.
    """
    saved = state.get('config') if isinstance(state, dict) else None
    if not isinstance(saved, dict) or saved == config or set(saved) != set(config) or any(
            saved[k] != config[k] for k in config if k != 'torque_edges_n_m'):
        return state
    old, new = saved['torque_edges_n_m'], config['torque_edges_n_m']
    if not (isinstance(old, list) and 2 <= len(old) < len(new) and new[:len(old)] == old):
        return state
    widened = dict(state, config=config)
    more = len(new) - len(old)
    for name in ('ldd_time_s', 'ldd_revolutions'):
        ldd = np.asarray(state[name], dtype=float)
        if ldd.ndim != 3 or ldd.shape[2] != len(old) - 1:
            return state
        widened[name] = np.pad(ldd, ((0, 0), (0, 0), (0, more))).tolist()
    return widened
