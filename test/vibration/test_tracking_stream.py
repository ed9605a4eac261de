"""
The streaming tracker: arrival order, gaps, late blocks, the speed reference, settings.

Results depend on the stamps only: the same inputs in another arrival order (within the
reorder window, or any order when the window covers the whole recording) give bit-identical
revolution blocks. Every abnormal input is a defined state with a counter.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.common.levels import Level
from hypoid_ros.vibration import tracking
from hypoid_ros.vibration.records import VibrationBlock
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.tracking import OrderTracker, track_orders
import numpy as np
import pytest

pytestmark = pytest.mark.unit

COMPONENTS = {10: 1.0, 20: 0.5j, 30: 0.25}


def _events(rec):
    """All inputs as (stamp, kind, payload), in stamp order."""
    items = [(b.stamp_ns, 'block', b) for b in rec.blocks]
    items += [(t, 'speed', (t, n, q)) for t, n, q in zip(
        rec.speed_t_ns.tolist(), rec.speed_rpm.tolist(), rec.torque_n_m.tolist())]
    return sorted(items, key=lambda item: item[0])


def _feed(tracker, events):
    out = []
    for _, kind, payload in events:
        if kind == 'block':
            out += tracker.add_block(payload)
        else:
            tracker.add_speed(*payload)
    return out + tracker.flush()


def _same(a, b):
    assert len(a) == len(b) > 0
    for x, y in zip(a, b):
        assert (x.t_ns, x.speed_rpm, x.speed_spread_rpm, x.torque_n_m, x.flank) == (
            y.t_ns, y.speed_rpm, y.speed_spread_rpm, y.torque_n_m, y.flank)
        assert np.array_equal(x.amplitude, y.amplitude, equal_nan=True)


def test_arrival_order_within_the_reorder_window_does_not_change_a_bit(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=2.0, snr_db=20.0)
    events = _events(rec)
    ref = _feed(OrderTracker(), events)
    rng = np.random.default_rng(11)
    for _ in range(3):
        # Each input delayed by up to 80 ms (window 100 ms), across both inputs.
        delay = rng.uniform(0.0, 0.08e9, len(events))
        shuffled = [events[i] for i in np.argsort([e[0] + d for e, d in zip(events, delay)])]
        tracker = OrderTracker()
        _same(ref, _feed(tracker, shuffled))
        assert tracker.counters.late_blocks == tracker.counters.late_speed_samples == 0


def test_any_arrival_order_when_the_window_covers_the_recording(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=1.0)
    settings = TrackingSettings(reorder_window_s=5.0, speed_timeout_s=10.0)
    events = _events(rec)
    ref = _feed(OrderTracker(settings), events)
    shuffled = [events[i] for i in np.random.default_rng(3).permutation(len(events))]
    _same(ref, _feed(OrderTracker(settings), shuffled))
    _same(ref, track_orders(rec.blocks, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m,
                            settings))


def test_a_gap_discards_the_block_in_progress_and_is_never_bridged(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=2.0)
    ref = track_orders(rec.blocks, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m)
    lost = rec.blocks[100]
    blocks = rec.blocks[:100] + rec.blocks[101:]
    tracker = OrderTracker()
    events = [e for e in _events(rec) if e[2] is not lost]
    out = _feed(tracker, events)
    assert tracker.counters.gaps == 1
    assert tracker.counters.discarded_revolution_blocks == 1
    assert tracker.counters.blocks == len(blocks)
    gap_from, gap_to = lost.stamp_ns, lost.end_ns
    # No block spans the missing samples; those that do not touch it are unchanged
    # before the gap, and after it as correct as ever.
    for item in out:
        half = 0.5 * 10 * 60e9 / abs(item.speed_rpm)
        assert item.t_ns + half < gap_from or item.t_ns - half > gap_to

    def ends_before_gap(item):
        return item.t_ns + 0.5 * 10 * 60e9 / abs(item.speed_rpm) < gap_from

    _same([item for item in out if item.t_ns < gap_from],
          [item for item in ref if ends_before_gap(item)])
    after = np.array([item.amplitude for item in out if item.t_ns > gap_to])
    np.testing.assert_allclose(after[:, [0]], 0.0, atol=2e-4)  # order 8: nothing there
    assert len(out) == len(ref) - 1 or len(out) == len(ref) - 2


def test_gap_state_and_late_block_state(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=1.0)
    tracker = OrderTracker()
    events = [e for e in _events(rec) if e[2] is not rec.blocks[50]]
    _feed(tracker, events)
    # The state reports the gap until a revolution block completes again; here one did.
    assert tracker.counters.gaps == 1
    assert tracker.state.condition == tracking.OK
    state_after_gap = OrderTracker()
    _feed(state_after_gap, [e for e in _events(rec) if e[0] <= rec.blocks[55].stamp_ns
                            and e[2] is not rec.blocks[50]])
    assert state_after_gap.state.level == Level.WARN
    assert state_after_gap.state.condition == tracking.GAP
    assert 'gap of 10.000 ms' in state_after_gap.state.message
    # A block older than what was processed is dropped and counted.
    before = tracker.counters.revolution_blocks
    assert tracker.add_block(rec.blocks[10]) == []
    assert tracker.counters.late_blocks == 1
    assert tracker.state.condition == tracking.LATE and tracker.state.level == Level.WARN
    assert tracker.counters.revolution_blocks == before


def test_no_vibration_input_and_no_speed_reference(synthetic):
    tracker = OrderTracker()
    assert tracker.state.condition == tracking.NO_INPUT
    assert tracker.state.level == Level.STALE
    rec = synthetic.make_runup(COMPONENTS, duration=3.0)
    out = []
    for block in rec.blocks:
        out += tracker.add_block(block)
    out += tracker.flush()
    assert out == []
    assert tracker.state.condition == tracking.NO_SPEED
    assert tracker.state.level == Level.STALE
    # Memory stays bounded: at most the speed timeout of samples is held.
    assert tracker.held_samples <= 0.5 * 20000 + 400
    # Speed without vibration: the state says the vibration is missing.
    speed_only = OrderTracker()
    for t, n in zip(rec.speed_t_ns.tolist(), rec.speed_rpm.tolist()):
        speed_only.add_speed(t, n, 10.0)
    assert speed_only.state.condition == tracking.NO_INPUT


def test_a_stale_speed_reference_discards_and_recovers(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=2.0)
    t = rec.speed_t_ns
    hole = (t > synthetic.EPOCH_NS + 0.8e9) & (t < synthetic.EPOCH_NS + 1.0e9)
    tracker = OrderTracker()
    events = [e for e in _events(rec) if not (e[1] == 'speed' and e[0] in set(t[hole]))]
    out = _feed(tracker, events)
    assert tracker.counters.discarded_revolution_blocks >= 1
    for item in out:
        half = 0.5 * 10 * 60e9 / abs(item.speed_rpm)
        assert item.t_ns + half < synthetic.EPOCH_NS + 0.8e9 or (
            item.t_ns - half >= synthetic.EPOCH_NS + 1.0e9 - 1.0)
    assert any(item.t_ns > synthetic.EPOCH_NS + 1.1e9 for item in out)
    amplitude = np.array([item.amplitude for item in out])
    np.testing.assert_allclose(amplitude[:, 2], 1.0, atol=2e-4)  # order 10
    partial = OrderTracker()
    _feed(partial, [e for e in events if e[0] < synthetic.EPOCH_NS + 0.95e9])
    assert partial.state.condition == tracking.NO_SPEED


def test_speed_too_low_for_tracking(synthetic):
    rec = synthetic.make_runup({10: 1.0}, n0=300.0, n1=400.0, duration=2.0)
    tracker = OrderTracker()
    assert _feed(tracker, _events(rec)) == []
    assert tracker.state.condition == tracking.TOO_SLOW
    assert '500 rpm' in tracker.state.message
    assert tracker.held_samples < 0.5 * 20000


def test_coast_and_reverse_rotation(synthetic):
    rec = synthetic.make_runup({10: 1.0}, n0=-6000.0, n1=-5000.0, duration=1.0, torque=50.0)
    out = track_orders(rec.blocks, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m)
    assert out and all(item.speed_rpm < 0 and item.flank == 'coast' for item in out)
    np.testing.assert_allclose([item.amplitude[2] for item in out], 1.0, atol=2e-4)


@pytest.mark.parametrize('field, value', [
    ('revolutions_per_block', 0), ('samples_per_revolution', 64), ('window', 'kaiser'),
    ('pinion_teeth', 2.5), ('max_gap_s', -1.0), ('speed_timeout_s', 0.05),
    ('antialias_fraction', 1.0), ('min_speed_rpm', float('nan'))])
def test_bad_settings_name_the_field(field, value):
    with pytest.raises(ConfigError) as caught:
        TrackingSettings(**{field: value})
    assert caught.value.field == field


def test_a_bad_block_is_refused():
    with pytest.raises(ConfigError, match='sample_rate_hz'):
        OrderTracker().add_block(VibrationBlock(0, 0.0, np.zeros(3)))


def test_a_single_missing_sample_is_a_gap(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=1.0)
    short = rec.blocks[40]
    rec.blocks[40] = VibrationBlock(short.stamp_ns, short.sample_rate_hz, short.samples[:-1])
    tracker = OrderTracker()
    _feed(tracker, _events(rec))
    assert tracker.counters.gaps == 1


def test_a_sensor_clock_drifting_against_its_rate_is_followed(synthetic):
    # The sensor samples at 20001 Hz but declares 20000 Hz; its stamps are true. The
    # stamps drift 50 us per second from the declared grid, 0.5 us per block: no gap, and
    # the samples are placed on the clock the stamps give.
    true_rate = 20001.0
    rec = synthetic.make_runup(COMPONENTS, duration=3.0, rate=true_rate)
    blocks = [VibrationBlock(b.stamp_ns, 20000.0, b.samples) for b in rec.blocks]
    tracker = OrderTracker()
    out = []
    for block in blocks:
        out += tracker.add_block(block)
        for t, n, q in zip(rec.speed_t_ns.tolist(), rec.speed_rpm.tolist(),
                           rec.torque_n_m.tolist()):
            if block.stamp_ns - 10_000_000 < t <= block.stamp_ns:
                tracker.add_speed(t, n, q)
    out += tracker.flush()
    assert tracker.counters.gaps == 0 and len(out) > 25
    amplitude = np.array([item.amplitude for item in out])
    orders = list(out[0].orders)
    for order, c in COMPONENTS.items():
        np.testing.assert_allclose(amplitude[:, orders.index(order)], abs(c), atol=3e-4)


def test_imu_stamps_jittering_within_half_a_sample_are_no_gaps(synthetic):
    rec = synthetic.make_runup({10: 1.0}, n0=3000.0, n1=3200.0, duration=2.0, rate=2000.0,
                               block=1)
    jitter = np.random.default_rng(2).uniform(-100e3, 100e3, len(rec.blocks)).astype(int)
    blocks = [VibrationBlock(b.stamp_ns + int(d), b.sample_rate_hz, b.samples)
              for b, d in zip(rec.blocks, jitter)]
    tracker = OrderTracker()
    out = track_orders(blocks, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m)
    _feed(tracker, sorted([(b.stamp_ns, 'block', b) for b in blocks]
                          + [e for e in _events(rec) if e[1] == 'speed'],
                          key=lambda e: e[0]))
    assert tracker.counters.gaps == 0 and tracker.counters.late_blocks == 0
    assert len(out) > 5
    # The samples are placed at their stamps, as sampling times: +-100 us uniform jitter
    # (58 us rms) at 500 Hz is a phase noise of 0.18 rad rms, which costs the coherent
    # amplitude of independently shifted samples exp(-0.18^2 / 2) = 0.984 (measured 0.988:
    # the filter sees neighbouring shifts together).
    phase = 2.0 * np.pi * 500.0 * 200e-6 / np.sqrt(12.0)
    mean = np.mean([item.amplitude[2] for item in out])
    assert np.exp(-0.5 * phase ** 2) - 0.002 < mean < 0.995


@pytest.mark.parametrize('rate_hz', [999.0, 1000.0, 2000.0])
def test_a_block_start_on_a_speed_stamp_is_tracked(rate_hz):
    # At 1000 and 2000 Hz the first block's start (lead margin / rate) falls on a speed
    # stamp every 2 ms: its float seconds and the stamp's ns round to either side, and the
    # speed sample at or before the start must still be held.
    n = int(3 * rate_hz)
    t = np.arange(n) / rate_hz
    # Order 10 at 1500 rpm: 250 Hz, inside the band of each rate.
    signal = np.cos(10 * 2 * np.pi * 1500.0 / 60.0 * t)
    blocks = [VibrationBlock(int(round(k * 1e9 / rate_hz)), rate_hz, signal[k:k + 10])
              for k in range(0, n, 10)]
    stamps = np.arange(0, 3_000_000_000, 2_000_000, dtype=np.int64)
    out = track_orders(blocks, stamps, np.full(len(stamps), 1500.0),
                       np.full(len(stamps), 50.0), TrackingSettings())
    # 75 revolutions in blocks of 10, the first one after the filter's lead margin.
    assert len(out) == 7
    assert all(abs(o.amplitude[list(o.orders).index(10.0)] - 1.0) < 1e-3 for o in out)
