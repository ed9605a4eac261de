"""
Damage state files and processes: the temporaries of dead writers, one process per asset.

A writer killed during a save leaves its temporary, which the next start removes (those of
running processes are left alone); the state lock of a running node refuses a second
process on the same asset and dies with its holder.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import subprocess
import sys

from hypoid_ros.durability.state import (
    remove_stale_temporaries, save_state, state_path, StateLock, StateLockedError)
from hypoid_testing import groups
from hypoid_testing.state_files import ASSET, restore_checked, saved_state, write_text
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = [pytest.mark.process, groups.no_dds]


@pytest.fixture()
def saved(model, tmp_path):
    """(path, payload) of a real state after 200 samples."""
    return saved_state(model, tmp_path)


def _dead_pid():
    proc = subprocess.Popen([sys.executable, '-c', 'pass'])
    proc.wait()
    return proc.pid


def test_temporaries_of_dead_writers_are_removed_at_start(model, saved):
    path, payload = saved
    save_state(path, ASSET, payload)
    dead = _dead_pid()
    stale = [f'{path}.tmp-{dead}', f'{path}.tmp-{dead}-k3j_x9']
    for name in stale:
        write_text(name, '')
    # A save in flight in a running process (pid 1 is always running) is left alone, and
    # so is a file that only looks alike.
    alive = f'{path}.tmp-1-abcdef'
    other = f'{path}.tmp-notes'
    for name in (alive, other):
        write_text(name, '{}')
    result = restore_checked(model, path)
    assert result.status == 'restored' and result.stale_removed == 2
    assert not any(os.path.exists(name) for name in stale)
    assert os.path.exists(alive) and os.path.exists(other)
    assert remove_stale_temporaries(path) == []


_HOLDER = """
import sys, time
from hypoid_ros.durability.state import StateLock
lock = StateLock(sys.argv[1])
print('held', flush=True)
time.sleep(600)
"""


def test_one_process_per_asset_and_the_lock_dies_with_its_holder(tmp_path):
    path = state_path(str(tmp_path), 'axle 1')
    holder = subprocess.Popen([sys.executable, '-c', _HOLDER, path], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert holder.stdout.readline().strip() == 'held'
        with pytest.raises(StateLockedError) as info:
            StateLock(path)
        message = str(info.value)
        assert f'(pid {holder.pid})' in message and 'held by another running process' in (
            message) and '\n' not in message
    finally:
        holder.kill()
        holder.wait()
    # Killed, it holds nothing: the lock file left behind does not block a later start.
    assert os.path.exists(path + '.lock')
    lock = StateLock(path)
    lock.release()
