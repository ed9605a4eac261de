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

"""recover: a damaged chunk is skipped, every good chunk around it kept, and the loss reported."""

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
    return subprocess.run([sys.executable, '-m', 'hypoid_ros.ros.recover_cli', *args],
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
    assert 'lost everything after' in result.stderr
    kept = ros_io.read_with_mcap_ros2(tmp_path / 'out.mcap')
    assert [m.data for *_, m in kept] == [float(i) for i in range(len(kept))]
    assert 0 < len(kept) < COUNT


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
