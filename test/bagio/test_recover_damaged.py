"""recover: a damaged chunk is skipped, every good chunk around it kept, and the loss reported."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import subprocess
import sys

from hypoid_ros.ros.mcap_recorder import McapRecorder
from mcap.reader import make_reader
import pytest
from std_msgs.msg import Float64

pytestmark = pytest.mark.process

T0 = 1_700_000_000_000_000_000
COUNT = 2000


@pytest.fixture(scope='module')
def finished(tmp_path_factory):
    """Record COUNT values in many small chunks; return the file and its chunk indexes."""
    recorder = McapRecorder(tmp_path_factory.mktemp('rec'), chunk_size=2000)
    for i in range(COUNT):
        recorder.write('/pinion_speed', Float64(data=float(i)), T0 + i * 1000)
    recorder.close()
    path = recorder.stats.files[0]
    with open(path, 'rb') as stream:
        chunks = sorted(make_reader(stream).get_summary().chunk_indexes,
                        key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 10
    return path, chunks


def _recover(ros_io, *args):
    return subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.recover', *args],
                          env=ros_io.ros_env(41), capture_output=True, text=True, timeout=60)


def _damage(source, target, chunk):
    """Copy ``source`` with one byte flipped in the middle of ``chunk``'s compressed data."""
    data = bytearray(open(source, 'rb').read())
    data[chunk.chunk_start_offset + chunk.chunk_length - 20] ^= 0xFF
    target.write_bytes(bytes(data))
    return target


def _values_outside(chunk):
    """Return the values a recording keeps when ``chunk`` is lost (log time T0 + i us)."""
    return [float(i) for i in range(COUNT)
            if not chunk.message_start_time <= T0 + i * 1000 <= chunk.message_end_time]


@pytest.mark.parametrize('which', [0, 3, -1])
def test_damaged_chunk_is_skipped_and_reported(finished, tmp_path, ros_io, which):
    path, chunks = finished
    damaged = _damage(path, tmp_path / 'damaged.mcap', chunks[which])
    out = tmp_path / 'out.mcap'
    result = _recover(ros_io, str(damaged), '-o', str(out))
    assert result.returncode == 1, result.stderr
    assert 'Traceback' not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and 'data lost: skipped 1 damaged records' in lines[0]
    assert f'byte {chunks[which].chunk_start_offset}' in lines[0]
    expected = _values_outside(chunks[which])
    assert 0 < len(expected) < COUNT
    # Both independent readers see every message of every good chunk, in order.
    assert [m.data for *_, m in ros_io.read_with_mcap_ros2(out)] == expected
    assert [m.data for *_, m in ros_io.read_with_rosbags(out)] == expected


def test_intact_file_exits_0(finished, tmp_path, ros_io):
    path, _ = finished
    out = tmp_path / 'out.mcap'
    result = _recover(ros_io, path, '-o', str(out))
    assert result.returncode == 0, result.stderr
    assert 'input was complete' in result.stdout
    assert len(ros_io.read_with_mcap_ros2(out)) == COUNT


def test_damaged_length_of_a_finished_file_is_a_loss(finished, tmp_path, ros_io):
    path, chunks = finished
    data = bytearray(open(path, 'rb').read())
    # The record length (8 bytes after the opcode) of chunk 5 now runs past the file end.
    data[chunks[5].chunk_start_offset + 8] = 0x7F
    damaged = tmp_path / 'length.mcap'
    damaged.write_bytes(bytes(data))
    result = _recover(ros_io, str(damaged), '-o', str(tmp_path / 'out.mcap'))
    assert result.returncode == 1
    # The walk resumes at chunk 6: only chunk 5's messages are lost.
    assert f'skipped 1 damaged records at byte {chunks[5].chunk_start_offset}' in result.stderr
    assert f'resumed at the next valid chunk at byte {chunks[6].chunk_start_offset}' in (
        result.stderr)
    kept = ros_io.read_with_mcap_ros2(tmp_path / 'out.mcap')
    assert [m.data for *_, m in kept] == _values_outside(chunks[5])


def test_symlink_at_the_temporary_or_output_path_is_not_written_through(
        finished, tmp_path, ros_io):
    path, _ = finished
    victim = tmp_path / 'victim.txt'
    victim.write_text('keep me\n')
    out = tmp_path / 'out.mcap'
    os.symlink(victim, str(out) + '.part')
    result = _recover(ros_io, path, '-o', str(out))
    assert result.returncode == 0, result.stderr
    assert victim.read_text() == 'keep me\n'
    assert len(ros_io.read_with_mcap_ros2(out)) == COUNT
    # --force replaces a symlink at the output path itself, never its target.
    linked = tmp_path / 'linked.mcap'
    os.symlink(victim, linked)
    assert _recover(ros_io, path, '-o', str(linked)).returncode == 2
    result = _recover(ros_io, path, '-o', str(linked), '--force')
    assert result.returncode == 0, result.stderr
    assert victim.read_text() == 'keep me\n' and not os.path.islink(linked)
    leftovers = [p for p in os.listdir(tmp_path) if p.endswith('.part')]
    assert leftovers == ['out.mcap.part']  # only the planted symlink


def _unfinished(path, chunks):
    """Return the bytes of ``path`` up to the end of its data (no summary, no footer)."""
    data = bytearray(open(path, 'rb').read())
    last = chunks[-1]
    return data[:last.chunk_start_offset + last.chunk_length + last.message_index_length]


@pytest.mark.parametrize('damage', ['length', 'zeroed'])
def test_damaged_framing_inside_an_unfinished_file_resynchronises(finished, tmp_path, ros_io,
                                                                  damage):
    path, chunks = finished
    data = _unfinished(path, chunks)
    if damage == 'length':
        # Chunk 4's record length now runs past the end of the file.
        data[chunks[4].chunk_start_offset + 8] = 0x7F
        lost = [chunks[4]]
    else:
        # 4 KB of zeros from the middle of chunk 4 on.
        start = chunks[4].chunk_start_offset + chunks[4].chunk_length // 2
        data[start:start + 4096] = bytes(4096)
        lost = [c for c in chunks if c.chunk_start_offset + c.chunk_length > start
                and c.chunk_start_offset < start + 4096]
    damaged = tmp_path / f'{damage}.mcap'
    damaged.write_bytes(bytes(data))
    out = tmp_path / f'{damage}.out.mcap'
    result = _recover(ros_io, str(damaged), '-o', str(out))
    assert result.returncode == 1, result.stdout + result.stderr
    assert 'data lost: skipped' in result.stderr and 'damaged record framing' in result.stderr
    assert f'byte {lost[0].chunk_start_offset}' in result.stderr or damage == 'zeroed'
    kept = [m.data for *_, m in ros_io.read_with_mcap_ros2(out)]
    lost_values = {v for chunk in lost for v in range(COUNT)
                   if chunk.message_start_time <= T0 + v * 1000 <= chunk.message_end_time}
    # Every chunk after the damage is back: only the damaged chunks' values are missing.
    assert kept == [float(i) for i in range(COUNT) if i not in lost_values]
    assert 0 < len(lost_values) < COUNT // 5


@pytest.mark.parametrize('opcode', [0x07, 0x0E, 0x80])
def test_a_chunk_with_a_damaged_opcode_is_kept_and_reported(finished, tmp_path, ros_io,
                                                            opcode):
    path, chunks = finished
    data = bytearray(open(path, 'rb').read())
    data[chunks[3].chunk_start_offset] = opcode
    damaged = tmp_path / f'opcode_{opcode}.mcap'
    damaged.write_bytes(bytes(data))
    out = tmp_path / f'opcode_{opcode}.out.mcap'
    result = _recover(ros_io, str(damaged), '-o', str(out))
    assert result.returncode == 1, result.stdout
    assert 'damaged, nothing lost: kept 1 chunks with a damaged opcode at byte ' \
        f'{chunks[3].chunk_start_offset}' in result.stderr
    assert f'opcode 0x{opcode:02x} where a chunk was' in result.stderr
    assert [m.data for *_, m in ros_io.read_with_mcap_ros2(out)] == [
        float(i) for i in range(COUNT)]


def test_output_into_a_missing_folder_names_the_folder(finished, tmp_path, ros_io):
    path, _ = finished
    missing = tmp_path / 'no' / 'such'
    result = _recover(ros_io, path, '-o', str(missing / 'out.mcap'))
    assert result.returncode == 1
    assert result.stderr.strip() == f'recover: {missing}: no such folder for the output'
