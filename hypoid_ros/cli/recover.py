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
Rewrite an unfinished (process killed) or damaged MCAP file into a finished one.

Everything readable is copied with its schemas, channels, times and sequence numbers: up
to the last complete chunk of a file cut short (the recorder's last flush), and every good
chunk before and after a damaged one (CRC or decompression failure), which is skipped and
reported. The output gets a summary, statistics and indexes so that ``ros2 bag play`` and
indexed readers accept it.

Damaged framing (a zeroed range, a damaged record length) is skipped up to the next valid
chunk, and a chunk whose opcode byte is damaged is recognised by its CRC and kept
(:mod:`hypoid_ros.bagio.mcap_salvage`).

Exit status (README, "Exit codes"): 0 when the input was intact (a file cut short after
its last complete chunk counts as intact up to there), 1 when a damaged record was skipped
or repaired, when messages had no readable channel, or when the input is not MCAP, 2 on a
usage error.

    recover hypoid_2026_01_01-12_00_00_0.mcap [-o fixed.mcap] [--force]
"""

import argparse
import os
import sys
import tempfile

from hypoid_ros.bagio.mcap_salvage import BagError, Salvage
from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, USAGE
from mcap.records import Channel, Header, Message, Schema
from mcap.writer import CompressionType, Writer


def default_output(path: str) -> str:
    """``run_0.mcap`` -> ``run_0.recovered.mcap``, next to the input."""
    stem = path[:-len('.mcap')] if path.endswith('.mcap') else path
    return stem + '.recovered.mcap'


def _schemas_and_channels(salvage):
    """First pass: every readable Schema and Channel, wherever it is in the file."""
    header = None
    schemas = {}
    channels = {}
    for record in salvage.records():
        if isinstance(record, Header) and header is None:
            header = record
        elif isinstance(record, Schema):
            schemas.setdefault(record.id, record)
        elif isinstance(record, Channel):
            channels.setdefault(record.id, record)
    return header, schemas, channels


def _exclusive_temp(target: str):
    """Create a new file next to ``target`` (never an existing path, so no symlink)."""
    folder = os.path.dirname(os.path.abspath(target))
    if not os.path.isdir(folder):
        raise OSError(2, 'no such folder for the output', folder)
    handle, temp = tempfile.mkstemp(prefix=os.path.basename(target) + '.', suffix='.part',
                                    dir=folder)
    os.chmod(temp, 0o644)
    return os.fdopen(handle, 'wb'), temp


def recover(source: str, target: str) -> dict:
    """
    Copy the readable part of ``source`` into a finished MCAP file ``target``.

    Returns counts, the skipped records (``skipped``: list of Skipped), the messages left
    out for want of a readable channel (``orphaned``) and why the walk stopped before a
    footer (``stopped``, None if it reached one). Raises BagError when ``source`` is not
    MCAP or holds no readable header.
    """
    salvage = Salvage(source)
    header, schemas, channels = _schemas_and_channels(salvage)
    if header is None:
        raise BagError(f'{source}: no readable MCAP header '
                       f'({salvage.report.stopped or "damaged"})')
    schema_ids = {}
    channel_ids = {}
    count = orphaned = 0
    first = last = None
    stream, temp = _exclusive_temp(target)
    try:
        with stream:
            writer = Writer(stream, compression=CompressionType.ZSTD)
            writer.start(profile=header.profile, library=header.library)
            for record in salvage.records():
                if not isinstance(record, Message):
                    continue
                channel = channels.get(record.channel_id)
                if channel is None:
                    orphaned += 1
                    continue
                if channel.id not in channel_ids:
                    schema = schemas.get(channel.schema_id)
                    if schema is not None and schema.id not in schema_ids:
                        schema_ids[schema.id] = writer.register_schema(
                            schema.name, schema.encoding, schema.data)
                    channel_ids[channel.id] = writer.register_channel(
                        channel.topic, channel.message_encoding,
                        schema_ids.get(channel.schema_id, 0), channel.metadata)
                writer.add_message(channel_ids[channel.id], record.log_time, record.data,
                                   record.publish_time, record.sequence)
                count += 1
                first = record.log_time if first is None else min(first, record.log_time)
                last = record.log_time if last is None else max(last, record.log_time)
            writer.finish()
    except BaseException:
        # A half-written output would look like another file needing recovery.
        os.remove(temp)
        raise
    os.replace(temp, target)
    report = salvage.report
    return {'messages': count, 'channels': len(channel_ids), 'first_ns': first,
            'last_ns': last, 'stopped': report.stopped, 'finished': report.finished,
            'skipped': report.skipped, 'repaired': report.repaired, 'orphaned': orphaned}


def _places(records) -> str:
    """Return the first five (offset, length, reason) of ``records`` and how many more."""
    where = ', '.join(f'byte {s.offset} ({s.length} B: {s.reason})' for s in records[:5])
    more = len(records) - 5
    return where + (f' and {more} more' if more > 0 else '')


def _lost(result) -> list:
    """One phrase per kind of loss; empty when everything readable was kept."""
    lost = []
    if result['skipped']:
        lost.append(f'skipped {len(result["skipped"])} damaged records at '
                    f'{_places(result["skipped"])}')
    if result['orphaned']:
        lost.append(f'{result["orphaned"]} messages left out: their channel is unreadable')
    if result['finished'] and result['stopped'] is not None:
        # A finished file has a footer: ending before it is damage, not a killed recorder.
        lost.append(f'lost everything after: {result["stopped"]}')
    return lost


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog='recover', description='Rewrite an unfinished (killed recorder) or damaged '
        'MCAP file into a finished one holding every readable chunk; damaged chunks are '
        'skipped and reported (exit status 1).')
    parser.add_argument('input', help='unfinished or damaged .mcap file')
    parser.add_argument('-o', '--output', help='output file (default: INPUT.recovered.mcap)')
    parser.add_argument('-f', '--force', action='store_true',
                        help='overwrite the output file if it exists')
    args = parser.parse_args(argv)
    output = args.output or default_output(args.input)
    if os.path.abspath(output) == os.path.abspath(args.input):
        return fail('recover', 'output must differ from input', USAGE)
    if os.path.lexists(output) and not args.force:
        return fail('recover', f'{output} exists (use --force to overwrite)', USAGE)
    try:
        result = recover(args.input, output)
    except BagError as exc:
        return fail('recover', exc)
    except OSError as exc:
        return fail('recover', f'{exc.filename or output}: {exc.strerror or exc}')
    span = ''
    if result['messages']:
        span = f', log time {result["first_ns"]} .. {result["last_ns"]} ns'
    state = ('input was complete' if result['stopped'] is None
             else f'input stops: {result["stopped"]}')
    print(f'recover: {result["messages"]} messages on {result["channels"]} channels{span} '
          f'written to {output} ({state})')
    lost = _lost(result)
    repaired = result['repaired'] and (f'kept {len(result["repaired"])} chunks with a '
                                       f'damaged opcode at {_places(result["repaired"])}')
    if lost:
        return fail('recover', f'{args.input}: data lost: ' + '; '.join(
            lost + [repaired] if repaired else lost), FAILURE)
    if repaired:
        return fail('recover', f'{args.input}: damaged, nothing lost: {repaired}', FAILURE)
    return OK


if __name__ == '__main__':
    sys.exit(main())
