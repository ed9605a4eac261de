"""
The operations along the samples: a block's at once equal one sample's folded over the block.

monitor.judging writes its recurrences from sample to sample (the revolutions, the stress
runs' starts) once, over ``previous``, ``running_sum``, ``latest`` and ``last``
(monitor.judging_ops). On a block, ArrayOps does each at once (a shift, a cumulative sum,
a forward fill); on a sample, NumberOps does the recurrence's one step with the state
carried. Each array operation equals the number operation folded over the block, bit
for bit, for blocks of one sample and none, flags at the first sample and none at all.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.monitor.judging_ops import ArrayOps, NumberOps
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _blocks():
    """Return (flags, values, state before) of blocks of several sizes, NaN state or not."""
    rng = np.random.default_rng(7)
    out = []
    for n in (0, 1, 2, 50, 400):
        for before in (math.nan, 12.5):
            flags = rng.random(n) < 0.2
            values = np.cumsum(rng.uniform(0.0, 3.0, n)) * np.pi
            out.append((flags, values, before))
    # A flag at the first sample, at every sample, at none.
    out += [(np.eye(1, 30, 0, dtype=bool)[0], np.arange(30.0) / 7.0, 1.0),
            (np.ones(30, dtype=bool), np.arange(30.0) / 7.0, math.nan),
            (np.zeros(30, dtype=bool), np.arange(30.0) / 7.0, 3.0)]
    return out


def _fold(step, before, *columns):
    """Apply a NumberOps step sample after sample, the state carried; return each result."""
    out = []
    for row in zip(*(c.tolist() for c in columns)):
        before = step(*row, before)
        out.append(before)
    return out


@pytest.mark.parametrize('flags, values, before', _blocks())
def test_block_operations_are_the_sample_recurrence(flags, values, before):
    n = flags.size
    # previous: each sample's predecessor, the state's before the first.
    shifted = ArrayOps.previous(values, before)
    assert shifted.dtype == values.dtype and shifted.shape == (n,)
    expected = [before] + values.tolist()[:-1] if n else []
    assert np.array_equal(shifted, np.array(expected, dtype=float), equal_nan=True)
    # running_sum: sequential sums on from the state's, bit for bit the sample's additions.
    start = 0.0 if math.isnan(before) else before
    sums = ArrayOps.running_sum(values, start)
    assert sums.tolist() == _fold(NumberOps.running_sum, start, values)
    # latest: the value at the latest flagged sample up to each, else the state's.
    latest = ArrayOps.latest(flags, values, before)
    folded = _fold(NumberOps.latest, before, flags, values)
    assert np.array_equal(latest, np.array(folded, dtype=float), equal_nan=True)
    if n:
        first = int(np.argmax(flags)) if flags.any() else n
        assert np.array_equal(latest[:first], np.full(first, before), equal_nan=True)
        assert np.all(latest[flags] == values[flags])
    # last: what the state keeps, the last sample's value or (a block of none) the state's.
    kept = ArrayOps.last(values, before)
    assert type(kept) is float
    assert _same(kept, NumberOps.last(values.tolist()[-1], before) if n else before)


def _same(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b
