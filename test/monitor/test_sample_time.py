"""The time of a sample: header stamp where plausible, else arrival."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.monitor.sample_time import (
    REASON_NO_STAMP, sample_time_ns, sample_times_ns, STAMP_SOURCE_ARRIVAL, STAMP_SOURCE_HEADER)
import numpy as np
import pytest

pytestmark = pytest.mark.unit

ARRIVAL = 1_000_000_000_000


def test_header_stamp_used_within_the_offset():
    stamp = ARRIVAL - 250_000_000
    assert sample_time_ns(stamp, ARRIVAL, STAMP_SOURCE_HEADER, 0.5) == (stamp, None)
    assert sample_time_ns(ARRIVAL + 500_000_000, ARRIVAL, STAMP_SOURCE_HEADER, 0.5) == (
        ARRIVAL + 500_000_000, None)


def test_arrival_when_chosen_unset_or_implausible():
    assert sample_time_ns(ARRIVAL - 1, ARRIVAL, STAMP_SOURCE_ARRIVAL, 0.5) == (ARRIVAL, None)
    assert sample_time_ns(0, ARRIVAL, STAMP_SOURCE_HEADER, 0.5) == (ARRIVAL, REASON_NO_STAMP)
    t_ns, reason = sample_time_ns(ARRIVAL - 2_000_000_000, ARRIVAL, STAMP_SOURCE_HEADER, 0.5)
    assert t_ns == ARRIVAL and '-2 s from the clock' in reason and 'max_stamp_offset_s' in reason


@pytest.mark.parametrize('source', [STAMP_SOURCE_HEADER, STAMP_SOURCE_ARRIVAL])
def test_array_form_is_the_scalar_rule(source):
    rng = np.random.default_rng(3)
    arrival = ARRIVAL + rng.integers(0, 10**9, 500)
    header = arrival + rng.integers(-800_000_000, 800_000_000, 500)
    header[::7] = 0
    times, used = sample_times_ns(header, arrival, source, 0.5)
    scalar = [sample_time_ns(int(h), int(a), source, 0.5) for h, a in zip(header, arrival)]
    assert times.tolist() == [t for t, _ in scalar]
    assert used.tolist() == [source == STAMP_SOURCE_HEADER and reason is None
                             for _, reason in scalar]
    assert 0 < used.sum() < used.size or source == STAMP_SOURCE_ARRIVAL
