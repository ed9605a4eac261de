"""The demo end to end, as `bash run.sh demo` runs it: exit 0, warnings, MCAP log, report."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import csv
import glob
import os
import re
import signal
import subprocess
import sys
import time

from hypoid_ros.cli import demo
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


def _scenario_output(stdout, name):
    """Return the demo's output of one scenario (up to the next one or the end)."""
    start = stdout.index(f': {name}: ')
    ends = [k for k in (stdout.find('\n=== Scenario', start), stdout.find('\nWhat happened:'))
            if k > 0]
    return stdout[start:min(ends)]


def _printed_changes(part):
    """(sim time or None, level, message) of the state changes the demo printed."""
    return [(None if t == '-' else float(t), level, message) for t, level, message in
            re.findall(r'^  \[sim +([-0-9.]+) s [-0-9:. ]*\] (\w+) +(.*)  \(speed ', part,
                       re.MULTILINE)]


def _check_log(folder, part, text):
    """Check the node's log: finished, every output topic, what the demo printed."""
    logs = glob.glob(str(folder / 'mcap' / '*' / '*.mcap'))
    assert len(logs) == 1, (logs, text)
    assert f'MCAP log: {logs[0]}' in part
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
    # What the demo printed is what the node published, in order: the warning topic keeps
    # the latest state only (transient local, depth 1), so a state replaced at once may
    # not reach a subscriber; none is invented or reordered.
    printed = [message for _, _, message in _printed_changes(part)]
    recorded = iter(message for _, message in warnings)
    assert printed and all(any(p == r for r in recorded) for p in printed), (printed, warnings)
    # The offline report of the recorded log: a CSV, its Parquet twin and the plots.
    report = folder / 'report'
    stem = os.path.splitext(os.path.basename(logs[0]))[0]
    assert sorted(os.listdir(report)) == [f'{stem}_analysis.{ext}' for ext in (
        'csv', 'parquet', 'png')] + [f'{stem}_analysis_risk_map.png'], text
    with open(report / f'{stem}_analysis.csv', newline='') as f:
        assert next(csv.reader(f))[0] == 'time_s', text
        assert sum(1 for _ in f) > 1000, text
    return [level for level, _ in warnings]


def test_demo_end_to_end(tmp_path):
    out_dir = tmp_path / 'demo'
    proc = subprocess.run(
        [sys.executable, '-m', 'hypoid_ros.cli.demo', '--output-dir', str(out_dir)],
        env=_env(), capture_output=True, text=True, timeout=900)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 0, text
    assert 'mesh mode: ' in proc.stdout and 'main resonance:' in proc.stdout, text

    # 1. The run-up, the contrast: at the shipped thresholds no criterion is breached
    # (README: at the fatigue strength and the P95 force the smallest S_H is 2.11 at 8037
    # rpm, so no stress run starts and the samples meet the static strength, S_H 3.436 as
    # judged): OK once it has input, no WARN or ERROR, in sim-time order within the bag's
    # 200 s (a STALE after its last sample is the inputs ending).
    runup = _scenario_output(proc.stdout, 'runup')
    changes = _printed_changes(runup)
    assert 'OK' in {c[1] for c in changes} and {c[1] for c in changes} <= {'OK', 'STALE'}
    times = [t for t, level, _ in changes if t is not None]
    assert times == sorted(times) and all(
        t <= 200.0 for t, level, _ in changes if t is not None and level != 'STALE'), text
    levels = _check_log(out_dir / 'runup', runup, text)
    assert 0 in levels and not {1, 2} & set(levels)
    assert 'warnings: 0' in runup and 'minimum S_H: 3.436 ' in runup, text
    assert 'ISO 10300-1 Method B K_v at 100.00 N*m' in runup, text

    # 2. The full-load pass: the band alert of the main resonance, by its contact stress at
    # the P95 peak force, raised entering the band and cleared past it.
    full = _scenario_output(proc.stdout, 'full_load_pass')
    changes = _printed_changes(full)
    warns = [(t, m) for t, level, m in changes if level == 'WARN']
    assert warns and not any(level == 'ERROR' for _, level, _ in changes), full
    message = warns[0][1]
    found = re.fullmatch(r'in the band of critical speed 839\.8 rad/s \(2673 Hz, mode 13 '
                         r'"gear-pair mesh", harmonic 2\): S_H ([0-9.]+) predicted at the '
                         r'P95 peak force for 510 N\*m, WARN below 1\.1 \(margin ([0-9.]+)\)',
                         message)
    assert found, message
    s_h, margin = float(found.group(1)), float(found.group(2))
    # The margin is S_H over the threshold, below 1: the breach is the dynamics' (the
    # full-load pass's static S_H is above 1.1 at 510 N*m: test/analysis/test_band_list.py).
    # Both printed to three decimals: |margin - s_h / 1.1| <= 5e-4 + 5e-4 / 1.1.
    assert margin == pytest.approx(s_h / 1.1, abs=1e-3) and 0.9 < margin < 1.0
    # Entering and leaving the band around 8020 rpm: judged by the pinion speed each state
    # change carries (the sample's), not by when it arrived (a busy machine delays that).
    speeds = [(level, float(rpm)) for level, rpm in re.findall(
        r'^  \[sim +[-0-9.]+ s [-0-9:. ]*\] (\w+) +.*  \(speed ([0-9.]+) rpm', full,
        re.MULTILINE)]
    first = next(k for k, (level, _) in enumerate(speeds) if level == 'WARN')
    last = max(k for k, (level, _) in enumerate(speeds) if level == 'WARN')
    cleared = [rpm for level, rpm in speeds[last + 1:] if level == 'OK']
    assert cleared, full
    assert 7000.0 < speeds[first][1] < 8019.7 < cleared[0] <= 9000.0, speeds
    # The alert drops in between only where inputs were lost (STALE, a busy machine), never
    # to OK on its own: each OK inside the band follows a STALE.
    inside = speeds[first + 1:last]
    assert all(level != 'OK' or inside[k - 1][0] == 'STALE' if k else level != 'OK'
               for k, (level, _) in enumerate(inside)), speeds
    levels = _check_log(out_dir / 'full_load_pass', full, text)
    assert 1 in levels and 2 not in levels
    # The summary says what happened in both.
    assert '  runup: no alert: OK throughout' in proc.stdout
    assert re.search(r'  full_load_pass: WARN raised at [0-9.]+ rpm, cleared at [0-9.]+ rpm'
                     r'(, inputs lost at [0-9., ]+ rpm meanwhile)?: in the band of critical '
                     r'speed 839\.8', proc.stdout), proc.stdout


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
    logs = glob.glob(str(out_dir / 'runup' / 'mcap' / '*' / '*.mcap'))
    assert len(logs) == 1, logs
    with open(logs[0], 'rb') as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None


def test_the_summary_holds_an_alert_through_lost_inputs():
    # As a busy machine gave it: inputs lost inside the band (STALE), judged afresh (OK),
    # the band alert raised again; one alert, cleared past the band, the loss said.
    changes = [(0.0, 'OK', 'ok', 7000.0), (16.3, 'WARN', 'in the band', 7542.0),
               (18.3, 'STALE', 'no input', 7611.33), (18.6, 'OK', 'ok', 7619.33),
               (19.2, 'WARN', 'in the band', 7640.0), (53.4, 'OK', 'ok', 8780.0)]
    assert demo.outcome(changes) == ('WARN raised at 7542.0 rpm, cleared at 8780.0 rpm, '
                                     'inputs lost at 7611.33 rpm meanwhile: in the band')
    assert demo.outcome(changes[:2] + changes[-1:]) == (
        'WARN raised at 7542.0 rpm, cleared at 8780.0 rpm: in the band')
    assert demo.outcome(changes[:1]) == 'no alert: OK throughout (no criterion breached)'
