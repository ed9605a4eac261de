"""
Waiting for events.

A test waits until what it expects has happened, with a timeout far above any plausible
delay on a loaded machine: the timeout only bounds how long a broken build takes to fail,
it never decides a passing run.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import time

# Long enough for a busy 2-core machine (DDS discovery, a Python process start-up).
EVENT_TIMEOUT_S = 60.0


def wait_for(condition, timeout_s: float = EVENT_TIMEOUT_S, poll_s: float = 0.02,
             wake=None):
    """
    Return condition()'s first truthy value, or its last value after ``timeout_s``.

    ``wake``: a ``threading.Condition`` notified whenever what ``condition`` reads may have
    changed (e.g. after each callback an executor ran): the wait then ends as soon as it
    holds instead of at the next poll. ``condition`` is evaluated holding ``wake``, so a
    notification between the check and the wait is never missed; ``poll_s`` still bounds
    each wait, for changes nobody notifies (DDS discovery).
    """
    deadline = time.monotonic() + timeout_s
    if wake is None:
        while True:
            value = condition()
            if value or time.monotonic() >= deadline:
                return value
            time.sleep(poll_s)
    with wake:
        while True:
            value = condition()
            remaining = deadline - time.monotonic()
            if value or remaining <= 0.0:
                return value
            wake.wait(min(poll_s, remaining))


def wait_until_quiet(count, settle_s: float = 1.0, timeout_s: float = EVENT_TIMEOUT_S):
    """Wait until ``count()`` stops changing for ``settle_s``; return its value."""
    deadline = time.monotonic() + timeout_s
    value = count()
    quiet_since = time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(min(0.1, settle_s))
        now = count()
        if now != value:
            value, quiet_since = now, time.monotonic()
        elif time.monotonic() - quiet_since >= settle_s:
            break
    return value
