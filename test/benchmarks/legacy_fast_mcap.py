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
The channel reader hypoid_ros had before the chunk-indexed one: bench_reader's baseline.

Kept here unchanged in its reading logic (records walked in runs of one
opcode and length; a run breaks at every change of record size, so interleaved topics cost
a Python step per run). Not used by the package.
"""

import struct
from typing import Dict, Iterable

from hypoid_ros.bagio.fast_mcap import _general, ChannelMessages, topic_channels
from hypoid_ros.bagio.mcap_reading import (
    _DECODE_ERRORS, _describe, BagError, read_summary)
from mcap.data_stream import ReadDataStream
from mcap.records import Chunk
from mcap.stream_reader import get_chunk_data_stream
import numpy as np

try:
    from zstandard import ZstdError
except ImportError:  # pragma: no cover - zstandard is a dependency of mcap
    ZstdError = RuntimeError

_OP_MESSAGE = 0x05
_OP_CHUNK = 0x06
# Message record body before the payload: channel u16, sequence u32, log and publish u64.
_MESSAGE_HEAD = 2 + 4 + 8 + 8
_RECORD_HEAD = 1 + 8
_ERRORS = _DECODE_ERRORS + (ZstdError,)
# CDR encapsulation of a little-endian plain CDR payload.
CDR_LE_HEADER = bytes((0, 1, 0, 0))


def _record_dtype(size: int) -> np.dtype:
    """Packed layout of a Message record of ``size`` bytes (opcode and length included)."""
    return np.dtype([('opcode', 'u1'), ('length', '<u8'), ('channel', '<u2'),
                     ('sequence', '<u4'), ('log_time', '<u8'), ('publish_time', '<u8'),
                     ('payload', 'u1', (size - _RECORD_HEAD - _MESSAGE_HEAD,))])


def _run_length(buf: np.ndarray, pos: int, size: int, end: int) -> int:
    """Count the consecutive records at ``pos`` with the opcode and length of the first."""
    max_count = (end - pos) // size
    head = buf[pos:pos + _RECORD_HEAD]
    count = 0
    step = 64
    while count < max_count:
        m = min(max_count - count, step)
        start = pos + count * size
        rows = buf[start:start + m * size].reshape(m, size)
        bad = np.flatnonzero(~(rows[:, :_RECORD_HEAD] == head).all(axis=1))
        if bad.size:
            return count + int(bad[0])
        count += m
        step *= 4
    return count


def _walk_chunk(data: bytes, wanted: np.ndarray, out: list) -> None:
    """Append the Message records of ``wanted`` channels in one chunk to ``out`` (file order)."""
    buf = np.frombuffer(data, dtype=np.uint8)
    end = len(data)
    pos = 0
    unpack = struct.unpack_from
    while pos < end:
        if end - pos < _RECORD_HEAD:
            raise BagError('record cut short inside a chunk')
        opcode, length = unpack('<BQ', data, pos)
        size = _RECORD_HEAD + length
        if pos + size > end:
            raise BagError('record cut short inside a chunk')
        if opcode != _OP_MESSAGE:
            pos += size
            continue
        if length < _MESSAGE_HEAD:
            raise BagError('message record shorter than its header')
        count = _run_length(buf, pos, size, end)
        records = np.frombuffer(data, dtype=_record_dtype(size), count=count, offset=pos)
        keep = np.isin(records['channel'], wanted)
        if keep.all():
            out.append(records)
        elif keep.any():
            out.append(records[keep])
        pos += count * size


def _read_chunks(path: str, summary, wanted: frozenset) -> list:
    out: list = []
    ids = np.array(sorted(wanted), dtype=np.uint16)
    with open(path, 'rb') as stream:
        for index in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset):
            if wanted.isdisjoint(index.message_index_offsets) and index.message_index_offsets:
                continue
            stream.seek(index.chunk_start_offset)
            head = stream.read(_RECORD_HEAD)
            if len(head) < _RECORD_HEAD:
                raise BagError('chunk index points past the end of the file')
            opcode, _ = struct.unpack('<BQ', head)
            if opcode != _OP_CHUNK:
                raise BagError(f'no chunk at offset {index.chunk_start_offset}')
            chunk = Chunk.read(ReadDataStream(stream))
            # Decompression and the CRC check are the mcap library's own (the same as
            # mcap_reading.iter_messages with validate_crcs).
            reader, length = get_chunk_data_stream(chunk, validate_crc=True)
            _walk_chunk(reader.read(length), ids, out)
    return out


def _assemble(pieces: list, wanted: Dict[int, str]) -> Dict[int, tuple]:
    """
    Put the gathered records (file order) into log-time order; split them by channel.

    Returns {channel id: (log, publish, sequence, rank, payloads)}.
    """
    def column(name, dtype):
        # Field by field: numpy copies a packed field fast, whole packed records slowly.
        if not pieces:
            return np.zeros(0, dtype)
        return np.concatenate([p[name] for p in pieces])

    log_time = column('log_time', np.uint64)
    channel = column('channel', np.uint16)
    publish = column('publish_time', np.uint64)
    sequence = column('sequence', np.uint32)
    widths = {p.dtype['payload'].shape[0] for p in pieces}
    if len(widths) <= 1:
        payload = column('payload', np.uint8)
        if not pieces:
            payload = payload.reshape(0, 0)
    else:
        payload = np.array([r.tobytes() for p in pieces for r in p['payload']], dtype=object)
    # The mcap reader's order: log time, ties in file order (chunk, then position).
    if log_time.size < 2 or bool((log_time[1:] >= log_time[:-1]).all()):
        order = np.arange(log_time.size, dtype=np.int64)
    else:
        order = np.argsort(log_time, kind='stable')
    rank = np.empty(order.size, dtype=np.int64)
    rank[order] = np.arange(order.size, dtype=np.int64)
    result = {}
    for cid in wanted:
        sel = order[channel[order] == cid]
        p = payload[sel]
        result[cid] = (log_time[sel], publish[sel], sequence[sel], rank[sel],
                       p if p.dtype == np.uint8 else p.tolist())
    return result


def read_channels(path: str, topics: Iterable[str], summary=None) -> Dict[str, ChannelMessages]:
    """
    Read the messages of ``topics`` from a finished MCAP file.

    Raises BagError (one line, naming the file) for a missing, non-MCAP, unfinished or
    corrupt file and for a topic the bag does not have.
    """
    if summary is None:
        _, summary = read_summary(path)
    available = topic_channels(summary)
    topics = list(dict.fromkeys(topics))
    missing = [t for t in topics if t not in available]
    if missing:
        raise BagError(f'{path}: no topic {", ".join(missing)} in the bag (topics: '
                       f'{", ".join(sorted(available)) or "none"})')
    wanted = {available[t]: t for t in topics}
    if not summary.chunk_indexes:
        return _general(path, summary, {t: available[t] for t in topics})
    try:
        assembled = _assemble(_read_chunks(path, summary, frozenset(wanted)), wanted)
    except BagError as exc:
        raise BagError(f'{path}: corrupt MCAP file ({exc})') from None
    except _ERRORS as exc:
        raise BagError(f'{path}: corrupt MCAP file ({_describe(exc)})') from None
    out = {}
    for cid, topic in wanted.items():
        log_time, publish, sequence, rank, payloads = assembled[cid]
        schema = summary.schemas.get(summary.channels[cid].schema_id)
        out[topic] = ChannelMessages(topic, schema.name if schema else '', log_time, publish,
                                     sequence, rank, payloads)
    return out
