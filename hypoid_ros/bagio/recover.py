"""
Rewrite an unfinished (process killed) or damaged MCAP file into a finished one.

Everything readable is copied with its schemas, channels, times and sequence numbers: up
to the last complete chunk of a file cut short (the recorder's last flush), and every good
chunk before and after a damaged one (CRC or decompression failure), which is skipped and
reported. The output gets a summary, statistics and indexes so that ``ros2 bag play`` and
indexed readers accept it.

Damaged framing (a zeroed range, a damaged record length) is skipped up to the next valid
chunk, and a chunk whose opcode byte is damaged is recognised by its CRC and kept
(:mod:`hypoid_ros.bagio.mcap_salvage`). The ``recover`` executable
(:mod:`hypoid_ros.cli.recover`) reports what :func:`recover` returns.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import tempfile

from hypoid_ros.bagio.mcap_salvage import BagError, Salvage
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
