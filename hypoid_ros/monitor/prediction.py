"""
Breach prediction, defined once: is a criterion breached at a dangerous critical speed.

Whether the surface predicts a breach (conditions.breach) at the critical speed for the
torque now applied.

A band counts only where the surface, queried at the critical speed (with the sample's
sign) and the sample's torque, predicts a WARN breach (docs/rating.md section 13). The
screen (monitor.breach_screen) answers most (critical, torque) pairs without a query; the
rest are queried. :class:`BreachPrediction` judges the lookups (the one rule) and answers
the live core sample by sample (:meth:`BreachPrediction.predicted`, with a memo for a
steady torque); :class:`SamplePredictions` answers the offline pass for every sample of a
bag at once, each (critical, sample) pair queried at most once.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from collections import OrderedDict
import math
from typing import Dict, Optional, Sequence, Tuple

from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.breach_screen import screen_for
from hypoid_ros.monitor.margins import band_margin
from hypoid_ros.surface.nonlinear_nodes import VALID_NONLINEAR, VALIDITY_NAMES
from hypoid_ros.surface.sample import CriticalSpeed
import numpy as np

_NONLINEAR = VALIDITY_NAMES[VALID_NONLINEAR]
_NO_SAFETY = (math.nan, math.nan, math.nan)
# Answers a memo of BreachPrediction keeps: a torque that changes at every sample (a drive
# cycle) asks a new key at every sample.
MEMO_SIZE = 4096


def _remember(memo: OrderedDict, key, value) -> None:
    """
    Keep ``value`` under ``key`` in ``memo``; beyond MEMO_SIZE answers the oldest goes.

    One answer per new one: emptying a full memo at once (deallocating thousands of keys)
    held the live core's sample for about a millisecond.
    """
    if len(memo) >= MEMO_SIZE:
        memo.popitem(last=False)
    memo[key] = value


class BreachPrediction:
    """
    The predictions of one surface, limits and rating.

    ``below``: {id of a critical: its figures below separation} (band_figures.
    figures_below_separation), which judge a prediction without a solution.
    """

    def __init__(self, surface, limits: cond.Limits, safety, below: Dict[int, CriticalSpeed]):
        self.surface = surface
        self.limits = limits
        self.safety = safety
        self.below = below
        self.screen = screen_for(surface, limits, safety)
        # (id of the critical, sign of the speed, torque) -> prediction, for the live core.
        self._memo: Dict[Tuple[int, float, float], bool] = OrderedDict()
        # The same key -> band_margin's answer, for the messages of a band.
        self._margins: Dict[Tuple[int, float, float], Optional[tuple]] = OrderedDict()

    def judge(self, q, torque, parts: Sequence[Tuple[CriticalSpeed, int, int]]) -> np.ndarray:
        """
        Whether each lookup at a critical speed predicts a breach.

        ``q``: SurfaceArrays of the queries; ``torque``: their torques; ``parts``:
        (critical, start, stop), the lookups ``start:stop`` being at that critical. K_v and
        the tooth stresses by the band statistic (nominal or P95); the stresses at the
        fatigue strength and the critical speed (a dwell there).
        """
        with np.errstate(invalid='ignore'):
            return self._judge(q, torque, parts)

    def _judge(self, q, torque, parts) -> np.ndarray:
        limits = self.limits
        statistic = limits.band_statistic
        speed = np.concatenate([np.full(b - a, c.speed_rad_s) for c, a, b in parts])
        defined = np.isfinite(q.kv)
        safety = np.full((defined.size, 3), np.nan)
        if self.safety is not None and defined.any():
            peak = cond.predicted_peak_force(q, statistic)
            safety[defined] = self.safety.safety_array(peak[defined], speed[defined])
        kv = cond.predicted_kv(q, statistic)
        amplitude = cond.force_amplitude(q.peak_force_n, q.min_force_n)
        light = cond.light_load(True, q.light_load, torque, limits.light_load_torque_n_m)
        sep = cond.separating(q.contact_loss, light, q.validity == VALID_NONLINEAR)
        out = np.zeros(defined.size, dtype=bool)
        for c, a, b in parts:
            # Where no solution is known, the band's figures below separation judge.
            out[a:b] = cond.breach(c, limits, defined[a:b], kv[a:b], safety[a:b],
                                   amplitude[a:b], sep[a:b], self.below.get(id(c)))
        return out

    def judge_one(self, p, torque: float, critical: CriticalSpeed) -> bool:
        """
        :meth:`judge` of one lookup ``p`` (a SurfaceSample at ``critical``), on plain numbers.

        The same steps and rule (conditions.breach takes numbers and arrays alike), without
        the arrays of one that cost the live core most of a prediction's time.
        """
        limits = self.limits
        statistic = limits.band_statistic
        defined = math.isfinite(p.kv)
        safety = _NO_SAFETY
        if self.safety is not None and defined:
            safety = self.safety.safety(cond.predicted_peak_force(p, statistic),
                                        critical.speed_rad_s)
        light = cond.light_load(True, p.light_load, torque, limits.light_load_torque_n_m)
        return bool(cond.breach(
            critical, limits, defined, cond.predicted_kv(p, statistic), safety,
            cond.force_amplitude(p.peak_force_n, p.min_force_n),
            cond.separating(p.contact_loss, light, p.validity == _NONLINEAR),
            self.below.get(id(critical))))

    def predicted(self, critical: CriticalSpeed, speed: float, torque: float) -> bool:
        """
        Whether a breach is predicted at ``critical`` for one sample (signed speed, torque).

        The answer depends on nothing else (a change of the limits makes a new
        BreachPrediction): a steady torque asks the surface once per band.
        """
        key = (id(critical), math.copysign(1.0, speed), torque)
        hit = self._memo.get(key)
        if hit is None:
            hit = False
            if self.screen.may_breach(critical.speed_rad_s, speed, torque):
                p = self.surface.query(math.copysign(critical.speed_rad_s, speed), torque)
                hit = self.judge_one(p, torque, critical)
            _remember(self._memo, key, hit)
        return hit

    def margin(self, critical: CriticalSpeed, speed: float, torque: float) -> Optional[tuple]:
        """
        Return margins.band_margin at ``critical`` for one sample; memoised as :meth:`predicted`.

        A held band's message names the margin at every warning repeat, and each answer
        costs a surface query and the margins' arrays (about a millisecond, on the
        executor in the node); it depends on the speed's sign and the torque alone.
        """
        key = (id(critical), math.copysign(1.0, speed), torque)
        memo = self._margins
        if key not in memo:
            _remember(memo, key, band_margin(self.surface, self.limits, self.safety, critical,
                                             speed, torque))
        return memo[key]


class SamplePredictions:
    """
    The predictions for every sample of a block (signed ``speeds``, ``torques``) at once.

    :meth:`breaches` is the array form conditions.CriticalIndex asks (PredictedArray).
    """

    def __init__(self, prediction: BreachPrediction, speeds, torques):
        self.prediction = prediction
        self.speeds = speeds
        self.torques = torques
        # id(critical) -> (predictions per sample, whether queried).
        self.cache = {}
        self.rows = {}
        screen = prediction.screen
        # The flank and torque cell each sample's prediction query finds (its speed has the
        # sample's sign), for the screen: one index into its flattened [flank, cell] table
        # (cell -1, the last column).
        query_flank, cell = screen.cells_of(speeds, torques)
        width = screen.passing_width
        self.screen_at = query_flank * width + np.where(cell < 0, width + cell, cell)

    def _passing_rows(self, criticals):
        """Return the screen's flattened passing table of each critical, stacked."""
        key = tuple(c.speed_rad_s for c in criticals)
        rows = self.rows.get(key)
        if rows is None:
            rows = self.rows[key] = np.stack(
                [self.prediction.screen.passing(speed).ravel() for speed in key])
        return rows

    def breaches(self, criticals, samples, bounds):
        """
        Predictions of critical i at ``samples[bounds[i]:bounds[i + 1]]``, one per sample.

        The screen answers most pairs at once (it never changes a result); the rest are
        queried, each pair once.
        """
        out = np.zeros(samples.size, dtype=bool)
        if not samples.size:
            return out
        rows = self._passing_rows(criticals)
        which = np.repeat(np.arange(len(criticals)), np.diff(bounds))
        at = which * rows.shape[1] + self.screen_at[samples]
        may = np.flatnonzero(~rows.ravel().take(at))
        if not may.size:
            return out
        # The pairs that may breach, critical by critical (``which`` ascends).
        cuts = np.searchsorted(which[may], np.arange(len(criticals) + 1)).tolist()
        pending = []
        for i, critical in enumerate(criticals):
            if cuts[i] == cuts[i + 1]:
                continue
            idx = samples[may[cuts[i]:cuts[i + 1]]]
            values, done = self.cache.get(id(critical), (None, None))
            if values is None:
                values = np.zeros(self.speeds.size, dtype=bool)
                done = np.zeros(self.speeds.size, dtype=bool)
                self.cache[id(critical)] = (values, done)
            todo = idx[~done[idx]]
            if todo.size:
                done[todo] = True
                pending.append((critical, values, todo))
        if pending:
            self._query(pending)
        for i, critical in enumerate(criticals):
            if cuts[i] < cuts[i + 1]:
                part = may[cuts[i]:cuts[i + 1]]
                out[part] = self.cache[id(critical)][0][samples[part]]
        return out

    def known(self, critical: CriticalSpeed, at: int) -> Optional[bool]:
        """Return the prediction of ``critical`` at sample ``at`` if it was queried, else None."""
        values, done = self.cache.get(id(critical), (None, None))
        return bool(values[at]) if done is not None and done[at] else None

    def _query(self, pending):
        """Fill in the predictions of (critical, values, sample indices): one query."""
        todo = np.concatenate([p[2] for p in pending])
        speed = np.concatenate([np.full(p[2].size, p[0].speed_rad_s) for p in pending])
        torque = self.torques[todo]
        q = self.prediction.surface.query_arrays(np.copysign(speed, self.speeds[todo]),
                                                 torque, nearest=False)
        parts = []
        at = 0
        for critical, _, idx in pending:
            parts.append((critical, at, at + idx.size))
            at += idx.size
        judged = self.prediction.judge(q, torque, parts)
        for (critical, values, idx), (_, a, b) in zip(pending, parts):
            values[idx] = judged[a:b]
