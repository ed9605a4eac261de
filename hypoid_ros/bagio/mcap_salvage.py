"""
Records of a damaged or unfinished MCAP file, skipping what does not decode.

The file is walked record by record on its outer framing (opcode, length): a chunk whose
CRC does not match or that does not decompress is skipped and reported, and the walk goes
on with the next record, so every good chunk before and after it is kept.

Where the framing itself is damaged (an opcode that no record has, a zeroed range, a length
that runs past the end of the file) the walk resynchronises: it looks for the next byte
from which a whole chunk reads and passes its CRC, skips and reports what lies between,
and goes on from there. Only when no valid chunk follows does it stop (a file cut short,
the usual state of a killed recorder). A record whose opcode says it is something the walk
passes over (an index, a private record) but whose body reads as a chunk with a matching
CRC is a chunk with a damaged opcode: its messages are kept and the repair is reported.

Schemas and channels are collected in a first pass over the whole file, summary section
included, so messages after a damaged chunk that held their channel still have it.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, field
import io
import mmap
import os
import struct
from typing import List, Optional

from hypoid_ros.bagio.mcap_reading import _describe, BagError, check_mcap, MAGIC
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema
from mcap.stream_reader import breakup_chunk

_FRAME = struct.Struct('<BQ')
# Largest chunk accepted after decompression: a damaged size field must not exhaust memory.
_MAX_CHUNK_BYTES = 1 << 30
_PARSERS = {Opcode.HEADER: Header, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
            Opcode.CHUNK: Chunk, Opcode.FOOTER: Footer}
# The opcodes of the specification (0x01 header .. 0x0F data end) and the private range
# (0x80 and above); 0x00 and 0x10-0x7F are no record's.
_KNOWN_OPCODES = frozenset(range(0x01, 0x10)) | frozenset(range(0x80, 0x100))
# A chunk body's fixed fields: start and end times, uncompressed size and CRC, the
# compression string's and the records' length prefixes.
_CHUNK_MIN_BODY = 8 + 8 + 8 + 4 + 4 + 8


@dataclass
class Skipped:
    """A record that was left out: where it starts [byte], its length [byte] and why."""

    offset: int
    length: int
    reason: str


@dataclass
class SalvageReport:
    """What a walk over the file found besides the records it yielded."""

    finished: bool = False          # the file ends in the MCAP magic
    skipped: List[Skipped] = field(default_factory=list)
    # Chunks kept although their opcode was damaged (offset, length, what was there).
    repaired: List[Skipped] = field(default_factory=list)
    stopped: Optional[str] = None   # why the walk ended before a footer, if it did


class Salvage:
    """Walk a possibly damaged MCAP file; ``report`` describes what was skipped."""

    def __init__(self, path: str):
        """Check that ``path`` starts with the MCAP magic (BagError otherwise)."""
        self.path = path
        self.report = SalvageReport(finished=check_mcap(path))

    def records(self):
        """
        Yield Header, Schema, Channel and Message records in file order.

        Records inside chunks come out one by one; damaged chunks are skipped, damaged
        framing is resynchronised on the next valid chunk. Each call walks the file again
        and rebuilds ``report``.
        """
        self.report = SalvageReport(finished=self.report.finished)
        size = os.path.getsize(self.path)
        with open(self.path, 'rb') as stream:
            if size <= len(MAGIC):
                self.report.stopped = f'no footer: the file ends after byte {size}'
                return
            data = mmap.mmap(stream.fileno(), 0, access=mmap.ACCESS_READ)
            try:
                yield from self._walk(data, size)
            finally:
                data.close()

    def _walk(self, data, size):
        offset = len(MAGIC)
        while True:
            if offset + _FRAME.size > size:
                self.report.stopped = f'no footer: the file ends after byte {size}'
                return
            opcode, length = _FRAME.unpack_from(data, offset)
            end = offset + _FRAME.size + length
            if opcode not in _KNOWN_OPCODES or end > size:
                found = _next_chunk(data, offset + 1, size)
                if found is None:
                    self.report.stopped = (
                        f'record at byte {offset} runs past the end of the file (file '
                        'truncated or damaged)' if opcode in _KNOWN_OPCODES else
                        f'no record at byte {offset} (opcode 0x{opcode:02x}) and no valid '
                        'chunk after it')
                    return
                self.report.skipped.append(Skipped(
                    offset, found - offset, f'damaged record framing (opcode 0x{opcode:02x},'
                    f' length {length}); resumed at the next valid chunk at byte {found}'))
                offset = found
                continue
            body = data[offset + _FRAME.size:end]
            record = self._parse(opcode, body, offset)
            if record is None and opcode not in _PARSERS and opcode != Opcode.MESSAGE:
                chunk = _as_chunk(body)
                if chunk is not None:
                    self.report.repaired.append(Skipped(
                        offset, length, f'opcode 0x{opcode:02x} where a chunk was (its CRC '
                        'matches): its messages are kept'))
                    record = chunk
            if isinstance(record, Footer):
                return
            if isinstance(record, Chunk):
                yield from self._open_chunk(record, offset, length)
            elif record is not None:
                yield record
            offset = end

    def _parse(self, opcode, body, offset):
        parser = _PARSERS.get(opcode)
        if opcode == Opcode.MESSAGE:
            try:
                return Message.read(ReadDataStream(io.BytesIO(body)), len(body))
            except Exception as exc:  # noqa: B902 - any decode failure skips the record
                self.report.skipped.append(Skipped(offset, len(body), _describe(exc)))
                return None
        if parser is None:
            return None  # indexes, statistics, attachments: rebuilt or not copied
        try:
            return parser.read(ReadDataStream(io.BytesIO(body)))
        except Exception as exc:  # noqa: B902 - any decode failure skips the record
            self.report.skipped.append(Skipped(offset, len(body), _describe(exc)))
            return None

    def _open_chunk(self, chunk, offset, length):
        try:
            if chunk.uncompressed_size > _MAX_CHUNK_BYTES:
                raise ValueError('chunk claims {} bytes uncompressed'.format(
                    chunk.uncompressed_size))
            # The CRC is checked: a damaged chunk can still decompress, into wrong messages.
            records = breakup_chunk(chunk, validate_crc=True)
        except Exception as exc:  # noqa: B902 - CRC, decompression or record decode failure
            self.report.skipped.append(Skipped(offset, length, _describe(exc)))
            return
        for record in records:
            if isinstance(record, (Schema, Channel, Message)):
                yield record


def _as_chunk(body):
    """Return ``body`` read as a Chunk whose records break up and pass the CRC, else None."""
    if len(body) < _CHUNK_MIN_BODY:
        return None
    try:
        chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
        if chunk.uncompressed_size > _MAX_CHUNK_BYTES:
            return None
        breakup_chunk(chunk, validate_crc=True)
    except Exception:  # noqa: B902 - whatever fails, it is not a chunk
        return None
    return chunk


def _next_chunk(data, start, size):
    """Return the offset of the next whole, CRC-valid chunk record at or after ``start``."""
    at = data.find(bytes([Opcode.CHUNK]), start)
    while at >= 0:
        if at + _FRAME.size <= size:
            _, length = _FRAME.unpack_from(data, at)
            end = at + _FRAME.size + length
            if _CHUNK_MIN_BODY <= length and end <= size and (
                    _as_chunk(data[at + _FRAME.size:end]) is not None):
                return at
        at = data.find(bytes([Opcode.CHUNK]), at + 1)
    return None


__all__ = ['BagError', 'Salvage', 'SalvageReport', 'Skipped']
