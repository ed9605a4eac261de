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
Records of a damaged or unfinished MCAP file, skipping what does not decode.

The file is walked record by record on its outer framing (opcode, length): a chunk whose
CRC does not match or that does not decompress is skipped and reported, and the walk goes
on with the next record, so every good chunk before and after it is kept. The walk stops
at the footer, or where a record runs past the end of the file (a file cut short, the
usual state of a killed recorder, or a damaged length field).

Schemas and channels are collected in a first pass over the whole file, summary section
included, so messages after a damaged chunk that held their channel still have it.
"""

from dataclasses import dataclass, field
import io
import os
import struct
from typing import List, Optional

from hypoid_ros.ros.mcap_reading import _describe, BagError, check_mcap, MAGIC
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Footer, Header, Message, Schema
from mcap.stream_reader import breakup_chunk

_FRAME = struct.Struct('<BQ')
# Largest chunk accepted after decompression: a damaged size field must not exhaust memory.
_MAX_CHUNK_BYTES = 1 << 30
_PARSERS = {Opcode.HEADER: Header, Opcode.SCHEMA: Schema, Opcode.CHANNEL: Channel,
            Opcode.CHUNK: Chunk, Opcode.FOOTER: Footer}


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

        Records inside chunks come out one by one; damaged chunks are skipped. Each call
        walks the file again and rebuilds ``report``.
        """
        self.report = SalvageReport(finished=self.report.finished)
        size = os.path.getsize(self.path)
        with open(self.path, 'rb') as stream:
            stream.seek(len(MAGIC))
            offset = len(MAGIC)
            while True:
                frame = stream.read(_FRAME.size)
                if len(frame) < _FRAME.size:
                    self.report.stopped = ('no footer: the file ends after byte {}'
                                           .format(offset + len(frame)))
                    return
                opcode, length = _FRAME.unpack(frame)
                if offset + _FRAME.size + length > size:
                    self.report.stopped = ('record at byte {} runs past the end of the file '
                                           '(file truncated or damaged)'.format(offset))
                    return
                body = stream.read(length)
                record = self._parse(opcode, body, offset)
                offset += _FRAME.size + length
                if isinstance(record, Footer):
                    return
                if isinstance(record, Chunk):
                    yield from self._open_chunk(record, offset - _FRAME.size - length,
                                                length)
                elif record is not None:
                    yield record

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


__all__ = ['BagError', 'Salvage', 'SalvageReport', 'Skipped']
