"""
Reading speed and torque from MCAP: the chunk-indexed reader against the floor and baselines.

For each file, in the same run (best of ``--repeat``, floor and new alternately; small files
repeated to about 0.5 s of floor time):

- floor: the summary read, then the chunks that hold /pinion_speed or /pinion_torque read
  and decompressed (zstd/lz4 as the mcap library does it), nothing parsed, no CRC;
- new: ``hypoid_ros.bagio.fast_mcap.read_channels`` and ``decode_float64`` (CRC-checked);
- mcap: ``mcap.reader.make_reader(..., validate_crcs=True).iter_messages`` over the two
  topics, keeping log times, a digest of the payloads and the topic order, against which
  the new reader's output is checked (same values, same order).

Times are wall clock; the ratios of process CPU time are printed beside them, since on a
shared machine the wall clock also counts waiting for a core. The CPU time includes the
thread on which the new reader has the pages of its large outputs faulted in
(hypoid_ros.bagio.prefault), so the two ratios differ by what that thread overlapped. The
process keeps freed memory for reuse as ``analyze``, the reader's user, does
(hypoid_ros.common.allocator); with ``--system-allocator`` it runs on glibc's default
settings instead.

Files: the bundled bags (one topic per run of records), a node log recorded by the demo
(topics interleaved; ``--node-log``, else the newest ``out/demo/mcap/*.mcap``, else the
demo is run into a temporary directory) and a synthetic 1 kHz node log (``--hours``,
default 1; written once to the temporary directory, see node_log.py). The peak RSS of a
process that only reads the synthetic log with the new reader is measured in a child.
Exit 1 if the new reader's output differs from the mcap reader's; the new/floor target
(<= 2) is printed, never asserted. ``--quick``: the two smaller bundled bags and a 2 s
synthetic node log, one repeat, no demo log.

Run from the repository root: ``bash run.sh exec python test/benchmarks/bench_reader.py``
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
import array
import glob
import hashlib
import io
import os
import resource
import subprocess
import sys
import tempfile
import time

from hypoid_ros.bagio import fast_mcap
from hypoid_ros.bagio.mcap_reading import read_summary
from hypoid_ros.common.allocator import retain_freed_memory
from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOPICS = ('/pinion_speed', '/pinion_torque')
CACHE = os.path.join(tempfile.gettempdir(), 'hypoid_ros_bench')
TARGET = 2.0


def floor_seconds(path):
    """Read the summary and the wanted chunks, decompress them; return the seconds."""
    import lz4.frame
    import zstandard
    t0 = time.perf_counter()
    _, summary = read_summary(path)
    channels = fast_mcap.topic_channels(summary)
    wanted = {channels[t] for t in TOPICS}
    with open(path, 'rb') as stream:
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            if index.message_index_offsets and wanted.isdisjoint(index.message_index_offsets):
                continue
            stream.seek(index.chunk_start_offset)
            blob = stream.read(index.chunk_length + index.message_index_length)
            chunk = Chunk.read(ReadDataStream(io.BytesIO(memoryview(blob)[9:])))
            if chunk.compression == 'zstd':
                zstandard.decompress(chunk.data, chunk.uncompressed_size)
            elif chunk.compression == 'lz4':
                lz4.frame.decompress(chunk.data)
    return time.perf_counter() - t0


def read_new(path):
    """Speed and torque values and the arrival order (0 speed, 1 torque), new reader."""
    read = fast_mcap.read_channels(path, TOPICS)
    s, q = read[TOPICS[0]], read[TOPICS[1]]
    return read, fast_mcap.decode_float64(s), fast_mcap.decode_float64(q), \
        fast_mcap.arrival_kinds(s, q)


def mcap_reference(path):
    """Log times, payload digests and topic order from the mcap library's reader."""
    times = {t: array.array('Q') for t in TOPICS}
    digests = {t: hashlib.sha256() for t in TOPICS}
    order = array.array('b')
    kind = {t: i for i, t in enumerate(TOPICS)}
    t0 = time.perf_counter()
    with open(path, 'rb') as stream:
        for _, channel, message in make_reader(stream, validate_crcs=True).iter_messages(
                topics=list(TOPICS), log_time_order=True):
            times[channel.topic].append(message.log_time)
            digests[channel.topic].update(message.data)
            order.append(kind[channel.topic])
    return time.perf_counter() - t0, times, digests, order


def same_as(read, order, reference):
    """Whether the new reader gave the mcap reader's messages, in its order."""
    _, times, digests, ref_order = reference
    for topic in TOPICS:
        m = read[topic]
        if not np.array_equal(m.log_time_ns, np.frombuffer(times[topic], np.uint64)):
            return False
        payloads = m.payloads if isinstance(m.payloads, np.ndarray) else None
        digest = hashlib.sha256(payloads.tobytes() if payloads is not None
                                else b''.join(m.payloads))
        if digest.digest() != digests[topic].digest():
            return False
    return bool(np.array_equal(order, np.frombuffer(ref_order, np.int8)))


def timed(fn):
    """Return the wall and process CPU seconds of ``fn()``."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


def floor_and_new(path, repeat, settle_s=0.5):
    """
    Best floor and new-reader (wall, CPU) seconds, the two measured alternately.

    On a shared machine the load drifts: alternating keeps both under the same load, and
    small files get more repetitions (about ``settle_s`` of floor in all) since a
    millisecond read is at the mercy of the scheduler.
    """
    floor, new = [], []
    while len(floor) < repeat or (sum(w for w, _ in floor) < settle_s and len(floor) < 200):
        floor.append(timed(lambda: floor_seconds(path)))
        new.append(timed(lambda: read_new(path)))
    return tuple(min(t) for t in zip(*floor)), tuple(min(t) for t in zip(*new))


def node_log_path(given):
    if given:
        return given
    # The demo's log is a rosbag2 folder: out/demo/mcap/<bag>/<bag>_0.mcap.
    found = sorted(glob.glob(os.path.join(REPO, 'out', 'demo', 'mcap', '**', '*.mcap'),
                             recursive=True), key=os.path.getmtime)
    out = os.path.join(CACHE, 'demo')
    found = found or sorted(glob.glob(os.path.join(out, 'mcap', '**', '*.mcap'),
                                      recursive=True), key=os.path.getmtime)
    if found:
        return found[-1]
    subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.demo', '--output-dir', out],
                   check=True, stdout=subprocess.DEVNULL)
    return sorted(glob.glob(os.path.join(out, 'mcap', '**', '*.mcap'), recursive=True),
                  key=os.path.getmtime)[-1]


def synthetic_log(hours, directory=CACHE):
    import node_log
    path = os.path.join(directory, f'node_log_1000hz_{hours * 3600:.0f}s.mcap')
    if not os.path.exists(path):
        os.makedirs(directory, exist_ok=True)
        print(f'writing {path} (once) ...', flush=True)
        node_log.write_node_log(path, hours * 3600.0)
    return path


def peak_rss_mib():
    """Return the VmHWM of this process (ru_maxrss keeps the parent's across exec)."""
    with open('/proc/self/status') as stream:
        for line in stream:
            if line.startswith('VmHWM:'):
                return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def rss_child(path):
    """Print the peak RSS [MiB] after the imports and after reading, and the output size."""
    before = peak_rss_mib()
    read, speeds, torques, order = read_new(path)
    after = peak_rss_mib()
    arrays = [speeds, torques, order] + [a for m in read.values() for a in (
        m.log_time_ns, m.publish_time_ns, m.sequence, m.rank, m.payloads)]
    print(f'{before:.1f} {after:.1f} {sum(a.nbytes for a in arrays) / 2**20:.1f}')


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--node-log', help='a node log to use (default: see above)')
    parser.add_argument('--hours', type=float, default=1.0, help='synthetic log length')
    parser.add_argument('--full', action='store_true', help='also time the mcap reader on '
                        'files over 50 MB (about 15 min on the 1-hour log)')
    parser.add_argument('--quick', action='store_true',
                        help='small bags and a 2 s synthetic log, one repeat')
    parser.add_argument('--system-allocator', action='store_true',
                        help="glibc's default malloc settings, not analyze's")
    parser.add_argument('--rss-child', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    retained = not args.system_allocator and retain_freed_memory()
    if args.rss_child:
        rss_child(args.rss_child)
        return 0
    bags = ('runup', 'resonance_dwell') if args.quick else (
        'wltc_class3b', 'runup', 'resonance_dwell')
    files = [('bag ' + n, os.path.join(REPO, 'bags', n + '.mcap')) for n in bags]
    if args.quick:
        repeat, settle_s = 1, 0.0
        files.append(('node log 1 kHz 2 s', synthetic_log(
            2.0 / 3600.0, tempfile.mkdtemp(prefix='hypoid_ros_bench_'))))
    else:
        repeat, settle_s = args.repeat, 0.5
        files.append(('node log (demo)', node_log_path(args.node_log)))
        files.append(('node log 1 kHz 3 min', synthetic_log(0.05)))
        files.append((f'node log 1 kHz {args.hours:g} h', synthetic_log(args.hours)))
    print('allocator: ' + ('freed memory retained (as analyze)' if retained else
                           'system defaults'))
    print(f'{"file":24} {"MB":>7} {"messages":>9} {"floor s":>8} {"new s":>8} '
          f'{"mcap s":>8} {"new/floor":>9} {"mcap/new":>8} {"cpu new/floor":>13}')
    worst = 0.0
    ok = True
    for label, path in files:
        big = os.path.getsize(path) > 50e6
        (floor_s, floor_cpu), (new_s, new_cpu) = floor_and_new(path, repeat, settle_s)
        read, speeds, torques, order = read_new(path)
        count = speeds.size + torques.size
        worst = max(worst, new_s / floor_s)
        line = (f'{label:24} {os.path.getsize(path) / 1e6:7.1f} {count:9d} {floor_s:8.4f} '
                f'{new_s:8.4f}')
        cpu = f' {new_cpu / floor_cpu:13.2f}'
        if big and not args.full:
            print(line + f' {"--full":>8} {new_s / floor_s:9.2f} {"":>8}' + cpu, flush=True)
            continue
        reference = mcap_reference(path)
        same = same_as(read, order, reference)
        ok = ok and same
        print(line + f' {reference[0]:8.3f} {new_s / floor_s:9.2f} '
              f'{reference[0] / new_s:8.1f}' + cpu + ('' if same else '  DIFFERS'),
              flush=True)
    proc = subprocess.run([sys.executable, __file__, '--rss-child', files[-1][1]] + (
        [] if retained else ['--system-allocator']), capture_output=True, text=True,
        check=True)
    before, after, output = (float(x) for x in proc.stdout.split())
    print(f'peak RSS reading {files[-1][0]}: {after:.0f} MiB ({before:.0f} MiB after the '
          f'imports; output arrays {output:.0f} MiB)')
    print(f'worst new/floor: {worst:.2f} (target <= {TARGET:g}): '
          f'{"met" if worst <= TARGET else "NOT met"}; messages: speed + torque read')
    print("new reader's messages equal to the mcap reader's where it ran" if ok else
          "FAIL: the new reader's messages differ from the mcap reader's")
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
