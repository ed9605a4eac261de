"""
Every valid MCAP layout is read, whatever its writer left out of the summary.

The MCAP conformance specs OneMessage, TenMessages and OneSchemalessMessage
(foxglove/mcap, tests/conformance) are written here by the mcap library's Writer in each of
the 128 layouts it offers: chunked (no compression, lz4, zstd) or not, indexes on or off,
schemas and channels repeated in the summary or not, statistics and summary offsets on or
off. The bulk reader, the summary and the library-backed message iterator must give the
same messages from every one of them, and `analyze` of the bundled run-up bag rewritten
without the repeated channels must give the same analysis as the bag itself.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import itertools
import shutil
import struct

from hypoid_ros.bagio import fast_mcap
from hypoid_ros.bagio.mcap_reading import iter_messages, read_summary
from hypoid_ros.cli import analyze as analyze_cli
from hypoid_ros.common.paths import share_path
from mcap.reader import make_reader
from mcap.writer import CompressionType, IndexType, Writer
import pytest

pytestmark = pytest.mark.unit

SPECS = {'OneMessage': 1, 'TenMessages': 10, 'OneSchemalessMessage': 1}


def _layouts():
    for chunked in (True, False):
        compressions = (CompressionType.NONE, CompressionType.LZ4, CompressionType.ZSTD)
        for compression in compressions if chunked else (CompressionType.NONE,):
            for indexes, channels, schemas, statistics, offsets in itertools.product(
                    (IndexType.ALL, IndexType.NONE), *[(True, False)] * 4):
                yield dict(use_chunking=chunked, compression=compression,
                           index_types=indexes, repeat_channels=channels,
                           repeat_schemas=schemas, use_statistics=statistics,
                           use_summary_offsets=offsets)


LAYOUTS = list(_layouts())


def _cdr_float64(value):
    return b'\x00\x01\x00\x00' + struct.pack('<d', value)


def _write_spec(path, spec, layout):
    """Two channels taking turns (the spec's messages on each), small chunks."""
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=64, **layout)
        writer.start('ros2', 'conformance')
        schema = 0 if spec == 'OneSchemalessMessage' else writer.register_schema(
            'std_msgs/msg/Float64', 'ros2msg', b'float64 data')
        speed = writer.register_channel('/pinion_speed', 'cdr', schema)
        torque = writer.register_channel('/pinion_torque', 'cdr', schema)
        for k in range(SPECS[spec]):
            writer.add_message(speed, log_time=100 + 2 * k, publish_time=100 + 2 * k,
                               sequence=k, data=_cdr_float64(10.0 + k))
            writer.add_message(torque, log_time=101 + 2 * k, publish_time=101 + 2 * k,
                               sequence=k, data=_cdr_float64(-5.0 - k))
        writer.finish()


def test_the_layouts_are_those_the_writer_offers():
    assert len(LAYOUTS) == 128


@pytest.mark.parametrize('spec', sorted(SPECS))
def test_every_layout_reads_the_same_messages(tmp_path, spec):
    n = SPECS[spec]
    schema_name = '' if spec == 'OneSchemalessMessage' else 'std_msgs/msg/Float64'
    for number, layout in enumerate(LAYOUTS):
        path = str(tmp_path / f'{number}.mcap')
        _write_spec(path, spec, layout)
        _, summary = read_summary(path)
        assert sorted(c.topic for c in summary.channels.values()) == [
            '/pinion_speed', '/pinion_torque'], layout
        assert summary.statistics.message_count == 2 * n, layout
        assert summary.statistics.message_start_time == 100, layout
        assert summary.statistics.message_end_time == 99 + 2 * n, layout
        read = fast_mcap.read_channels(path, ['/pinion_speed', '/pinion_torque'])
        speed, torque = read['/pinion_speed'], read['/pinion_torque']
        assert speed.schema_name == schema_name, layout
        assert fast_mcap.decode_float64(speed).tolist() == [10.0 + k for k in range(n)]
        assert fast_mcap.decode_float64(torque).tolist() == [-5.0 - k for k in range(n)]
        assert speed.log_time_ns.tolist() == [100 + 2 * k for k in range(n)], layout
        assert fast_mcap.arrival_kinds(speed, torque).tolist() == [0, 1] * n, layout
        messages = [(c.topic, m.log_time, m.data) for _, c, m in iter_messages(path)]
        assert messages == [(topic, t, _cdr_float64(v)) for k in range(n) for topic, t, v in (
            ('/pinion_speed', 100 + 2 * k, 10.0 + k), ('/pinion_torque', 101 + 2 * k, -5.0 - k))]


def _rewrite(source, target, **layout):
    """Copy every message of ``source`` into ``target`` with the Writer's ``layout``."""
    with open(source, 'rb') as inp, open(target, 'wb') as out:
        reader = make_reader(inp)
        writer = Writer(out, **layout)
        header = reader.get_header()
        writer.start(header.profile, header.library)
        schemas, channels = {}, {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if schema is not None and schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding,
                                                            schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding,
                    schemas.get(channel.schema_id, 0), channel.metadata)
            writer.add_message(channels[channel.id], message.log_time, message.data,
                               message.publish_time, message.sequence)
        writer.finish()


@pytest.mark.parametrize('layout', [dict(repeat_channels=False),
                                    dict(repeat_channels=False, repeat_schemas=False,
                                         use_statistics=False, index_types=IndexType.NONE)],
                         ids=['no repeated channels', 'bare summary'])
def test_analyze_of_a_rewritten_bag_is_the_analysis_of_the_bag(tmp_path, capsys, layout):
    original = tmp_path / 'runup.mcap'
    shutil.copy(share_path('bags', 'runup.mcap'), original)
    rewritten = tmp_path / 'rewritten' / 'runup.mcap'
    rewritten.parent.mkdir()
    _rewrite(str(original), str(rewritten), **layout)

    def analysis(bag, folder):
        assert analyze_cli.main([str(bag), '--output-dir', str(tmp_path / folder)]) == 0
        out = capsys.readouterr().out
        out = out.replace(str(bag), 'BAG').replace(str(tmp_path / folder), 'OUT')
        # All but the line of timings ("reading 2.5 ms, monitor core ..., real time").
        return [line for line in out.splitlines() if 'real time' not in line]

    assert analysis(rewritten, 'b') == analysis(original, 'a')
    assert (tmp_path / 'b' / 'runup_analysis.csv').read_bytes() == (
        tmp_path / 'a' / 'runup_analysis.csv').read_bytes()
