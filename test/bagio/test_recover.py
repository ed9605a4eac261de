"""recover: an MCAP file left by a killed recorder becomes a finished, readable file."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import signal
import subprocess
import sys

from hypoid_ros.ros.mcap_recorder import McapRecorder
from mcap.reader import make_reader
import pytest
from std_msgs.msg import Float64

pytestmark = pytest.mark.process

T0 = 1_700_000_000_000_000_000

CHILD = """
import sys, time
from std_msgs.msg import Float64
from hypoid_ros.ros.mcap_recorder import McapRecorder
recorder = McapRecorder(sys.argv[1], flush_period_s=0.1)
for i in range(500):
    recorder.write('/pinion_speed', Float64(data=float(i)), {t0} + i * 1000000)
while recorder.stats.written < 500:
    time.sleep(0.005)
print(recorder.stats.current_file, flush=True)
i = 500
while True:
    recorder.write('/pinion_speed', Float64(data=float(i)), {t0} + i * 1000000)
    i += 1
    time.sleep(0.0005)
""".format(t0=T0)


def _recover(ros_io, *args):
    return subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.recover', *args],
                          env=ros_io.ros_env(41), capture_output=True, text=True, timeout=60)


def test_sigkilled_recording_recovers_up_to_last_flush(tmp_path, ros_io):
    child = subprocess.Popen([sys.executable, '-c', CHILD, str(tmp_path)],
                             env=ros_io.ros_env(41), stdout=subprocess.PIPE, text=True)
    try:
        path = child.stdout.readline().strip()
        assert path, 'recording child did not report its file'
        # Let the second batch straddle a few flushes, then kill without any cleanup.
        subprocess.run(['sleep', '0.35'])
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(10)
    assert child.returncode == -signal.SIGKILL

    # Without a footer the indexed readers refuse the file.
    with pytest.raises(Exception):
        with open(path, 'rb') as stream:
            list(make_reader(stream).iter_messages())

    out = tmp_path / 'recovered.mcap'
    result = _recover(ros_io, path, '-o', str(out))
    assert result.returncode == 0, result.stderr
    assert 'messages on 1 channels' in result.stdout
    values = [m.data for *_, m in ros_io.read_with_mcap_ros2(out)]
    # Everything flushed before the report, then a prefix of what followed: nothing
    # reordered, nothing invented.
    assert len(values) >= 500
    assert values == [float(i) for i in range(len(values))]
    assert [m.data for *_, m in ros_io.read_with_rosbags(out)] == values
    with open(out, 'rb') as stream:
        assert make_reader(stream).get_summary().statistics.message_count == len(values)


def test_truncated_file_recovers_whole_chunks_only(tmp_path, ros_io):
    recorder = McapRecorder(tmp_path, chunk_size=2000)
    for i in range(2000):
        recorder.write('/pinion_speed', Float64(data=float(i)), T0 + i * 1000)
    recorder.close()
    data = open(recorder.stats.files[0], 'rb').read()
    counts = []
    # Cuts inside the data section, and one that loses only the closing magic bytes.
    for length in (len(data) // 5, len(data) // 2, len(data) - 1):
        cut = tmp_path / f'cut_{length}.mcap'
        cut.write_bytes(data[:length])
        out = tmp_path / f'out_{length}.mcap'
        result = _recover(ros_io, str(cut), '-o', str(out))
        assert result.returncode == 0, result.stderr
        values = [m.data for *_, m in ros_io.read_with_mcap_ros2(out)]
        assert values == [float(i) for i in range(len(values))]
        counts.append(len(values))
    assert 0 < counts[0] < counts[1] < counts[2] == 2000


def test_bad_inputs_give_one_line_and_nonzero_exit(tmp_path, ros_io):
    text = tmp_path / 'notes.mcap'
    text.write_text('not a bag\n')
    missing = tmp_path / 'missing.mcap'
    for path in (text, missing):
        result = _recover(ros_io, str(path), '-o', str(tmp_path / 'x.mcap'))
        assert result.returncode == 1
        assert 'Traceback' not in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1
        assert str(path) in result.stderr
    assert not os.path.exists(tmp_path / 'x.mcap')
