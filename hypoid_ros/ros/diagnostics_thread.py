"""
The monitor node's diagnostics thread: /diagnostics built and serialized off the executor.

At 1 kHz input no callback may hold the node's single-threaded executor for long: every
sample queued behind it waits. Building /diagnostics is the largest periodic piece of work
of the node (a hundred KeyValue messages in three to five statuses, then their
serialization: about 1-2 ms of a loaded core), so the node's tick does only what must see
the node's state at the tick, and leaves the rest to one thread of its own:

- the tick, on a diagnostics tick (the timer on the executor takes the inputs' counts
  and loss, the node's judging thread the rest, after the samples taken before it:
  hypoid_ros/ros/judging_thread.py): the core's report as numbers (its level, message and
  state, and what its key/values are made of: hypoid_ros.monitor.report.ReportNumbers,
  taken under the node's lock, as every sample takes it), the recorder's counters, the
  vibration verdict and the damage's prepared values, as
  :class:`~hypoid_ros.ros.diagnostics.StatusReport` tuples of strings and one
  :class:`~hypoid_ros.ros.diagnostics.CoreStatusReport`; hands them with the tick's time to
  :meth:`DiagnosticsThread.tick` (a put into a queue, once per tick);
- this thread: the core's numbers written as key/value text (some fifty values
  formatted, most of a report's cost), the DiagnosticArray of the reports, stamped with
  the tick's time, serialized; the bytes go to a queue of prepared messages and a guard
  condition wakes the executor;
- the executor, in the guard condition's callback: publishes and records the prepared
  bytes (:meth:`~hypoid_ros.ros.monitor_outputs.MonitorOutputs.publish_bytes`), in the
  order of the ticks, and after each /diagnostics the outputs the tick handed over with
  it, serialized already (the fatigue_damage of the period): the tick publishes nothing
  on a diagnostics tick, its busiest.

The node's graph check (hypoid_ros/ros/graph_check.py: one endpoint's look-up in the ROS
graph per tick, 0.1-0.4 ms) runs here too, a step at every tick handed over.

Thread safety: what the tick hands over is immutable (tuples of strings, Levels, an
rclpy Time, and the core's numbers: the objects the core replaces rather than changes,
see ReportNumbers); nothing this thread reads is written by another thread afterwards,
so it takes no lock of the node. The ticks go over in a queue.SimpleQueue, the prepared
messages come back in a deque (append and popleft are atomic); the guard condition's
trigger is thread-safe in rcl. A failure of the thread is kept in one attribute, written
once by the thread and raised at the node's next tick (on the judging thread, which then
fails and makes the executor raise). The graph check's state
(its round-robin position, its findings) is touched by this thread only; rclpy's graph
queries and logging may be called from any thread. The thread shares the interpreter lock
with the executor and the judging thread (its switch interval:
hypoid_ros/ros/monitor_process.py). :meth:`DiagnosticsThread.close` waits for the ticks
handed over, then publishes what is prepared (before the node finishes its recording).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from collections import deque
import queue
import threading
from typing import Optional, Sequence

from hypoid_ros.ros import diagnostics as diag
from rclpy.serialization import serialize_message

TOPIC = '/diagnostics'


class DiagnosticsThread:
    """Builds and serializes the node's /diagnostics on a thread; the executor publishes."""

    def __init__(self, node, publish_bytes, publisher, graph_check=None):
        """
        Start the thread and the guard condition that hands its results to ``node``.

        ``publish_bytes(name, publisher, data, t_ns)`` publishes and records serialized
        output (MonitorOutputs.publish_bytes; called on the executor); ``publisher``: the
        /diagnostics publisher; ``graph_check``: the node's GraphCheck (None: none).
        """
        self._logger = node.get_logger()
        self._publish_bytes = publish_bytes
        self._publisher = publisher
        self._graph_check = graph_check
        # The ticks handed over (a C queue: a put costs a few microseconds);
        # None ends the thread.
        self._ticks = queue.SimpleQueue()
        # (name, publisher, serialized message, t_ns) in the order of the ticks, published
        # by the executor: each /diagnostics, then the outputs handed over with it.
        self._prepared = deque()
        # A failure of the thread, raised at the node's next tick.
        self._failure = None
        self._guard = node.create_guard_condition(self.publish_prepared)
        self._thread = threading.Thread(target=self._run, name='diagnostics', daemon=True)
        self._thread.start()

    def tick(self, now, t_ns: int,
             statuses: Optional[Sequence[diag.StatusReport]] = None,
             outputs: Sequence[tuple] = ()) -> None:
        """
        Hand a tick of the node over: a graph check step, /diagnostics if given.

        ``statuses``: the StatusReports of the /diagnostics due at ``now`` (an rclpy Time,
        ``t_ns`` its nanoseconds); None on a tick without /diagnostics. ``outputs``:
        (name, publisher, CDR bytes) published after that /diagnostics, recorded at
        ``t_ns``.
        """
        failure = self._failure
        if failure is not None:
            raise failure           # a failure of the thread's work ends the node
        self._ticks.put((now, t_ns, None if statuses is None else tuple(statuses),
                         tuple(outputs)))

    def _run(self) -> None:
        """Take the ticks handed over until close (this thread)."""
        while True:
            tick = self._ticks.get()
            if tick is None:
                return
            try:
                self._work(*tick)
            except Exception as exc:  # noqa: B902 - re-raised at the next tick
                self._failure = exc
                return

    def _work(self, now, t_ns: int, statuses, outputs) -> None:
        if self._graph_check is not None:
            self._graph_check.step()
        if statuses is not None:
            msg = diag.diagnostic_array(now.to_msg(),
                                        [diag.status_message(s) for s in statuses])
            self._prepared.append((TOPIC, self._publisher, serialize_message(msg), t_ns))
        for name, publisher, data in outputs:
            self._prepared.append((name, publisher, data, t_ns))
        if statuses is not None or outputs:
            self._guard.trigger()

    def publish_prepared(self) -> None:
        """Publish and record the prepared messages, oldest first (the executor)."""
        prepared = self._prepared
        while prepared:
            self._publish_bytes(*prepared.popleft())

    def close(self) -> None:
        """
        Wait for the ticks handed over, publish what is prepared, stop the thread.

        A failure of the thread is logged, not raised: the node goes on to save its damage
        state and finish its recording.
        """
        self._ticks.put(None)
        self._thread.join()
        self.publish_prepared()
        if self._failure is not None:
            self._logger.error(f'the diagnostics thread failed: {self._failure!r}')
