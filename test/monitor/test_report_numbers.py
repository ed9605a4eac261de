"""
The core's report taken as numbers at one time, formatted later, is that time's report.

The node's timer takes :meth:`MonitorCore.diagnostic_numbers` under its lock and its
diagnostics thread formats them while the core goes on taking samples: the text must be
what :meth:`MonitorCore.diagnostics` said at the time of the numbers, whatever the core
took after them (new samples, a state change, a reconfiguration, a reset).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore, STATE_CRITICAL_BAND, STATE_NO_INPUT
from hypoid_testing.criteria_surface import criteria_surface
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.surface_double import SdofSurface
import pytest

pytestmark = pytest.mark.unit

RATE_HZ = 200.0


def _feed(core, t0, t1, speed0, speed1, torque):
    """Feed a linear speed ramp at RATE_HZ from ``t0`` to ``t1``; return the last time."""
    n = int(round((t1 - t0) * RATE_HZ))
    for k in range(n + 1):
        t = t0 + k / RATE_HZ
        core.on_torque(t, torque)
        core.on_speed(t, speed0 + (speed1 - speed0) * k / n)
        core.step(t)
    return t1


def _later_formatted(core, t, after):
    """Return (the report at ``t``, its numbers at ``t`` formatted after ``after(core)``)."""
    report = core.diagnostics(t)
    numbers = core.diagnostic_numbers(t)
    after(core)
    return report, numbers.formatted()


def test_numbers_format_as_the_report_of_their_time_after_more_samples():
    # In the critical band at 100 rad/s, K_v warning raised; then away from it at 40 N*m.
    core = MonitorCore(SdofSurface(), MonitorConfig(**KV_ON).with_values(
        raise_dwell_s=0.0, trend_horizon_s=0.0))
    t = _feed(core, 0.0, 1.0, 99.0, 100.0, 200.0)
    report, formatted = _later_formatted(
        core, t, lambda c: _feed(c, t + 0.005, t + 2.0, 100.0, 180.0, 40.0))
    assert STATE_CRITICAL_BAND in report.state and report.level == Level.WARN
    assert formatted == report
    # The core did change: its report now is another one.
    now = core.diagnostics(t + 2.0)
    assert dict(now.values)['pinion speed [rad/s]'] != dict(report.values)[
        'pinion speed [rad/s]']
    assert dict(now.values)['samples'] != dict(report.values)['samples']


def test_numbers_with_the_rating_format_as_their_report_after_a_reset(safety):
    # The bundled rating on the criteria surface (the safety factors, the governing
    # criterion), then the core forgets everything.
    core = MonitorCore(criteria_surface(), MonitorConfig(), safety)
    t = _feed(core, 0.0, 0.5, 150.0, 160.0, 300.0)
    report, formatted = _later_formatted(core, t, lambda c: c.reset())
    values = dict(report.values)
    for key in ('S_H [-]', 'S_F1 [-]', 'S_H nominal at design life [-]',
                'S_F2 P95 at design life [-]', 'governing margin [-]'):
        assert float(values[key]) > 0.0, key
    assert formatted == report
    assert core.diagnostics(t).state == (STATE_NO_INPUT,)


def test_numbers_format_as_their_report_after_a_reconfiguration():
    core = MonitorCore(SdofSurface(), MonitorConfig(**KV_ON).with_values(raise_dwell_s=0.0))
    t = _feed(core, 0.0, 0.5, 60.0, 62.0, 200.0)
    report, formatted = _later_formatted(
        core, t, lambda c: c.configure(c.config.with_values(input_timeout_s=5.0)))
    assert formatted == report


def test_numbers_before_any_input_format_as_the_stale_report():
    core = MonitorCore(SdofSurface(), MonitorConfig())
    report, formatted = _later_formatted(
        core, 0.0, lambda c: _feed(c, 0.0, 0.2, 60.0, 60.0, 100.0))
    assert report.level == Level.STALE and report.state == (STATE_NO_INPUT,)
    assert formatted == report
