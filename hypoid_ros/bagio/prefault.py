"""
The pages of large new arrays faulted in on a thread of their own, ahead of their first writes.

Fresh memory is mapped lazily: the first write to each page (2 MiB with transparent huge
pages, else 4 KiB) traps into the kernel, which finds and zeroes a page. For the bulk
reader's output columns (275 MiB for an hour of a 1 kHz node log's speed and torque) that
took 0.1-0.5 s in a fresh process, in the reader's own thread, beside 0.77 s for reading and
decompressing the chunks. ``madvise(MADV_POPULATE_WRITE)`` (Linux 5.14) does the same work
in one call without touching the contents; made on a daemon thread (ctypes releases the GIL
for the call) it runs on another core while the reader decompresses, and the reader's
writes find their pages in place. The process's CPU time is the same; its wall clock is
shorter where a core is free. Elsewhere than Linux, or on an older kernel, nothing is done.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import ctypes
import functools
import mmap
import sys
import threading
from typing import Optional, Sequence

import numpy as np

# madvise(2) advice of Linux's uapi/asm-generic/mman-common.h.
MADV_POPULATE_WRITE = 23
# Below this a thread's start (about 0.1 ms) costs more than the faults it takes over.
SMALLEST_BYTES = 8 << 20


@functools.lru_cache(maxsize=None)
def _madvise():
    """Return libc's madvise, found among the process's own symbols; None off Linux."""
    if not sys.platform.startswith('linux'):
        return None
    try:
        function = ctypes.CDLL(None).madvise
    except (OSError, AttributeError):
        return None
    function.argtypes = (ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int)
    function.restype = ctypes.c_int
    return function


def _populate(arrays: Sequence[np.ndarray]) -> None:
    page = mmap.PAGESIZE
    for array in arrays:
        # Whole pages inside the array only: the pages it shares with neighbours hold
        # other data (populating never changes contents, but those are mapped anyway).
        start = -(-array.ctypes.data // page) * page
        end = (array.ctypes.data + array.nbytes) // page * page
        # An error (EINVAL before Linux 5.14) leaves the pages to fault in as usual.
        if end > start:
            _madvise()(start, end - start, MADV_POPULATE_WRITE)


def populate_soon(arrays: Sequence[np.ndarray]) -> Optional[threading.Thread]:
    """
    Start faulting in the pages of ``arrays`` (new, C-contiguous) on a daemon thread.

    Returns the thread (it holds the arrays until done), or None where nothing was
    started: arrays of fewer than ``SMALLEST_BYTES`` in all, or no ``madvise``.
    """
    if sum(a.nbytes for a in arrays) < SMALLEST_BYTES or _madvise() is None:
        return None
    thread = threading.Thread(target=_populate, args=(list(arrays),), daemon=True,
                              name='hypoid-prefault')
    thread.start()
    return thread
