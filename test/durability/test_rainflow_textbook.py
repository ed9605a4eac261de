"""
The rainflow count of ASTM E1049-85 (2017), Fig. 6 / Table 4, also when fed in pieces.

The live node counts a series block by block: every split of the textbook sequence into
two blocks must give the published cycles.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.durability.rainflow_count import RainflowCounter
import numpy as np
import pytest

pytestmark = pytest.mark.literature


def test_rainflow_textbook_sequence_in_chunks():
    # ASTM E1049-85 (2017) Fig. 6 / Table 4: -2, 1, -3, 5, -1, 3, -4, 4, -2 gives
    # range 3: 0.5, 4: 1.5, 6: 0.5, 8: 1.0, 9: 0.5 cycles.
    series = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]
    want = {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}
    edges = np.arange(0.5, 11.0, 1.0)     # one bin per integer range
    for split in range(1, len(series)):
        counter = RainflowCounter(edges, [-10.0, 10.0])
        counter.update(series[:split])
        counter.update(series[split:])
        counts = counter.cycles()[:, 0]
        got = {float(edges[i] + 0.5): c for i, c in enumerate(counts) if c}
        assert got == want, split
