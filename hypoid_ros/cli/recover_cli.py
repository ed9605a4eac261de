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
Rewrite an unfinished MCAP file (process killed) into a finished one.

Everything up to the last complete chunk, that is up to the recorder's last flush, is
copied with its schemas, channels, times and sequence numbers; the output gets a summary,
statistics and indexes so that ``ros2 bag play`` and indexed readers accept it.

    recover hypoid_2026_01_01-12_00_00_0.mcap [-o fixed.mcap] [--force]
"""

import argparse
import os
import sys

from hypoid_ros.bagio.mcap_reading import BagError, LenientScan
from mcap.records import Channel, Header, Message, Schema
from mcap.writer import CompressionType, Writer


def default_output(path: str) -> str:
    """``run_0.mcap`` -> ``run_0.recovered.mcap``, next to the input."""
    stem = path[:-len('.mcap')] if path.endswith('.mcap') else path
    return stem + '.recovered.mcap'


def recover(source: str, target: str) -> dict:
    """
    Copy the readable part of ``source`` into a finished MCAP file ``target``.

    Returns counts and the reason the scan stopped (None if ``source`` was complete).
    Raises BagError when ``source`` is not MCAP or holds no readable header.
    """
    scan = LenientScan(source)
    records = iter(scan)
    header = next(records, None)
    if not isinstance(header, Header):
        raise BagError(f'{source}: no readable MCAP header ({scan.stopped or "empty"})')
    schema_ids = {}
    channel_ids = {}
    count = 0
    first = last = None
    tmp = target + '.part'
    try:
        with open(tmp, 'wb') as stream:
            writer = Writer(stream, compression=CompressionType.ZSTD)
            writer.start(profile=header.profile, library=header.library)
            for record in records:
                if isinstance(record, Schema):
                    if record.id not in schema_ids:
                        schema_ids[record.id] = writer.register_schema(
                            record.name, record.encoding, record.data)
                elif isinstance(record, Channel):
                    if record.id not in channel_ids:
                        channel_ids[record.id] = writer.register_channel(
                            record.topic, record.message_encoding,
                            schema_ids.get(record.schema_id, 0), record.metadata)
                elif isinstance(record, Message) and record.channel_id in channel_ids:
                    writer.add_message(channel_ids[record.channel_id], record.log_time,
                                       record.data, record.publish_time, record.sequence)
                    count += 1
                    first = record.log_time if first is None else min(first, record.log_time)
                    last = record.log_time if last is None else max(last, record.log_time)
            writer.finish()
    except BaseException:
        # A half-written output would look like another file needing recovery.
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    os.replace(tmp, target)
    return {'messages': count, 'channels': len(channel_ids), 'first_ns': first,
            'last_ns': last, 'stopped': scan.stopped, 'finished': scan.finished}


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog='recover', description='Rewrite an unfinished MCAP file (killed recorder) into '
        'a finished one holding everything up to the last flush.')
    parser.add_argument('input', help='unfinished .mcap file')
    parser.add_argument('-o', '--output', help='output file (default: INPUT.recovered.mcap)')
    parser.add_argument('-f', '--force', action='store_true',
                        help='overwrite the output file if it exists')
    args = parser.parse_args(argv)
    output = args.output or default_output(args.input)
    if os.path.abspath(output) == os.path.abspath(args.input):
        print('recover: output must differ from input', file=sys.stderr)
        return 1
    if os.path.exists(output) and not args.force:
        print(f'recover: {output} exists (use --force to overwrite)', file=sys.stderr)
        return 1
    try:
        result = recover(args.input, output)
    except BagError as exc:
        print(f'recover: {exc}', file=sys.stderr)
        return 1
    except OSError as exc:
        print(f'recover: {output}: {exc.strerror or exc}', file=sys.stderr)
        return 1
    span = ''
    if result['messages']:
        span = f', log time {result["first_ns"]} .. {result["last_ns"]} ns'
    state = ('input was already complete' if result['stopped'] is None
             else f'input stops: {result["stopped"]}')
    print(f'recover: {result["messages"]} messages on {result["channels"]} channels{span} '
          f'written to {output} ({state})')
    return 0


if __name__ == '__main__':
    sys.exit(main())
