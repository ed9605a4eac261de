"""Input rate and loss: sequence gaps per publisher stream, timestamp gaps, windows."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import random

from hypoid_ros.monitor.input_loss import InputLoss, MAX_STREAMS, SequenceGaps, StampGaps
import pytest

pytestmark = pytest.mark.unit

MS = 1_000_000


def test_one_publisher_gaps_are_the_missing_numbers():
    gaps = SequenceGaps()
    # A subscriber that joins at number 41 has lost nothing before it.
    got = [gaps.add(k * MS, n) for k, n in enumerate([41, 42, 45, 46, 50])]
    assert got == [0, 0, 2, 0, 3]
    assert gaps.streams == 1


def test_random_drops_of_one_publisher_are_counted_exactly():
    rng = random.Random(7)
    sent = list(range(1, 5001))
    kept = [n for n in sent if rng.random() > 0.3 or n == 1]
    gaps = SequenceGaps()
    lost = sum(gaps.add(k * MS, n) for k, n in enumerate(kept))
    # Nothing is known after the last sample taken: the tail is not loss (yet).
    assert lost == kept[-1] - len(kept)


def test_two_interleaved_publishers_and_a_restart():
    gaps = SequenceGaps()
    a = list(range(1000, 1100))
    b = list(range(1, 101))
    lost_a = {1010, 1011, 1050}
    lost_b = {7, 8, 9, 60}
    got = 0
    t = 0
    for na, nb in zip(a, b):
        for n, dropped in ((na, lost_a), (nb, lost_b)):
            if n not in dropped:
                t += MS
                got += gaps.add(t, n)
    assert got == len(lost_a) + len(lost_b)
    assert gaps.streams == 2
    # A restarted publisher counts from 1 again: a new stream, nothing lost.
    assert gaps.add(t + MS, 1) == 0
    assert gaps.add(t + 2 * MS, 2) == 0
    assert gaps.streams == 3


def test_streams_are_bounded_the_stalest_goes():
    gaps = SequenceGaps()
    for k in range(MAX_STREAMS + 3):
        # Each number below every stream's last: a new publisher each time.
        gaps.add(k * MS, 10_000 - 100 * k)
    assert gaps.streams == MAX_STREAMS


def test_stamp_gaps_against_the_median_period():
    gaps = StampGaps()
    period = MS  # 1 kHz
    stamps = [k * period for k in range(100)]
    # Small jitter around the period must not count as loss.
    jitter = [s + (period // 5 if k % 3 == 0 else 0) for k, s in enumerate(stamps)]
    dropped = {30, 31, 32, 70}
    lost = sum(gaps.add(s) for k, s in enumerate(jitter) if k not in dropped)
    assert lost == len(dropped)
    assert gaps.period_s == pytest.approx(1e-3, rel=0.25)


def test_stamp_gaps_need_a_measured_period_first():
    gaps = StampGaps()
    # Before MIN_PERIODS periods are known no gap can be judged.
    assert [gaps.add(s) for s in (0, 10 * MS, 11 * MS)] == [0, 0, 0]
    assert gaps.period_s is None
    # A repeated or earlier stamp is neither a period nor a gap.
    assert gaps.add(11 * MS) == 0 and gaps.add(5 * MS) == 0


def test_window_rate_and_loss_percent():
    loss = InputLoss(window_s=1.0)
    t0 = 5_000 * MS
    seq = 0
    # 1 s at 1 kHz with every 10th sample lost, then 1 s at 500 Hz without loss.
    for k in range(1000):
        seq += 1
        if k % 10 == 9:
            continue
        loss.add(t0 + k * MS, seq, None)
    report = loss.report(t0 + 1000 * MS)
    assert report.window_s == pytest.approx(1.0)
    assert report.window_received == 900 and report.window_lost == 99
    # The last sample of the window was lost: it is counted with the next one taken.
    assert report.rate_hz == pytest.approx(900.0)
    assert report.loss_percent == pytest.approx(100.0 * 99 / 999)
    assert report.method == 'sequence'
    for k in range(500):
        seq += 1
        loss.add(t0 + 1000 * MS + 2 * k * MS, seq, None)
    report = loss.report(t0 + 2000 * MS)
    assert report.window_received == 500 and report.window_lost == 1
    assert report.rate_hz == pytest.approx(500.0)
    assert (report.received, report.lost) == (1400, 100)
    assert report.total_loss_percent == pytest.approx(100.0 * 100 / 1500)
    # Inputs stop: the next window reports no rate and no loss.
    report = loss.report(t0 + 3500 * MS)
    assert report.rate_hz == 0.0 and report.loss_percent == 0.0


def test_no_window_before_one_ends_and_stamp_fallback():
    loss = InputLoss(window_s=2.0)
    assert loss.report(0).rate_hz is None and loss.report(0).loss_percent is None
    for k in range(50):
        if k in (20, 21):
            continue
        # No sequence number (0: the middleware's 'unsupported'): the stamps judge.
        loss.add(k * MS, 0, 10 * MS + k * MS)
    assert loss.lost == 2 and loss.method == 'stamp'
    assert loss.report(MS).window_s is None
