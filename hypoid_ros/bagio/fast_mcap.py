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
Bulk reading of selected MCAP channels into numpy arrays, for offline analysis.

The ``mcap`` reader builds a Python object per message (about 10 us each). Here the summary's
chunk indexes say which chunks hold the wanted channels; only those are read and, by the
``mcap`` library (one call per chunk), decompressed and CRC-checked. Inside a chunk, the
message index records (one per channel, right after the chunk) give each message's offset,
and the fixed-size record heads and payloads are gathered at those offsets in one numpy
pass per channel, whether or not the channels' records interleave. A chunk without message
indexes is walked record by record instead. Memory: one chunk and the output arrays.

Messages come out in the order ``mcap.reader.make_reader(...).iter_messages(
log_time_order=True)`` yields them: by log time, ties in file order (chunk, then position).
A file without chunk indexes is read through ``hypoid_ros.bagio.mcap_reading.iter_messages``
instead; the results are the same.
"""

import io
import struct
from typing import Dict, Iterable, NamedTuple

from hypoid_ros.bagio import cdr
from hypoid_ros.bagio.mcap_reading import (
    _DECODE_ERRORS, _describe, BagError, iter_messages, read_summary)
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
_OP_MESSAGE_INDEX = 0x07
_RECORD_HEAD = 1 + 8
# Message record body before the payload: channel u16, sequence u32, log and publish u64.
_MESSAGE_HEAD = 2 + 4 + 8 + 8
_HEAD = np.dtype([('opcode', 'u1'), ('length', '<u8'), ('channel', '<u2'),
                  ('sequence', '<u4'), ('log_time', '<u8'), ('publish_time', '<u8')])
_INDEX_ENTRY = np.dtype([('log_time', '<u8'), ('offset', '<u8')])
_ERRORS = _DECODE_ERRORS + (ZstdError,)
CDR_LE_HEADER = cdr.CDR_LE_HEADER


class ChannelMessages(NamedTuple):
    """The messages of one channel in log-time order."""

    topic: str
    schema_name: str
    log_time_ns: np.ndarray       # uint64
    publish_time_ns: np.ndarray   # uint64
    sequence: np.ndarray          # uint32
    # Position of each message in the merged log-time order of all channels read.
    rank: np.ndarray              # int64
    # Payloads: a (count, size) uint8 array when all have one size, else a list of bytes.
    payloads: object

    def payload(self, i: int) -> bytes:
        """Return the serialized message ``i``."""
        p = self.payloads
        return bytes(p[i]) if isinstance(p, np.ndarray) else p[i]


class _FileOrder:
    """How many wanted messages came before (file order); whether log times kept up."""

    def __init__(self):
        self.count = 0
        self.last_log_time = 0
        self.log_ordered = True


class _Gathered:
    """Messages of one channel collected chunk by chunk (file order), field by field."""

    def __init__(self):
        self.log_time, self.publish_time, self.sequence = [], [], []
        self.file_rank, self.payloads = [], []

    def add(self, records, file_rank: np.ndarray) -> None:
        self.log_time.append(records.log_time)
        self.publish_time.append(records.publish_time)
        self.sequence.append(records.sequence)
        self.file_rank.append(file_rank)
        self.payloads.append(records.payloads)

    def column(self, name: str, dtype) -> np.ndarray:
        """Join the pieces of one field and let them go (peak memory: one field twice)."""
        pieces = getattr(self, name)
        joined = np.concatenate(pieces) if pieces else np.zeros(0, dtype)
        pieces.clear()
        return joined


def _message_index(blob: bytes, pos: int, channel: int) -> np.ndarray:
    """Return the (log_time, offset) entries of the message index record at ``pos``."""
    if pos < 0 or pos + _RECORD_HEAD + 6 > len(blob):
        raise BagError("message index offset outside the chunk's indexes")
    opcode, length, cid, size = struct.unpack_from('<BQHI', blob, pos)
    start = pos + _RECORD_HEAD + 6
    if (opcode != _OP_MESSAGE_INDEX or cid != channel or size % _INDEX_ENTRY.itemsize
            or size + 6 > length or start + size > len(blob)):
        raise BagError(f'bad message index record for channel {channel}')
    return np.frombuffer(blob, dtype=_INDEX_ENTRY, count=size // _INDEX_ENTRY.itemsize,
                         offset=start)


def _walk_offsets(data: bytes, channels: frozenset) -> Dict[int, list]:
    """Offsets of the Message records of ``channels`` in a chunk without message indexes."""
    out = {c: [] for c in channels}
    end = len(data)
    pos = 0
    unpack = struct.unpack_from
    while pos < end:
        if end - pos < _RECORD_HEAD:
            raise BagError('record cut short inside a chunk')
        opcode, length = unpack('<BQ', data, pos)
        if pos + _RECORD_HEAD + length > end:
            raise BagError('record cut short inside a chunk')
        if opcode == _OP_MESSAGE:
            if length < _MESSAGE_HEAD:
                raise BagError('message record shorter than its header')
            (cid,) = unpack('<H', data, pos + _RECORD_HEAD)
            if cid in out:
                out[cid].append(pos)
        pos += _RECORD_HEAD + length
    return out


def _at_every_byte(data: bytes, dtype: np.dtype) -> np.ndarray:
    """Return a read-only view of ``data`` with a ``dtype`` item at every byte."""
    count = len(data) - dtype.itemsize + 1
    if count <= 0:
        return np.zeros(0, dtype)
    return np.ndarray(shape=(count,), dtype=dtype, buffer=data, strides=(1,))


def _field(data: bytes, starts: np.ndarray, dtype: str) -> np.ndarray:
    """
    Return the ``dtype`` values at byte offsets ``starts`` of ``data``, contiguous.

    One fancy index over a view with an item at every byte copies them out in a single C
    loop, whatever lies between them; the items are opaque (``V<size>``), which numpy
    copies with memcpy, then viewed as ``dtype``.
    """
    dtype = np.dtype(dtype)
    raw = _at_every_byte(data, np.dtype(f'V{dtype.itemsize}'))[starts]
    return raw.view(dtype)


class _Records(NamedTuple):
    """The fields of some Message records of one chunk."""

    log_time: np.ndarray
    publish_time: np.ndarray
    sequence: np.ndarray
    payloads: object


def _gather(data: bytes, offsets: np.ndarray, channel: int, log_time) -> _Records:
    """
    Gather one channel's Message records at ``offsets`` of a decompressed chunk.

    ``log_time``: the message index's times, checked against the records, or None. Raises
    BagError where the records are not what the index says.
    """
    if offsets.size and int(offsets.max()) + _HEAD.itemsize > len(data):
        raise BagError('message index points past the end of its chunk')
    opcode = np.frombuffer(data, np.uint8)[offsets]
    lengths = _field(data, offsets + 1, '<u8')
    channels = _field(data, offsets + 9, '<u2')
    times = _field(data, offsets + 15, '<u8')
    if ((opcode != _OP_MESSAGE).any() or (channels != channel).any()
            or (lengths < _MESSAGE_HEAD).any()
            or (offsets.size and int((offsets + _RECORD_HEAD + lengths).max()) > len(data))
            or (log_time is not None and (times != log_time).any())):
        raise BagError(f'message index of channel {channel} does not match its records')
    sizes = lengths - _MESSAGE_HEAD
    starts = offsets + _HEAD.itemsize
    if sizes.size == 0 or bool((sizes == sizes[0]).all()):
        width = int(sizes[0]) if sizes.size else 0
        payloads = (_field(data, starts, f'V{width}').view(np.uint8).reshape(-1, width)
                    if width else np.zeros((offsets.size, 0), np.uint8))
    else:
        payloads = [data[s:s + n] for s, n in zip(starts.tolist(), sizes.tolist())]
    return _Records(times, _field(data, offsets + 23, '<u8'), _field(data, offsets + 11, '<u4'),
                    payloads)


def _chunk_messages(data: bytes, blob: bytes, index, wanted: frozenset,
                    out: Dict[int, _Gathered], seen: _FileOrder) -> None:
    """Add the wanted channels' messages of one decompressed chunk to ``out``."""
    if index.message_index_offsets:
        located = {}
        for cid in wanted.intersection(index.message_index_offsets):
            entries = _message_index(
                blob, index.message_index_offsets[cid] - index.chunk_start_offset, cid)
            located[cid] = (entries['offset'].astype(np.int64), entries['log_time'])
    else:
        located = {cid: (np.array(offs, dtype=np.int64), None)
                   for cid, offs in _walk_offsets(data, wanted).items()}
    gathered = {}
    for cid, (offsets, log_time) in located.items():
        if offsets.size > 1 and not bool((offsets[1:] > offsets[:-1]).all()):
            order = np.argsort(offsets, kind='stable')
            offsets = offsets[order]
            log_time = None if log_time is None else log_time[order]
        gathered[cid] = (offsets, _gather(data, offsets, cid, log_time))
    # File-order ranks of this chunk's wanted messages: a sort of a chunk's offsets, in
    # cache; and whether log times still rise in file order (then no global sort is due).
    offsets = np.concatenate([o for o, _ in gathered.values()] or [np.zeros(0, np.int64)])
    order = np.argsort(offsets, kind='stable')
    local = np.empty(order.size, dtype=np.int64)
    local[order] = np.arange(seen.count, seen.count + order.size, dtype=np.int64)
    if order.size:
        log_file = np.concatenate([r.log_time for _, r in gathered.values()])[order]
        if seen.log_ordered and (int(log_file[0]) < seen.last_log_time or not bool(
                (log_file[1:] >= log_file[:-1]).all())):
            seen.log_ordered = False
        seen.last_log_time = int(log_file[-1])
    start = 0
    for cid, (chunk_offsets, records) in gathered.items():
        out[cid].add(records, local[start:start + chunk_offsets.size])
        start += chunk_offsets.size
    seen.count += order.size


def _read_chunks(path: str, summary, wanted: frozenset) -> Dict[int, _Gathered]:
    out = {cid: _Gathered() for cid in wanted}
    seen = _FileOrder()
    indexes = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    with open(path, 'rb') as stream:
        for index in indexes:
            if index.message_index_offsets and wanted.isdisjoint(index.message_index_offsets):
                continue
            stream.seek(index.chunk_start_offset)
            # The chunk record and, right after it, its message index records: one read.
            blob = stream.read(index.chunk_length + index.message_index_length)
            if len(blob) < _RECORD_HEAD:
                raise BagError('chunk index points past the end of the file')
            opcode, _ = struct.unpack_from('<BQ', blob)
            if opcode != _OP_CHUNK:
                raise BagError(f'no chunk at offset {index.chunk_start_offset}')
            chunk = Chunk.read(ReadDataStream(io.BytesIO(memoryview(blob)[_RECORD_HEAD:])))
            # Decompression and the CRC check are the mcap library's own (the same as
            # mcap_reading.iter_messages with validate_crcs).
            reader, length = get_chunk_data_stream(chunk, validate_crc=True)
            _chunk_messages(reader.read(length), blob, index, wanted, out, seen)
    return out, seen


def _payload_column(pieces: list, order: np.ndarray):
    arrays = [p for p in pieces if isinstance(p, np.ndarray)]
    if len(arrays) == len(pieces) and len({p.shape[1] for p in arrays}) <= 1:
        joined = np.concatenate(arrays) if arrays else np.zeros((0, 0), np.uint8)
        return joined if order is None else joined[order]
    flat = [bytes(r) if isinstance(p, np.ndarray) else r for p in pieces for r in p]
    return flat if order is None else [flat[i] for i in order.tolist()]


def _assemble(gathered: Dict[int, _Gathered], seen: _FileOrder) -> Dict[int, tuple]:
    """
    Put each channel's messages into log-time order and rank them across channels.

    The rank is the position in the merged order: log time, ties in file order. When log
    times rise in file order (the usual recording) that is the file-order rank itself.
    Returns {channel id: (log, publish, sequence, rank, payloads)}.
    """
    columns = {}
    for cid, g in gathered.items():
        log_time = g.column('log_time', np.uint64)
        publish = g.column('publish_time', np.uint64)
        sequence = g.column('sequence', np.uint32)
        file_rank = g.column('file_rank', np.int64)
        order = None
        if log_time.size > 1 and not bool((log_time[1:] >= log_time[:-1]).all()):
            order = np.argsort(log_time, kind='stable')   # file order within the channel
            log_time, publish, sequence, file_rank = (
                log_time[order], publish[order], sequence[order], file_rank[order])
        payloads = _payload_column(g.payloads, order)
        g.payloads.clear()
        columns[cid] = (log_time, publish, sequence, file_rank, payloads)
    if not seen.log_ordered:
        log_file = np.empty(seen.count, dtype=np.uint64)
        for log_time, _, _, file_rank, _ in columns.values():
            log_file[file_rank] = log_time
        rank_of = np.empty(seen.count, dtype=np.int64)
        rank_of[np.argsort(log_file, kind='stable')] = np.arange(seen.count, dtype=np.int64)
        columns = {cid: (c[0], c[1], c[2], rank_of[c[3]], c[4]) for cid, c in columns.items()}
    return columns


def _general(path: str, summary, topics: Dict[str, int]) -> Dict[str, ChannelMessages]:
    """Read through the mcap library's reader (files without chunk indexes)."""
    gathered = {t: [] for t in topics}
    for rank, (_, channel, message) in enumerate(iter_messages(path, list(topics))):
        gathered[channel.topic].append((message.log_time, message.publish_time,
                                        message.sequence, rank, message.data))
    out = {}
    for topic, items in gathered.items():
        schema = summary.schemas.get(summary.channels[topics[topic]].schema_id)
        out[topic] = ChannelMessages(
            topic, schema.name if schema else '',
            np.array([i[0] for i in items], dtype=np.uint64),
            np.array([i[1] for i in items], dtype=np.uint64),
            np.array([i[2] for i in items], dtype=np.uint32),
            np.array([i[3] for i in items], dtype=np.int64), [i[4] for i in items])
    return out


def topic_channels(summary) -> Dict[str, int]:
    """Map each topic of a bag summary to its channel id (the first one, by id)."""
    out: Dict[str, int] = {}
    for channel in sorted(summary.channels.values(), key=lambda c: c.id):
        out.setdefault(channel.topic, channel.id)
    return out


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
        assembled = _assemble(*_read_chunks(path, summary, frozenset(wanted)))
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


def arrival_kinds(*channels: ChannelMessages) -> np.ndarray:
    """
    Return which channel (0, 1, ...) each message of the merged log-time order came from.

    ``channels``: all the channels one ``read_channels`` call returned (their ranks are a
    permutation of 0..N-1), so one scatter gives the order, no sort.
    """
    kinds = np.empty(sum(c.rank.size for c in channels), dtype=np.int8)
    for k, c in enumerate(channels):
        kinds[c.rank] = k
    return kinds


def decode_float64(messages: ChannelMessages) -> np.ndarray:
    """Values of std_msgs/msg/Float64 messages (vectorised for little-endian CDR)."""
    return cdr.decode_float64(messages.payloads)
