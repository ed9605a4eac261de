"""
replay's pacing on a virtual clock: when each message and each /clock tick goes out.

The player reads ``time.monotonic`` and sleeps with ``time.sleep``; here both run on a clock
the test owns, so the schedule is checked exactly, whatever the machine's load (delivery
over real DDS is tested in test_replay.py).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
import types

from hypoid_ros.analysis.sample_traces import Trace
from hypoid_ros.ros import replay
from hypoid_ros.ros.sample_bags import write_bag
import numpy as np
import pytest

pytestmark = pytest.mark.unit

SAMPLES = 101  # 2 s of bag time at 50 Hz


class VirtualTime:
    """monotonic() and sleep() on a clock that only sleep() advances."""

    def __init__(self):
        self.now = 100.0

    def monotonic(self):
        return self.now

    def sleep(self, seconds):
        assert seconds >= 0.0
        self.now += seconds


class RecordingPublisher:
    def __init__(self, clock, topic):
        self.clock, self.topic, self.sent = clock, topic, []

    def publish(self, msg):
        # The player reuses its /clock message: keep what it was when sent.
        self.sent.append((self.clock.now, copy.deepcopy(msg)))

    def get_subscription_count(self):
        return 1


class StubNode:
    """The part of an rclpy node the player uses."""

    def __init__(self, clock):
        self.clock = clock
        self.context = types.SimpleNamespace(ok=lambda: True)
        self.publishers = {}

    def create_publisher(self, msg_type, topic, qos):
        self.publishers[topic] = RecordingPublisher(self.clock, topic)
        return self.publishers[topic]


@pytest.fixture
def small_bag(tmp_path):
    path = tmp_path / 'small.mcap'
    values = np.arange(SAMPLES, dtype=float)
    write_bag(str(path), Trace(values, -values))
    return path


@pytest.mark.parametrize('rate', [0.5, 2.0, 10.0])
def test_messages_leave_at_their_bag_time_over_rate(small_bag, monkeypatch, rate):
    clock = VirtualTime()
    monkeypatch.setattr(replay, 'time', clock)
    playlist = replay.Playlist(str(small_bag), exclude=(replay.CLOCK_TOPIC,))
    node = StubNode(clock)
    player = replay.Player(node, playlist, rate, clock_hz=50.0)
    start = clock.now
    assert player.play_once()
    speed = node.publishers['/pinion_speed'].sent
    assert len(speed) == SAMPLES and player.published == 2 * SAMPLES
    # Sample k of the bag is at k * 20 ms of bag time: on the wall it leaves at k * 20 ms
    # / rate after the start, never early and never later than the next check.
    for k, (t_s, _) in enumerate(speed):
        target = start + k * 0.02 / rate
        assert target - 1e-9 <= t_s <= target + 1e-9, (k, t_s - start)
    # /clock: 50 ticks per wall second, each carrying the bag time of its wall time.
    ticks = node.publishers[replay.CLOCK_TOPIC].sent
    duration_s = 2.0 / rate
    assert len(ticks) == pytest.approx(50.0 * duration_s, abs=1.0)
    for t_s, msg in ticks:
        bag_ns = msg.clock.sec * 10**9 + msg.clock.nanosec
        expected = playlist.start_ns + (t_s - start) * rate * 1e9
        assert abs(bag_ns - expected) <= 1.0
    gaps = np.diff([t for t, _ in ticks])
    assert np.allclose(gaps, 0.02, atol=1e-9)


def test_a_delay_holds_the_clock_at_the_bag_start(small_bag, monkeypatch):
    # --delay with a clock: a subscriber on sim time has /clock before the first message.
    clock = VirtualTime()
    monkeypatch.setattr(replay, 'time', clock)
    playlist = replay.Playlist(str(small_bag), exclude=(replay.CLOCK_TOPIC,))
    node = StubNode(clock)
    player = replay.Player(node, playlist, 1.0, clock_hz=50.0)
    start = clock.now
    assert player.hold(1.0)
    assert clock.now == pytest.approx(start + 1.0)
    ticks = node.publishers[replay.CLOCK_TOPIC].sent
    # One at the start and one every 20 ms (float steps may add one at the very end).
    assert 51 <= len(ticks) <= 52
    assert {m.clock.sec * 10**9 + m.clock.nanosec for _, m in ticks} == {playlist.start_ns}
    assert node.publishers['/pinion_speed'].sent == []
    # Without a clock it only waits.
    quiet = replay.Player(StubNode(clock), playlist, 1.0, clock_hz=None)
    before = clock.now
    assert quiet.hold(0.5) and clock.now == pytest.approx(before + 0.5)


def _checked_player(small_bag, monkeypatch, running, refuse_at):
    """
    Return (player, checked): 10 Hz, no clock, the context up while ``running[0]``.

    The payload check records each payload in ``checked`` and raises the binding's
    TypeError at the ``refuse_at``-th, where ``running[0]`` is set to the second item
    of ``running`` first (False: the shutdown has reached the context).
    """
    clock = VirtualTime()
    monkeypatch.setattr(replay, 'time', clock)
    playlist = replay.Playlist(str(small_bag), exclude=(replay.CLOCK_TOPIC,))
    node = StubNode(clock)
    player = replay.Player(node, playlist, 10.0, clock_hz=None)
    node.context = types.SimpleNamespace(ok=lambda: running[0])
    checked = []

    def deserialize(data, msg_type):
        checked.append(data)
        if len(checked) == refuse_at:
            running[0] = running[1]
            raise TypeError('Unable to convert function return value to a Python type!')

    monkeypatch.setattr(replay, 'deserialize_message', deserialize)
    return player, checked


def test_a_shutdown_inside_the_payload_check_is_no_bad_payload(small_bag, monkeypatch):
    # Ctrl-C while a payload deserializes makes the binding raise (a TypeError) after
    # rclpy's handler shut the context down: play stops, nothing is counted as invalid.
    running = [True, False]
    player, checked = _checked_player(small_bag, monkeypatch, running, 11)
    assert not player.play_once()
    assert player.invalid == 0 and player.first_invalid is None
    assert player.published == 10
    # A payload that does not deserialize while running is still counted.
    running[0] = True
    monkeypatch.setattr(replay, 'deserialize_message', lambda data, msg_type: 1 / 0)
    assert player.play_once()
    assert player.invalid == 2 * SAMPLES and player.published == 10


def test_a_payload_refused_once_then_read_is_played(small_bag, monkeypatch):
    # The binding's error from a Ctrl-C can come before the context reports the shutdown:
    # a payload refused once, with the context up, and read on the second try is played.
    player, checked = _checked_player(small_bag, monkeypatch, [True, True], 11)
    assert player.play_once()
    assert player.invalid == 0 and player.first_invalid is None
    assert player.published == 2 * SAMPLES and len(checked) == 2 * SAMPLES + 1
