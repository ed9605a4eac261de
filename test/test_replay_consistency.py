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
Live and offline agree: same warning intervals, same K_v.

A bag replayed through the node on simulated time gives the warning intervals and the K_v
that ``analyze`` finds in the same bag.

Real processes over real DDS: the monitor node (``use_sim_time``, recording), ``replay`` at
5x with ``/clock`` generated from the bag time, a subscriber in the test, then the offline
analysis of the bag.
"""

import csv
import glob
import os
import signal
import subprocess
import sys
import threading
import time

from diagnostic_msgs.msg import DiagnosticStatus
from hypoid_ros.ros.monitor_node import WARNING_QOS
from mcap_ros2.reader import read_ros2_messages
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

pytestmark = [pytest.mark.dds, pytest.mark.process]

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAG = os.path.join(ROOT, 'bags', 'resonance_dwell.mcap')
# A domain of the 71..79 block kept for the end-to-end tests.
DOMAIN_ID = 72
# 100 s of bag in 20 s: slow enough for the node to see (almost) every sample on two cores.
RATE = 5.0
SAMPLE_PERIOD_S = 0.02
# /clock ticks per wall second: one tick per sample period of bag time.
CLOCK_HZ = RATE / SAMPLE_PERIOD_S
# The node stamps a sample with the last /clock tick it has received, which is up to one
# tick (20 ms of bag time) off the sample's own time; offline the exact bag times are used.
# Those stamps feed the dwell timers and the speed trend, so a state change can land on the
# neighbouring sample (one sample period), and its stamp is then off by up to one tick more.
TOLERANCE_S = SAMPLE_PERIOD_S + SAMPLE_PERIOD_S
KV_RTOL = 1e-9
# The shipped kv_warn (1.5) is above every K_v of the example pair at the bag's 100 N*m
# (about 1.13 at the main resonance): with these the dwell raises K_v, band and trend
# warnings, for the node and the offline analysis alike. At 5x a scheduling hiccup of 10 ms
# is 50 ms of simulated time between a torque and its speed: the wider pairing age keeps
# that from unpairing samples live (offline every pair is simultaneous either way).
# The early warning from the speed trend is left out: its onset is where the trend's
# extrapolation over trend_horizon_s (3 s) reaches a band, so a slope error from stamps off
# by up to one tick (20 ms) within its 0.5 s window moves the onset by several samples;
# the transitions compared here are those of the K_v and band latches, which depend on the
# samples and the raise/clear dwell times only.
PARAMS = ('/**:\n  ros__parameters:\n    kv_warn: 1.1\n    kv_warn_clear: 1.08\n'
          '    max_pairing_age_s: 0.2\n    trend_horizon_s: 0.0\n')
LEVELS = {'OK': 0, 'WARN': 1, 'ERROR': 2, 'STALE': 3}
LEVEL_WARN, LEVEL_ERROR = LEVELS['WARN'], LEVELS['ERROR']


def _env():
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([ROOT] + [p for p in [env.get('PYTHONPATH')] if p])
    env['ROS_DOMAIN_ID'] = str(DOMAIN_ID)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


def _level(msg):
    return msg.level[0] if isinstance(msg.level, bytes) else int(msg.level)


def warning_intervals(changes):
    """[(start, end)] of the runs at WARN or ERROR in [(t_s, level)] state changes."""
    intervals = []
    start = None
    for t_s, level in changes:
        alerting = level in (LEVEL_WARN, LEVEL_ERROR)
        if alerting and start is None:
            start = t_s
        elif not alerting and start is not None:
            intervals.append((start, t_s))
            start = None
    if start is not None:
        intervals.append((start, None))
    return intervals


def match_in_order(values, reference, rtol):
    """
    Return indices into ``reference`` of each value, matched in order (a subsequence).

    The node may miss a sample (its inputs are best effort) and the test subscriber a K_v
    (the output queue is 10 deep), so the live values are a subsequence of the offline
    ones, not necessarily all of them. None where a value has no match.
    """
    indices = []
    j = 0
    for value in values:
        while j < len(reference) and abs(reference[j] - value) > rtol * abs(reference[j]):
            j += 1
        if j == len(reference):
            return None
        indices.append(j)
        j += 1
    return indices


class Probe:
    """The test's subscriber: every K_v and every resonance_warning the node publishes."""

    def __init__(self, context):
        self.node = rclpy.create_node('consistency_probe', context=context)
        self.kv = []
        self.warnings = []
        self._lock = threading.Lock()
        self.node.create_subscription(
            Float64, 'dynamic_load_factor', self._on_kv,
            QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
        self.warning_sub = self.node.create_subscription(
            DiagnosticStatus, 'resonance_warning', self._on_warning,
            QoSProfile(depth=100, reliability=WARNING_QOS.reliability,
                       durability=WARNING_QOS.durability))
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._stop = False
        self._thread.start()

    def _spin(self):
        while not self._stop and self.node.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def _on_kv(self, msg):
        with self._lock:
            self.kv.append(msg.data)

    def _on_warning(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        if values['repeat'] == 'false':
            with self._lock:
                self.warnings.append((_level(msg), msg.message))

    def kv_count(self):
        with self._lock:
            return len(self.kv)

    def close(self):
        self._stop = True
        self._thread.join(5.0)
        self.node.destroy_node()


def _wait(condition, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < deadline, f'timed out: {what}'
        time.sleep(0.05)


def live_run(tmp_path, params):
    """Replay BAG through the node; return (probe, recorded state changes [(t_s, level)])."""
    mcap_dir = tmp_path / 'mcap'
    node = subprocess.Popen(
        [sys.executable, '-m', 'hypoid_ros.ros.monitor_node', '--ros-args',
         '--params-file', str(params), '-p', 'use_sim_time:=true',
         '-p', 'mcap_enabled:=true', '-p', f'mcap_directory:={mcap_dir}'],
        env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    probe = None
    try:
        probe = Probe(context)
        _wait(lambda: node.poll() is not None or (
            probe.warning_sub.get_publisher_count() > 0 and
            probe.node.count_subscribers('/pinion_speed') > 0), 60.0, 'monitor start-up')
        assert node.poll() is None, node.communicate()[0]
        replay = subprocess.run(
            [sys.executable, '-m', 'hypoid_ros.ros.replay_cli', BAG, '--rate', str(RATE),
             '--clock', str(CLOCK_HZ), '--wait-for-subscribers', '10'],
            env=_env(), capture_output=True, text=True, timeout=120)
        assert replay.returncode == 0, replay.stdout + replay.stderr
        # Until the last outputs are in.
        count = -1
        while probe.kv_count() != count:
            count = probe.kv_count()
            time.sleep(0.5)
        node.send_signal(signal.SIGINT)
        out, _ = node.communicate(timeout=20)
        assert node.returncode == 0, out
    finally:
        if node.poll() is None:
            node.kill()
            node.wait()
        if probe is not None:
            probe.close()
        context.try_shutdown()
    logs = glob.glob(str(mcap_dir / '*.mcap'))
    assert len(logs) == 1, logs
    # The node's own record of each state change, stamped with its clock: the live times.
    recorded = []
    for message in read_ros2_messages(logs[0], topics=['/resonance_warning']):
        values = {kv.key: kv.value for kv in message.ros_msg.values}
        if values['repeat'] == 'false':
            recorded.append((message.log_time_ns * 1e-9, _level(message.ros_msg),
                             values['state'], message.ros_msg.message))
    return probe, recorded


def offline_analysis(tmp_path, params):
    """
    Run ``analyze`` on BAG; return its samples [(t_s, kv)] and state changes.

    State changes are [(t_s, level, state)] at the samples where the level or the state
    differs from the sample before, as the node publishes them.
    """
    from hypoid_ros.ros import analyze_cli
    out_dir = tmp_path / 'analysis'
    assert analyze_cli.main([BAG, '--output-dir', str(out_dir), '--params', str(params),
                             '--no-plot']) == 0
    stem = os.path.splitext(os.path.basename(BAG))[0]
    samples, changes = [], []
    with open(out_dir / f'{stem}_analysis.csv', newline='') as f:
        for row in csv.DictReader(f):
            t_s = float(row['time_s'])
            samples.append((t_s, float(row['kv']) if row['kv'] else None))
            change = (LEVELS[row['level']], row['state'])
            if not changes or changes[-1][1:] != change:
                changes.append((t_s,) + change)
    return samples, changes


def test_live_replay_matches_offline_analysis(tmp_path):
    params = tmp_path / 'params.yaml'
    params.write_text(PARAMS)
    probe, recorded = live_run(tmp_path, params)
    # What the subscriber saw is what the node recorded (the subscriber may have joined
    # after the first state change; transient local then gave it the latest one).
    assert probe.warnings, recorded
    assert [(level, text) for _, level, _, text in recorded][-len(probe.warnings):] == \
        probe.warnings

    samples, changes = offline_analysis(tmp_path, params)
    t0 = samples[0][0]
    live = warning_intervals([(t - t0, level) for t, level, _, _ in recorded])
    offline = warning_intervals([(t - t0, level) for t, level, _ in changes])
    assert offline, changes
    assert len(live) == len(offline), (live, offline)
    for (ls, le), (os_, oe) in zip(live, offline):
        assert abs(ls - os_) <= TOLERANCE_S, (live, offline)
        assert (le is None) == (oe is None), (live, offline)
        if le is not None:
            assert abs(le - oe) <= TOLERANCE_S, (live, offline)
    # Within the warnings, every change of state (K_v latch, band) at the same time too.
    first = offline[0][0] + t0 - TOLERANCE_S
    live_states = [(t - t0, state) for t, _, state, _ in recorded if t >= first]
    offline_states = [(t - t0, state) for t, _, state in changes if t >= first]
    assert [s for _, s in live_states] == [s for _, s in offline_states], (
        live_states, offline_states)
    assert all(abs(lt - ot) <= TOLERANCE_S
               for (lt, _), (ot, _) in zip(live_states, offline_states)), (
        live_states, offline_states)

    offline_kv = [kv for _, kv in samples if kv is not None]
    indices = match_in_order(probe.kv, offline_kv, KV_RTOL)
    assert indices is not None, 'a published K_v is not the offline K_v of any later sample'
    # Nearly every sample made it through live; the K_v sweeps 1..peak in the ramps, so
    # the in-order match cannot come from a few repeated values.
    assert len(indices) >= 0.95 * len(offline_kv), (len(indices), len(offline_kv))
    assert max(probe.kv) > 1.05 and min(probe.kv) < 1.01
