"""Pages of new arrays faulted in on a thread: contents untouched, small arrays left alone."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import sys

from hypoid_ros.bagio import prefault
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _resident_pages(array):
    """Pages of ``array`` in memory, from /proc/self/pagemap's present bits (Linux)."""
    import mmap
    page = mmap.PAGESIZE
    first = array.ctypes.data // page
    count = (array.ctypes.data + array.nbytes - 1) // page - first + 1
    with open('/proc/self/pagemap', 'rb') as stream:
        stream.seek(8 * first)
        entries = np.frombuffer(stream.read(8 * count), np.uint64)
    return int(((entries >> np.uint64(63)) & np.uint64(1)).sum()), count


def test_populating_keeps_contents_and_brings_pages_in():
    written = np.arange(3 << 20, dtype=np.uint64)       # 24 MiB, written: its values stay
    fresh = np.empty(3 << 20, dtype=np.uint64)          # 24 MiB never touched
    thread = prefault.populate_soon([written, fresh])
    if not sys.platform.startswith('linux'):
        assert thread is None
        return
    assert thread is not None
    thread.join()
    np.testing.assert_array_equal(written, np.arange(3 << 20, dtype=np.uint64))
    present, pages = _resident_pages(fresh)
    # All of the fresh array's whole pages (the two it shares at its ends may not be).
    assert present >= pages - 2


def test_small_arrays_start_no_thread():
    assert prefault.populate_soon([np.empty(1000), np.empty(prefault.SMALLEST_BYTES // 16)]) \
        is None
