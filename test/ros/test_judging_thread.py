"""
The judging thread on its own: work run in order on its thread, drops counted, failures kept.

No ROS: the work handed over is plain functions, the thread's logger a list. What is
checked is counted (the work run, its thread, the drops), never timed.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import threading

from hypoid_ros.ros.judging_thread import DROPPED_KEY, JudgingFailed, JudgingThread
from hypoid_testing.waiting import EVENT_TIMEOUT_S, wait_for
import pytest

pytestmark = pytest.mark.unit


class Logger:
    """The logger's error lines, kept."""

    def __init__(self):
        self.errors = []

    def error(self, line):
        self.errors.append(line)


def test_work_runs_in_the_order_put_on_the_thread_of_its_own():
    judging = JudgingThread(Logger())
    ran = []

    def work(k):
        ran.append((k, threading.current_thread().name))
    try:
        for k in range(500):
            (judging.put if k % 7 == 0 else judging.put_sample)(work, k)
    finally:
        judging.close()
    assert [k for k, _ in ran] == list(range(500))
    assert {name for _, name in ran} == {'judging'}
    assert judging.dropped == 0
    assert judging.diagnostic_values() == ((), None)


def test_close_runs_everything_put_before_it():
    judging = JudgingThread(Logger())
    release = threading.Event()
    ran = []
    judging.put_sample(release.wait, EVENT_TIMEOUT_S)
    for k in range(100):
        judging.put_sample(ran.append, k)
    # Nothing of it has run yet: the first piece of work holds the thread.
    assert ran == []
    closing = threading.Thread(target=judging.close)
    closing.start()
    release.set()
    closing.join(EVENT_TIMEOUT_S)
    assert not closing.is_alive()
    assert ran == list(range(100))


def test_samples_beyond_the_limit_are_dropped_and_counted_ticks_never():
    judging = JudgingThread(Logger(), limit=10)
    release = threading.Event()
    ran = []
    judging.put_sample(release.wait, EVENT_TIMEOUT_S)
    # Until the thread holds the first piece (the queue is empty then).
    assert wait_for(lambda: judging._queue.qsize() == 0, poll_s=0.001)
    for k in range(25):
        judging.put_sample(ran.append, k)
    judging.put(ran.append, 'tick')
    values, warning = judging.diagnostic_values()
    release.set()
    judging.close()
    assert ran == list(range(10)) + ['tick']
    assert judging.dropped == 15
    assert values == ((DROPPED_KEY, '15'),)
    assert warning.startswith('15 input samples dropped since the last report')
    # Reported once: the next report keeps the count, without a warning.
    assert judging.diagnostic_values() == (((DROPPED_KEY, '15'),), None)


def test_a_failure_is_logged_kept_and_raised_at_the_next_hand_over():
    logger = Logger()
    judging = JudgingThread(logger)
    ran = []

    def fail():
        raise ValueError('a broken sample')
    judging.put_sample(fail)
    judging.put_sample(ran.append, 'after')
    judging._thread.join(EVENT_TIMEOUT_S)
    assert not judging._thread.is_alive()
    with pytest.raises(JudgingFailed) as raised:
        judging.put_sample(ran.append, 'later')
    assert isinstance(raised.value.__cause__, ValueError)
    with pytest.raises(JudgingFailed):
        judging.put(ran.append, 'tick')
    judging.close()             # does not raise: the node finishes first
    with pytest.raises(JudgingFailed, match='a broken sample'):
        judging.check()
    assert ran == []
    assert len(logger.errors) == 2, logger.errors
    assert 'the judging thread failed' in logger.errors[0] and 'a broken sample' in (
        logger.errors[0])
    assert logger.errors[1].startswith('1 input samples and ticks not judged')


def test_on_judged_is_called_after_each_piece_of_work():
    judging = JudgingThread(Logger())
    done = []
    judging.on_judged = lambda: done.append(threading.current_thread().name)
    for k in range(5):
        judging.put_sample(int, k)
    judging.close()
    assert done == ['judging'] * 5
