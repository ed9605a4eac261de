"""
What LiveVibration makes of the tracker's revolution blocks: mesh orders, cut, verdict.

The tracker here is a script (it hands out given revolution blocks), so that the judgement
(measured vs predicted, resonances in safe bands, refused blocks, no input) is checked on
exact numbers; the tracking itself is checked in test_live_equivalence.py with the real one.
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

from hypoid_ros.common.levels import Level
from hypoid_ros.dynamics.critical_speed import CriticalSpeed
from hypoid_ros.monitor.conditions import Limits
from hypoid_ros.vibration.block_checks import REASON_SATURATED, REASON_STAMP
from hypoid_ros.vibration.live import (
    LiveVibration, mesh_orders, MISMATCH, path_explains, RESONANCE_PERIOD_NS)
from hypoid_ros.vibration.prediction import PredictedAmplitude
from hypoid_ros.vibration.records import (
    HousingPath, IdentifiedResonance, OrderAmplitudes, SOURCE_GEAR, SOURCE_PATH,
    VibrationBlock)
from hypoid_ros.vibration.running_cut import RunningCut
import numpy as np
import pytest

pytestmark = pytest.mark.unit

TEETH = 10
ORDERS = np.array([8.0, 9.0, 10.0, 11.0, 12.0, 18.0, 19.0, 20.0, 21.0, 22.0, 28.0, 29.0,
                   30.0, 31.0, 32.0])
S = 1_000_000_000


@dataclass(frozen=True)
class _State:
    level: Level
    condition: str
    message: str


@dataclass
class _Counters:
    blocks: int = 0
    revolution_blocks: int = 0


class ScriptedTracker:
    """Hands out the revolution blocks queued for the next add_block."""

    def __init__(self):
        self.queue = []
        self.counters = _Counters()
        self.state = _State(Level.OK, 'ok', 'ok')

    def add_speed(self, t_ns, speed_rpm, torque_n_m):
        return None

    def add_block(self, block):
        self.counters.blocks += 1
        out, self.queue = self.queue, []
        self.counters.revolution_blocks += len(out)
        return out

    def flush(self):
        return self.add_block(None)


def _revolution_block(t_ns, speed_rpm, amplitudes, observable=None, torque=200.0):
    amplitude = np.full(len(ORDERS), 0.01)
    for order, value in amplitudes.items():
        amplitude[ORDERS == order] = value
    seen = np.ones(len(ORDERS), dtype=bool) if observable is None else ORDERS <= observable
    amplitude[~seen] = math.nan
    return OrderAmplitudes(t_ns, speed_rpm, 1.0, torque, 'drive' if torque > 0 else 'coast',
                           ORDERS, amplitude, seen)


def _block(t_ns):
    return VibrationBlock(t_ns, 20_000.0, np.zeros(200))


class Prediction:
    """order / 10 [m/s^2] at every speed at the band statistic (OrderPrediction.predict)."""

    def predict(self, speed_rpm, torque_n_m):
        orders = np.array([10.0, 20.0, 30.0])
        return PredictedAmplitude(orders, orders / 20.0, orders / 10.0, 'p95', 'drive', True)


def _live(**kwargs):
    return LiveVibration(ScriptedTracker(), TEETH, 3, cut_bin_rpm=20.0, warn_ratio=2.0,
                         **kwargs)


def test_mesh_orders_take_z_2z_3z_and_mark_the_unobservable_none():
    block = _revolution_block(5, 3000.0, {10.0: 1.5, 20.0: 2.5, 30.0: 3.5}, observable=25.0)
    orders = mesh_orders(block, TEETH, 3)
    assert orders.orders == (10.0, 20.0, 30.0)
    assert orders.amplitude == (1.5, 2.5, None)
    assert orders.observable_prefix() == (1.5, 2.5)
    assert orders.flank == 'drive' and orders.speed_rpm == 3000.0


def test_no_block_yet_is_stale_and_an_old_one_too():
    live = _live()
    verdict = live.verdict(10 * S, timeout_s=0.5)
    assert verdict.level == Level.STALE and 'no vibration block received' in verdict.message
    live.add_block(_block(10 * S))
    assert live.verdict(10 * S + 10_000_000, 0.5).level == Level.OK
    late = live.verdict(12 * S, 0.5)
    assert late.level == Level.STALE and 'no vibration block for 1.99 s' in late.message


def test_amplitudes_are_compared_with_the_prediction_at_the_warn_ratio():
    live = _live(prediction=Prediction())
    live.tracker.queue = [_revolution_block(S, 3000.0, {10.0: 1.9, 20.0: 3.0, 30.0: 3.0})]
    done = live.add_block(_block(S))
    assert [o.amplitude for o in done] == [(1.9, 3.0, 3.0)]
    verdict = live.verdict(S, 0.5)
    assert verdict.level == Level.OK, verdict.message
    values = dict(verdict.values)
    assert values['order 10 measured / predicted'] == '1.900'
    assert values['order 20 predicted [m/s^2]'] == '2'
    assert values['amplitude comparison'] == 'on'
    # Order 20 at 2.1 x its prediction: WARN, the message names order, speed and ratio.
    live.tracker.queue = [_revolution_block(2 * S, 3100.0, {10.0: 1.0, 20.0: 4.2, 30.0: 3.0})]
    live.add_block(_block(2 * S))
    verdict = live.verdict(2 * S, 0.5)
    assert verdict.level == Level.WARN
    assert verdict.message.startswith(MISMATCH + ': order 20 at 3100 rpm 4.2 m/s^2, 2.10x')


def test_without_a_transfer_path_the_amplitudes_are_shown_not_compared():
    live = _live()
    live.tracker.queue = [_revolution_block(S, 3000.0, {10.0: 100.0})]
    live.add_block(_block(S))
    verdict = live.verdict(S, 0.5)
    values = dict(verdict.values)
    assert verdict.level == Level.OK
    assert values['order 10 measured [m/s^2]'] == '100'
    assert 'order 10 predicted [m/s^2]' not in values
    assert values['amplitude comparison'] == 'off (no vibration_transfer_path)'


def test_unobservable_orders_have_no_number_anywhere():
    live = _live(prediction=Prediction())
    live.tracker.queue = [_revolution_block(S, 3000.0, {10.0: 1.0, 20.0: 2.0},
                                            observable=25.0)]
    live.add_block(_block(S))
    values = dict(live.verdict(S, 0.5).values)
    assert values['order 30 measured [m/s^2]'] == 'n/a'
    assert values['order 30 measured / predicted'] == 'n/a'
    assert live.cuts[2].flanks() == ()


def test_refused_blocks_make_a_warn_for_one_period_and_stay_counted():
    live = _live()
    live.add_block(_block(S))
    live.refuse(REASON_SATURATED)
    live.refuse(REASON_SATURATED)
    live.refuse(REASON_STAMP)
    verdict = live.verdict(S, 0.5)
    assert verdict.level == Level.WARN
    assert 'blocks refused: 2 saturated (a sample at range_max), 1 header stamp off the ' \
        'clock' in verdict.message
    values = dict(verdict.values)
    assert values['blocks refused'] == '3'
    assert values[f'blocks refused: {REASON_SATURATED}'] == '2'
    again = live.verdict(S, 0.5)
    assert again.level == Level.OK and dict(again.values)['blocks refused'] == '3'


def test_the_tracker_state_says_why_there_is_no_number():
    live = _live()
    live.add_block(_block(S))
    live.tracker.state = _State(Level.WARN, 'gap', 'gap of 0.2 s in the vibration')
    verdict = live.verdict(S, 0.5)
    assert (verdict.level, verdict.message) == (Level.WARN, 'gap of 0.2 s in the vibration')
    assert dict(verdict.values)['tracker: revolution blocks'] == '0'


def _critical(speed_rpm, mode_index=1, kv_peak=None):
    return CriticalSpeed(speed_rpm * math.pi / 30.0, speed_rpm * 2 / 3.0, mode_index,
                         'mesh', 2, 'drive', 0.06, kv_peak=kv_peak)


def _resonance(speed_rpm, matched=None, source=SOURCE_GEAR, order=20.0):
    return IdentifiedResonance(order, 'drive', speed_rpm, (speed_rpm - 5, speed_rpm + 5),
                               order * speed_rpm / 60.0, 0.06, (0.05, 0.07), 3.0, source,
                               matched)


def _with_resonances(found, **kwargs):
    calls = []

    def identify(speed, amplitude, order, flank, criticals, pinion_teeth):
        assert pinion_teeth == TEETH
        calls.append((order, flank, len(speed)))
        return found if order == 20.0 else []
    live = _live(identify=identify, **kwargs)
    live.tracker.queue = [_revolution_block(S + k, 6000.0 + 20.0 * k, {20.0: 1.0 + k})
                          for k in range(25)]
    live.add_block(_block(S))
    return live, calls


def test_a_resonance_in_a_band_the_model_rates_safe_is_a_warn():
    safe = _critical(8000.0, kv_peak=1.2)
    live, calls = _with_resonances([_resonance(8010.0, safe)], criticals=[safe],
                                   limits=Limits(kv_warn=1.5))
    verdict = live.verdict(S, 0.5)
    assert verdict.level == Level.WARN
    assert verdict.message == (f'{MISMATCH}: a resonance on order 20 at 8010 rpm (2670 Hz, '
                               'drive) in the band of mode 2 that the model rates safe')
    # Each harmonic's cut of the flank with blocks, one point per 20 rpm bin.
    assert sorted(calls) == [(10.0, 'drive', 25), (20.0, 'drive', 25), (30.0, 'drive', 25)]
    assert dict(verdict.values)['resonances identified'] == '1'


def test_a_background_search_gives_the_verdict_the_same_resonances_a_tick_later():
    """
    The node's way (hypoid_ros/ros/housing_vibration.py): the verdict itself never searches.

    search_due copies the cuts, search (on a thread of the node's own) identifies them,
    take_resonances keeps the result: the next verdict says what the synchronous one says.
    """
    safe = _critical(8000.0, kv_peak=1.2)
    inline, _ = _with_resonances([_resonance(8010.0, safe)], criticals=[safe],
                                 limits=Limits(kv_warn=1.5))
    live, calls = _with_resonances([_resonance(8010.0, safe)], criticals=[safe],
                                   limits=Limits(kv_warn=1.5))
    live.background_search = True
    assert live.verdict(S, 0.5).level == Level.OK and calls == []
    due = live.search_due(S)
    assert due is not None and calls == []
    # Blocks that come while the search runs do not change the copy it searches.
    live.cuts[1].add('drive', 9000.0, 5.0)
    assert [len(speed) for _, _, speed, _ in due.cuts] == [25, 25, 25]
    live.take_resonances(due, live.search(due))
    assert sorted(calls) == [(10.0, 'drive', 25), (20.0, 'drive', 25), (30.0, 'drive', 25)]
    assert live.verdict(S, 0.5) == inline.verdict(S, 0.5)
    # Not due again within the period, whatever the cuts do.
    assert live.search_due(S + 1) is None


def test_a_resonance_in_a_dangerous_band_is_the_models_own_alert_not_a_mismatch():
    dangerous = _critical(8000.0, kv_peak=1.8)
    live, _ = _with_resonances([_resonance(8010.0, dangerous)], limits=Limits(kv_warn=1.5))
    assert live.verdict(S, 0.5).level == Level.OK


def test_a_resonance_where_the_model_has_none_is_a_warn_unless_the_path_explains_it():
    unmatched = _resonance(6000.0, None, SOURCE_PATH)
    live, _ = _with_resonances([unmatched])
    verdict = live.verdict(S, 0.5)
    assert verdict.level == Level.WARN
    assert 'at 6000 rpm (2000 Hz, drive) where the model has no critical speed' in \
        verdict.message
    path = HousingPath(gain=0.01, mode_hz=2000.0, damping_ratio=0.03)
    live, _ = _with_resonances([unmatched], path=path, prediction=None)
    assert live.verdict(S, 0.5).level == Level.OK
    assert path_explains(path, 2059.0) and not path_explains(path, 2061.0)


def test_too_few_revolution_blocks_are_not_searched_for_resonances():
    calls = []
    live = _live(identify=lambda *args, **kwargs: calls.append(args) or [])
    live.tracker.queue = [_revolution_block(S + k, 6000.0 + 20.0 * k, {}) for k in range(19)]
    live.add_block(_block(S))
    live.verdict(S, 0.5)
    assert calls == []


def test_the_running_cut_is_the_mean_per_speed_bin_and_ignores_nan():
    cut = RunningCut(20.0, bin_rpm=20.0)
    for speed, value in ((6001.0, 1.0), (6019.0, 3.0), (-6030.0, 5.0), (6040.0, math.nan)):
        cut.add('drive', speed, value)
    cut.add('coast', 6001.0, 7.0)
    speed, amplitude = cut.cut('drive')
    assert speed.tolist() == [6010.0, 6030.0] and amplitude.tolist() == [2.0, 5.0]
    assert cut.blocks('drive') == 3 and cut.flanks() == ('coast', 'drive')
    empty = cut.cut('none')
    assert empty[0].shape == (0,) and empty[1].shape == (0,)


def test_resonances_are_looked_for_again_only_after_the_period_and_new_blocks():
    calls = []
    live = _live(identify=lambda *args, **kwargs: calls.append(args[2]) or [])
    live.tracker.queue = [_revolution_block(S + k, 6000.0 + 20.0 * k, {}) for k in range(25)]
    live.add_block(_block(S))
    live.verdict(S, 0.5)
    assert calls == [10.0, 20.0, 30.0]
    # New blocks within the period: the last search stands; after it: searched again.
    live.tracker.queue = [_revolution_block(2 * S, 7000.0, {})]
    live.add_block(_block(2 * S))
    live.verdict(S + RESONANCE_PERIOD_NS - 1, 0.5e10)
    assert len(calls) == 3
    live.verdict(S + RESONANCE_PERIOD_NS, 0.5e10)
    assert len(calls) == 6
    # Nothing new: no search, whatever the time.
    live.verdict(S + 3 * RESONANCE_PERIOD_NS, 0.5e10)
    assert len(calls) == 6
