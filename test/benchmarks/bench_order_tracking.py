"""
Cost of order tracking per second of signal at the node's input rate, against baselines.

In one process, on a synthetic run-up (4500 -> 9500 rpm, orders 10, 20, 30 and sidebands)
at ``--rate`` Hz in blocks of ``--block`` samples (10 ms at 20 kHz) with speed
samples at 1 kHz: the OrderTracker fed block by block as the node feeds it, against two
baselines on the same data: copying every block into one buffer (the least a subscriber
does) and a plain scipy rfft of each revolution block's worth of raw samples (the
transform alone, no tracking). Best of ``--repeat`` runs each, interleaved; prints the
seconds per second of signal, the real-time factor (signal seconds per processing second
on one core) and the ratios. The script exits 1 unless every tracked mesh-harmonic
amplitude is within 0.05 % of the synthetic truth (the signal is noise-free: the cost does
not depend on the values); ratios are printed, never asserted. ``--quick``: 2 s of signal, one run.

Run from the repository root: ``bash run.sh exec python
test/benchmarks/bench_order_tracking.py [--seconds 20] [--rate 20000] [--block 200]
[--quick]``
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import argparse
import os
import sys
import time

from hypoid_ros.vibration.records import VibrationBlock
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.tracking import OrderTracker
import numpy as np
from scipy import fft

COMPONENTS = {10: 1.0, 20: 0.6, 30: 0.4, 9: 0.2, 11: 0.2, 19: 0.15, 21: 0.15}
MESH = (10.0, 20.0, 30.0)
LIMIT = 5e-4


def synthetic(seconds, rate, block):
    """Return (blocks, speed events) of a run-up: events (t_ns, rpm, N*m) in stamp order."""
    n0, n1 = 4500.0, 9500.0
    alpha = (n1 - n0) / seconds
    t = np.arange(int(seconds * rate)) / rate
    revolutions = n0 * t / 60.0 + alpha * t * t / 120.0
    signal = sum(a * np.cos(2.0 * np.pi * q * revolutions) for q, a in COMPONENTS.items())
    blocks = [VibrationBlock(int(round(i * 1e9 / rate)), rate, signal[i:i + block])
              for i in range(0, t.size, block)]
    ts = np.arange(0.0, seconds + 0.2, 1e-3)
    speed = [(int(round(x * 1e9)), n0 + alpha * x, 100.0) for x in ts]
    return blocks, speed


def run_tracker(blocks, speed):
    """Feed the tracker as the node does (speed as it comes, then each block)."""
    tracker = OrderTracker()
    out = []
    k = 0
    start = time.perf_counter()
    for block in blocks:
        while k < len(speed) and speed[k][0] <= block.end_ns:
            tracker.add_speed(*speed[k])
            k += 1
        out.extend(tracker.add_block(block))
    seconds = time.perf_counter() - start
    return seconds, out + tracker.flush()


def run_copy(blocks):
    """Copy each block's samples into one buffer: the bare subscriber's work."""
    total = sum(len(b.samples) for b in blocks)
    start = time.perf_counter()
    buffer = np.empty(total)
    at = 0
    for block in blocks:
        buffer[at:at + len(block.samples)] = block.samples
        at += len(block.samples)
    return time.perf_counter() - start


def run_fft(blocks, rate):
    """One rfft of each revolution block's worth of raw samples (no tracking)."""
    settings = TrackingSettings()
    samples = np.concatenate([b.samples for b in blocks])
    # Revolution blocks at the run-up's mean speed, 7000 rpm.
    size = int(rate * 60.0 * settings.revolutions_per_block / 7000.0)
    window = np.hanning(size)
    start = time.perf_counter()
    for at in range(0, samples.size - size, size):
        np.abs(fft.rfft(window * samples[at:at + size]))
    return time.perf_counter() - start


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--seconds', type=float, default=20.0, help='signal length (s)')
    parser.add_argument('--rate', type=float, default=20000.0, help='sample rate (Hz)')
    parser.add_argument('--block', type=int, default=200, help='samples per block')
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--quick', action='store_true', help='2 s of signal, one run')
    args = parser.parse_args(argv)
    if args.quick:
        args.seconds, args.repeat = 2.0, 1
    blocks, speed = synthetic(args.seconds, args.rate, args.block)
    best = {'tracker': np.inf, 'copy': np.inf, 'rfft': np.inf}
    out = []
    for _ in range(args.repeat):
        seconds, out = run_tracker(blocks, speed)
        best['tracker'] = min(best['tracker'], seconds)
        best['copy'] = min(best['copy'], run_copy(blocks))
        best['rfft'] = min(best['rfft'], run_fft(blocks, args.rate))
    print(f'{args.seconds:g} s of signal at {args.rate:g} Hz in blocks of {args.block} '
          f'({len(blocks)} blocks, {len(out)} revolution blocks)')
    for name, seconds in best.items():
        print(f'  {name:8} {seconds / args.seconds * 1e3:8.3f} ms per second of signal')
    print(f'  real-time factor of the tracker: {args.seconds / best["tracker"]:.1f} '
          '(signal seconds per second of one core)')
    print(f'  tracker / copy = {best["tracker"] / best["copy"]:.0f}, tracker / rfft = '
          f'{best["tracker"] / best["rfft"]:.1f}; load average {os.getloadavg()[0]:.1f} on '
          f'{os.cpu_count()} CPUs')
    orders = list(out[0].orders)
    worst = max(abs(item.amplitude[orders.index(q)] / COMPONENTS[int(q)] - 1.0)
                for item in out for q in MESH)
    ok = worst <= LIMIT
    print(f'  largest mesh-harmonic amplitude error {100 * worst:.2f} % (limit '
          f'{100 * LIMIT:g} %): ' + ('amplitudes agree with the synthetic truth' if ok
                                     else 'FAIL: amplitudes differ'))
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
