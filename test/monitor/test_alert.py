"""Alert building blocks: latch hysteresis and dwell, speed trend, critical-band geometry."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import random

from hypoid_ros.monitor.alert import Latch
from hypoid_ros.monitor.conditions import CriticalIndex, Limits, time_to_reach
from hypoid_ros.monitor.trend import SpeedTrend
from hypoid_ros.surface.sample import CriticalSpeed
import pytest

pytestmark = pytest.mark.unit


def KV(kv_warn):
    """Limits judging bands by their K_v peak only."""
    return Limits(kv_warn=kv_warn)


def crit(speed, kv_peak, index=0):
    return CriticalSpeed(speed, speed * 2.0, index, f'mode {index}', 1, kv_peak=kv_peak)


def test_latch_raises_only_after_uninterrupted_dwell():
    latch = Latch()
    assert not latch.update(0.0, True, False, 0.1, 1.0)
    assert not latch.update(0.05, True, False, 0.1, 1.0)
    # Interruption restarts the dwell.
    assert not latch.update(0.06, False, True, 0.1, 1.0)
    assert not latch.update(0.07, True, False, 0.1, 1.0)
    assert not latch.update(0.15, True, False, 0.1, 1.0)
    assert latch.update(0.17, True, False, 0.1, 1.0)
    assert latch.active


def test_latch_holds_inside_hysteresis_and_clears_after_dwell():
    latch = Latch()
    latch.update(0.0, True, False, 0.0, 1.0)
    assert latch.active
    # Neither set nor clear: stays.
    for k in range(50):
        latch.update(0.1 * k, False, False, 0.0, 1.0)
    assert latch.active
    assert not latch.update(10.0, False, True, 0.0, 1.0)
    assert not latch.update(10.9, False, True, 0.0, 1.0)
    assert latch.update(11.0, False, True, 0.0, 1.0)
    assert not latch.active


def test_latch_does_not_chatter_on_noise():
    rng = random.Random(3)
    latch = Latch()
    changes = 0
    for k in range(5000):
        x = 1.0 + rng.gauss(0.0, 0.05)
        # Set at x >= 1.0, clear at x < 0.9: noise around the set level raises once.
        changes += latch.update(k * 1e-3, x >= 1.0, x < 0.9, 0.0, 0.5)
    assert changes == 1


def test_trend_slope_of_ramp_and_precision_far_from_zero():
    trend = SpeedTrend(0.5)
    assert trend.rate() is None
    t0 = 1.0e6  # a clock a million seconds in: sums stay precise
    for k in range(3000):
        t = t0 + k * 1e-3
        trend.add(t, 100.0 + 20.0 * (t - t0))
    assert trend.rate() == pytest.approx(20.0, rel=1e-6)


def test_trend_needs_half_a_window():
    trend = SpeedTrend(1.0)
    for k in range(100):
        trend.add(k * 1e-3, 100.0 + k)
    assert trend.rate() is None
    for k in range(100, 600):
        trend.add(k * 1e-3, 100.0 + k)
    assert trend.rate() == pytest.approx(1000.0)


def test_trend_noise_averaged():
    rng = random.Random(1)
    trend = SpeedTrend(1.0)
    for k in range(2000):
        t = k * 1e-3
        trend.add(t, 200.0 - 10.0 * t + rng.gauss(0.0, 1.0))
    assert trend.rate() == pytest.approx(-10.0, abs=1.0)


def test_critical_index_nearest_band_and_approach():
    idx = CriticalIndex([crit(400.0, 2.5, 2), crit(100.0, 1.8, 0), crit(250.0, 1.2, 1)], 0.05)
    assert [c.speed_rad_s for c in idx.criticals] == [100.0, 250.0, 400.0]
    assert idx.nearest(180.0).speed_rad_s == 250.0
    assert idx.nearest(170.0).speed_rad_s == 100.0
    assert idx.nearest(1e4).speed_rad_s == 400.0
    # Band: 100 +/- 5 at multiple 1; the 250 critical is not dangerous at kv_warn 1.5.
    assert idx.in_band(104.9, KV(1.5), 1.0).speed_rad_s == 100.0
    assert idx.in_band(105.1, KV(1.5), 1.0) is None
    assert idx.in_band(107.0, KV(1.5), 1.5).speed_rad_s == 100.0
    assert idx.in_band(250.0, KV(1.5), 1.0) is None
    assert idx.in_band(250.0, KV(1.1), 1.0).speed_rad_s == 250.0
    # Accelerating at 10 rad/s^2 from 80: the band edge 95 is 1.5 s away.
    a = idx.approach(80.0, 10.0, KV(1.5), 1.0)
    assert a.critical.speed_rad_s == 100.0 and a.time_s == pytest.approx(1.5)
    # Past the first band the next dangerous one is 400 (edge 380), 250 is skipped.
    a = idx.approach(200.0, 10.0, KV(1.5), 1.0)
    assert a.critical.speed_rad_s == 400.0 and a.time_s == pytest.approx(18.0)
    # Decelerating from 200 reaches the upper edge of the 100 band (105).
    a = idx.approach(200.0, -19.0, KV(1.5), 1.0)
    assert a.critical.speed_rad_s == 100.0 and a.time_s == pytest.approx(5.0)
    assert idx.approach(100.0, 10.0, KV(1.5), 1.0).critical.speed_rad_s == 400.0
    assert idx.approach(500.0, 10.0, KV(1.5), 1.0) is None
    assert idx.approach(80.0, None, KV(1.5), 1.0) is None


def test_time_to_reach():
    assert time_to_reach(90.0, 5.0, 100.0) == pytest.approx(2.0)
    assert time_to_reach(90.0, -5.0, 100.0) == math.inf
    assert time_to_reach(90.0, None, 100.0) == math.inf
    assert time_to_reach(90.0, 0.0, 100.0) == math.inf


def test_in_band_matches_a_full_scan_with_overlapping_bands():
    rng = random.Random(5)
    crits = [crit(rng.uniform(50.0, 1000.0), rng.uniform(1.0, 3.0), i) for i in range(40)]
    idx = CriticalIndex(crits, 0.05)
    for _ in range(2000):
        speed = rng.uniform(0.0, 1100.0)
        for kv_warn, multiple in ((1.5, 1.0), (1.2, 2.5)):
            inside = [c for c in crits if c.kv_peak >= kv_warn and
                      abs(speed - c.speed_rad_s) <= multiple * 0.05 * c.speed_rad_s]
            best = min(inside, key=lambda c: abs(speed - c.speed_rad_s)) if inside else None
            assert idx.in_band(speed, KV(kv_warn), multiple) == best


def flank_crit(speed, kv_peak, zeta, flank, index=0):
    return CriticalSpeed(speed, speed * 2.0, index, f'mode {index}', 1, kv_peak=kv_peak,
                         flank=flank, damping_ratio=zeta)


def test_band_width_is_each_modes_own_damping():
    # A lightly damped mode above a well damped one: the upper edges do not ascend.
    wide = flank_crit(100.0, 2.0, 0.20, 'drive', 0)
    narrow = flank_crit(110.0, 2.0, 0.01, 'drive', 1)
    idx = CriticalIndex([narrow, wide], 0.05)
    assert idx.in_band(119.0, KV(1.5), 1.0) is wide          # 100 +/- 20
    assert idx.in_band(80.5, KV(1.5), 1.0) is wide
    assert idx.in_band(110.5, KV(1.5), 1.0) is narrow        # closest of the two
    assert idx.in_band(121.0, KV(1.5), 1.0) is None
    assert idx.in_band(112.0, KV(1.5), 1.0) is wide          # outside 110 +/- 1.1
    # Approaches use each band's own edges: from 0 at 10 rad/s^2 the wide band's 80 comes
    # first; from 150 down at -1 rad/s^2 its upper edge 120 comes before the narrow 111.1;
    # from 112 down (inside the wide band already) the narrow band's 111.1.
    assert idx.approach(0.0, 10.0, KV(1.5), 1.0).time_s == pytest.approx(8.0)
    a = idx.approach(150.0, -1.0, KV(1.5), 1.0)
    assert a.critical is wide and a.time_s == pytest.approx(30.0)
    a = idx.approach(112.0, -1.0, KV(1.5), 1.0)
    assert a.critical is narrow and a.time_s == pytest.approx(112.0 - 111.1)
    # No ratio on the critical: the index's zeta applies.
    plain = CriticalIndex([crit(100.0, 2.0)], 0.05)
    assert plain.in_band(104.9, KV(1.5), 1.0) is not None
    assert plain.in_band(105.1, KV(1.5), 1.0) is None


def test_in_band_with_own_widths_matches_a_full_scan():
    rng = random.Random(11)
    crits = [flank_crit(rng.uniform(50.0, 1000.0), rng.uniform(1.0, 3.0),
                        rng.uniform(0.005, 0.15), rng.choice(('drive', 'coast', None)), i)
             for i in range(40)]
    idx = CriticalIndex(crits, 0.05)
    for _ in range(2000):
        speed = rng.uniform(0.0, 1100.0)
        flank = rng.choice(('drive', 'coast', 'none'))
        loaded = 'drive' if flank == 'none' else flank
        for kv_warn, multiple in ((1.5, 1.0), (1.2, 2.5)):
            inside = [c for c in crits if c.kv_peak >= kv_warn and c.flank in (None, loaded)
                      and abs(speed - c.speed_rad_s) <= multiple * c.damping_ratio
                      * c.speed_rad_s]
            best = min(inside, key=lambda c: abs(speed - c.speed_rad_s)) if inside else None
            assert idx.for_flank(flank).in_band(speed, KV(kv_warn), multiple) == best


def test_only_the_loaded_flanks_criticals_count():
    drive = flank_crit(100.0, 2.0, 0.05, 'drive', 0)
    coast = flank_crit(106.0, 2.0, 0.05, 'coast', 1)
    idx = CriticalIndex([drive, coast], 0.05)
    assert idx.for_flank('drive').in_band(104.0, KV(1.5), 1.0) is drive
    assert idx.for_flank('coast').in_band(104.0, KV(1.5), 1.0) is coast
    assert idx.for_flank('none').in_band(104.0, KV(1.5), 1.0) is drive
    assert idx.for_flank('coast').in_band(96.0, KV(1.5), 1.0) is None
    assert idx.for_flank(None).in_band(104.0, KV(1.5), 1.0) is coast
    assert idx.for_flank('coast').approach(50.0, 1.0, KV(1.5), 1.0).critical is coast
