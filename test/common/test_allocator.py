"""The offline tools' allocator settings: applied on glibc, and freed memory reused."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import platform
import subprocess
import sys

import pytest

pytestmark = pytest.mark.unit

# In a fresh interpreter: allocate and free arrays of a bag's size in a mixed pattern, as
# the analysis does, and count the minor page faults that costs.
_FAULTS = """
import json, resource, sys
import numpy as np
from hypoid_ros.common.allocator import retain_freed_memory
applied = [retain_freed_memory(), retain_freed_memory()] if sys.argv[1] == 'retain' else []
sizes = [90001, 180002, 360004, 90001 * 12]
work = [np.ones(n) for n in sizes]
del work
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for k in range(80):
    a = np.ones(sizes[k % 4])
    b = np.ones(sizes[(k + 1) % 4])
    c = a[:1000].sum() + b[:1000].sum()
    del a, b
faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
print(json.dumps({'applied': applied, 'faults': faults}))
"""


def _run(mode):
    out = subprocess.run([sys.executable, '-c', _FAULTS, mode], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout)


@pytest.mark.skipif(platform.system() != 'Linux' or platform.libc_ver()[0] != 'glibc',
                    reason='mallopt thresholds are glibc settings')
def test_freed_memory_is_reused_instead_of_faulted_in_again():
    default, retained = _run('default'), _run('retain')
    assert retained['applied'] == [True, True]
    # 80 rounds of two arrays of 0.7-8.6 MB: with glibc's defaults (whose thresholds adapt)
    # some are mapped and unmapped again, 250 faults per MB each time; retained, reused.
    assert default['faults'] > 1000
    assert retained['faults'] < 0.05 * default['faults']
