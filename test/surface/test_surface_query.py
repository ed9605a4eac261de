# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Surface queries: scalar and array agree, edge cases have defined answers, never NaN."""

import math

from hypoid_ros.surface.sample import (
    FLANK_COAST, FLANK_DRIVE, FLANK_NONE, STATUS_INVALID, STATUS_OK, STATUS_OUT_OF_RANGE)
from hypoid_ros.surface.table import FLANK_OF_CODE, STATUS_OF_CODE
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _numbers(sample):
    return (sample.kv, sample.peak_force_n, sample.min_force_n, sample.static_force_n,
            sample.mesh_frequency_hz) + tuple(sample.pinion_force_n)


def test_scalar_query_equals_array_query(example_surface):
    rng = np.random.default_rng(7)
    speeds = rng.uniform(-1100.0, 1100.0, 2000)
    torques = rng.uniform(-300.0, 550.0, 2000)
    speeds[:5] = [0.0, 0.0, 0.0, 500.0, -500.0]
    torques[:5] = [0.0, 10.0, -10.0, 0.0, 0.0]
    result = example_surface.query_arrays(speeds, torques)
    for k in range(len(speeds)):
        sample = example_surface.query(speeds[k], torques[k])
        assert sample.status == STATUS_OF_CODE[result.status[k]]
        assert sample.flank == FLANK_OF_CODE[result.flank[k]]
        assert sample.kv == pytest.approx(result.kv[k], rel=1e-12, abs=1e-12)
        assert sample.min_force_n == pytest.approx(result.min_force_n[k], rel=1e-12,
                                                   abs=1e-9)
        assert sample.light_load == bool(result.light_load[k])
        assert sample.contact_loss == bool(result.contact_loss[k])
        nearest = sample.nearest_critical
        index = result.nearest_critical[k]
        assert nearest == (example_surface.critical_speeds[index] if index >= 0 else None)


def test_flank_follows_sign_of_torque_relative_to_speed(example_surface):
    assert example_surface.query(300.0, 100.0).flank == FLANK_DRIVE
    assert example_surface.query(-300.0, -100.0).flank == FLANK_DRIVE
    assert example_surface.query(300.0, -100.0).flank == FLANK_COAST
    assert example_surface.query(-300.0, 100.0).flank == FLANK_COAST
    assert example_surface.query(0.0, -100.0).flank == FLANK_COAST
    assert example_surface.query(300.0, 0.0).flank == FLANK_NONE
    # Reverse running on the drive flank is the same physics as forward running.
    assert example_surface.query(-300.0, -100.0).kv == example_surface.query(300.0, 100.0).kv


def test_invalid_and_out_of_range_inputs(example_surface):
    top = example_surface.speed_range_rad_s[1]
    lo, hi = example_surface.torque_range_n_m
    for speed, torque in ((math.nan, 1.0), (1.0, math.nan), (math.inf, 1.0),
                          (1.0, -math.inf)):
        sample = example_surface.query(speed, torque)
        assert sample.status == STATUS_INVALID and not sample.ok
        assert all(v == 0.0 for v in _numbers(sample))
    for speed, torque in ((top * 1.001, 100.0), (-top * 1.001, 100.0), (100.0, hi + 1.0),
                          (100.0, lo - 1.0)):
        sample = example_surface.query(speed, torque)
        assert sample.status == STATUS_OUT_OF_RANGE
        assert all(v == 0.0 for v in _numbers(sample))
        assert sample.nearest_critical is not None
    assert example_surface.query(top, hi).status == STATUS_OK
    assert example_surface.query(-top, lo).status == STATUS_OK


def test_light_load_is_defined_and_flagged(example_surface):
    floor = example_surface.tables['drive'].floor_force_n
    sample = example_surface.query(550.0, 0.0)
    assert sample.ok and sample.light_load
    assert math.isfinite(sample.kv) and sample.kv > 1.0
    assert sample.kv == pytest.approx(sample.peak_force_n / floor)
    loaded = example_surface.query(550.0, 100.0)
    assert not loaded.light_load
    assert loaded.kv == pytest.approx(loaded.peak_force_n / loaded.static_force_n)


def test_low_speed_limit_and_mesh_frequency(example_surface):
    sample = example_surface.query(0.0, 100.0)
    assert sample.kv == pytest.approx(1.0, abs=1e-9)
    assert sample.peak_force_n == pytest.approx(sample.static_force_n, rel=1e-9)
    sample = example_surface.query(100.0, 100.0)
    assert sample.mesh_frequency_hz == pytest.approx(10 * 100.0 / (2 * math.pi))


def test_no_nan_anywhere(example_surface):
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.normal(0, 1e3, 4000), rng.normal(0, 1e6, 1000),
                             [0.0, -0.0, 1e308, -1e308, 5e-324, math.nan, math.inf]])
    speeds = rng.permutation(np.resize(values, 5000))
    torques = rng.permutation(np.resize(values, 5000))
    result = example_surface.query_arrays(speeds, torques)
    for name in ('kv', 'peak_force_n', 'min_force_n', 'static_force_n', 'mesh_frequency_hz'):
        assert np.isfinite(getattr(result, name)).all(), name
    for speed, torque in zip(speeds[:500], torques[:500]):
        assert all(math.isfinite(v) for v in _numbers(example_surface.query(speed, torque)))


def test_critical_speeds_carry_band_peaks(example_surface):
    crit = example_surface.critical_speeds
    assert crit and all(a.speed_rad_s <= b.speed_rad_s for a, b in zip(crit, crit[1:]))
    for c in crit:
        assert 1 <= c.harmonic <= 10 and c.kv_peak >= 1.0 and c.mode_label
        s = example_surface.query(c.speed_rad_s, 100.0)
        assert s.kv <= c.kv_peak + 1e-9
