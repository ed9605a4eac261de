"""The chunk-indexed MCAP reader against the mcap library's reader, and its CDR decoders."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import io
import pathlib
import struct
import sys

from hypoid_ros.bagio import cdr, chunk_ranges, fast_mcap, prefault
from hypoid_ros.bagio.mcap_reading import BagError, read_summary
from hypoid_testing.readers import fast_messages, mcap_reader_messages
from mcap.data_stream import ReadDataStream
from mcap.records import Chunk
from mcap.writer import CompressionType, IndexType, Writer
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, String

pytestmark = pytest.mark.unit
REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]
TOPICS = ['/pinion_speed', '/pinion_torque', '/joint_states', '/text']


def write_interleaved(path, *, index_types=IndexType.ALL, compression=CompressionType.ZSTD,
                      chunk_size=20000, count=2500):
    """Seven topics interleaved message by message, as the node's own log has them."""
    rng = np.random.default_rng(11)
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=chunk_size, compression=compression,
                        index_types=index_types)
        writer.start('ros2', 'test')
        f64 = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        js = writer.register_schema('sensor_msgs/msg/JointState', 'ros2msg', b'')
        text = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
        ids = {t: writer.register_channel(t, 'cdr', f64) for t in
               ('/pinion_speed', '/pinion_torque', '/kv', '/mesh_force')}
        ids['/joint_states'] = writer.register_channel('/joint_states', 'cdr', js)
        ids['/text'] = writer.register_channel('/text', 'cdr', text)
        ids['/silent'] = writer.register_channel('/silent', 'cdr', f64)
        base = 5_000_000_000
        for k in range(count):
            t = base + k * 1_000_000 + int(rng.integers(-3_000_000, 3_000_000))
            for topic in ('/pinion_speed', '/kv', '/pinion_torque', '/mesh_force'):
                if topic == '/kv' and k % 4:
                    continue
                data = serialize_message(Float64(data=float(rng.normal())))
                writer.add_message(ids[topic], t, data, t + 7, k)
            if k % 5 == 0:
                n = int(rng.integers(1, 4))
                msg = JointState(name=['pinion', 'ring', 'axle'][:n], velocity=[k * 0.5] * n,
                                 effort=[2.0] * int(rng.integers(0, n + 1)))
                writer.add_message(ids['/joint_states'], t, serialize_message(msg), t, k)
            if k % 9 == 0:
                msg = String(data='x' * int(rng.integers(0, 40)))
                writer.add_message(ids['/text'], t - 2_000_000, serialize_message(msg), t, k)
        writer.finish()


@pytest.mark.parametrize('compression', [CompressionType.ZSTD, CompressionType.LZ4,
                                         CompressionType.NONE])
@pytest.mark.parametrize('index_types', [IndexType.ALL, IndexType.CHUNK],
                         ids=['message-indexes', 'chunk-indexes-only'])
def test_interleaved_topics_match_mcap_reader(tmp_path, compression, index_types):
    path = str(tmp_path / 'interleaved.mcap')
    write_interleaved(path, compression=compression, index_types=index_types)
    if index_types == IndexType.CHUNK:
        _, summary = read_summary(path)
        assert summary.chunk_indexes and not any(
            c.message_index_offsets for c in summary.chunk_indexes)
    for topics in (TOPICS[:2], TOPICS, ['/text'], ['/pinion_torque', '/silent']):
        assert fast_messages(path, topics) == mcap_reader_messages(path, topics)


def test_chunks_without_wanted_channels_are_not_decompressed(tmp_path, monkeypatch):
    path = str(tmp_path / 'split.mcap')
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=10**6, compression=CompressionType.ZSTD)
        writer.start('ros2', 'test')
        f64 = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        a = writer.register_channel('/pinion_speed', 'cdr', f64)
        b = writer.register_channel('/other', 'cdr', f64)
        for block, channel in enumerate((a, b, b, a, b)):
            for k in range(100):
                t = (block * 100 + k) * 1000
                writer.add_message(channel, t, serialize_message(Float64(data=float(k))), t, k)
            writer.flush()   # one chunk per block
        writer.finish()
    decompressed = []
    original = fast_mcap._Decompressor.__call__

    def counting(self, chunk, room):
        decompressed.append(chunk.message_start_time)
        return original(self, chunk, room)

    monkeypatch.setattr(fast_mcap._Decompressor, '__call__', counting)
    read = fast_mcap.read_channels(path, ['/pinion_speed'])['/pinion_speed']
    assert decompressed == [0, 300_000]
    np.testing.assert_array_equal(fast_mcap.decode_float64(read),
                                  np.concatenate([np.arange(100.0), np.arange(100.0)]))


@pytest.mark.parametrize('compression', [CompressionType.ZSTD, CompressionType.LZ4])
def test_chunks_larger_than_a_span(tmp_path, monkeypatch, compression):
    # A span of 3000 bytes: chunks of about 20 kB do not fit (zstd decompresses what fits
    # into the span, then the rest), the buffer grows to the largest.
    monkeypatch.setattr(fast_mcap, '_SPAN_BYTES', 3000)
    path = str(tmp_path / 'interleaved.mcap')
    write_interleaved(path, compression=compression)
    for topics in (TOPICS[:2], TOPICS):
        assert fast_messages(path, topics) == mcap_reader_messages(path, topics)


def test_record_crossing_into_the_next_chunk_is_a_corrupt_file(tmp_path):
    # Chunks joined into one span must not let a record run on into the next chunk: the
    # last speed record of the first chunk made 12 bytes longer, its chunk's CRC cleared
    # (a writer may leave it 0) so that only the record check can tell.
    summary, first, data = _uncompressed_file(tmp_path)
    cid = fast_mcap.topic_channels(summary)['/pinion_speed']
    index = first.message_index_offsets[cid]
    (size,) = struct.unpack_from('<I', data, index + 1 + 8 + 2)
    (last,) = struct.unpack_from('<Q', data, index + 1 + 8 + 2 + 4 + size - 8)
    # Chunk record: opcode, length, start and end times, uncompressed size, then the CRC,
    # compression (u32 length + bytes), records (u64 length + bytes).
    crc_at = first.chunk_start_offset + 1 + 8 + 8 + 8 + 8
    struct.pack_into('<I', data, crc_at, 0)
    records_at = crc_at + 4 + 4 + 8
    (length,) = struct.unpack_from('<Q', data, records_at + last + 1)
    struct.pack_into('<Q', data, records_at + last + 1, length + 12)
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(data))
    with pytest.raises(BagError, match='corrupt MCAP file .*message index'):
        fast_mcap.read_channels(str(damaged), ['/pinion_speed'])


def test_index_entry_pointing_into_the_next_chunk_is_a_corrupt_file(tmp_path):
    # The first chunk's last speed entry moved onto the next chunk's first speed record,
    # with that record's log time: in the span the two chunks share it points at a whole
    # speed record at the index's log time; only the end of its own chunk tells.
    summary, first, data = _uncompressed_file(tmp_path)
    chunks = fast_mcap.sorted_chunks(summary)
    cid = fast_mcap.topic_channels(summary)['/pinion_speed']
    assert chunks[1].message_index_offsets[cid]   # the next chunk has speed records
    entries_at = first.message_index_offsets[cid] + 1 + 8 + 2 + 4
    (size,) = struct.unpack_from('<I', data, entries_at - 4)
    last_entry = entries_at + size - 16
    next_first = struct.unpack_from('<QQ', data, chunks[1].message_index_offsets[cid] + 15)
    struct.pack_into('<QQ', data, last_entry, next_first[0],
                     first.uncompressed_size + next_first[1])
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(data))
    # The two chunks share a span (the file is far smaller than one).
    assert sum(c.uncompressed_size for c in chunks) < fast_mcap._SPAN_BYTES
    with pytest.raises(BagError, match='corrupt MCAP file .*message index points outside'):
        fast_mcap.read_channels(str(damaged), ['/pinion_speed'])


def test_chunk_records_parsed_as_the_mcap_library_parses_them(tmp_path):
    for compression in (CompressionType.ZSTD, CompressionType.LZ4, CompressionType.NONE):
        path = tmp_path / f'{compression.value or "none"}.mcap'
        write_interleaved(str(path), compression=compression)
        _, summary = read_summary(str(path))
        data = path.read_bytes()
        for index in fast_mcap.sorted_chunks(summary):
            blob = data[index.chunk_start_offset:][:index.chunk_length +
                                                   index.message_index_length]
            ours = fast_mcap._chunk_record(blob)
            theirs = Chunk.read(ReadDataStream(io.BytesIO(blob[9:])))
            assert ours == theirs and bytes(ours.data) == theirs.data


def test_chunk_data_running_past_its_record_is_a_corrupt_file(tmp_path):
    _, first, data = _uncompressed_file(tmp_path)
    # Chunk record: opcode, length, start and end times, uncompressed size, CRC, then the
    # compression (u32 length, here 0 bytes) and the records' u64 length.
    records_length_at = first.chunk_start_offset + 1 + 8 + 8 + 8 + 8 + 4 + 4
    (length,) = struct.unpack_from('<Q', data, records_length_at)
    struct.pack_into('<Q', data, records_length_at, length + 1)
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(data))
    with pytest.raises(BagError, match='corrupt MCAP file .*chunk record cut short'):
        fast_mcap.read_channels(str(damaged), ['/pinion_speed'])


def test_columns_faulted_in_ahead_read_the_same(tmp_path, monkeypatch):
    # Every output column large enough for its pages to be faulted in on a thread.
    started = []
    original = prefault.populate_soon

    def recording(arrays):
        thread = original(arrays)
        started.append(thread)
        return thread

    monkeypatch.setattr(prefault, 'SMALLEST_BYTES', 0)
    monkeypatch.setattr(prefault, 'populate_soon', recording)
    path = str(tmp_path / 'interleaved.mcap')
    write_interleaved(path)
    assert fast_messages(path, TOPICS) == mcap_reader_messages(path, TOPICS)
    # One call per channel's columns and per fixed-size payload array; on Linux each
    # started a thread.
    assert len(started) >= len(TOPICS)
    assert all(t is not None for t in started) or not sys.platform.startswith('linux')


def _first_message_index_offset(path, channel_topic):
    _, summary = read_summary(path)
    cid = fast_mcap.topic_channels(summary)[channel_topic]
    index = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)[0]
    return index.message_index_offsets[cid]


def test_damaged_message_index_is_a_corrupt_file(tmp_path):
    path = tmp_path / 'interleaved.mcap'
    write_interleaved(str(path))
    data = bytearray(path.read_bytes())
    at = _first_message_index_offset(str(path), '/pinion_torque')
    # The offset of the second entry: it now points into the middle of another record.
    entry = at + 1 + 8 + 2 + 4 + 16 + 8
    struct.pack_into('<Q', data, entry, struct.unpack_from('<Q', data, entry)[0] + 3)
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(data))
    with pytest.raises(BagError, match='corrupt MCAP file .*message index') as info:
        fast_mcap.read_channels(str(damaged), ['/pinion_torque'])
    # The data section is whole: the line says that recover gets every message back.
    assert 'data section is intact' in str(info.value)
    assert f'`recover {damaged}` rebuilds the summary and indexes' in str(info.value)


def _uncompressed_file(tmp_path):
    """Write the interleaved file uncompressed; return its summary, first chunk, bytes."""
    path = tmp_path / 'interleaved.mcap'
    write_interleaved(str(path), compression=CompressionType.NONE)
    _, summary = read_summary(str(path))
    first = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)[0]
    return summary, first, bytearray(path.read_bytes())


def test_damaged_chunk_fails_its_crc(tmp_path):
    _, first, data = _uncompressed_file(tmp_path)
    # A payload byte near the end of the first chunk's records: still well-formed records,
    # so only the CRC tells.
    data[first.chunk_start_offset + first.chunk_length - 3] ^= 0x40
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(data))
    with pytest.raises(BagError, match='corrupt MCAP file .*crc validation failed') as info:
        fast_mcap.read_channels(str(damaged), TOPICS)
    # Damaged data: nothing promises that recover would get it back.
    assert 'recover' not in str(info.value)


@pytest.mark.parametrize('use_statistics', [True, False], ids=['counts', 'no-statistics'])
def test_payload_sizes_changing_between_chunks(tmp_path, use_statistics):
    # Sizes fixed within a chunk but not across chunks, and one chunk mixing sizes; without
    # statistics the output arrays grow from nothing.
    path = str(tmp_path / 'sizes.mcap')
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=10**6, compression=CompressionType.LZ4,
                        use_statistics=use_statistics)
        writer.start('ros2', 'test')
        text = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
        fixed = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        a = writer.register_channel('/text', 'cdr', text)
        b = writer.register_channel('/pinion_speed', 'cdr', fixed)
        t = 0
        for block, sizes in enumerate(([3] * 50, [7] * 60, [1, 9, 4] * 20, [7] * 10)):
            for k, n in enumerate(sizes):
                t += 1000
                writer.add_message(a, t, serialize_message(String(data='x' * n)), t, k)
                writer.add_message(b, t, serialize_message(Float64(data=t * 1.0)), t, k)
            writer.flush()
        writer.finish()
    for topics in (['/text'], ['/text', '/pinion_speed'], ['/pinion_speed']):
        assert fast_messages(path, topics) == mcap_reader_messages(path, topics)
    speed = fast_mcap.read_channels(path, ['/pinion_speed'])['/pinion_speed']
    assert isinstance(speed.payloads, np.ndarray) and speed.payloads.shape == (180, 12)


def _same_messages(a, b):
    assert list(a) == list(b)
    for topic in a:
        x, y = a[topic], b[topic]
        assert x.topic == y.topic and x.schema_name == y.schema_name
        for field in ('log_time_ns', 'publish_time_ns', 'sequence', 'rank'):
            np.testing.assert_array_equal(getattr(x, field), getattr(y, field), err_msg=field)
        assert [x.payload(i) for i in range(x.rank.size)] == [
            y.payload(i) for i in range(y.rank.size)]


@pytest.mark.parametrize('name', ['interleaved', 'wltc_class3b'])
def test_parts_join_into_the_whole_file(tmp_path, name):
    if name == 'interleaved':
        path = str(tmp_path / 'interleaved.mcap')
        write_interleaved(path)
        topics, in_sequence = TOPICS, False   # jittered log times: the parts overlap
    else:
        path = str(REPO_ROOT / 'bags' / (name + '.mcap'))
        topics, in_sequence = ['/pinion_speed', '/pinion_torque'], True
    _, summary = read_summary(path)
    whole = fast_mcap.read_channels(path, topics, summary)
    count = len(summary.chunk_indexes)
    for part_bytes in (1, max(c.chunk_length for c in summary.chunk_indexes) * 2):
        ranges = chunk_ranges.plan_ranges(summary, topics, part_bytes)
        assert ranges[0][0] == 0 and ranges[-1][1] == count and all(
            a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
        assert (len(ranges) == count) if part_bytes == 1 else (1 < len(ranges) < count)
        parts = [fast_mcap.read_channels(path, topics, summary, chunks=r) for r in ranges]
        assert chunk_ranges._in_sequence(parts) == in_sequence
        _same_messages(chunk_ranges.join_parts(parts), whole)


def test_ranks_of_channels_taking_turns_equal_the_sort():
    rng = np.random.default_rng(5)
    seen_turns = seen_other = 0
    for _ in range(300):
        k = int(rng.integers(1, 4))
        rounds = int(rng.integers(1, 6))
        # Records of k channels in rounds (a random order kept every round, or shuffled),
        # the last round cut short at random, at random gaps.
        place = rng.permutation(k)
        channels = [c for r in range(rounds) for c in (
            place if rng.random() < 0.7 else rng.permutation(k))]
        channels = channels[:len(channels) - int(rng.integers(0, k))]
        positions = np.cumsum(rng.integers(1, 50, len(channels)))
        offsets = [positions[np.array(channels) == c].astype(np.int64) for c in range(k)]
        expected = fast_mcap._ranks_by_sort(offsets)
        turns = fast_mcap._ranks_taking_turns(offsets)
        if turns is None:
            seen_other += 1
            continue
        seen_turns += 1
        for ours, reference in zip(turns, expected):
            np.testing.assert_array_equal(ours, reference)
        # The last offset in file order, found without merging.
        in_turns = [offsets[j] for j in fast_mcap._turn_order(offsets)]
        assert fast_mcap._last_in_turns(in_turns) == positions[-1]
    assert seen_turns > 50 and seen_other > 20


def test_joint_state_decoder_matches_rclpy(tmp_path):
    path = str(tmp_path / 'interleaved.mcap')
    write_interleaved(path)
    m = fast_mcap.read_channels(path, ['/joint_states'])['/joint_states']
    payloads = [m.payload(i) for i in range(len(m.log_time_ns))]
    assert len(payloads) == 500
    for payload in payloads:
        ours = cdr.decode_joint_state(payload)
        ref = deserialize_message(payload, JointState)
        assert ours.name == list(ref.name)
        assert ours.velocity == tuple(ref.velocity)
        assert ours.effort == tuple(ref.effort)
        assert ours.position == tuple(ref.position)
        assert ours.stamp_ns == ref.header.stamp.sec * 10**9 + ref.header.stamp.nanosec
    kept, velocity, effort, v_missing, e_missing, stamps = cdr.joint_samples(payloads, 'ring')
    refs = [deserialize_message(payloads[k], JointState) for k in kept.tolist()]
    assert kept.size == sum('ring' in deserialize_message(p, JointState).name
                            for p in payloads) > 0
    np.testing.assert_array_equal(velocity, [r.velocity[1] for r in refs])
    assert e_missing.tolist() == [len(r.effort) < 2 for r in refs]
    assert not v_missing.any()
    assert np.isnan(effort[e_missing]).all()


def test_float64_decoder_both_byte_orders():
    values = [0.0, -1.5, 1234.5678, 1e300]
    little = [serialize_message(Float64(data=v)) for v in values]
    big = [bytes((0, 0, 0, 0)) + struct.pack('>d', v) for v in values]
    array = np.frombuffer(b''.join(little), np.uint8).reshape(len(values), 12)
    np.testing.assert_array_equal(cdr.decode_float64(array), values)
    np.testing.assert_array_equal(cdr.decode_float64(little), values)
    np.testing.assert_array_equal(cdr.decode_float64(big), values)
    with pytest.raises(cdr.CdrError):
        cdr.decode_float64([b'\x01\x02'])
    with pytest.raises(cdr.CdrError):
        cdr.decode_joint_state(little[0])


def test_arrival_kinds_is_the_merged_order(tmp_path):
    path = str(tmp_path / 'interleaved.mcap')
    write_interleaved(path)
    read = fast_mcap.read_channels(path, ['/pinion_speed', '/text', '/pinion_torque'])
    channels = list(read.values())
    ranks = np.concatenate([c.rank for c in channels])
    kinds = np.concatenate([np.full(c.rank.size, k, np.int8) for k, c in enumerate(channels)])
    expected = kinds[np.argsort(ranks, kind='stable')]
    np.testing.assert_array_equal(fast_mcap.arrival_kinds(*channels), expected)
    reference = [t for t, *_ in mcap_reader_messages(path, list(read))]
    assert [channels[k].topic for k in expected.tolist()] == reference


def test_index_counts_are_the_message_index_sizes(tmp_path):
    path = tmp_path / 'interleaved.mcap'
    write_interleaved(str(path))
    data = path.read_bytes()
    _, summary = read_summary(str(path))
    for index in fast_mcap.sorted_chunks(summary):
        blob = data[index.chunk_start_offset:][:index.chunk_length + index.message_index_length]
        entries = {cid: fast_mcap._message_index(blob, at - index.chunk_start_offset, cid).size
                   for cid, at in index.message_index_offsets.items()}
        assert fast_mcap.index_counts(index) == entries
        some = [min(entries), 999]   # one the chunk has, one it has not
        assert fast_mcap.index_counts(index, some) == {min(entries): entries[min(entries)]}


def write_node_like(path, *, chunks=6, rounds=40, break_at=None,
                    compression=CompressionType.ZSTD):
    """
    Write a node's log in miniature: speed, torque and K_v take turns, a chunk per block.

    The first chunk holds the schema and channel records and a status message; every later
    one the same layout (``rounds`` rounds, then a status message), so each channel's
    records lie on a lattice across chunks. ``break_at``: (chunk, round) after which one
    more status message breaks the spacing.
    """
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=10**7, compression=compression)
        writer.start('ros2', 'test')
        f64 = writer.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        text = writer.register_schema('std_msgs/msg/String', 'ros2msg', b'string data')
        ids = [writer.register_channel(t, 'cdr', f64)
               for t in ('/pinion_speed', '/pinion_torque', '/kv')]
        status = writer.register_channel('/text', 'cdr', text)
        t = 1_000_000_000
        writer.add_message(status, t, serialize_message(String(data='up')), t, 0)
        writer.flush()
        for c in range(chunks):
            for r in range(rounds):
                t += 1_000_000
                for k, cid in enumerate(ids):
                    value = serialize_message(Float64(data=t * 1e-9 + k))
                    writer.add_message(cid, t, value, t + 5, c * rounds + r)
                if break_at == (c, r):
                    writer.add_message(status, t, serialize_message(String(data='no')), t, 0)
            writer.add_message(status, t, serialize_message(String(data='ok')), t, c)
            writer.flush()
        writer.finish()


def _lattices_taken(monkeypatch):
    """Record, for each call of ``_lattice``, whether it found a lattice."""
    taken = []
    original = fast_mcap._lattice

    def recording(offsets, rows):
        found = original(offsets, rows)
        taken.append(found is not None)
        return found

    monkeypatch.setattr(fast_mcap, '_lattice', recording)
    return taken


def test_lattice_of_offsets():
    offsets = (7 + 300 * np.arange(3)[:, None] + 43 * np.arange(4)).reshape(-1)
    offsets = offsets.astype(np.uint64)
    lattice = fast_mcap._lattice(offsets, 3)
    assert lattice == dict(shape=(3, 4), offset=7, strides=(300, 43))
    data = np.arange(1000, dtype=np.uint16).astype(np.uint8)
    view = np.ndarray(buffer=data, dtype=np.uint8, **lattice)
    np.testing.assert_array_equal(view.reshape(-1), data[offsets.astype(np.int64)])
    moved = offsets.copy()
    moved[6] += 1
    assert fast_mcap._lattice(moved, 3) is None
    assert fast_mcap._lattice(offsets[:-1], 3) is None   # the last row one short
    assert fast_mcap._lattice(offsets, 4) is None        # 4 rows of 3: not a lattice
    assert fast_mcap._lattice(offsets[:4], 1) is None      # one chunk: gathered


@pytest.mark.parametrize('break_at', [None, (3, 19)], ids=['even', 'breaking-half-way'])
def test_lattice_view_reads_what_the_gather_reads(tmp_path, monkeypatch, break_at):
    # Spans of two chunks: with the spacing broken in the fourth chunk, the first and
    # last spans are lattices and the middle one is gathered.
    monkeypatch.setattr(fast_mcap, '_SPAN_BYTES', 12000)
    path = str(tmp_path / 'node.mcap')
    write_node_like(path, break_at=break_at)
    topics = ['/pinion_speed', '/pinion_torque', '/kv', '/text']
    taken = _lattices_taken(monkeypatch)
    viewed = fast_mcap.read_channels(path, topics)
    assert any(taken) and (all(taken) if break_at is None else not all(taken))
    monkeypatch.setattr(fast_mcap, '_lattice', lambda offsets, rows: None)
    gathered = fast_mcap.read_channels(path, topics)
    _same_messages(viewed, gathered)
    for topic in topics[:3]:
        assert isinstance(viewed[topic].payloads, np.ndarray)
        np.testing.assert_array_equal(fast_mcap.decode_float64(viewed[topic]),
                                      fast_mcap.decode_float64(gathered[topic]))
    assert fast_messages(path, topics) == mcap_reader_messages(path, topics)


def test_damaged_record_on_a_lattice_is_a_corrupt_file(tmp_path, monkeypatch):
    # A torque record in the middle of a chunk given the speed channel's id, the chunk's
    # CRC cleared: the offsets still form a lattice, and the record check on the view
    # must tell.
    path = tmp_path / 'node.mcap'
    write_node_like(str(path), compression=CompressionType.NONE)
    _, summary = read_summary(str(path))
    ids = fast_mcap.topic_channels(summary)
    chunk = fast_mcap.sorted_chunks(summary)[3]
    data = bytearray(path.read_bytes())
    blob = bytes(data[chunk.chunk_start_offset:][:chunk.chunk_length +
                                                 chunk.message_index_length])
    torque = ids['/pinion_torque']
    entries = fast_mcap._message_index(
        blob, chunk.message_index_offsets[torque] - chunk.chunk_start_offset, torque)
    # Chunk record: opcode, length, start and end times, uncompressed size, then the CRC,
    # compression (u32 length + bytes), records (u64 length + bytes).
    crc_at = chunk.chunk_start_offset + 1 + 8 + 8 + 8 + 8
    struct.pack_into('<I', data, crc_at, 0)
    record_at = crc_at + 4 + 4 + 8 + int(entries['offset'][20])
    assert struct.unpack_from('<BQH', data, record_at)[2] == torque
    struct.pack_into('<H', data, record_at + 1 + 8, ids['/pinion_speed'])
    damaged = tmp_path / 'damaged.mcap'
    damaged.write_bytes(bytes(data))
    taken = _lattices_taken(monkeypatch)
    with pytest.raises(BagError, match='corrupt MCAP file .*does not match its records'):
        fast_mcap.read_channels(str(damaged), ['/pinion_torque'])
    assert taken == [True]
