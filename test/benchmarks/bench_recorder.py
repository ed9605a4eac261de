# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Throughput of McapRecorder.write (until close) against a bare mcap Writer, same run.

Both sides start from the same message objects and produce the same file content: the bare
writer serializes each message and adds it to an mcap Writer on the calling thread; the
recorder serializes in ``write`` and leaves the file work to its writer thread. The third
figure, a bare writer fed bytes serialized beforehand, bounds what any Python recorder
built on the mcap Writer can reach.

Run: AMENT_PREFIX_PATH=/tmp/v1 PYTHONPATH=. python test/benchmarks/bench_recorder.py [N]
"""

import os
import sys
import tempfile
import time

from hypoid_ros.ros.mcap_recorder import default_qos_profile, McapRecorder, offered_qos_yaml
from hypoid_ros.ros.ros2msg_schema import definition_text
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


def _recorder(directory, messages):
    start = time.perf_counter()
    recorder = McapRecorder(directory, queue_size=len(messages) + 1)
    recorder.add_topic('/pinion_speed', Float64)
    for stamp, msg in messages:
        recorder.write('/pinion_speed', msg, stamp)
    recorder.close()
    elapsed = time.perf_counter() - start
    stats = recorder.stats
    if stats.written != len(messages) or stats.dropped or stats.error:
        raise RuntimeError(f'recorder lost messages: {stats}')
    return elapsed


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    count = int(argv[0]) if argv else 200000
    messages = [(1_000_000_000 + i * 1_000_000, Float64(data=0.001 * i)) for i in range(count)]
    serialized = [(stamp, serialize_message(msg)) for stamp, msg in messages]
    best = {'bare': float('inf'), 'bare_preserialized': float('inf'), 'recorder': float('inf')}
    with tempfile.TemporaryDirectory() as tmp:
        # Interleaved repeats, best of each, so machine load affects both sides alike.
        for repeat in range(3):
            best['bare'] = min(best['bare'], _bare(os.path.join(tmp, f'b{repeat}.mcap'),
                                                   messages, False))
            best['bare_preserialized'] = min(
                best['bare_preserialized'],
                _bare(os.path.join(tmp, f'p{repeat}.mcap'), serialized, True))
            best['recorder'] = min(best['recorder'],
                                   _recorder(os.path.join(tmp, f'r{repeat}'), messages))
    for name, seconds in best.items():
        print(f'{name:20s} {count / seconds:10.0f} messages/s')
    print(f'ratio recorder / bare writer:              {best["bare"] / best["recorder"]:.2f}x')
    print(f'ratio recorder / bare, bytes serialized before: '
          f'{best["bare_preserialized"] / best["recorder"]:.2f}x')
    return 0


if __name__ == '__main__':
    sys.exit(main())
