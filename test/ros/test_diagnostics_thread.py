"""
The monitor node's timer hands /diagnostics over as plain values; its thread builds them.

Counted, not timed: on the thread that runs the timer callback, a diagnostics tick formats
none of the core's numbers, builds no KeyValue or DiagnosticStatus message and serializes
no DiagnosticArray; the node's diagnostics thread does all three, and the executor
publishes the prepared bytes, whose content is the statuses the node reported at the tick.
The fatigue_damage of the period goes out after that /diagnostics from the guard
condition's callback, not from the timer's tick.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import collections
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypoid_ros.monitor import report
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros.monitor_node import MonitorNode
from hypoid_testing.surface_double import SdofSurface
import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
import rclpy.serialization

pytestmark = pytest.mark.dds

TIMEOUT_S = 30.0


class WorkCounter:
    """Counts the core's numbers formatted, the messages built and the arrays serialized."""

    def __init__(self, monkeypatch):
        self.counts = collections.Counter()     # (thread name, what) -> count
        self._lock = threading.Lock()
        fmt = report.fmt

        def counted_fmt(x):
            self._count('formatted number')
            return fmt(x)
        monkeypatch.setattr(report, 'fmt', counted_fmt)
        for cls in (KeyValue, DiagnosticStatus):
            monkeypatch.setattr(cls, '__init__', self._counting(cls.__name__, cls.__init__))
        rclpy_impl = rclpy.serialization._rclpy
        serialize = rclpy_impl.rclpy_serialize

        def counted_serialize(message, message_type):
            if message_type is DiagnosticArray:
                self._count('serialized DiagnosticArray')
            return serialize(message, message_type)
        monkeypatch.setattr(rclpy_impl, 'rclpy_serialize', counted_serialize)

    def _count(self, what):
        with self._lock:
            self.counts[(threading.current_thread().name, what)] += 1

    def _counting(self, what, init):
        def counted_init(msg, *args, **kwargs):
            self._count(what)
            init(msg, *args, **kwargs)
        return counted_init

    def on(self, thread_name):
        """Return {what: count} of the work done on the thread ``thread_name``."""
        with self._lock:
            return {what: n for (name, what), n in self.counts.items() if name == thread_name}

    def off(self, thread_name):
        """Return {what: count} of the work done on every other thread."""
        out = collections.Counter()
        with self._lock:
            for (name, what), n in self.counts.items():
                if name != thread_name:
                    out[what] += n
        return dict(out)


def _spin_until_published(executor, published):
    deadline = time.monotonic() + TIMEOUT_S
    while not published and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    assert published, 'the prepared /diagnostics was not published'


def _node_without_timer(ros_context, namespace, tmp_path):
    """Return a MonitorNode (damage on) whose timer is cancelled: the ticks are the test's."""
    node = MonitorNode(surface=SdofSurface(), namespace=namespace, context=ros_context,
                       parameter_overrides=[
                           Parameter('damage_state_directory', value=str(tmp_path / 'state')),
                           Parameter('mcap_directory', value=str(tmp_path / 'mcap'))])
    node._timer.cancel()
    return node


def test_a_diagnostics_tick_builds_nothing_on_the_executor(ros_context, namespace, tmp_path,
                                                           monkeypatch):
    node = _node_without_timer(ros_context, namespace, tmp_path)
    published = []
    publish = node.outputs.diag_pub.publish

    def recording_publish(data):
        published.append((threading.current_thread().name, data))
        publish(data)
    monkeypatch.setattr(node.outputs.diag_pub, 'publish', recording_publish)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    try:
        # A first tick: the state change to STALE goes out on resonance_warning (built on
        # the executor, as a sample's state change is).
        node._on_timer()
        _spin_until_published(executor, published)
        counter = WorkCounter(monkeypatch)
        executor_thread = threading.current_thread().name
        now = node.get_clock().now()
        node._diagnostics_slot = None            # the next tick is a diagnostics tick
        published.clear()
        node._on_timer()
        assert counter.on(executor_thread) == {}
        _spin_until_published(executor, published)
        thread, data = published[0]
        assert thread == executor_thread        # published by the executor
        done = counter.off(executor_thread)
        array = rclpy.serialization.deserialize_message(data, DiagnosticArray)
        kinds = [s.name.split(': ', 1)[1] for s in array.status]
        assert kinds == [diag.TASK_MESH_DYNAMICS, diag.TASK_RECORDER,
                         diag.TASK_FATIGUE_DAMAGE]
        n_values = sum(len(s.values) for s in array.status)
        # The core's numbers formatted, the messages built and serialized once, on the
        # diagnostics thread.
        assert done.pop('formatted number', 0) > 0, done
        assert done == {'KeyValue': n_values, 'DiagnosticStatus': len(array.status),
                        'serialized DiagnosticArray': 1}, done
        stamp_ns = array.header.stamp.sec * 1_000_000_000 + array.header.stamp.nanosec
        assert stamp_ns >= now.nanoseconds
        mesh = {kv.key: kv.value for kv in array.status[0].values}
        assert mesh['input mode'] == 'float64'
        assert mesh['pinion_speed received'] == '0'
        assert array.status[0].level == DiagnosticStatus.STALE
        assert array.status[0].message.startswith('waiting for input')
    finally:
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()


class FailingGraphCheck:
    """A graph check whose look-up fails."""

    def step(self):
        raise RuntimeError('graph look-up failed')


def test_a_failure_of_the_thread_is_raised_at_the_next_tick(ros_context, namespace):
    from hypoid_ros.ros.diagnostics_thread import DiagnosticsThread
    from rclpy.node import Node
    node = Node('diagnostics_thread_test', namespace=namespace, context=ros_context)
    published = []
    thread = DiagnosticsThread(node, lambda *args: published.append(args), None,
                               FailingGraphCheck())
    try:
        now = node.get_clock().now()
        thread.tick(now, now.nanoseconds)
        thread._thread.join(timeout=TIMEOUT_S)
        assert not thread._thread.is_alive()
        with pytest.raises(RuntimeError, match='graph look-up failed'):
            thread.tick(now, now.nanoseconds)
    finally:
        thread.close()              # logs the failure, does not raise
        node.destroy_node()
    assert published == []


def test_fatigue_damage_goes_out_after_its_diagnostics_not_from_the_timer(
        ros_context, namespace, tmp_path, monkeypatch):
    from std_msgs.msg import Float64MultiArray
    node = _node_without_timer(ros_context, namespace, tmp_path)
    published = []
    in_timer = [False]

    def recording(topic, publisher):
        publish = publisher.publish

        def recording_publish(data):
            published.append((topic, in_timer[0], data))
            publish(data)
        monkeypatch.setattr(publisher, 'publish', recording_publish)
    recording('/diagnostics', node.outputs.diag_pub)
    recording('fatigue_damage', node.damage.publisher)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    try:
        node._diagnostics_slot = None            # the next tick is a diagnostics tick
        in_timer[0] = True
        node._on_timer()
        in_timer[0] = False
        deadline = time.monotonic() + TIMEOUT_S
        while len(published) < 2 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        # Both from the guard condition's callback, /diagnostics first; none in the tick.
        assert [(topic, timer) for topic, timer, _ in published] == [
            ('/diagnostics', False), ('fatigue_damage', False)]
        damage = rclpy.serialization.deserialize_message(published[1][2], Float64MultiArray)
        assert len(damage.data) == 16 and damage.layout.dim[0].label.startswith('quantity')
    finally:
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
