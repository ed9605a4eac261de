"""
The monitor node's judging thread: every input sample judged off the executor, in arrival order.

At 1 kHz input no callback may hold the node's single-threaded executor for long (target:
0.5 ms): every sample queued behind it waits. Judging a speed sample (the surface query,
the rating, the conditions and latches of hypoid_ros.monitor.core) and sending its results
(the damage sums, three DDS publishes, their recording) costs 0.2-0.3 ms of CPU with a tail
above 0.5 ms; taking it costs a tenth of that. So the executor only takes each sample and
hands it over, and one thread of the node judges:

- the executor, at a sample's arrival: its time, its loss count, its decoding and the
  recording of its bytes (everything that must see the moment it arrived, so sample times
  and loss counts are what they were on the executor), then :meth:`JudgingThread.put_sample`
  of the work that reads or changes the core (a put into a queue);
- the executor, at the node's timer: the tick's time and what only the executor writes
  (the inputs' counts and loss, the samples dropped here), then :meth:`JudgingThread.put`
  of the tick's work;
- this thread: each piece of work in the order it was put, the core under the node's
  lock as on the executor, and what follows from it (damage, outputs published and
  recorded, the tick's warning, the damage's flush, the /diagnostics values handed to the
  diagnostics thread).

One queue for every input and the ticks, in the order the executor took them: the
core sees the sequence it saw on the executor (a torque before the speed it goes with, a
tick after every sample taken before it), so its results are the same bit for bit. A
tick cannot find an input stale because samples of it are still waiting: they are judged
before it. Parameter updates are applied on the executor under the node's lock at once
(a service call has no time to order it by), so they apply to samples still waiting.

Back-pressure: at most ``QUEUE_LIMIT`` samples wait. A sample put while the queue is full
is dropped and counted (/diagnostics, mesh dynamics: ``input samples dropped (judging
behind)``, WARN when samples were dropped since the previous report); a tick is never
dropped (ten a second). At 1 kHz the thread keeps up with a hundredfold margin of queue:
the limit only bounds the memory and the delay of a node whose judging cannot keep up.

A failure of the work is logged at once and kept; the thread stops, and the executor
raises :class:`JudgingFailed` at its next hand-over (the next sample or, at the latest,
the next tick), which ends the spin as an exception in a callback does. :meth:`close`
judges everything put before it, then stops the thread; the node closes it before the
damage's final save and the recording's close, and raises a failure there once it has
finished (a failure while the last samples are judged still ends the process with an
error).

The thread shares the interpreter lock with the executor, which the node process hands
over every 20 us (hypoid_ros/ros/monitor_process.py): the executor woken by a sample while
this thread judges gets the interpreter within that time.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import queue
import threading

# Samples waiting at most: two seconds of speed and torque at 1 kHz.
QUEUE_LIMIT = 4000
THREAD_NAME = 'judging'
DROPPED_KEY = 'input samples dropped (judging behind)'


class JudgingFailed(RuntimeError):
    """The judging thread failed; the cause is the work's exception."""


class JudgingThread:
    """One thread that runs the work handed over by the executor, in order."""

    def __init__(self, logger, limit: int = QUEUE_LIMIT):
        """Start the thread; ``logger`` logs a failure; ``limit``: samples waiting at most."""
        self._logger = logger
        self.limit = limit
        # (work, args) in the order put; None ends the thread. A C queue: a put costs the
        # executor a microsecond, and wakes the thread without a Python lock.
        self._queue = queue.SimpleQueue()
        # Samples dropped because the queue was full (the executor's count); the count at
        # the previous report.
        self.dropped = 0
        self._reported = 0
        # The work's exception (written once by the thread).
        self._failure = None
        # Called on this thread after each piece of work (None: nothing), e.g. by what
        # waits for the node's results.
        self.on_judged = None
        self._thread = threading.Thread(target=self._run, name=THREAD_NAME, daemon=True)
        self._thread.start()

    def put_sample(self, work, *args) -> None:
        """
        Hand ``work(*args)`` of an input sample over (the executor); dropped when full.

        :raises JudgingFailed: the thread failed (the cause: its exception).
        """
        if self._failure is not None:
            self.check()
        if self._queue.qsize() >= self.limit:
            self.dropped += 1
            return
        self._queue.put((work, args))

    def put(self, work, *args) -> None:
        """
        Hand ``work(*args)`` over whatever the queue holds (a tick: never dropped).

        :raises JudgingFailed: the thread failed (the cause: its exception).
        """
        if self._failure is not None:
            self.check()
        self._queue.put((work, args))

    def check(self) -> None:
        """Raise :class:`JudgingFailed` from the work's exception if the thread failed."""
        failure = self._failure
        if failure is not None:
            raise JudgingFailed(f'the judging thread failed: {failure!r}') from failure

    def diagnostic_values(self) -> tuple:
        """
        Return (key/value pairs, warning or None) of the samples dropped (the executor).

        The count shows once a sample was dropped; the warning when some were dropped since
        the previous call.
        """
        dropped, new = self.dropped, self.dropped - self._reported
        self._reported = dropped
        values = ((DROPPED_KEY, str(dropped)),) if dropped else ()
        warning = (f'{new} input samples dropped since the last report: the judging fell '
                   'behind' if new else None)
        return values, warning

    def _run(self) -> None:
        """Run the work in order until close or a failure (this thread)."""
        get = self._queue.get
        while True:
            item = get()
            if item is None:
                return
            work, args = item
            try:
                work(*args)
            except Exception as exc:  # noqa: B902 - raised on the executor (check)
                self._failure = exc
                self._logger.error(f'the judging thread failed: {exc!r}; the node stops')
                return
            done = self.on_judged
            if done is not None:
                done()

    def close(self) -> None:
        """
        Run the work put so far, then stop the thread (once the executor no longer puts).

        A failure is not raised here (the caller finishes the node first, then
        :meth:`check`); the work left behind it is counted in the log.
        """
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()
        if self._failure is not None:
            left = self._queue.qsize()
            if left:
                self._logger.error(f'{left} input samples and ticks not judged after the '
                                   'judging thread failed')
