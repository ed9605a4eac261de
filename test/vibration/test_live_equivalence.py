"""
Live equals offline: the node's path through LiveVibration gives ``track_orders``' amplitudes.

The same blocks and speed samples of a short run-up, fed to LiveVibration (with the real
OrderTracker) in arrival orders other than the stamp order (delays of either input within
the tracker's reorder window, bursts of blocks), give the same mesh-order amplitudes, speeds
and torques as the offline ``track_orders`` on the stamp-sorted inputs, and they are the
tones sent (the tracker's accuracy on a clean signal).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.vibration.live import LiveVibration, mesh_orders
from hypoid_ros.vibration.records import VibrationBlock
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.tracking import OrderTracker, track_orders
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RATE_HZ = 20_000.0
BLOCK = 200
T0_NS = 1_700_000_000_000_000_000
TONES = {10: 1.0, 20: 2.0, 30: 0.5}
SETTINGS = TrackingSettings()


def _run(seconds=2.0, start_rpm=3000.0, end_rpm=3300.0, speed_rate_hz=500.0):
    """Return a linear run-up: blocks of the tones in shaft angle, and the speed samples."""
    accel = (end_rpm - start_rpm) / 60.0 / seconds      # rev/s^2
    f0 = start_rpm / 60.0
    count = int(seconds * RATE_HZ)
    t = np.arange(count) / RATE_HZ
    revolutions = f0 * t + 0.5 * accel * t ** 2
    signal = sum(a * np.sin(2 * math.pi * order * revolutions) for order, a in TONES.items())
    blocks = [VibrationBlock(T0_NS + int(round(k * 1e9 / RATE_HZ)), RATE_HZ,
                             signal[k:k + BLOCK]) for k in range(0, count, BLOCK)]
    ts = np.arange(int(seconds * speed_rate_hz)) / speed_rate_hz
    # Off the blocks' grid: no speed sample at the very stamp a block ends.
    speed_t = T0_NS + 1_000_000 + np.round(ts * 1e9).astype(np.int64)
    speed = 60.0 * (f0 + accel * (ts + 1e-3))
    torque = np.full(len(ts), 180.0)
    return blocks, speed_t, speed, torque


def _live():
    return LiveVibration(OrderTracker(SETTINGS), SETTINGS.pinion_teeth,
                         SETTINGS.mesh_harmonics, cut_bin_rpm=20.0, warn_ratio=2.0)


def _feed(live, events):
    out = []
    for _, kind, item in sorted(events, key=lambda e: e[0]):
        out += live.add_block(item) if kind == 'block' else live.add_speed(*item)
    return out + live.flush()


def _events(blocks, speed_t, speed, torque, block_delay, speed_delay):
    # A block is sent once its last sample is taken: it arrives after its end.
    events = [(b.end_ns + block_delay(k), 'block', b) for k, b in enumerate(blocks)]
    events += [(int(t) + speed_delay(k), 'speed', (int(t), float(v), float(q)))
               for k, (t, v, q) in enumerate(zip(speed_t, speed, torque))]
    return events


def _as_rows(orders):
    return sorted((o.t_ns, o.speed_rpm, o.torque_n_m, o.flank, o.amplitude) for o in orders)


def test_live_in_any_arrival_order_equals_offline_tracking():
    blocks, speed_t, speed, torque = _run()
    offline = [mesh_orders(o, SETTINGS.pinion_teeth, SETTINGS.mesh_harmonics)
               for o in track_orders(blocks, speed_t, speed, torque, SETTINGS)]
    assert len(offline) >= 8
    window_ns = int(SETTINGS.reorder_window_s * 1e9)
    rng = np.random.default_rng(3)
    jitter = rng.integers(0, window_ns // 2, size=len(blocks) + len(speed_t))
    orders = {
        'in stamp order': (lambda k: 0, lambda k: 0),
        'speed later than its blocks': (lambda k: 0, lambda k: window_ns // 2),
        # The node's case: a block comes after the speed samples it spans, and later.
        'blocks later than the speed': (lambda k: window_ns // 2, lambda k: 0),
        'random delays of both': (lambda k: int(jitter[k]), lambda k: int(jitter[-1 - k])),
        'bursts of five blocks': (lambda k: (4 - k % 5) * 10_000_000, lambda k: 0),
    }
    expected = _as_rows(offline)
    for name, (block_delay, speed_delay) in orders.items():
        live = _live()
        events = _events(blocks, speed_t, speed, torque, block_delay, speed_delay)
        published = _feed(live, events)
        assert _as_rows(published) == expected, name
        assert live.tracker.counters.late_blocks == 0, name
    # And the amplitudes are the tones sent (away from the start of the run).
    for o in offline:
        assert o.amplitude == pytest.approx(tuple(TONES[k] for k in (10, 20, 30)), rel=1e-3)
        assert 3000.0 < o.speed_rpm < 3300.0


def test_the_running_cut_holds_every_revolution_block_whatever_the_order():
    blocks, speed_t, speed, torque = _run()
    cuts = []
    for delay in (lambda k: 0, lambda k: (4 - k % 5) * 10_000_000):
        live = _live()
        done = _feed(live, _events(blocks, speed_t, speed, torque, delay, lambda k: 0))
        cut = live.cuts[1]
        assert cut.blocks('drive') == len(done)
        cuts.append(cut.cut('drive'))
    np.testing.assert_allclose(cuts[0][0], cuts[1][0], rtol=1e-14)
    np.testing.assert_allclose(cuts[0][1], cuts[1][1], rtol=1e-14)
    np.testing.assert_allclose(cuts[0][1], 2.0, rtol=1e-3)
