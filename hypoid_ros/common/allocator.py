"""
Allocator settings for the whole-bag array work of ``analyze`` and ``durability``.

The offline analysis runs hundreds of numpy operations over arrays of a bag's length
(0.7 MB for a 30-minute drive cycle at 50 Hz). With glibc's defaults, each such temporary
above the mmap threshold is mapped fresh and unmapped when freed, and a free heap top above
the trim threshold is given back to the system, so the next operation faults the same
memory in again, page by page. Keeping freed memory in the heap for reuse made the analysis
of the 30-minute WLTC bag 15-20 % faster, of the short bundled bags 0-4 %
(docs/durability.md section 10). The cost is memory the process keeps after a peak,
bounded by the trim threshold.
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
import ctypes.util
import sys

# mallopt(3) parameters of glibc's malloc.h.
_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3
# Up to glibc's largest mmap threshold on 64-bit systems (32 MiB): larger arrays are still
# mapped (their page faults are small beside the work on them).
MMAP_THRESHOLD_BYTES = 32 * 1024 * 1024
# The free heap top the process keeps for reuse before giving it back.
TRIM_THRESHOLD_BYTES = 64 * 1024 * 1024

_applied = None


def retain_freed_memory() -> bool:
    """
    Set glibc's mmap and trim thresholds for this process (once); return whether set.

    Fixed thresholds also end glibc's own adjustment of them. Elsewhere than Linux with
    glibc nothing is changed and the result is False.
    """
    global _applied
    if _applied is None:
        _applied = False
        if sys.platform.startswith('linux'):
            try:
                libc = ctypes.CDLL(ctypes.util.find_library('c') or 'libc.so.6')
                mallopt = libc.mallopt
            except (OSError, AttributeError):
                return False
            mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
            # mallopt returns 1 on success; musl has a stub that returns 0.
            _applied = bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) and
                            mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
    return _applied
