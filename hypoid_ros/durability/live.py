"""
Live damage accumulation for the monitor node, docs/durability.md section 6.1 (no ROS).

The node hands every output sample of the monitor core to :meth:`LiveDamage.add` (one
tuple appended to a list: the per-sample cost stays tiny); its timer calls
:meth:`LiveDamage.tick`, which feeds the samples gathered since the last tick to the one
:class:`Accumulator` as a block, with their critical bands from
:func:`hypoid_ros.durability.bands.band_index` and the peak-force bound above the speed
range of :mod:`hypoid_ros.durability.speed_bound`, and saves the state every save period.
The accumulator keeps the last sample and the rainflow residue across blocks, so the live
sums over a stream equal one offline pass over it (to rounding), whatever the block
boundaries.

The damage rate is the damage added over the last ``rate_window_s`` of the caller's clock
(since the start when that is shorter), per hour. The state is persisted per asset id
(:mod:`hypoid_ros.durability.state`); a state file that cannot be used is set aside and
reported (:attr:`LiveDamage.restore`), never silently replaced.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from collections import deque

from hypoid_ros.common.levels import Level
from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.bands import band_index
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.speed_bound import with_speed_bound
from hypoid_ros.durability.state import PeriodicSaver, restore_state, save_state, StateLock
import numpy as np

SECONDS_PER_HOUR = 3600.0
# Rows of the published damage vector, each with one value per mode of MODE_NAMES.
QUANTITIES = ('damage_dynamic', 'damage_kv1', 'rate_dynamic_per_h', 'rate_kv1_per_h')
# Diagnostics labels of the modes.
MODE_LABELS = dict(zip(MODE_NAMES, ('pitting pinion', 'pitting wheel', 'bending pinion',
                                    'bending wheel')))


class LiveDamage:
    """
    Cumulative spectrum and damage of one asset, fed sample by sample, persisted.

    :param model: :class:`~hypoid_ros.durability.damage.DamageModel`; :param config:
        :class:`~hypoid_ros.durability.config.DurabilityConfig`; :param surface: the
        monitor's surface (its critical speeds give the bands); :param state_file: the
        asset's state file (:func:`~hypoid_ros.durability.state.state_path`);
        :param save_period_s: seconds of the caller's clock between saves (> 0);
        :param rate_window_s: window of the damage rate (s, > 0); :param background: write
        the periodic saves on a thread of their own (the node: a save's fsync takes tens of
        milliseconds, which would hold up the samples behind it). The state is taken when
        the save is due; the write's outcome shows at the next tick; a save due while the
        last write is still in flight waits for it in :meth:`tick` (the node calls it from a
        thread of its damage's own), so that a slow disk delays a save but never skips one;
        :meth:`finish` waits for it and saves in the caller's thread. :param exclusive:
        hold the state file (:class:`~hypoid_ros.durability.state.StateLock`) until
        :meth:`finish`, so that a second process on the same asset is refused instead of
        overwriting its sums (StateLockedError).
    """

    def __init__(self, model, config, surface, state_file, asset_id, save_period_s,
                 rate_window_s, background=False, exclusive=False):
        if not (rate_window_s > 0.0):
            raise ValueError(f'rate_window_s: {rate_window_s!r}: expected a number > 0 s')
        self.lock = None
        if exclusive:
            try:
                self.lock = StateLock(state_file)
            except OSError:
                # The folder cannot be made or written: the saves fail too, and say so
                # (save_error, ERROR on /diagnostics) while the monitor goes on.
                pass
        self.surface = surface
        self.asset_id = asset_id
        self.state_file = state_file
        self.rate_window_s = float(rate_window_s)
        self.accumulator = Accumulator(model, config)
        bands = len(surface.critical_speeds)
        self.restore = restore_state(
            state_file, asset_id,
            check=lambda state: self.accumulator.load_dict(state, band_count=bands))
        if self.restore.status != 'restored':
            # A state that failed its check may have been loaded in part.
            self.accumulator = Accumulator(model, config)
        self.saver = PeriodicSaver(state_file, asset_id, self.accumulator.to_dict,
                                   save_period_s)
        self.save_error = ''
        self.saves = 0
        self.background = bool(background)
        self._writer = None            # ThreadPoolExecutor of the background writes
        self._writing = None           # the write in flight (a Future)
        self._pending = []             # (t, speed, torque, peak force) since the flush
        self._history = deque()        # (t, damage [2, mode]) at the ticks in the window
        self._rate = np.zeros((2, len(MODE_NAMES)))

    def add(self, t_s, speed_rad_s, torque_n_m, peak_force_n):
        """
        Take one output sample of the monitor core (None: not defined at that sample).

        Speed and torque are the paired values (None when the sample was not paired), the
        peak force the surface's (None where it gives none), as the offline analysis
        records them.
        """
        self._pending.append((t_s, speed_rad_s, torque_n_m, peak_force_n))

    def take(self):
        """Return the samples taken since the last flush (a block) and start a new one."""
        pending, self._pending = self._pending, []
        return pending

    def flush(self, block=None):
        """
        Accumulate a block of samples; return how many.

        ``block``: one :meth:`take` returned (None: the samples taken since the last flush).
        A caller that adds samples on one thread and flushes on another takes the block
        under its own lock and accumulates it outside (the node: accumulate off the
        executor's thread).
        """
        pending = self.take() if block is None else block
        n = len(pending)
        if n:
            # One conversion for the block; None (not defined) becomes NaN.
            t, w, q, f = np.array(pending, dtype=float).T
            band = band_index(self.surface, w)
            # Above the speed range, the bound `durability` charges (speed_bound).
            f, _ = with_speed_bound(self.surface, w, q, f)
            self.accumulator.update(t, w, q, f, band)
        return n

    def totals(self):
        """Return damage [2, mode]: row 0 dynamic, row 1 K_v = 1 (drive + coast)."""
        acc = self.accumulator
        return np.stack([acc.damage_dynamic.sum(axis=1), acc.damage_static.sum(axis=1)])

    def tick(self, now_s, block=None):
        """
        Flush (``block``: as :meth:`flush`), update the damage rate at ``now_s`` (s), save if due.

        A save that fails (disk full, read-only) is kept in :attr:`save_error` and retried
        at the next tick; the accumulation goes on. Returns whether it saved (in the
        background mode: whether a save was started; its outcome is taken at a later tick).
        """
        self.flush(block)
        self._update_rate(now_s)
        self._collect(wait=False)
        if self.save_error or self.saver.due(now_s):
            self._collect(wait=True)
            if self.background:
                return self._save_in_background(now_s)
            return self._save(now_s)
        return False

    def finish(self, now_s=None):
        """Flush and save (at shutdown), give up the state file; return whether it saved."""
        self.flush()
        self.wait_saved()
        if self._writer is not None:
            self._writer.shutdown(wait=True)
            self._writer = None
        saved = self._save(now_s)
        if self.lock is not None:
            self.lock.release()
        return saved

    def _save_in_background(self, now_s):
        from concurrent.futures import ThreadPoolExecutor
        if self._writer is None:
            self._writer = ThreadPoolExecutor(max_workers=1,
                                              thread_name_prefix='damage_state')
        saver = self.saver
        # The state as of now, as plain values: the accumulation goes on meanwhile.
        payload = saver.snapshot()
        self._writing = self._writer.submit(save_state, saver.path, saver.asset_id, payload)
        saver.last_save = now_s
        return True

    def wait_saved(self):
        """Wait for a background write in flight and take its outcome."""
        self._collect(wait=True)

    def _collect(self, wait):
        """Take the outcome of the background write once it has ended (``wait``: wait)."""
        writing = self._writing
        if writing is None or not (wait or writing.done()):
            return
        self._writing = None
        exc = writing.exception()
        if exc is None:
            self.save_error = ''
            self.saves += 1
        elif isinstance(exc, OSError):
            self.save_error = f'{self.state_file}: {exc.strerror or exc}'
        else:
            raise exc

    def _save(self, now_s):
        try:
            self.saver.save(now_s)
        except OSError as exc:
            self.save_error = f'{self.state_file}: {exc.strerror or exc}'
            return False
        self.save_error = ''
        self.saves += 1
        return True

    def _update_rate(self, now_s):
        history = self._history
        if history and now_s < history[-1][0]:
            history.clear()         # the clock went back (a replay restarted)
        history.append((now_s, self.totals()))
        # Keep the newest entry at or before the window's start.
        while len(history) > 1 and history[1][0] <= now_s - self.rate_window_s:
            history.popleft()
        t0, d0 = history[0]
        span = now_s - t0
        self._rate = (history[-1][1] - d0) * (SECONDS_PER_HOUR / span) if span > 0.0 else (
            np.zeros_like(d0))

    def rate_per_hour(self):
        """Return the damage rate [2, mode] (1/h) as of the last tick."""
        return self._rate.copy()

    def vector(self):
        """Return the published values, rows QUANTITIES x columns MODE_NAMES, flattened."""
        return np.concatenate([self.totals(), self._rate]).ravel().tolist()

    def report(self):
        """
        Return (level, message, key/value pairs) for /diagnostics.

        OK while accumulating; WARN when the state file could not be used at start (set
        aside: the sums restarted from zero, which the message says for the whole run);
        ERROR while the state cannot be saved.
        """
        acc = self.accumulator
        totals = acc.totals
        restore = self.restore
        level, message = Level.OK, 'accumulating'
        if restore.status == 'restored':
            message = 'accumulating (state restored)'
        elif restore.status == 'corrupt':
            level = Level.WARN
            message = (f'state file not usable, sums restarted from zero: '
                       f'{restore.message}')
        if self.save_error:
            level = Level.ERROR
            message = f'state not saved: {self.save_error}'
        damage, rate = self.totals(), self._rate
        values = [('asset id', self.asset_id), ('state file', self.state_file),
                  ('state at start', restore.status), ('state at start detail', restore.message),
                  ('stale temporaries removed', str(restore.stale_removed)),
                  ('state saves', str(self.saves)),
                  ('last save [s]', _text(self.saver.last_save)),
                  ('save error', self.save_error or 'none')]
        for row, kind in enumerate(('dynamic', 'K_v = 1')):
            for m, mode in enumerate(MODE_NAMES):
                values.append((f'damage {MODE_LABELS[mode]} ({kind}) [-]',
                               repr(float(damage[row, m]))))
        for row, kind in enumerate(('dynamic', 'K_v = 1')):
            for m, mode in enumerate(MODE_NAMES):
                values.append((f'damage rate {MODE_LABELS[mode]} ({kind}) [1/h]',
                               repr(float(rate[row, m]))))
        values += [('damage rate window [s]', repr(self.rate_window_s)),
                   ('damage samples', str(totals['samples'])),
                   ('running time [s]', repr(totals['time_s'])),
                   ('pinion revolutions', repr(totals['revolutions'])),
                   ('gap time [s]', repr(totals['gap_s'])),
                   ('invalid time [s]', repr(totals['invalid_s'])),
                   ('time without dynamic force [s]', repr(totals['uncovered_s']))]
        return level, message, tuple(values)


def _text(x):
    return 'n/a' if x is None else repr(float(x))
