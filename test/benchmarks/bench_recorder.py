"""
Throughput of McapRecorder (until close) against a bare mcap Writer, same run, same messages.

The node records the CDR bytes a raw subscription hands over (inputs) or that it publishes
(outputs), so the main figure starts from bytes on both sides: the bare writer adds them to
an mcap Writer on the calling thread; the recorder's ``write_serialized`` queues them and its
writer thread does the file work (schemas, channels, rosbag2 metadata.yaml included). The
second pair starts from message objects: the bare writer serializes each one, the recorder's
``write`` does the same before queueing. Both recorders run with the node's default
rotation limits, which these runs never reach. The messages in every file written are
read back with the mcap library's reader: each recorder file must hold the bare writer's
messages (log times and CDR bytes, in order; exit 1 otherwise). The ratios are printed,
never asserted. ``--quick``: 5,000 messages, 2 repeats.

Run: bash run.sh exec python test/benchmarks/bench_recorder.py [--count 100000] [--quick]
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
import tempfile
import time

from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.ros.mcap_recorder import default_qos_profile, McapRecorder, offered_qos_yaml
from hypoid_ros.ros.ros2msg_schema import definition_text
from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64


def _bare(path, messages, serialized):
    start = time.perf_counter()
    with open(path, 'wb') as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library='bench')
        schema = writer.register_schema(
            'std_msgs/msg/Float64', 'ros2msg', definition_text('std_msgs/msg/Float64').encode())
        channel = writer.register_channel(
            '/pinion_speed', 'cdr', schema,
            {'offered_qos_profiles': offered_qos_yaml(default_qos_profile())})
        if serialized:
            for stamp, data in messages:
                writer.add_message(channel, stamp, data, stamp)
        else:
            for stamp, msg in messages:
                writer.add_message(channel, stamp, serialize_message(msg), stamp)
        writer.finish()
    return time.perf_counter() - start


def _recorder(directory, messages, serialized):
    defaults = NodeConfig()
    start = time.perf_counter()
    recorder = McapRecorder(directory, queue_size=len(messages) + 1,
                            max_file_bytes=defaults.mcap_max_file_bytes or None,
                            max_file_duration_s=defaults.mcap_max_file_duration_s or None)
    recorder.add_topic('/pinion_speed', Float64)
    if serialized:
        write = recorder.write_serialized
        for stamp, data in messages:
            write('/pinion_speed', data, stamp, stamp)
    else:
        for stamp, msg in messages:
            recorder.write('/pinion_speed', msg, stamp)
    recorder.close()
    elapsed = time.perf_counter() - start
    stats = recorder.stats
    if stats.written != len(messages) or stats.dropped or stats.error or len(stats.files) != 1:
        raise RuntimeError(f'recorder lost messages or rotated: {stats}')
    return elapsed


def messages_in(path):
    """Return [(log time, CDR bytes)] of /pinion_speed in an MCAP file or rosbag2 folder."""
    if os.path.isdir(path):
        path = next(os.path.join(root, name) for root, _, names in os.walk(path)
                    for name in names if name.endswith('.mcap'))
    with open(path, 'rb') as stream:
        return [(message.log_time, bytes(message.data)) for _, _, message in
                make_reader(stream, validate_crcs=True).iter_messages(topics=['/pinion_speed'])]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--count', type=int, default=100000, help='messages per run')
    parser.add_argument('--quick', action='store_true', help='5,000 messages, 2 repeats')
    args = parser.parse_args(argv)
    count = 5000 if args.quick else args.count
    repeats = 2 if args.quick else 5
    # 1 kHz samples: 100 s of log time, well inside the default rotation period.
    messages = [(1_000_000_000 + i * 1_000_000, Float64(data=0.001 * i)) for i in range(count)]
    serialized = [(stamp, serialize_message(msg)) for stamp, msg in messages]
    runs = {
        'bare, bytes': lambda d, r: _bare(os.path.join(d, f'b{r}.mcap'), serialized, True),
        'recorder, bytes': lambda d, r: _recorder(os.path.join(d, f'r{r}'), serialized, True),
        'bare, messages': lambda d, r: _bare(os.path.join(d, f'm{r}.mcap'), messages, False),
        'recorder, messages': lambda d, r: _recorder(os.path.join(d, f's{r}'), messages,
                                                     False),
    }
    best = {name: float('inf') for name in runs}
    with tempfile.TemporaryDirectory() as tmp:
        # Interleaved repeats, best of each, so machine load affects every side alike.
        for repeat in range(repeats):
            for name, run in runs.items():
                best[name] = min(best[name], run(tmp, repeat))
        expected = messages_in(os.path.join(tmp, 'b0.mcap'))
        written = [name for r in range(repeats) for name in (
            f'b{r}.mcap', f'r{r}', f'm{r}.mcap', f's{r}')]
        same = len(expected) == count and all(
            messages_in(os.path.join(tmp, name)) == expected for name in written)
    for name, seconds in best.items():
        print(f'{name:20s} {count / seconds:10.0f} messages/s')
    print(f'ratio recorder / bare writer, CDR bytes (raw subscriptions): '
          f'{best["bare, bytes"] / best["recorder, bytes"]:.2f}x')
    print(f'ratio recorder / bare writer, message objects:              '
          f'{best["bare, messages"] / best["recorder, messages"]:.2f}x')
    print('every file holds the same messages' if same else
          'FAIL: the recorder and the bare writer wrote different messages')
    return 0 if same else 1


if __name__ == '__main__':
    sys.exit(main())
