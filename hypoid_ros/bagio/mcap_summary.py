"""
An MCAP file's summary section read in one piece, its chunk indexes parsed by struct.

``mcap.reader.SeekingReader.get_summary`` reads the summary record by record and field by
field from the file: a 1-hour 1 kHz node log has 3600 chunk indexes, and that took about
0.13 s, a sixth of reading and decompressing all its chunks. Here the section is read with
one call and each Chunk Index record (MCAP specification, "Chunk Index", opcode 0x08) is
unpacked by one struct call (a few microseconds); the other records the summary keeps
(schemas, channels, statistics, attachment and metadata indexes) are parsed by the mcap
library's own record classes. The result is the library's: a ``mcap.summary.Summary`` with
the same records. Anything this reading cannot follow raises, and the caller reads the
summary through the library instead (so a damaged summary fails as it always did).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import io
import struct
from typing import Optional

from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.opcode import Opcode
from mcap.records import (
    AttachmentIndex, Channel, ChunkIndex, MetadataIndex, Schema, Statistics)
from mcap.summary import Summary

_RECORD_HEAD = struct.Struct('<BQ')
# Footer record: summary start, summary offset start (u64), summary CRC (u32).
_FOOTER = struct.Struct('<BQQQI')
_MAGIC_SIZE = 8
# Chunk Index: message start and end times, chunk start offset, chunk length (u64), the
# byte length of the message index offsets (u32), then (channel u16, offset u64) pairs,
# message index length (u64), compression (u32 length + bytes), compressed and
# uncompressed size (u64).
_CHUNK_INDEX_HEAD = struct.Struct('<QQQQI')
_OFFSET_ENTRY = struct.Struct('<HQ')
_CHUNK_INDEX_TAIL = struct.Struct('<QI')
_SIZES = struct.Struct('<QQ')
# The records a summary keeps, parsed by the library (in the order its reader files them).
_LIBRARY_RECORDS = {Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
                    Opcode.STATISTICS: Statistics, Opcode.ATTACHMENT_INDEX: AttachmentIndex,
                    Opcode.METADATA_INDEX: MetadataIndex}


class UnreadSummary(McapError):
    """A summary section this reading does not follow (the library's reading decides)."""


def _chunk_index(section: bytes, start: int, end: int) -> ChunkIndex:
    """Parse the body of a Chunk Index record, ``section[start:end]``."""
    (message_start_time, message_end_time, chunk_start_offset, chunk_length,
     offsets_length) = _CHUNK_INDEX_HEAD.unpack_from(section, start)
    at = start + _CHUNK_INDEX_HEAD.size
    if offsets_length % _OFFSET_ENTRY.size:
        raise UnreadSummary('chunk index offsets of a partial entry')
    offsets = dict(_OFFSET_ENTRY.iter_unpack(section[at:at + offsets_length]))
    at += offsets_length
    message_index_length, name_length = _CHUNK_INDEX_TAIL.unpack_from(section, at)
    at += _CHUNK_INDEX_TAIL.size
    compression = str(section[at:at + name_length], 'utf-8')
    at += name_length
    compressed_size, uncompressed_size = _SIZES.unpack_from(section, at)
    if at + _SIZES.size > end:
        raise UnreadSummary('chunk index longer than its record')
    return ChunkIndex(message_start_time=message_start_time,
                      message_end_time=message_end_time,
                      chunk_start_offset=chunk_start_offset, chunk_length=chunk_length,
                      message_index_offsets=offsets,
                      message_index_length=message_index_length, compression=compression,
                      compressed_size=compressed_size, uncompressed_size=uncompressed_size)


def read_summary_section(stream) -> Optional[Summary]:
    """
    Return the summary of the MCAP file open in ``stream`` (seekable), None if it has none.

    What ``make_reader(stream).get_summary()`` returns. Raises UnreadSummary, or the
    errors of struct and the record classes, where the footer or the section cannot be
    followed.
    """
    stream.seek(0, io.SEEK_END)
    size = stream.tell()
    footer_at = size - _MAGIC_SIZE - _FOOTER.size
    if footer_at < 0:
        raise UnreadSummary('file shorter than a footer')
    stream.seek(footer_at)
    opcode, length, summary_start, _, _ = _FOOTER.unpack(stream.read(_FOOTER.size))
    if opcode != Opcode.FOOTER or length != _FOOTER.size - _RECORD_HEAD.size:
        raise UnreadSummary('no footer at the end of the file')
    if summary_start == 0:
        return None
    if summary_start > footer_at:
        raise UnreadSummary('summary start past the footer')
    stream.seek(summary_start)
    section = stream.read(footer_at - summary_start)
    summary = Summary()
    # One stream over the section for the library's records: each is read from its start
    # exactly as the library reads it (past its end if it is malformed: then it is left
    # to the library's reading).
    records = io.BytesIO(section)
    pos = 0
    while pos < len(section):
        opcode, length = _RECORD_HEAD.unpack_from(section, pos)
        start, end = pos + _RECORD_HEAD.size, pos + _RECORD_HEAD.size + length
        if end > len(section):
            raise UnreadSummary('summary record runs into the footer')
        if opcode == Opcode.CHUNK_INDEX:
            summary.chunk_indexes.append(_chunk_index(section, start, end))
        elif opcode in _LIBRARY_RECORDS:
            records.seek(start)
            fields = ReadDataStream(records)
            record = _LIBRARY_RECORDS[opcode].read(fields)
            if fields.count > length:
                raise UnreadSummary('summary record longer than its length')
            if opcode == Opcode.SCHEMA:
                summary.schemas[record.id] = record
            elif opcode == Opcode.CHANNEL:
                summary.channels[record.id] = record
            elif opcode == Opcode.STATISTICS:
                summary.statistics = record
            elif opcode == Opcode.ATTACHMENT_INDEX:
                summary.attachment_indexes.append(record)
            else:
                summary.metadata_indexes.append(record)
        elif opcode == Opcode.FOOTER:
            raise UnreadSummary('a footer inside the summary section')
        # Summary offsets and records of other kinds: the library's summary keeps none.
        pos = end
    return summary
