"""The monitor as a process: bad configuration exits non-zero, signals finish the bag."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

from hypoid_testing.env import REPO_ROOT, ros_env
from hypoid_testing.run_monitor_double import RETRY_ENV
from hypoid_testing.waiting import wait_for
from mcap.reader import make_reader
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rosbags.rosbag2 import Reader
from std_msgs.msg import Float64

pytestmark = pytest.mark.process

RUNNER = 'hypoid_testing.run_monitor_double'
RETRY_S = 0.5
# The feeder waits for two /diagnostics with the same counts: at 0.1 s instead of the
# shipped 0.5 s they come sooner (the counts, which the tests compare, are the same).
FAST_DIAGNOSTICS = ('-p', 'diagnostics_period_s:=0.1')


def _start(*ros_args, module=RUNNER, own_group=False, **env):
    cmd = [sys.executable, '-m', module, '--ros-args'] + list(ros_args)
    # own_group: a process group of its own, like a terminal's foreground job.
    return subprocess.Popen(cmd, env=ros_env(RCUTILS_LOGGING_BUFFERED_STREAM='0', **env),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=own_group)


BAD_CONFIG = [
    (['-p', 'kv_warn:=0.5'], 'kv_warn'),
    (['-p', 'kv_warn:=1.5', '-p', 'kv_warn_clear:=1.8'], 'kv_warn_clear'),
    (['-p', 'decimation:=2.5'], 'decimation'),
    (['-p', 'input_mode:=twist'], 'input_mode'),
    (['-p', 'mcap_topics:=[pinion_speed,cmd_vel]'], 'mcap_topics'),
    (['-p', 'mcap_prefix:=../outside'], 'mcap_prefix'),
    (['-p', 'rating_path:=/nonexistent/rating.yaml'], 'rating_path'),
]


def test_bad_config_names_field_and_exits_non_zero():
    # The process: the refusal is its fatal log line and exit status 2 (cli/monitor.py).
    args, field = BAD_CONFIG[0]
    proc = _start(*args)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 2, out
    assert f'start-up failed: {field} = ' in out


@pytest.mark.dds
@pytest.mark.parametrize('args,field', BAD_CONFIG)
def test_bad_config_is_refused_by_the_node_naming_the_field(args, field):
    # What the process logs as 'start-up failed: <ConfigError>' and exits 2 on: the node
    # built from the same command line (rcl parses it into the context) refuses it. One
    # child process start-up each (1.5 s) added nothing to this.
    from hypoid_ros.monitor.config import ConfigError
    from hypoid_ros.ros.monitor_node import MonitorNode
    from hypoid_testing.surface_double import SdofSurface
    context = rclpy.Context()
    rclpy.init(args=['monitor', '--ros-args', *args], context=context)
    try:
        with pytest.raises(ConfigError) as refused:
            MonitorNode(surface=SdofSurface(), context=context)
        assert str(refused.value).startswith(f'{field} = '), refused.value
    finally:
        context.try_shutdown()


def test_bad_params_file_names_field(tmp_path):
    params = tmp_path / 'bad.yaml'
    params.write_text('/**:\n  ros__parameters:\n    input_timeout_s: 0.01\n'
                      '    max_pairing_age_s: 0.05\n')
    proc = _start('--params-file', str(params))
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 2, out
    assert 'start-up failed: max_pairing_age_s = 0.05: expected' in out


def _feed_until_counted(namespace, outputs=20):
    """
    Feed the monitor process until it has published ``outputs`` K_v values; then stop.

    Returns the monitor's own counts from its last /diagnostics once they no longer change
    (every sample sent has been taken), as {key: value}.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('feeder', namespace=namespace, context=context)
        kv, diagnostics = [], []
        node.create_subscription(Float64, 'dynamic_load_factor', lambda m: kv.append(m), 100)
        node.create_subscription(DiagnosticArray, '/diagnostics', diagnostics.append, 100)
        speed = node.create_publisher(Float64, 'pinion_speed', 10)
        torque = node.create_publisher(Float64, 'pinion_torque', 10)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)

        def spin_until(condition):
            return wait_for(lambda: executor.spin_once(timeout_sec=0.05) or condition(),
                            poll_s=0.0)
        assert spin_until(lambda: speed.get_subscription_count() > 0 and
                          torque.get_subscription_count() > 0), 'monitor not discovered'
        # Samples at a gentle pace until enough K_v came back (a speed that arrives before
        # its torque, or misses it, gives none; that is counted by the node, not here).
        for k in range(100 * outputs):
            if len(kv) >= outputs:
                break
            torque.publish(Float64(data=200.0))
            speed.publish(Float64(data=90.0 + 0.2 * k))
            executor.spin_once(timeout_sec=0.01)
        assert len(kv) >= outputs, 'the monitor published too few K_v'

        def monitor_counts(array):
            for status in array.status:
                if status.name.endswith(': mesh dynamics'):
                    return {v.key: v.value for v in status.values}
            return None
        # Settled: two /diagnostics after the last sample with the same sample count.
        start = len(diagnostics)

        def settled():
            ours = [c for c in map(monitor_counts, diagnostics[start:]) if c is not None]
            return len(ours) >= 2 and ours[-1]['samples'] == ours[-2]['samples'] and ours[-1]
        counts = spin_until(settled)
        assert counts, 'no /diagnostics from the monitor'
        node.destroy_node()
        return counts
    finally:
        context.try_shutdown()


def _check_bag(tmp_path, namespace, out):
    """Check the run's bag folder (a finished MCAP file, rosbags opens it); return counts."""
    (bag,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    files = sorted(bag.glob('*.mcap'))
    assert len(files) == 1, (files, out)
    with open(files[0], 'rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        topics = {c.topic for c in summary.channels.values()}
        recorded = {summary.channels[cid].topic: n
                    for cid, n in summary.statistics.channel_message_counts.items()}
    for rel in ('pinion_speed', 'pinion_torque', 'dynamic_load_factor', 'dynamic_mesh_force',
                'pinion_mesh_force', 'resonance_warning'):
        assert f'{namespace}/{rel}' in topics
        assert recorded.get(f'{namespace}/{rel}', 0) > 0, (rel, recorded)
    assert recorded.get('/diagnostics', 0) > 0
    with Reader(bag) as bag_reader:
        assert {c.topic: c.msgcount for c in bag_reader.connections} == recorded
        assert sum(1 for _ in bag_reader.messages()) == sum(recorded.values())
    return recorded


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT, signal.SIGHUP])
def test_signal_shuts_down_cleanly_and_finishes_the_bag(tmp_path, sig):
    namespace = f'/proc_{os.getpid()}_{sig.name.lower()}'
    # The shipped params file first: later overrides win.
    proc = _start('--params-file', str(REPO_ROOT / 'config' / 'monitor.yaml'),
                  '-r', f'__ns:={namespace}', '-p', f'mcap_directory:={tmp_path}',
                  '-p', 'mcap_flush_period_s:=0.2', *FAST_DIAGNOSTICS)
    try:
        counts = _feed_until_counted(namespace)
        proc.send_signal(sig)
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    # Every key of the shipped params file is a parameter of the node.
    assert 'not used by this node' not in out
    recorded = _check_bag(tmp_path, namespace, out)
    # Everything the node took is in the file: every speed sample, and one output per
    # paired sample (whether a speed finds its torque depends on delivery, not on the file).
    assert recorded[f'{namespace}/pinion_speed'] == int(counts['samples']), (counts, recorded)
    assert recorded[f'{namespace}/dynamic_load_factor'] == int(counts['paired samples'])
    assert recorded[f'{namespace}/dynamic_mesh_force'] == int(counts['paired samples'])


@pytest.mark.parametrize('gap_s', [0.0, 0.05, 0.2])
def test_second_sigint_to_the_process_group_does_not_interrupt_finishing(tmp_path, gap_s):
    # A terminal's Ctrl-C reaches the whole foreground group; ros2 launch forwards another
    # SIGINT to its child: two signals, the second while the bag is being finished.
    namespace = f'/proc_{os.getpid()}_double_{int(gap_s * 1000)}'
    proc = _start('-r', f'__ns:={namespace}', '-p', f'mcap_directory:={tmp_path}',
                  *FAST_DIAGNOSTICS, own_group=True)
    try:
        _feed_until_counted(namespace)
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(gap_s)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out
    assert 'Traceback' not in out and 'KeyboardInterrupt' not in out, out
    _check_bag(tmp_path, namespace, out)


def _wait_for_line(proc, text, timeout=60.0):
    """Read the process's output up to a line containing ``text``; return what was read."""
    lines = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return ''.join(lines)
    raise AssertionError(f'no line with {text!r} in:\n' + ''.join(lines))


def test_recording_failure_and_recovery_are_logged_once_each(tmp_path):
    blocker = tmp_path / 'bags'
    blocker.write_text('a file where the directory should be')
    # A retry every 0.5 s instead of 2 s (how often does not change what is logged).
    proc = _start('-p', f'mcap_directory:={blocker}', '-p', 'mcap_flush_period_s:=0.1',
                  **{RETRY_ENV: str(RETRY_S)})
    try:
        head = _wait_for_line(proc, 'MCAP recording cannot start')
        assert 'recording /' not in head, head
        # Long enough for two retries: none of them is logged again.
        time.sleep(2.25 * RETRY_S)
        blocker.unlink()
        rest = _wait_for_line(proc, 'MCAP recording resumed')
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        tail, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    out = head + rest + tail
    assert proc.returncode == 0, out
    assert out.count('MCAP recording cannot start') == 1, out
    assert out.count('MCAP recording failed') == 0, out
    assert out.count('MCAP recording resumed') == 1, out
    (bag,) = [p for p in blocker.iterdir() if p.is_dir()]
    with Reader(bag) as reader:
        assert any(c.topic == '/diagnostics' and c.msgcount > 0 for c in reader.connections)


@pytest.mark.skipif(shutil.which('ros2') is None, reason='ros2 launch is not installed')
def test_ctrl_c_under_ros2_launch_exits_zero_and_finishes_the_bag(tmp_path):
    pytest.importorskip('launch')
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n'
                      f'    mcap_directory: {tmp_path / "bags"}\n')
    proc = subprocess.Popen(
        ['ros2', 'launch', 'hypoid_ros', 'monitor.launch.py', f'params_file:={params}'],
        env=ros_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True)
    try:
        _wait_for_line(proc, 'monitoring ')
        time.sleep(1.0)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 0, out
    assert 'process has died' not in out, out
    (bag,) = pathlib.Path(tmp_path / 'bags').iterdir()
    with Reader(bag) as reader:
        assert reader.message_count > 0


def test_unknown_parameter_in_params_file_is_named(tmp_path):
    params = tmp_path / 'typo.yaml'
    params.write_text('/**:\n  ros__parameters:\n    kv_wran: 1.6\n    input_timeout_s: 0.01\n'
                      '    max_pairing_age_s: 0.05\n')
    proc = _start('--params-file', str(params))
    out, _ = proc.communicate(timeout=120)
    # The typo is named as unused; the invalid pair of values stops start-up.
    assert 'parameters given but not used by this node: kv_wran' in out
    assert proc.returncode == 2, out
