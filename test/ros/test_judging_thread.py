"""
The judging thread on its own: work run in order on its thread, waits counted, failures kept.

No ROS: the work handed over is plain functions, the thread's logger a list. What is
checked is counted (the work run, its thread, the waits), never timed.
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

from hypoid_ros.ros.judging_thread import JudgingFailed, JudgingThread, WAITED_KEY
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
    judging = JudgingThread(Logger(), limit=1000)
    ran = []

    def work(k):
        ran.append((k, threading.current_thread().name))
    try:
        for k in range(500):
            if k % 7 == 0:
                judging.put(work, k)            # a tick, after the samples noted
            else:
                judging.put_sample(work, k)
            if k % 3 == 0:
                judging.hand_over()
        judging.hand_over()
    finally:
        judging.close()
    assert [k for k, _ in ran] == list(range(500))
    assert {name for _, name in ran} == {'judging'}
    assert judging.waited == 0
    assert judging.diagnostic_values() == ((), None)


def test_nothing_runs_before_the_hand_over():
    judging = JudgingThread(Logger())
    ran = []
    judging.put_sample(ran.append, 1)
    judging.put(ran.append, 'tick')             # hands over what was noted before it
    judging.put_sample(ran.append, 2)
    assert wait_for(lambda: len(ran) == 2, poll_s=0.001)
    assert ran == [1, 'tick']
    judging.hand_over()
    judging.close()
    assert ran == [1, 'tick', 2]


def test_close_runs_everything_handed_over_before_it():
    judging = JudgingThread(Logger())
    release = threading.Event()
    ran = []
    judging.put_sample(release.wait, EVENT_TIMEOUT_S)
    for k in range(100):
        judging.put_sample(ran.append, k)
    judging.hand_over()
    # Nothing of it has run yet: the first piece of work holds the thread.
    assert ran == []
    closing = threading.Thread(target=judging.close)
    closing.start()
    release.set()
    closing.join(EVENT_TIMEOUT_S)
    assert not closing.is_alive()
    assert ran == list(range(100))


def test_a_sample_beyond_the_limit_waits_for_room_and_is_counted():
    judging = JudgingThread(Logger(), limit=10)
    release = threading.Event()
    ran = []
    judging.put_sample(release.wait, EVENT_TIMEOUT_S)
    for k in range(8):
        judging.put_sample(ran.append, k)
    judging.hand_over()                         # 9 waiting

    def more():
        judging.put_sample(ran.append, 'a')     # the tenth: handed over at once
        judging.put_sample(ran.append, 'b')     # the eleventh: waits for room
        judging.hand_over()
    handing = threading.Thread(target=more)
    handing.start()
    assert wait_for(lambda: judging.waited == 1, poll_s=0.001)
    # Still waiting while the thread is held.
    assert handing.is_alive() and ran == []
    release.set()
    handing.join(EVENT_TIMEOUT_S)
    assert not handing.is_alive()
    judging.put(ran.append, 'tick')             # a tick never waits
    judging.close()
    assert ran == list(range(8)) + ['a', 'b', 'tick']
    values, warning = judging.diagnostic_values()
    assert values == ((WAITED_KEY, '1'),)
    assert warning.startswith('the judging fell behind: 1 hand-overs of input samples waited')
    # Reported once: the next report keeps the count, without a warning.
    assert judging.diagnostic_values() == (((WAITED_KEY, '1'),), None)


def test_a_failure_is_logged_kept_and_raised_at_the_next_hand_over():
    logger = Logger()
    judging = JudgingThread(logger)
    ran = []

    def fail():
        raise ValueError('a broken sample')
    judging.put_sample(fail)
    judging.put_sample(ran.append, 'after')
    judging.hand_over()
    judging._thread.join(EVENT_TIMEOUT_S)
    assert not judging._thread.is_alive()
    judging.put_sample(ran.append, 'later')
    with pytest.raises(JudgingFailed) as raised:
        judging.hand_over()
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


def test_a_hand_over_waiting_for_a_thread_that_fails_raises():
    judging = JudgingThread(Logger(), limit=2)
    release = threading.Event()

    def fail():
        release.wait(EVENT_TIMEOUT_S)
        raise ValueError('a broken sample')
    judging.put_sample(fail)
    judging.put_sample(int)                     # the limit: handed over
    raised = []

    def more():
        try:
            judging.put_sample(int)             # waits for room
        except JudgingFailed as exc:
            raised.append(exc)
    handing = threading.Thread(target=more)
    handing.start()
    assert wait_for(lambda: judging.waited == 1, poll_s=0.001)
    release.set()
    handing.join(EVENT_TIMEOUT_S)
    assert not handing.is_alive() and len(raised) == 1
    judging.close()


def test_on_judged_is_called_after_each_piece_of_work():
    judging = JudgingThread(Logger())
    done = []
    judging.on_judged = lambda: done.append(threading.current_thread().name)
    for k in range(5):
        judging.put_sample(int, k)
    judging.hand_over()
    judging.close()
    assert done == ['judging'] * 5
