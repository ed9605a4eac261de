"""
Bulk reading of selected MCAP channels into numpy arrays, for offline analysis.

The ``mcap`` reader builds a Python object per message (about 10 us each). Here the summary's
chunk indexes say which chunks hold the wanted channels; only those are read, decompressed
and CRC-checked (as ``mcap.stream_reader.get_chunk_data_stream`` does, with one zstd context
for the file). Inside a chunk, the message index records (one per channel, right after the
chunk) give each message's offset; a chunk without them is walked record by record instead.
Consecutive chunks are decompressed back to back into one buffer and read as one span of up
to 2 MiB (a node's log has a chunk per second: 8 of them, 8000 messages of each channel at
1 kHz). Where a channel's records of one size lie on a lattice (at a constant stride within
a chunk, chunks of one layout back to back: a node's log) they are read where they lie,
through one strided view per channel and span; otherwise one numpy gather per channel and
span copies the whole records out. Either way they are checked against the index and their
fields go straight into the output arrays, whether or not the channels' records
interleave. A record may not run past its chunk: each chunk's largest offset is checked
once per span, and records of one size by it (others one by one). The output arrays are
sized once from the message index sizes (else the summary's message counts), so memory is
one span (or the largest chunk) and the outputs; a large output's pages are faulted in on
another thread while the chunks decompress.

Spans, not chunks, because a numpy call costs about as much as a thousand messages: strided
views per chunk and channel in place of the gather from the span (a node's log has one
channel's records at a constant stride within a chunk) made the checks and copies 1.6 times
slower on the 1 kHz node log (0.40 s against 0.25 s for an hour). One view per span of
2 MiB where the records lie on a lattice, against a gather per span of 1 MiB, took the
hour's speed and torque from 1.38 to 1.31 s of CPU (best of 8 reads each, interleaved, on
a shared 2-core machine; decompressing alone took 0.76 s). Spans of 1, 2 and 4 MiB read
alike within the scatter of such runs (the larger need fewer calls, but stay less in the
caches between decompression and gathers); of 2 MiB, one in eight spans of that log holds
a chunk of another size (a once-a-minute message) and is gathered.

Messages come out in the order ``mcap.reader.make_reader(...).iter_messages(
log_time_order=True)`` yields them: by log time, ties in file order (chunk, then position).
A file without chunk indexes is read through ``hypoid_ros.bagio.mcap_reading.iter_messages``
instead; the results are the same.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import bisect
import struct
from typing import Dict, Iterable, NamedTuple

from hypoid_ros.bagio import cdr, prefault
from hypoid_ros.bagio.mcap_reading import (
    _DECODE_ERRORS, BagError, damaged_index, iter_messages, read_summary)
import lz4.frame
from mcap.exceptions import UnsupportedCompressionError
from mcap.records import Chunk
from mcap.stream_reader import CRCValidationError
import numpy as np
# zlib-ng's CRC-32 is zlib's (same polynomial and result), several times faster (SIMD).
from zlib_ng.zlib_ng import crc32
import zstandard

_OP_MESSAGE = 0x05
_OP_CHUNK = 0x06
_OP_MESSAGE_INDEX = 0x07
_RECORD_HEAD = 1 + 8
# Message record body before the payload: channel u16, sequence u32, log and publish u64.
_MESSAGE_HEAD = 2 + 4 + 8 + 8
# Chunk record body: message start and end times, uncompressed size, uncompressed CRC, the
# compression's length (its bytes follow, then the records' u64 length and the records).
_CHUNK_HEAD = struct.Struct('<QQQII')
_HEAD = np.dtype([('opcode', 'u1'), ('length', '<u8'), ('channel', '<u2'),
                  ('sequence', '<u4'), ('log_time', '<u8'), ('publish_time', '<u8')])
_INDEX_ENTRY = np.dtype([('log_time', '<u8'), ('offset', '<u8')])
_ERRORS = _DECODE_ERRORS + (zstandard.ZstdError,)
# Sized by the 1 kHz node log's read (module docstring).
_SPAN_BYTES = 2 << 20
_LARGEST_BUFFER = 256 << 20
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


class _FileOrder:
    """How many wanted messages came before (file order); whether log times kept up."""

    def __init__(self):
        self.count = 0
        self.last_log_time = 0
        self.log_ordered = True


def _at_every_byte(data: bytes, dtype: np.dtype) -> np.ndarray:
    """Return a read-only view of ``data`` with a ``dtype`` item at every byte."""
    count = len(data) - dtype.itemsize + 1
    if count <= 0:
        return np.zeros(0, dtype)
    return np.ndarray(shape=(count,), dtype=dtype, buffer=data, strides=(1,))


class _Column:
    """
    One channel's messages, written chunk by chunk into arrays sized once.

    ``capacity``: the channel's message count from the message index sizes or the summary's
    statistics (0 when it has none; the arrays then grow by doubling); ``fault_ahead``:
    whether it is the index sizes (``_capacities``), and the pages of large arrays may be
    faulted in ahead (``hypoid_ros.bagio.prefault``). Payloads of one size go into one
    (count, size) array; from the first message of another size on, all payloads are kept
    as bytes.
    """

    _FIELDS = ('log_time', 'publish_time', 'sequence', 'file_rank')

    def __init__(self, capacity: int, fault_ahead: bool = False):
        self.size = 0
        self.log_time = np.empty(capacity, np.uint64)
        self.publish_time = np.empty(capacity, np.uint64)
        self.sequence = np.empty(capacity, np.uint32)
        self.file_rank = np.empty(capacity, np.int64)
        self.width = -1          # payload size, once the first message is in
        self.payloads = None     # 1-D array of V<width> items, or a list of bytes
        # Large columns sized by the message indexes (so no larger than the chunks can
        # fill) have their pages faulted in on another core while chunks decompress.
        self.fault_ahead = fault_ahead
        if fault_ahead:
            prefault.populate_soon([getattr(self, name) for name in self._FIELDS])

    def _reserve(self, count: int) -> None:
        capacity = self.log_time.size
        if self.size + count <= capacity:
            return
        grown = max(self.size + count, 2 * capacity)
        names = self._FIELDS + (('payloads',) if isinstance(self.payloads, np.ndarray)
                                else ())
        for name in names:
            old = getattr(self, name)
            new = np.empty(grown, old.dtype)
            new[:self.size] = old[:self.size]
            setattr(self, name, new)

    def add(self, records: '_Records', file_rank: np.ndarray, base: int) -> None:
        """Append one chunk's records of the channel (checked by ``_records``)."""
        heads, payloads, log_time = records
        count = heads.size
        if not count:
            return
        self._reserve(count)
        a, b = self.size, self.size + count
        # Heads and payloads may be a lattice view (rows, columns) of the span: written
        # into the same shape of the output slice, row after row.
        shape = heads.shape
        self.log_time[a:b] = log_time
        self.publish_time[a:b].reshape(shape)[...] = heads['publish_time']
        self.sequence[a:b].reshape(shape)[...] = heads['sequence']
        np.add(file_rank, base, out=self.file_rank[a:b])
        if self.width < 0 and isinstance(payloads, np.ndarray):
            self.width = payloads.dtype.itemsize
            self.payloads = np.empty(self.log_time.size, payloads.dtype)
            if self.fault_ahead:
                prefault.populate_soon([self.payloads])
        elif self.width < 0:
            self.width, self.payloads = 0, []
        if isinstance(self.payloads, np.ndarray) and isinstance(payloads, np.ndarray) and (
                payloads.dtype.itemsize == self.width):
            self.payloads[a:b].reshape(shape)[...] = payloads
        else:
            if isinstance(self.payloads, np.ndarray):
                rows = self.payloads[:a].view(np.uint8).reshape(a, self.width)
                self.payloads = [row.tobytes() for row in rows]
            self.payloads.extend(payloads if isinstance(payloads, list)
                                 else [p.tobytes() for p in payloads.reshape(-1)])
        self.size = b

    def arrays(self):
        """Return (log, publish, sequence, file rank, payloads) of the messages added."""
        n = self.size
        payloads = self.payloads
        if isinstance(payloads, np.ndarray):
            payloads = payloads[:n].view(np.uint8).reshape(n, self.width)
        elif not payloads or not any(payloads):
            payloads = np.zeros((n, 0), np.uint8)
        return (self.log_time[:n], self.publish_time[:n], self.sequence[:n],
                self.file_rank[:n], payloads)


class _Records(NamedTuple):
    """Some Message records of one span and channel."""

    heads: np.ndarray   # _HEAD fields (a structured array or view)
    payloads: object    # an array of V<size> items when all have one size, else bytes
    # Their log times: the index's once checked equal (contiguous, so faster to read
    # than the records' field), else the records'.
    log_time: np.ndarray


_RECORD_DTYPES: Dict[int, tuple] = {}
_OPAQUE_HEAD = np.dtype(f'V{_HEAD.itemsize}')


def _record_dtype(width: int) -> tuple:
    """Layout of a whole Message record with a ``width``-byte payload, and its opaque item."""
    if width not in _RECORD_DTYPES:
        fields = [(name, _HEAD.fields[name][0]) for name in _HEAD.names]
        dtype = np.dtype(fields + [('payload', f'V{width}')])
        _RECORD_DTYPES[width] = dtype, np.dtype(f'V{dtype.itemsize}')
    return _RECORD_DTYPES[width]


def _records(data: bytes, offsets: np.ndarray, channel: int, log_time,
             ends: np.ndarray, lasts: list) -> _Records:
    """
    Return one channel's Message records at ``offsets`` (ascending) of a span's chunks.

    The records are checked against the message index: Message records of ``channel``
    that fit in their chunk, at the index's log times (``log_time``, or None without an
    index). ``ends``: where each chunk ends in ``data``; ``lasts``: (largest offset, end
    of its chunk) for each chunk that has records of the channel (``_Span.read``). Raises
    BagError where they are not. When every record has the first one's length (one
    message type of fixed size, the usual case) they fit in their chunks when each chunk's
    last one does, and are read where they lie when their offsets form a lattice
    (``_lattice``), else copied whole out of the span by one gather; otherwise one gathers
    the heads, checks each record against the end of its chunk and slices the payloads.
    """
    if not offsets.size:
        return _Records(np.zeros(0, _HEAD), np.zeros(0, 'V1'), np.zeros(0, np.uint64))
    # Every record's head inside its own chunk (a chunk's records lie between its start
    # and its largest offset): what the gathers below may read.
    if not _fit(lasts, _HEAD.itemsize):
        raise BagError('message index points outside its chunk')
    end = len(data)
    (length,) = struct.unpack_from('<Q', data, int(offsets[0]) + 1)
    width = length - _MESSAGE_HEAD
    if width > 0 and _fit(lasts, _RECORD_HEAD + length):
        dtype, opaque = _record_dtype(width)
        lattice = _lattice(offsets, len(lasts))
        if lattice is None:
            records = _at_every_byte(data, opaque)[offsets].view(dtype)
        else:
            records = np.ndarray(buffer=data, dtype=dtype, **lattice)
        if bool((records['length'] == length).all()):
            return _Records(records, records['payload'], _check(records, channel, log_time))
    offsets = offsets.astype(np.int64)
    heads = _at_every_byte(data, _OPAQUE_HEAD)[offsets].view(_HEAD)
    lengths = heads['length']
    chunk_ends = ends[np.searchsorted(ends, offsets, side='right')]
    if ((lengths < _MESSAGE_HEAD).any() or (lengths > end).any() or (
            offsets + _RECORD_HEAD + lengths.astype(np.int64) > chunk_ends).any()):
        raise BagError(f'message index of channel {channel} does not match its records')
    log_time = _check(heads, channel, log_time)
    starts = (offsets + _HEAD.itemsize).tolist()
    sizes = (lengths - _MESSAGE_HEAD).tolist()
    return _Records(heads, [bytes(data[s:s + n]) for s, n in zip(starts, sizes)], log_time)


def _lattice(offsets: np.ndarray, rows: int):
    """
    Return the strided view that has an item at each of ``offsets``, if there is one.

    A node's log has one channel's records at a constant stride within a chunk, and
    chunks of one layout back to back: ``rows`` (the span's chunks with records of the
    channel) rows of as many offsets each, ``offsets[0] + row * rows_apart + column *
    apart``. Returns ``np.ndarray`` keywords (shape, offset, strides) of the view whose
    items in C order are at ``offsets``, or None where the offsets are not such a lattice
    (every offset is compared with its item's). ``offsets`` rise and lie in the span
    (``_records`` has checked them against their chunks' ends).

    A span of one chunk is left to the gather: in the bundled bags (a run of records per
    topic) its records lie back to back, and the gather, a sequential copy then, cost
    less than this comparison (3-4 % of their read).
    """
    columns = offsets.size // max(rows, 1)
    if rows < 2 or rows * columns != offsets.size:
        return None
    first = int(offsets[0])
    apart = int(offsets[1]) - first if columns > 1 else 0
    rows_apart = int(offsets[columns]) - first
    lattice = (first + rows_apart * np.arange(rows, dtype=offsets.dtype)[:, None]
               + apart * np.arange(columns, dtype=offsets.dtype))
    if not np.array_equal(lattice.reshape(-1), offsets):
        return None
    return dict(shape=(rows, columns), offset=first, strides=(rows_apart, apart))


def _fit(lasts: list, size: int) -> bool:
    """Whether ``size`` bytes from each chunk's largest offset (``lasts``) stay in it."""
    return all(last + size <= end for last, end in lasts)


def _check(heads: np.ndarray, channel: int, log_time) -> np.ndarray:
    """Check the records' opcode, channel and log times (if given); return the log times."""
    if ((heads['opcode'] != _OP_MESSAGE).any() or (heads['channel'] != channel).any()
            or (log_time is not None and (
                heads['log_time'] != log_time.reshape(heads.shape)).any())):
        raise BagError(f'message index of channel {channel} does not match its records')
    return heads['log_time'].reshape(-1) if log_time is None else log_time


def _locate(data: bytes, blob: bytes, index, wanted: frozenset) -> Dict[int, tuple]:
    """
    Return {channel: (offsets, index log times)} of the wanted messages in one chunk.

    From the message index records after the chunk (``blob``); a chunk without them is
    walked record by record, and has no index log times (None).
    """
    if not index.message_index_offsets:
        return {cid: (np.array(offs, dtype=np.int64), None)
                for cid, offs in _walk_offsets(data, wanted).items()}
    located = {}
    for cid in wanted.intersection(index.message_index_offsets):
        entries = _message_index(
            blob, index.message_index_offsets[cid] - index.chunk_start_offset, cid)
        located[cid] = (entries['offset'], entries['log_time'])
    return located


class _Span:
    """
    Consecutive chunks decompressed back to back into one buffer and read as one.

    A chunk of a node's log holds a second of messages (a few thousand); the numpy calls
    that check and copy them cost about as much per call as per thousand messages, so
    they are made once per span of up to ``_SPAN_BYTES`` (8 such chunks) instead of once
    per chunk. The buffer is kept from span to span (memory: one span, or the largest
    chunk; a file smaller than a span gets a buffer of its size). Chunks with and without
    message indexes are not mixed in a span (only the first have index log times to check
    against).
    """

    def __init__(self, size: int):
        self.buffer = bytearray(size)
        self.clear()

    def clear(self) -> None:
        """Empty the span (the buffer stays)."""
        self.size = 0
        self.ends = []           # where each chunk's data ends in the span
        self.indexed = None
        self.located: Dict[int, tuple] = {}

    def takes(self, chunk: Chunk, indexed: bool) -> bool:
        """Whether ``chunk`` may join the span (an empty span takes any)."""
        return not self.size or (indexed == self.indexed and (
            self.size + chunk.uncompressed_size <= len(self.buffer)))

    def add(self, chunk: Chunk, blob: bytes, index, wanted: frozenset,
            decompress: '_Decompressor') -> None:
        """Decompress ``chunk`` into the span and locate its wanted messages."""
        # The room is what the buffer has free, up to the chunk's uncompressed size.
        data = decompress(chunk, memoryview(self.buffer)[self.size:][:chunk.uncompressed_size])
        if not (isinstance(data, memoryview) and data.obj is self.buffer):
            self._room(len(data))[:] = data   # not decompressed into the buffer
        data = memoryview(self.buffer)[self.size:self.size + len(data)]
        number = len(self.ends)   # of the chunk in the span
        for cid, (offsets, log_time) in _locate(data, blob, index, wanted).items():
            if offsets.size:
                offsets_of, log_times, numbers = self.located.setdefault(cid, ([], [], []))
                offsets_of.append(offsets + self.size)
                log_times.append(log_time)
                numbers.append(number)
        self.size += len(data)
        self.ends.append(self.size)
        self.indexed = bool(index.message_index_offsets)

    def _room(self, count: int) -> memoryview:
        """Return the ``count`` bytes after the span's data (the buffer grown to hold them)."""
        if self.size + count > len(self.buffer):
            grown = bytearray(max(self.size + count, 2 * len(self.buffer)))
            grown[:self.size] = memoryview(self.buffer)[:self.size]
            self.buffer = grown
        return memoryview(self.buffer)[self.size:self.size + count]

    def read(self, out: Dict[int, '_Column'], seen: '_FileOrder') -> None:
        """Add the span's wanted messages to ``out``; empty the span."""
        if not self.size:
            return
        located = {}
        for cid, (offsets, log_times, numbers) in self.located.items():
            joined = np.concatenate(offsets)
            # Each chunk's largest offset (an index need not list them in offset order)
            # and the end of that chunk: one reduction for the span, not one per chunk.
            firsts = np.cumsum([0] + [o.size for o in offsets[:-1]])
            lasts = list(zip(np.maximum.reduceat(joined, firsts).tolist(),
                             [self.ends[k] for k in numbers]))
            located[cid] = (joined, np.concatenate(log_times) if self.indexed else None,
                            lasts)
        if located:
            _span_messages(memoryview(self.buffer)[:self.size], np.array(self.ends),
                           located, out, seen)
        self.clear()


def _span_messages(data: memoryview, ends: np.ndarray, located: Dict[int, tuple],
                   out: Dict[int, _Column], seen: _FileOrder) -> None:
    """
    Add the messages at ``located`` of a span's ``data`` (``_Span.read``) to ``out``.

    ``ends``: where each chunk's data ends in the span (no record may cross one).
    """
    cids = list(located)
    offsets = [located[cid][0] for cid in cids]
    turns = _turn_order(offsets)
    if turns is None:
        for j, cid in enumerate(cids):
            o, log_time, lasts = located[cid]
            if o.size > 1 and not bool((o[1:] > o[:-1]).all()):
                order = np.argsort(o, kind='stable')
                located[cid] = (o[order], None if log_time is None else log_time[order],
                                lasts)
        offsets = [located[cid][0] for cid in cids]
        ranks = _ranks_by_sort(offsets)
    else:
        ranks = _turn_ranks(offsets, turns)
    records = [_records(data, o, cid, located[cid][1], ends, located[cid][2])
               for cid, o in zip(cids, offsets)]
    total = sum(o.size for o in offsets)
    if total:
        # Whether log times still rise in file order (then no global sort is due).
        if turns is None:
            log_file = np.empty(total, np.uint64)
            for r, rank in zip(records, ranks):
                log_file[rank] = r.log_time
            first, last = log_file[0], log_file[-1]
            rising = bool((log_file[1:] >= log_file[:-1]).all())
        else:
            in_turns = [records[j].log_time for j in turns]
            first, last = in_turns[0][0], _last_in_turns(in_turns)
            rising = _rise_in_turns(in_turns, strict=False)
        seen.log_ordered = seen.log_ordered and rising and int(first) >= seen.last_log_time
        seen.last_log_time = int(last)
    for cid, r, rank in zip(cids, records, ranks):
        out[cid].add(r, rank, seen.count)
    seen.count += total


def _turn_order(offsets: list):
    """
    Return the order in which the channels take turns in a span, else None.

    ``offsets``: each channel's record offsets. Taking turns (a node's log: speed, torque,
    speed, torque, ...) means one record of each channel per round in the same order, the
    last round possibly short: then the order (indexes into ``offsets``) is that of their
    first offsets, and the ranks are ``round * k + place`` (``_turn_ranks``). One channel
    takes turns with itself when its offsets rise.
    """
    if any(o.size == 0 for o in offsets):
        return None if len(offsets) > 1 else [0]
    order = sorted(range(len(offsets)), key=lambda j: int(offsets[j][0]))
    counts = [offsets[j].size for j in order]
    if counts != sorted(counts, reverse=True) or counts[0] - counts[-1] > 1:
        return None
    return order if _rise_in_turns([offsets[j] for j in order], strict=True) else None


def _rise_in_turns(values: list, strict: bool) -> bool:
    """
    Whether ``values`` (one array per channel, in turn order) rise taken in turns.

    Taken in turns: values[0][0], values[1][0], ..., values[-1][0], values[0][1], ...
    Each consecutive pair of that sequence is compared once, where it lies: within a
    round (channel j against j + 1) or across (the last channel against the first's next
    value); nothing is merged.
    """
    less = np.less if strict else np.less_equal
    pairs = [(a[:b.size], b) for a, b in zip(values, values[1:])]
    pairs.append((values[-1][:values[0].size - 1], values[0][1:]))
    return all(bool(less(a, b).all()) for a, b in pairs)


def _last_in_turns(values: list):
    """Return the last value of ``values`` taken in turns (see ``_rise_in_turns``)."""
    full = sum(v.size == values[0].size for v in values)
    return values[full - 1][-1]


def _turn_ranks(offsets: list, order: list) -> list:
    """Return each channel's file-order ranks when they take turns in ``order``."""
    k = len(offsets)
    ranks = [None] * k
    for place, j in enumerate(order):
        ranks[j] = np.arange(place, offsets[j].size * k, k, dtype=np.int64)
    return ranks


def _ranks_taking_turns(offsets: list):
    """Return each channel's file-order ranks if the channels take turns, else None."""
    order = _turn_order(offsets)
    return None if order is None else _turn_ranks(offsets, order)


def _ranks_by_sort(offsets: list) -> list:
    """Return each channel's file-order ranks in a chunk: a sort of its offsets (in cache)."""
    joined = np.concatenate(offsets) if offsets else np.zeros(0, np.int64)
    rank = np.empty(joined.size, np.int64)
    rank[np.argsort(joined, kind='stable')] = np.arange(joined.size, dtype=np.int64)
    starts = np.cumsum([0] + [o.size for o in offsets])
    return [rank[a:b] for a, b in zip(starts[:-1], starts[1:])]


class _Decompressor:
    """Chunk decompression and CRC check as ``mcap.stream_reader.get_chunk_data_stream``."""

    def __init__(self):
        # One zstd context for all chunks of a file (the library makes one per chunk).
        self._zstd = zstandard.ZstdDecompressor()

    def __call__(self, chunk: Chunk, room: memoryview):
        """
        Return the data of ``chunk``, CRC-checked.

        A zstd chunk is decompressed into ``room`` (where its uncompressed size fits) and
        the view of it returned; other chunks, and a zstd chunk that does not fit, are
        returned where they are (bytes, or an uncompressed chunk's data as read).
        """
        if chunk.compression == 'zstd':
            data = self._zstd_into(chunk, room)
        elif chunk.compression == 'lz4':
            data = lz4.frame.decompress(chunk.data)
        elif chunk.compression == '':
            data = chunk.data
        else:
            raise UnsupportedCompressionError(chunk.compression)
        if chunk.uncompressed_crc != 0:
            crc = crc32(data)
            if crc != chunk.uncompressed_crc:
                raise CRCValidationError(expected=chunk.uncompressed_crc, actual=crc,
                                         record=chunk)
        return data

    def _zstd_into(self, chunk: Chunk, room: memoryview):
        size = 0
        with self._zstd.stream_reader(chunk.data) as reader:
            while size < len(room):
                count = reader.readinto(room[size:])
                if not count:
                    return room[:size]
                size += count
            rest = reader.read()   # a chunk larger than it says, or than the room
        return bytes(room) + rest if rest else room


def index_counts(index, channels: Iterable[int] = None) -> Dict[int, int]:
    """
    Return {channel id: messages} of one chunk from its chunk index alone.

    The message index records follow the chunk back to back, in the order of their
    offsets; each holds 16 bytes per message after its 15-byte head, up to the next one's
    offset (records at one offset, of a damaged index, each up to the next larger one).
    ``channels``: only these (those the chunk has), else all; a read of a few channels of
    a file of thousands of chunks asks for those only (a third of the time).
    """
    offsets = index.message_index_offsets
    ordered = sorted(offsets.values())
    end = index.chunk_start_offset + index.chunk_length + index.message_index_length
    # A damaged index must not ask for more messages than the chunk can hold.
    most = index.uncompressed_size // _HEAD.itemsize
    counts = {}
    for cid in offsets if channels is None else [c for c in channels if c in offsets]:
        start = offsets[cid]
        k = bisect.bisect_right(ordered, start)
        stop = ordered[k] if k < len(ordered) else end
        counts[cid] = min(most, max(0, (stop - start - _RECORD_HEAD - 6) //
                                    _INDEX_ENTRY.itemsize))
    return counts


def sorted_chunks(summary) -> list:
    """Return the summary's chunk indexes in file order (what ``chunks`` ranges index)."""
    return sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)


def _capacities(summary, indexes, wanted: frozenset, whole: bool):
    """
    Messages per wanted channel: from the message index sizes, else the statistics.

    Returns ({channel: count}, whether the counts are the index sizes: bounded by what the
    chunks can hold, unlike statistics that a damaged file may give any value).
    """
    if all(index.message_index_offsets for index in indexes):
        totals = dict.fromkeys(wanted, 0)
        for index in indexes:
            for cid, count in index_counts(index, wanted).items():
                totals[cid] += count
        return totals, True
    counts = summary.statistics.channel_message_counts if summary.statistics and whole else {}
    return {cid: int(counts.get(cid, 0)) for cid in wanted}, False


def _chunk_record(blob: bytes) -> Chunk:
    """
    Return the Chunk record at the start of ``blob``, its data a view into ``blob``.

    What ``mcap.records.Chunk.read`` returns, parsed by one struct call instead of a
    stream read per field (about 25 us a chunk, a tenth of the floor for a node's log),
    and the compressed data not copied.
    """
    (length,) = struct.unpack_from('<Q', blob, 1)
    end = min(len(blob), _RECORD_HEAD + length)
    start_time, end_time, size, crc, name_length = _CHUNK_HEAD.unpack_from(blob, _RECORD_HEAD)
    at = _RECORD_HEAD + _CHUNK_HEAD.size
    compression = str(blob[at:at + name_length], 'utf-8')
    (data_length,) = struct.unpack_from('<Q', blob, at + name_length)
    at += name_length + 8
    if at + data_length > end:
        raise BagError('chunk record cut short')
    return Chunk(compression=compression, data=memoryview(blob)[at:at + data_length],
                 message_end_time=end_time, message_start_time=start_time,
                 uncompressed_crc=crc, uncompressed_size=size)


def _read_chunks(path: str, summary, wanted: frozenset, chunks=None):
    indexes = sorted_chunks(summary)
    if chunks is not None:
        indexes = indexes[chunks[0]:chunks[1]]
    capacities, bounded = _capacities(summary, indexes, wanted, chunks is None)
    out = {cid: _Column(n, fault_ahead=bounded) for cid, n in capacities.items()}
    seen = _FileOrder()
    decompress = _Decompressor()
    reading = [index for index in indexes if not index.message_index_offsets
               or not wanted.isdisjoint(index.message_index_offsets)]
    sizes = [index.uncompressed_size for index in reading]
    # One span, or the largest chunk (one that would not fit is copied in, and the buffer
    # grown); a size beyond reason (a damaged index) is left to that.
    largest = max([_SPAN_BYTES] + [n for n in sizes if n <= _LARGEST_BUFFER])
    span = _Span(min(largest, sum(sizes)))
    with open(path, 'rb') as stream:
        for index in reading:
            stream.seek(index.chunk_start_offset)
            # The chunk record and, right after it, its message index records: one read.
            blob = stream.read(index.chunk_length + index.message_index_length)
            if len(blob) < _RECORD_HEAD:
                raise BagError('chunk index points past the end of the file')
            if blob[0] != _OP_CHUNK:
                raise BagError(f'no chunk at offset {index.chunk_start_offset}')
            chunk = _chunk_record(blob)
            if not span.takes(chunk, bool(index.message_index_offsets)):
                span.read(out, seen)
            span.add(chunk, blob, index, wanted, decompress)
    span.read(out, seen)
    return out, seen


def _assemble(columns: Dict[int, _Column], seen: _FileOrder) -> Dict[int, tuple]:
    """
    Put each channel's messages into log-time order and rank them across channels.

    The rank is the position in the merged order: log time, ties in file order. When log
    times rise in file order (the usual recording) that is the file-order rank itself and
    the arrays are returned as they were filled. Returns {channel id: (log, publish,
    sequence, rank, payloads)}.
    """
    assembled = {}
    for cid, column in columns.items():
        log_time, publish, sequence, file_rank, payloads = column.arrays()
        # When log times rise in file order, so do each channel's (nothing to check).
        if not seen.log_ordered and log_time.size > 1 and not bool(
                (log_time[1:] >= log_time[:-1]).all()):
            order = np.argsort(log_time, kind='stable')   # file order within the channel
            log_time, publish, sequence, file_rank = (
                log_time[order], publish[order], sequence[order], file_rank[order])
            payloads = (payloads[order] if isinstance(payloads, np.ndarray)
                        else [payloads[i] for i in order.tolist()])
        assembled[cid] = (log_time, publish, sequence, file_rank, payloads)
    if not seen.log_ordered:
        log_file = np.empty(seen.count, dtype=np.uint64)
        for log_time, _, _, file_rank, _ in assembled.values():
            log_file[file_rank] = log_time
        rank_of = np.empty(seen.count, dtype=np.int64)
        rank_of[np.argsort(log_file, kind='stable')] = np.arange(seen.count, dtype=np.int64)
        assembled = {cid: (c[0], c[1], c[2], rank_of[c[3]], c[4])
                     for cid, c in assembled.items()}
    return assembled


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


def read_channels(path: str, topics: Iterable[str], summary=None,
                  chunks=None) -> Dict[str, ChannelMessages]:
    """
    Read the messages of ``topics`` from a finished MCAP file.

    ``chunks``: (start, stop), read only those chunks of ``sorted_chunks(summary)`` (a part
    of a large file; ``hypoid_ros.bagio.chunk_ranges`` plans and joins parts). Raises
    BagError (one line, naming the file) for a missing, non-MCAP, unfinished or corrupt
    file and for a topic the bag does not have.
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
        if chunks is not None and tuple(chunks) != (0, 0):
            raise BagError(f'{path}: no chunk index to read chunks {chunks} by')
        return _general(path, summary, {t: available[t] for t in topics})
    try:
        assembled = _assemble(*_read_chunks(path, summary, frozenset(wanted), chunks))
    except (BagError,) + _ERRORS as exc:
        raise damaged_index(path, exc) from None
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
