"""US06 through the bundled road-load model: inside the surface, and an overload beyond it."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.analysis.drive_cycle import load_drive_cycle, pinion_load, sample_times
from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.analysis.summary import format_summary, summarize
from hypoid_ros.common.levels import Level
from hypoid_ros.common.paths import share_path
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore, STATE_BEYOND_RANGE, STATE_OUT_OF_RANGE
import numpy as np
import pytest

pytestmark = pytest.mark.unit

RATE_HZ = 100
# SHA-256 of bags/drive_cycles/us06.csv (source and checks: bags/README.md).
US06_SHA256 = 'c8f0beb1fadace09a8fdfc176848e55ddd15ee1d8bd087523a7b6f7f8117a32e'
# A synthetic overload: the cycle's torque doubled, up to 1147 N*m drive, 697 N*m coast.
OVERLOAD = 2.0


@pytest.fixture(scope='module')
def us06():
    cycle = load_drive_cycle(share_path('bags', 'drive_cycles', 'us06.csv'), US06_SHA256)
    # As published: 600 s, 80.3 mph at most.
    assert cycle.time_s[-1] == 600.0
    assert cycle.speed_kmh.max() == pytest.approx(80.3 * 1.609344, abs=1e-6)
    return pinion_load(cycle, sample_times(float(cycle.time_s[-1]), RATE_HZ))


def _analyze(surface, load, torque):
    return analyze_samples(surface, MonitorConfig(), load.time_s, load.pinion_speed_rad_s,
                           load.time_s, torque, joint_state=True)


def test_us06_stays_inside_the_default_range(real_surface, us06):
    surface = real_surface[1]
    torque = us06.pinion_torque_n_m
    # The cycle's extremes (bags/README.md): -348.7 .. 573.5 N*m, up to 460 rad/s.
    assert torque.min() == pytest.approx(-348.68, abs=0.01)
    assert torque.max() == pytest.approx(573.50, abs=0.01)
    lo, hi = surface.torque_range_n_m
    assert lo < torque.min() and torque.max() < hi
    result = _analyze(surface, us06, torque)
    assert len(result) == torque.size == 60001
    assert int(result.has_state(STATE_OUT_OF_RANGE).sum()) == 0
    assert int(result.has_state(STATE_BEYOND_RANGE).sum()) == 0
    summary = summarize(result, surface, MonitorConfig())
    assert (summary.out_of_range_samples, summary.beyond_range_samples) == (0, 0)
    moving = (us06.pinion_speed_rad_s > 0.0) & (np.abs(torque) > 20.0)
    assert np.isfinite(result.kv[moving]).all()


def test_overload_beyond_the_range_publishes_flagged_bounds(real_surface, us06):
    surface = real_surface[1]
    torque = OVERLOAD * us06.pinion_torque_n_m
    lo, hi = surface.torque_range_n_m
    beyond = (torque > hi) | (torque < lo)
    assert beyond.sum() > 100
    result = _analyze(surface, us06, torque)
    flagged = result.has_state(STATE_BEYOND_RANGE)
    assert np.array_equal(flagged, beyond)
    assert int(result.has_state(STATE_OUT_OF_RANGE).sum()) == 0
    assert (result.level[flagged] >= int(Level.WARN)).all()
    # Every flagged sample has a K_v and a peak force: the bounds, never NaN.
    assert np.isfinite(result.kv[flagged]).all()
    assert np.isfinite(result.peak_force_n[flagged]).all()
    bounds = surface.query_arrays(us06.pinion_speed_rad_s[flagged], torque[flagged])
    assert np.array_equal(result.kv[flagged], bounds.kv)
    assert np.array_equal(result.peak_force_n[flagged], bounds.peak_force_n)
    assert (bounds.kv >= 1.0).all()
    summary = summarize(result, surface, MonitorConfig())
    assert summary.beyond_range_samples == int(beyond.sum())
    assert summary.out_of_range_samples == 0
    assert f'bounds): {int(beyond.sum())}' in format_summary(summary)


def test_overload_live_core_equals_analyze(real_surface, us06):
    """The core stepped per sample (as the node does) gives what analyze gives."""
    surface = real_surface[1]
    peak = int(np.argmax(us06.pinion_torque_n_m))
    window = slice(peak - 5 * RATE_HZ, peak + 5 * RATE_HZ)
    t = us06.time_s[window]
    speed = us06.pinion_speed_rad_s[window]
    torque = OVERLOAD * us06.pinion_torque_n_m[window]
    result = analyze_samples(surface, MonitorConfig(), t, speed, t, torque, joint_state=True)
    core = MonitorCore(surface, MonitorConfig())
    warnings = []
    for k in range(t.size):
        core.on_joint_state(float(t[k]), float(speed[k]), float(torque[k]))
        out = core.step(float(t[k]))
        assert (int(out.level), out.state) == (int(result.level[k]), result.state(k))
        kv = math.nan if out.kv is None else out.kv
        assert kv == result.kv[k] or (math.isnan(kv) and math.isnan(result.kv[k]))
        if out.warning is not None:
            warnings.append(out.warning)
    assert warnings == result.warnings
    raised = [w for w in warnings if STATE_BEYOND_RANGE in w.state]
    assert raised and all(w.level == Level.WARN for w in raised)
    message = raised[0].message
    assert 'beyond the torque range' in message and 'N*m' in message
    assert '{:.4g}..{:.4g} N*m'.format(*surface.torque_range_n_m) in message
    values = dict(raised[0].values)
    assert values['surface status'] == 'beyond_range_bound'
    assert values['values are bounds'] == 'true'
