"""
The live side of the housing vibration: tracked mesh orders, compared with the model.

What the monitor node calls (no ROS, no clock of its own): blocks and the node's paired
speed/torque samples go in, each at its own sample time, into the one
:class:`~hypoid_ros.vibration.tracking.OrderTracker` that ``analyze`` runs too, so the
revolution blocks, and with them every amplitude, depend only on the stamps, not on the
order of arrival. Each completed revolution block adds its mesh-order amplitudes to a
running order cut per flank (:class:`~hypoid_ros.vibration.running_cut.RunningCut`) and
is compared with the model:

- a measured mesh-order amplitude above ``warn_ratio`` times the model's prediction
  (:class:`~hypoid_ros.vibration.prediction.OrderPrediction` at the band statistic,
  through the calibrated housing transfer path) is a WARN: the axle does not behave like
  its model;
- a resonance found in the running cut (``identify_resonances``) inside a band the model
  rates safe (``monitor.conditions.is_dangerous`` false), or where the model has no
  critical speed and the transfer path no mode, is a WARN of the same kind;
- otherwise OK. The tracker's own state (no input, gap, late block, no speed, speed too
  low, unobservable orders) and the blocks refused at the input
  (``vibration.block_checks``) come first: they say why there is no number.

:meth:`LiveVibration.verdict` gives the level, a one-line message and the key/values of
the node's ``housing vibration`` status.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from collections import Counter
import dataclasses
import math
from typing import List, NamedTuple, Optional, Sequence, Tuple

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.conditions import is_dangerous, Limits
from hypoid_ros.vibration.block_checks import REASONS
from hypoid_ros.vibration.records import HousingPath, OrderAmplitudes, SOURCE_PATH
from hypoid_ros.vibration.running_cut import RunningCut
import numpy as np

MISMATCH = 'the axle does not behave like its model'
# Fewest revolution blocks in a flank's cut before resonances are looked for in it.
MIN_CUT_BLOCKS = 20
# Shortest time between two searches for resonances in the running cuts (node time).
RESONANCE_PERIOD_NS = 5_000_000_000


class MeshOrders(NamedTuple):
    """The mesh-order harmonics of one revolution block, as the node publishes them."""

    t_ns: int
    speed_rpm: float
    torque_n_m: float
    flank: str
    orders: Tuple[float, ...]
    # None where the order is unobservable (above the input's anti-alias limit).
    amplitude: Tuple[Optional[float], ...]

    def observable_prefix(self) -> Tuple[float, ...]:
        """
        Return the amplitudes up to the first unobservable order.

        Orders are ascending and one is unobservable above a frequency, so the unobservable
        ones are always the tail: what is left keeps its index.
        """
        out = []
        for value in self.amplitude:
            if value is None:
                break
            out.append(value)
        return tuple(out)


def mesh_orders(block: OrderAmplitudes, pinion_teeth: int, harmonics: int) -> MeshOrders:
    """Return the mesh harmonics z, 2z, ... of a tracker's revolution block."""
    orders = np.asarray(block.orders, dtype=float)
    wanted = tuple(float(pinion_teeth * k) for k in range(1, harmonics + 1))
    amplitude = []
    for order in wanted:
        hit = np.flatnonzero(np.isclose(orders, order, rtol=0.0, atol=1e-9))
        value = float(block.amplitude[hit[0]]) if hit.size else math.nan
        ok = hit.size and bool(block.observable[hit[0]]) and math.isfinite(value)
        amplitude.append(value if ok else None)
    return MeshOrders(int(block.t_ns), float(block.speed_rpm), float(block.torque_n_m),
                      block.flank, wanted, tuple(amplitude))


class Comparison(NamedTuple):
    """Measured against predicted for one mesh order of the latest revolution block."""

    order: float
    measured: float
    predicted: Optional[float]

    @property
    def ratio(self) -> Optional[float]:
        """Return measured / predicted (None without a positive prediction)."""
        if self.predicted is None or not self.predicted > 0.0:
            return None
        return self.measured / self.predicted


class Verdict(NamedTuple):
    """Level, one-line message and the key/values of the housing vibration status."""

    level: Level
    message: str
    values: Tuple[Tuple[str, str], ...]


def _fmt(value: Optional[float], spec: str = '.4g') -> str:
    return 'n/a' if value is None or not math.isfinite(value) else format(value, spec)


def path_explains(path: Optional[HousingPath], frequency_hz: float) -> bool:
    """Whether ``frequency_hz`` lies in the half-power band of the transfer path's mode."""
    if path is None:
        return False
    return abs(frequency_hz - path.mode_hz) <= path.damping_ratio * path.mode_hz


@dataclasses.dataclass(frozen=True)
class ResonanceSearch:
    """A copy of the running cuts to search: (order, flank, speed rpm, amplitude) each."""

    version: int
    cuts: Tuple


class LiveVibration:
    """The node's order tracking, running cut and comparison with the model."""

    def __init__(self, tracker, pinion_teeth: int, harmonics: int, *, cut_bin_rpm: float,
                 warn_ratio: float, prediction=None, path: Optional[HousingPath] = None,
                 criticals: Sequence = (), limits: Optional[Limits] = None,
                 identify=None):
        """
        Compare ``tracker``'s mesh orders with the model.

        :param tracker: an OrderTracker (hypoid_ros.vibration.tracking).
        :param prediction: the OrderPrediction (its ``predict(speed_rpm, torque_n_m)``
            ``band``: at the band statistic); None: amplitudes are not compared (no
            transfer path configured).
        :param path: the HousingPath of ``prediction`` (its mode explains a resonance).
        :param criticals: the surface's critical speeds with the monitor's band figures
            (what ``identify`` matches a resonance to, and what decides "safe").
        :param limits: the monitor's Limits (what makes a band dangerous).
        :param identify: ``identify_resonances`` of hypoid_ros.vibration.resonance (given
            so that a node can run without the identification's imports until needed).
        """
        self.tracker = tracker
        self.pinion_teeth = int(pinion_teeth)
        self.harmonics = int(harmonics)
        self.warn_ratio = float(warn_ratio)
        self.prediction = prediction
        self.path = path
        self.criticals = tuple(criticals)
        self.limits = limits if limits is not None else Limits()
        self._identify = identify
        self.cuts = [RunningCut(self.pinion_teeth * k, cut_bin_rpm)
                     for k in range(1, self.harmonics + 1)]
        self.latest: Optional[MeshOrders] = None
        self.comparisons: Tuple[Comparison, ...] = ()
        self.refused = Counter()
        self._refused_since_verdict = Counter()
        self._resonances: Tuple = ()
        # The node searches on a thread of its own (hypoid_ros/ros/housing_vibration.py).
        self.background_search = False
        self._resonance_version = -1
        self._resonance_t_ns: Optional[int] = None
        self.last_stamp_ns: Optional[int] = None

    # -- inputs ---------------------------------------------------------------------------

    def add_speed(self, t_ns: int, speed_rpm: float, torque_n_m: float) -> List[MeshOrders]:
        """Take one paired speed/torque sample at its sample time; return blocks completed."""
        done = self.tracker.add_speed(int(t_ns), float(speed_rpm), float(torque_n_m))
        return self._take(done or ())

    def add_block(self, block) -> List[MeshOrders]:
        """Take one accepted VibrationBlock; return the revolution blocks it completed."""
        self.last_stamp_ns = block.end_ns if self.last_stamp_ns is None else max(
            self.last_stamp_ns, block.end_ns)
        return self._take(self.tracker.add_block(block) or ())

    def refuse(self, reason: str) -> None:
        """Count a block refused at the input (one of block_checks.REASONS)."""
        self.refused[reason] += 1
        self._refused_since_verdict[reason] += 1

    def flush(self) -> List[MeshOrders]:
        """Complete what the tracker can still complete (end of a run)."""
        return self._take(self.tracker.flush() or ())

    def _take(self, done) -> List[MeshOrders]:
        out = []
        for block in done:
            orders = mesh_orders(block, self.pinion_teeth, self.harmonics)
            for cut, value in zip(self.cuts, orders.amplitude):
                if value is not None:
                    cut.add(orders.flank, orders.speed_rpm, value)
            out.append(orders)
        if out:
            newest = max(out, key=lambda o: o.t_ns)
            if self.latest is None or newest.t_ns >= self.latest.t_ns:
                self.latest = newest
                self.comparisons = self._compare(newest)
        return out

    # -- comparison -----------------------------------------------------------------------

    def _compare(self, orders: MeshOrders) -> Tuple[Comparison, ...]:
        predicted = {}
        if self.prediction is not None:
            result = self.prediction.predict(orders.speed_rpm, orders.torque_n_m)
            predicted = {float(o): float(v) for o, v in zip(result.orders, result.band)
                         if math.isfinite(v)}
        return tuple(Comparison(order, value, _nearest(predicted, order))
                     for order, value in zip(orders.orders, orders.amplitude)
                     if value is not None)

    def resonances(self, t_ns: Optional[int] = None) -> Tuple:
        """
        Return the resonances identified in the running cuts, searching when one is due.

        Looked for again when the cuts have grown and, given the time ``t_ns``, at most
        every RESONANCE_PERIOD_NS: a search over every cut costs about 0.1 s of a core
        on a 5000 rpm run-up's 250 bins, which the node must not spend every period. With
        ``background_search`` set the search is the caller's (:meth:`search_due`,
        :meth:`search`, :meth:`take_resonances`, on a thread of its own) and this returns
        the latest found.
        """
        if not self.background_search:
            due = self.search_due(t_ns)
            if due is not None:
                self.take_resonances(due, self.search(due))
        return self._resonances

    def search_due(self, t_ns: Optional[int] = None) -> Optional['ResonanceSearch']:
        """Return a copy of the cuts to search when a search is due (see resonances)."""
        version = sum(cut.version for cut in self.cuts)
        if self._identify is None or version == self._resonance_version:
            return None
        if t_ns is not None and self._resonance_t_ns is not None and (
                t_ns - self._resonance_t_ns < RESONANCE_PERIOD_NS):
            return None
        self._resonance_t_ns = t_ns
        cuts = tuple((cut.order, flank) + cut.cut(flank) for cut in self.cuts
                     for flank in cut.flanks() if cut.blocks(flank) >= MIN_CUT_BLOCKS)
        return ResonanceSearch(version, cuts)

    def search(self, due: 'ResonanceSearch') -> Tuple:
        """
        Identify the resonances of the copied cuts ``due``.

        Reads nothing that changes after construction (the identification, the critical
        speeds, the tooth count), so a thread may run it while blocks keep coming.
        """
        found = []
        for order, flank, speed, amplitude in due.cuts:
            found += list(self._identify(speed, amplitude, order, flank, self.criticals,
                                         pinion_teeth=self.pinion_teeth))
        return tuple(found)

    def take_resonances(self, due: 'ResonanceSearch', found: Tuple) -> None:
        """Keep ``found``, the result of :meth:`search` of ``due``."""
        self._resonances = tuple(found)
        self._resonance_version = due.version

    def _mismatches(self, t_ns: int) -> List[str]:
        out = []
        for c in self.comparisons:
            ratio = c.ratio
            if ratio is not None and ratio > self.warn_ratio:
                speed = self.latest.speed_rpm
                out.append(f'order {c.order:g} at {speed:.0f} rpm {c.measured:.3g} m/s^2, '
                           f'{ratio:.2f}x the predicted {c.predicted:.3g} m/s^2 '
                           f'(warn above {self.warn_ratio:g}x)')
        for r in self.resonances(t_ns):
            where = f'a resonance on order {r.order:g} at {r.speed_rpm:.0f} rpm ' \
                    f'({r.frequency_hz:.0f} Hz, {r.flank})'
            if r.matched is not None:
                if not is_dangerous(r.matched, self.limits):
                    out.append(f'{where} in the band of mode {r.matched.mode_index + 1} '
                               f'that the model rates safe')
            elif not (r.source == SOURCE_PATH and path_explains(self.path, r.frequency_hz)):
                out.append(f'{where} where the model has no critical speed')
        return out

    def verdict(self, t_ns: int, timeout_s: float) -> Verdict:
        """
        Return the housing vibration status at node time ``t_ns``.

        STALE when no block ended within ``timeout_s`` before ``t_ns`` (or none came);
        the refused blocks counted since the last verdict make a WARN.
        """
        level, messages = Level.OK, []
        state_level, state_message = tracker_state(self.tracker)
        if self.last_stamp_ns is None or (t_ns - self.last_stamp_ns) * 1e-9 > timeout_s:
            age = 'no vibration block received' if self.last_stamp_ns is None else \
                f'no vibration block for {(t_ns - self.last_stamp_ns) * 1e-9:.2f} s'
            level, messages = Level.STALE, [age]
        elif state_level > Level.OK:
            level, messages = state_level, [state_message]
        refused = self._refused_since_verdict
        if refused:
            level = max(level, Level.WARN) if level != Level.STALE else level
            messages.append('blocks refused: ' + ', '.join(
                f'{refused[r]} {r}' for r in REASONS if refused[r]))
        self._refused_since_verdict = Counter()
        mismatches = self._mismatches(t_ns)
        if mismatches:
            level = max(level, Level.WARN) if level != Level.STALE else level
            messages.append(f'{MISMATCH}: ' + '; '.join(mismatches))
        if not messages:
            messages = [state_message or 'ok']
        return Verdict(level, '; '.join(messages), self.values(state_message))

    def values(self, state_message: str = '') -> Tuple[Tuple[str, str], ...]:
        """Return the status key/values: counts, the latest amplitudes, measured vs predicted."""
        out = [('tracker state', state_message or 'n/a'),
               ('blocks refused', str(sum(self.refused.values())))]
        out += [(f'blocks refused: {r}', str(self.refused[r])) for r in REASONS
                if self.refused[r]]
        out += [(f'tracker: {k}', str(v)) for k, v in tracker_counters(self.tracker)]
        latest = self.latest
        out.append(('latest speed [rpm]', _fmt(None if latest is None else latest.speed_rpm,
                                               '.1f')))
        compared = {c.order: c for c in self.comparisons}
        for k, order in enumerate(self.cuts, start=1):
            c = compared.get(order.order)
            out.append((f'order {order.order:g} measured [m/s^2]',
                        _fmt(None if c is None else c.measured)))
            if self.prediction is None:
                continue
            out.append((f'order {order.order:g} predicted [m/s^2]',
                        _fmt(None if c is None else c.predicted)))
            out.append((f'order {order.order:g} measured / predicted',
                        _fmt(None if c is None else c.ratio, '.3f')))
        out.append(('amplitude comparison', 'on' if self.prediction is not None else
                    'off (no vibration_transfer_path)'))
        out.append(('resonances identified', str(len(self._resonances))))
        return tuple(out)


def tracker_state(tracker) -> Tuple[Level, str]:
    """Return the tracker's (level, one-line message)."""
    state = tracker.state
    return Level(state.level), str(state.message)


def tracker_counters(tracker) -> Tuple[Tuple[str, int], ...]:
    """Return the tracker's counters as (name with spaces, count) pairs."""
    return tuple((name.replace('_', ' '), int(value))
                 for name, value in dataclasses.asdict(tracker.counters).items())


def _nearest(predicted, order: float) -> Optional[float]:
    """Return the prediction of ``order`` among ``predicted`` (order -> value), or None."""
    for key, value in predicted.items():
        if math.isclose(key, order, rel_tol=0.0, abs_tol=1e-9):
            return value
    return None
