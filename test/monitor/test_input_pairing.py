"""Input pairing: ages, validation, rpm conversion."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.input_pairing import (
    InputPairing, PAIR_INVALID, PAIR_NO_INPUT, PAIR_OK, PAIR_STALE, PAIR_UNPAIRED)
import pytest

pytestmark = pytest.mark.unit


def make(**kw):
    return InputPairing(MonitorConfig().with_values(**kw))


def test_pairs_latest_samples():
    p = make()
    assert p.pair(0.0).status == PAIR_NO_INPUT
    p.on_torque(0.0, 100.0)
    assert p.pair(0.0).status == PAIR_NO_INPUT
    p.on_speed(0.01, 50.0)
    p.on_torque(0.011, 120.0)
    pair = p.pair(0.011)
    assert (pair.status, pair.speed_rad_s, pair.torque_n_m) == (PAIR_OK, 50.0, 120.0)


def test_rpm_converted_to_rad_s():
    p = make(speed_unit='rpm')
    p.on_speed(0.0, 600.0)
    p.on_torque(0.0, 10.0)
    assert p.pair(0.0).speed_rad_s == pytest.approx(600.0 * 2.0 * math.pi / 60.0)


def test_pairing_age_and_timeout():
    p = make(max_pairing_age_s=0.05, input_timeout_s=0.5)
    p.on_torque(0.0, 100.0)
    p.on_speed(0.2, 50.0)
    assert p.pair(0.2).status == PAIR_UNPAIRED
    p.on_torque(0.21, 100.0)
    assert p.pair(0.21).status == PAIR_OK
    pair = p.pair(0.75)
    assert pair.status == PAIR_STALE
    assert 'speed' in pair.reason


@pytest.mark.parametrize('value,word', [
    (float('nan'), 'NaN'), (float('inf'), 'infinite'), (-float('inf'), 'infinite'),
    (5000.0, 'sensor limit'), (None, 'missing'), ('abc', 'NaN')])
def test_invalid_speed_reported_and_replaces_last_valid(value, word):
    p = make(speed_limit_rad_s=2000.0)
    p.on_speed(0.0, 50.0)
    p.on_torque(0.0, 10.0)
    assert p.on_speed(0.001, value) is False
    pair = p.pair(0.001)
    assert pair.status == PAIR_INVALID
    assert word in pair.reason
    assert pair.speed_rad_s is None
    assert p.speed.invalid_count == 1
    assert p.on_speed(0.002, 60.0) is True
    assert p.pair(0.002).speed_rad_s == 60.0


def test_torque_limit():
    p = make(torque_limit_n_m=100.0)
    p.on_speed(0.0, 50.0)
    assert p.on_torque(0.0, -100.0) is True
    assert p.on_torque(0.0, -100.5) is False
    assert 'torque' in p.pair(0.0).reason
