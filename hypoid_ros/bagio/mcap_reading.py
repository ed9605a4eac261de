"""
Reading MCAP files for replay and recovery, with one-line errors instead of tracebacks.

A finished file (footer and summary) is read through its index; an unfinished or damaged
one is walked record by record by :mod:`hypoid_ros.bagio.mcap_salvage`.

Every layout the MCAP specification allows is read. A writer may leave out the summary
section, the statistics, or the copies of the schema and channel records in it (the mcap
library's Writer does so on request): where the summary does not name every channel and
schema the file has, they are taken from a scan of the data section
(:func:`scan_summary`), and messages are read by a linear pass where the summary's
indexes cannot be followed. A summary or index that cannot be read, over a data section
that can, is refused with a line saying that ``recover`` rebuilds it.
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
import struct

from hypoid_ros.common.errors import InputDataError
from mcap.exceptions import McapError
from mcap.reader import breakup_chunk, make_reader, NonSeekingReader
from mcap.records import Attachment, Channel, Chunk, Message, Metadata, Schema, Statistics
from mcap.stream_reader import StreamReader
from mcap.summary import Summary

MAGIC = struct.pack('<8B', 137, 77, 67, 65, 80, 48, 13, 10)

# Anything a damaged file can make the mcap reader raise while decoding records.
_DECODE_ERRORS = (McapError, EOFError, OSError, ValueError, KeyError, IndexError,
                  struct.error, UnicodeDecodeError, RuntimeError, MemoryError)


class BagError(InputDataError):
    """A file that cannot be read as MCAP; ``str()`` is a one-line explanation."""


def check_mcap(path: str) -> bool:
    """
    Check that ``path`` is an MCAP file; return whether it is finished (ends in magic).

    Raises BagError for a missing, unreadable, empty or non-MCAP file.
    """
    try:
        size = os.path.getsize(path)
        with open(path, 'rb') as stream:
            head = stream.read(len(MAGIC))
            if size >= 2 * len(MAGIC):
                stream.seek(size - len(MAGIC))
                tail = stream.read(len(MAGIC))
            else:
                tail = b''
    except OSError as exc:
        raise BagError(f'{path}: {exc.strerror or exc}') from None
    if head != MAGIC:
        raise BagError(f'{path}: not an MCAP file')
    return tail == MAGIC


def read_summary(path: str):
    """Return the summary (schemas, channels, statistics) of a finished MCAP file."""
    if not check_mcap(path):
        raise BagError(f'{path}: unfinished MCAP file (no footer); run recover on it first')
    try:
        with open(path, 'rb') as stream:
            reader = make_reader(stream)
            header = reader.get_header()
            summary = reader.get_summary()
    except _DECODE_ERRORS as exc:
        raise damaged_index(path, exc) from None
    if not summary_complete(summary):
        summary = scan_summary(path, summary)
    return header, summary


def summary_complete(summary) -> bool:
    """
    Return whether ``summary`` names every schema and channel the file has.

    Only the statistics say how many there are; without them the data section must be
    scanned to know. Every channel's schema and every channel a chunk index lists must be
    in the summary too.
    """
    stats = summary.statistics if summary is not None else None
    if stats is None or len(summary.channels) != stats.channel_count or (
            len(summary.schemas) != stats.schema_count):
        return False
    if any(c.schema_id and c.schema_id not in summary.schemas
           for c in summary.channels.values()):
        return False
    return all(set(index.message_index_offsets) <= set(summary.channels)
               for index in summary.chunk_indexes)


def scan_summary(path: str, summary=None) -> Summary:
    """
    Return a summary built from the data section: schemas, channels and statistics.

    The chunk indexes (and the other indexes) of ``summary`` are kept where it has them,
    so the indexed reading still applies. Raises BagError for a damaged data section.
    """
    out = Summary()
    counts, times = {}, []
    attachments = metadata = chunks = 0
    try:
        with open(path, 'rb') as stream:
            for record in StreamReader(stream, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    chunks += 1
                    records = breakup_chunk(record, validate_crc=True)
                else:
                    records = (record,)
                for item in records:
                    if isinstance(item, Message):
                        counts[item.channel_id] = counts.get(item.channel_id, 0) + 1
                        times.append(item.log_time)
                    elif isinstance(item, Schema):
                        out.schemas[item.id] = item
                    elif isinstance(item, Channel):
                        out.channels[item.id] = item
                    elif isinstance(item, Attachment):
                        attachments += 1
                    elif isinstance(item, Metadata):
                        metadata += 1
    except _DECODE_ERRORS as exc:
        raise BagError(f'{path}: corrupt MCAP file ({_describe(exc)})') from None
    if summary is not None:
        out.chunk_indexes = list(summary.chunk_indexes)
        out.attachment_indexes = list(summary.attachment_indexes)
        out.metadata_indexes = list(summary.metadata_indexes)
    out.statistics = Statistics(
        message_count=sum(counts.values()), schema_count=len(out.schemas),
        channel_count=len(out.channels), attachment_count=attachments,
        metadata_count=metadata, chunk_count=chunks,
        message_start_time=min(times, default=0), message_end_time=max(times, default=0),
        channel_message_counts=counts)
    return out


def damaged_index(path: str, exc: Exception) -> BagError:
    """
    Return the BagError for a summary or index that cannot be followed (``exc``).

    When the data section reads cleanly all the messages are still there, and the line
    says that ``recover`` rebuilds the summary and indexes from them.
    """
    reason = f'{path}: corrupt MCAP file ({_describe(exc)})'
    try:
        scanned = scan_summary(path)
    except BagError:
        return BagError(reason)
    return BagError(f'{reason}; its data section is intact '
                    f'({scanned.statistics.message_count} messages): '
                    f'`recover {path}` rebuilds the summary and indexes')


def iter_messages(path: str, topics=None):
    """
    Yield (schema, channel, message) of a finished file in log-time order.

    Raises BagError if the file turns out to be damaged part way.
    """
    try:
        with open(path, 'rb') as stream:
            # Chunk CRCs checked: a damaged chunk can still decompress, into wrong messages.
            reader = make_reader(stream, validate_crcs=True)
            if not summary_complete(reader.get_summary()):
                # The indexed reader looks channels up in the summary: read linearly.
                stream.seek(0)
                reader = NonSeekingReader(stream, validate_crcs=True)
            for item in reader.iter_messages(topics=topics, log_time_order=True):
                yield item
    except _DECODE_ERRORS as exc:
        raise BagError(f'{path}: corrupt MCAP file ({_describe(exc)})') from None


def _describe(exc: Exception) -> str:
    if isinstance(exc, BagError):
        return str(exc)
    if type(exc).__name__ == 'EndOfFile' or isinstance(exc, (struct.error, EOFError)):
        return 'record cut short (file truncated or damaged)'
    text = str(exc).strip().splitlines()
    return f'{type(exc).__name__}: {text[0]}' if text else type(exc).__name__
