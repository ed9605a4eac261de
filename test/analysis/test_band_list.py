"""
The summary's critical bands: starred where the bag's torques breach them, ranked by margin.

Two passes through the main resonance of the bundled pair at constant torque: at 100 N*m
(the run-up's load) no band is dangerous for the bag, at 510 N*m (full load near top speed,
below the load whose static stress breaches S_H's WARN threshold) the main resonance is, by
its contact safety at the P95 peak force, and its margin is
S_H / s_h_warn at that torque computed directly from the surface and the tooth safety. The
printed list holds at most 15 bands unless all are asked for. The headline K_v is at a
torque above separation.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.analysis.summary import format_summary, LISTED_BANDS, summarize
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.conditions import BAND_P95
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.tooth_safety import load_tooth_safety
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _pass(surface, safety, torque, rpm=(7000.0, 9000.0), seconds=60.0):
    t = np.arange(0.0, seconds, 0.02)
    speed = (rpm[0] + (rpm[1] - rpm[0]) * t / seconds) * RPM_TO_RAD_S
    config = MonitorConfig()
    result = analyze_samples(surface, config, t, speed, t - 1e-3, np.full(t.size, torque),
                             safety=safety)
    return summarize(result, surface, config, safety), config


@pytest.fixture(scope='module')
def safety(example_surface):
    return load_tooth_safety('', example_surface)


def _main(summary, surface):
    """Return the main resonance the pass crosses: the drive flank's band near 8000 rpm."""
    main = min((c for c in surface.critical_speeds if c.flank in (None, 'drive')),
               key=lambda c: abs(c.speed_rad_s - 8000.0 * RPM_TO_RAD_S))
    return next(b for b in summary.bands if b.speed_rad_s == main.speed_rad_s), main


def test_the_load_decides_whether_the_main_resonance_is_dangerous(example_surface, safety):
    light, config = _pass(example_surface, safety, 100.0)
    assert not any(b.dangerous for b in light.bands)
    full, config = _pass(example_surface, safety, 510.0)
    band, main = _main(full, example_surface)
    assert band.dangerous and band.margin < 1.0 and band.seconds > 1.0
    assert band.margin_torque_n_m == pytest.approx(510.0)
    # The margin by hand: S_H at the P95 peak force at the critical speed, over s_h_warn.
    sample = example_surface.query(main.speed_rad_s, 510.0)
    assert config.band_statistic == BAND_P95
    s_h = safety.safety(sample.peak_force_p95_n, main.speed_rad_s)[0]
    assert band.margin == pytest.approx(min(s_h / config.s_h_warn,
                                            config.kv_warn / sample.kv_p95
                                            if config.kv_warn > 0.0 else np.inf), rel=1e-9)
    text = format_summary(full)
    first = text.splitlines()[2]
    assert first.lstrip().startswith('*') and f'{main.speed_rad_s:9.2f} rad/s' in first


def test_at_most_fifteen_bands_unless_all(example_surface, safety):
    summary, _ = _pass(example_surface, safety, 510.0, rpm=(0.0, 10000.0), seconds=200.0)
    visited = [b for b in summary.bands if b.seconds > 0.0]
    assert len(visited) > LISTED_BANDS
    listed = [line for line in format_summary(summary).splitlines() if ' rpm  mode ' in line]
    assert len(listed) == LISTED_BANDS
    every = [line for line in format_summary(summary, all_bands=True).splitlines()
             if ' rpm  mode ' in line]
    assert len(every) == len(summary.bands)
    margins = [b.margin for b in summary.bands if b.dangerous]
    assert margins and max(margins) < 1.0


def test_headline_kv_is_above_separation(example_surface, safety):
    t = np.arange(0.0, 20.0, 0.02)
    # Below the separation torque (above the light-load torque, where K_v is defined; at
    # 3000 rpm the teeth stay in contact there), then loaded: the K_v of small forces is
    # reported apart.
    torque = np.where(t < 10.0, 10.0, 300.0)
    speed = np.full(t.size, 3000.0 * RPM_TO_RAD_S)
    config = MonitorConfig()
    result = analyze_samples(example_surface, config, t, speed, t - 1e-3, torque,
                             safety=safety)
    summary = summarize(result, example_surface, config, safety)
    assert summary.kv_max[3] == 300.0
    assert summary.kv_max_light[3] == 10.0 and summary.kv_max_light[0] > summary.kv_max[0]
