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

"""The demo end to end, as `bash run.sh demo` runs it: exit 0, warnings, MCAP log, report."""

import csv
import glob
import os
import re
import signal
import subprocess
import sys
import time

from hypoid_testing.env import ros_env
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
import pytest

pytestmark = [pytest.mark.dds, pytest.mark.process]

EXPECTED_TOPICS = {'/pinion_speed', '/pinion_torque', '/dynamic_load_factor',
                   '/dynamic_mesh_force', '/pinion_mesh_force', '/resonance_warning',
                   '/diagnostics'}


def _env():
    return ros_env()


def test_help_exits_zero():
    proc = subprocess.run([sys.executable, '-m', 'hypoid_ros.cli.demo', '--help'], env=_env(),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert '--output-dir' in proc.stdout


def test_demo_end_to_end(tmp_path):
    out_dir = tmp_path / 'demo'
    proc = subprocess.run(
        [sys.executable, '-m', 'hypoid_ros.cli.demo', '--output-dir', str(out_dir)],
        env=_env(), capture_output=True, text=True, timeout=600)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text

    # The model summary, then the warnings as they arrived: in sim-time order.
    assert 'mesh mode: ' in proc.stdout and 'main resonance:' in proc.stdout, text
    lines = re.findall(r'^  \[sim +([0-9.]+) s [0-9:.]+\] (\w+) ', proc.stdout, re.MULTILINE)
    # At the shipped thresholds no criterion is breached on the run-up (README: at the
    # fatigue strength and the P95 force the smallest S_H is 2.11 at 8037 rpm, so no stress
    # run starts and the samples meet the static strength, S_H 3.445 as judged): the node
    # reports OK once it has input, and no WARN or ERROR.
    # (A state the node publishes before the bag's first sample has no sim time: '-'.)
    printed_levels = re.findall(r'^  \[sim +[-0-9.]+ s [-0-9:. ]*\] (\w+) ', proc.stdout,
                                re.MULTILINE)
    assert 'OK' in printed_levels and set(printed_levels) <= {'OK', 'STALE'}, text
    times = [float(t) for t, _ in lines]
    # Within the bag's 200 s; a STALE after its last sample is the inputs ending.
    assert times == sorted(times) and all(t <= 200.0 for t, level in zip(times, (
        level for _, level in lines)) if level != 'STALE'), text

    # The node's log is finished and readable: every output topic, and its own record of
    # the state changes: none above OK.
    logs = glob.glob(str(out_dir / 'mcap' / '*' / '*.mcap'))
    assert len(logs) == 1, (logs, text)
    assert f'MCAP log: {logs[0]}' in proc.stdout
    topics = set()
    warnings = []
    for message in read_ros2_messages(logs[0], topics=['/resonance_warning']):
        values = {kv.key: kv.value for kv in message.ros_msg.values}
        if values['repeat'] == 'false':
            warnings.append((int(message.ros_msg.level), message.ros_msg.message))
    for message in read_ros2_messages(logs[0]):
        topics.add(message.channel.topic)
        if topics >= EXPECTED_TOPICS:
            break
    assert topics >= EXPECTED_TOPICS, topics
    levels = [level for level, _ in warnings]
    assert 0 in levels and not {1, 2} & set(levels), warnings
    # What the demo printed is what the node published, in order: the warning topic keeps
    # the latest state only (transient local, depth 1), so a state replaced at once may
    # not reach a subscriber; none is invented or reordered.
    printed = re.findall(r'^  \[sim +[-0-9.]+ s [0-9:. ]*\] \w+ +(.*)  \(speed ', proc.stdout,
                         re.MULTILINE)
    recorded = iter(message for _, message in warnings)
    assert printed and all(any(p == r for r in recorded) for p in printed), (printed, warnings)

    # The offline report of the recorded log: a CSV, its Parquet twin and a plot.
    report = out_dir / 'report'
    stem = os.path.splitext(os.path.basename(logs[0]))[0]
    assert sorted(os.listdir(report)) == [f'{stem}_analysis.{ext}' for ext in (
        'csv', 'parquet', 'png')] + [f'{stem}_analysis_risk_map.png'], text
    with open(report / f'{stem}_analysis.csv', newline='') as f:
        assert next(csv.reader(f))[0] == 'time_s', text
        assert sum(1 for _ in f) > 1000, text
    # Its summary: no warnings, the smallest safety factors and ISO's K_v beside the model's.
    assert 'warnings: 0' in proc.stdout and 'minimum S_H: 3.445 ' in proc.stdout, text
    assert 'ISO 10300-1 Method B K_v at 100.00 N*m' in proc.stdout, text


def _gone(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def test_ctrl_c_stops_children_and_finishes_the_log(tmp_path):
    out_dir = tmp_path / 'demo'
    proc = subprocess.Popen(
        [sys.executable, '-m', 'hypoid_ros.cli.demo', '--output-dir', str(out_dir)], env=_env(),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = []
    try:
        # Into the replay, with messages recorded: the first state change printed after the
        # replay started (at the shipped thresholds the run-up raises no warning, so that
        # may be the node's first OK, stamped before the bag's clock: '-'), then two
        # seconds of replay (20 s of the bag at 10x) before the interrupt.
        replaying = False
        for line in proc.stdout:
            seen.append(line)
            replaying = replaying or '(replay pid ' in line
            if replaying and re.match(r'  \[sim +[-0-9.]+ s', line):
                break
        time.sleep(2.0)
        text = ''.join(seen)
        monitor_pid = int(re.search(r'Monitor node started \(pid (\d+)', text).group(1))
        replay_pid = int(re.search(r'\(replay pid (\d+)', text).group(1))
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    text += rest
    assert proc.returncode == 130, text
    assert 'demo: interrupted' in text
    assert _gone(monitor_pid) and _gone(replay_pid), text
    # SIGINT reached the node, which finished its file (summary and statistics written).
    logs = glob.glob(str(out_dir / 'mcap' / '*' / '*.mcap'))
    assert len(logs) == 1, logs
    with open(logs[0], 'rb') as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
