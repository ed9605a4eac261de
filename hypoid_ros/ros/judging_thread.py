"""
The monitor node's judging thread: every input sample judged off the executor, in arrival order.

At 1 kHz input no callback may hold the node's single-threaded executor for long (target:
0.5 ms): every sample queued behind it waits. Judging a speed sample (the surface query,
the rating, the conditions and latches of hypoid_ros.monitor.core) and sending its results
(the damage sums, three DDS publishes, their recording) costs 0.2-0.3 ms of CPU with a tail
above 0.5 ms; taking it costs a fifth of that. So the executor only takes each sample and
hands it over, and one thread of the node judges:

- the executor, at a sample's arrival: its time, its loss count, its decoding and the
  recording of its bytes (everything that must see the moment it arrived, so sample times
  and loss counts are what they were on the executor), then
  :meth:`JudgingThread.put_sample` of the work that reads or changes the core; at the end
  of the callback (the samples of one wake-up) :meth:`JudgingThread.hand_over` puts them
  into the queue as one batch, one wake-up of this thread per wake-up of the executor;
- the executor, at the node's timer: the tick's time and what only the executor writes
  (the inputs' counts and loss, the hand-overs that waited), then :meth:`JudgingThread.put`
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

Back-pressure: at most ``QUEUE_LIMIT`` samples wait. A hand-over that finds the queue
full waits until there is room (the executor is held, as it was while it judged the
samples itself), and the samples behind wait in the subscriptions' queues: a best-effort
one keeps its newest few and loses the oldest, counted as input loss on /diagnostics
(hypoid_ros/monitor/input_loss.py); a reliable one holds a second of input. The waits are
counted on /diagnostics too (mesh dynamics: ``hand-overs that waited for the judging``,
WARN when some waited since the previous report). A tick never waits (ten a second). The
limit is small on purpose: a node that cannot keep up would turn a long queue into
latency (with 4000 samples allowed and dropped beyond, the answers of a node on a loaded
machine came 0.27 s late at the p99, against 0.016 s judged on the executor), so past a
tenth of a second of input it loses the oldest samples, as the node did before.

A failure of the work is logged at once and kept; the thread stops, and the executor
raises :class:`JudgingFailed` at its next hand-over (the next sample or, at the latest,
the next tick), which ends the spin as an exception in a callback does. :meth:`close`
judges everything put before it, then stops the thread; the node closes it before the
damage's final save and the recording's close, and raises a failure there once it has
finished (a failure while the last samples are judged still ends the process with an
error).

The thread shares the interpreter lock with the executor. The node process keeps
Python's switch interval of 5 ms (hypoid_ros/ros/monitor_process.py gives the
measurements against 20 us): a sample's judging runs without being cut into slices that
alternate with the executor's and the recorder's work, and the executor, woken by a sample
while this thread works, waits for the interpreter at most 5 ms, the five samples a
best-effort input queue holds at 1 kHz.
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
import time

# Samples waiting at most: a tenth of a second of speed and torque at 1 kHz, about 30 ms
# of judging.
QUEUE_LIMIT = 200
THREAD_NAME = 'judging'
WAITED_KEY = 'hand-overs that waited for the judging'
# How often a hand-over that waits for room looks again [s].
WAIT_POLL_S = 2e-4


class JudgingFailed(RuntimeError):
    """The judging thread failed; the cause is the work's exception."""


class JudgingThread:
    """One thread that runs the work handed over by the executor, in order."""

    def __init__(self, logger, limit: int = QUEUE_LIMIT):
        """Start the thread; ``logger`` logs a failure; ``limit``: samples waiting at most."""
        self._logger = logger
        self.limit = limit
        # Batches of (work, args) in the order handed over; None ends the thread. A C
        # queue: a put costs the executor a microsecond and wakes the thread.
        self._queue = queue.SimpleQueue()
        # The samples of the executor's current callback, not handed over yet.
        self._pending = []
        # Samples handed over (written by the executor) and judged (by this thread): their
        # difference is what waits.
        self._handed = 0
        self._judged = 0
        # Hand-overs that waited for room (the executor's count); the count at the previous
        # report.
        self.waited = 0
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
        Note ``work(*args)`` of an input sample for the next :meth:`hand_over`.

        Hands over at once when the samples waiting and noted reach ``limit`` (a wake-up's
        drain may take hundreds).

        :raises JudgingFailed: the thread failed (the cause: its exception).
        """
        pending = self._pending
        pending.append((work, args))
        if self._handed - self._judged + len(pending) >= self.limit:
            self.hand_over()

    def hand_over(self) -> None:
        """
        Put the samples noted into the queue (the executor, at the end of a callback).

        Waits while ``limit`` samples or more wait already.

        :raises JudgingFailed: the thread failed (the cause: its exception).
        """
        pending = self._pending
        if not pending:
            return
        self.check()
        if self._handed - self._judged >= self.limit:
            self._wait_for_room()
        self._enqueue()

    def put(self, work, *args) -> None:
        """
        Hand ``work(*args)`` over after the samples noted, whatever waits (a tick).

        :raises JudgingFailed: the thread failed (the cause: its exception).
        """
        self.check()
        self._pending.append((work, args))
        self._enqueue()

    def _enqueue(self) -> None:
        """Put the work noted into the queue as one batch (the executor's thread)."""
        pending, self._pending = self._pending, []
        self._handed += len(pending)
        self._queue.put(pending)

    def _wait_for_room(self) -> None:
        self.waited += 1
        while self._handed - self._judged >= self.limit and self._thread.is_alive():
            time.sleep(WAIT_POLL_S)
        self.check()

    def check(self) -> None:
        """Raise :class:`JudgingFailed` from the work's exception if the thread failed."""
        failure = self._failure
        if failure is not None:
            raise JudgingFailed(f'the judging thread failed: {failure!r}') from failure

    def diagnostic_values(self) -> tuple:
        """
        Return (key/value pairs, warning or None) of the hand-overs that waited (executor).

        The count shows once one waited; the warning when some waited since the previous
        call.
        """
        waited, new = self.waited, self.waited - self._reported
        self._reported = waited
        values = ((WAITED_KEY, str(waited)),) if waited else ()
        warning = (f'the judging fell behind: {new} hand-overs of input samples waited for it '
                   'since the last report' if new else None)
        return values, warning

    def _run(self) -> None:
        """Run the work in order until close or a failure (this thread)."""
        get = self._queue.get
        while True:
            batch = get()
            if batch is None:
                return
            for work, args in batch:
                try:
                    work(*args)
                except Exception as exc:  # noqa: B902 - raised on the executor (check)
                    self._failure = exc
                    self._logger.error(f'the judging thread failed: {exc!r}; the node stops')
                    return
                self._judged += 1
                done = self.on_judged
                if done is not None:
                    done()

    def close(self) -> None:
        """
        Run the work handed over so far, then stop the thread (the executor has stopped).

        A failure is not raised here (the caller finishes the node first, then
        :meth:`check`); the work left behind it is counted in the log.
        """
        if self._thread.is_alive():
            if self._pending:
                self._enqueue()
            self._queue.put(None)
            self._thread.join()
        if self._failure is not None:
            left = self._handed - self._judged - 1
            if left > 0:
                self._logger.error(f'{left} input samples and ticks not judged after the '
                                   'judging thread failed')
