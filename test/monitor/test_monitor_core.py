"""MonitorCore over the analytic surface double: alerts, staleness, invalid input, flanks."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import random

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import (
    MonitorCore, STATE_APPROACHING, STATE_CONTACT_LOSS, STATE_CRITICAL_BAND, STATE_INVALID_INPUT,
    STATE_KV_ERROR, STATE_KV_WARN, STATE_LIGHT_LOAD, STATE_NO_INPUT, STATE_OK, STATE_OUT_OF_RANGE,
    STATE_STALE)
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.surface_double import SdofSurface
import pytest

pytestmark = pytest.mark.unit

RATE_HZ = 200.0


def make_core(**kw):
    cfg = MonitorConfig(**KV_ON).with_values(**kw)
    return MonitorCore(SdofSurface(), cfg)


def feed(core, t, speed, torque=200.0):
    core.on_torque(t, torque)
    core.on_speed(t, speed)
    return core.step(t)


def ramp(core, t0, t1, s0, s1, torque=200.0, noise=0.0, seed=0):
    """Feed a linear speed ramp at RATE_HZ; return the outputs."""
    rng = random.Random(seed)
    n = int(round((t1 - t0) * RATE_HZ))
    outs = []
    for k in range(n + 1):
        t = t0 + k / RATE_HZ
        s = s0 + (s1 - s0) * (t - t0) / (t1 - t0) + (rng.gauss(0.0, noise) if noise else 0.0)
        outs.append(feed(core, t, s, torque))
    return outs


def test_no_input_is_stale_and_no_output_without_speed():
    core = make_core()
    assert core.step(0.0) is None
    report = core.diagnostics(0.0)
    assert report.level == Level.STALE
    assert report.state == (STATE_NO_INPUT,)
    core.on_torque(0.0, 10.0)
    assert core.step(0.0) is None


def test_kv_and_forces_equal_the_surface():
    surface = SdofSurface()
    core = MonitorCore(surface, MonitorConfig())
    for k, speed in enumerate([20.0, 97.0, 100.0, 180.0, 399.0, -150.0]):
        out = feed(core, k * 0.005, speed, 300.0)
        ref = surface.query(speed, 300.0)
        assert out.kv == ref.kv
        assert out.peak_force_n == ref.peak_force_n
        assert out.pinion_force_n == ref.pinion_force_n
        assert out.publish


def test_ramp_through_critical_warns_in_band_and_clears_after():
    # 60 -> 140 rad/s in 8 s (10 rad/s^2) through the 100 rad/s critical (band 95..105).
    core = make_core(raise_dwell_s=0.1, clear_dwell_s=0.5, trend_horizon_s=0.0)
    outs = ramp(core, 0.0, 8.0, 60.0, 140.0)
    band = [o for o in outs if STATE_CRITICAL_BAND in o.state]
    assert band, 'no band warning'
    first, last = band[0], band[-1]
    # Raised after the dwell inside the set band (speed >= 95 + 0.1 s * 10 rad/s^2).
    assert 95.0 + 1.0 - 0.1 <= first.speed_rad_s <= 95.0 + 1.0 + 0.1
    assert first.level == Level.WARN
    # Cleared only after leaving the wider clear band (107.5) plus the clear dwell.
    assert 107.5 + 5.0 - 0.1 <= last.speed_rad_s <= 107.5 + 5.0 + 0.1
    assert outs[-1].level == Level.OK and outs[-1].state == (STATE_OK,)
    events = [o.warning for o in outs if o.warning is not None and not o.warning.periodic]
    levels = [e.level for e in events]
    assert levels[0] == Level.OK and Level.WARN in levels and levels[-1] == Level.OK
    assert any('mode 1 "pinion bending", harmonic 1' in e.message for e in events)


def test_kv_warn_and_band_reasons_and_diagnostic_values():
    core = make_core(raise_dwell_s=0.0, trend_horizon_s=0.0)
    ramp(core, 0.0, 1.0, 99.0, 100.0)
    report = core.diagnostics(1.0)
    assert report.level == Level.WARN
    assert STATE_KV_WARN in report.state and STATE_CRITICAL_BAND in report.state
    values = dict(report.values)
    assert float(values['K_v [-]']) == pytest.approx(SdofSurface().kv_at(100.0), rel=1e-5)
    assert float(values['nearest critical speed [rad/s]']) == 100.0
    assert values['nearest critical mode'] == '1 pinion bending'
    assert values['nearest critical harmonic'] == '1'
    assert float(values['margin to critical [rad/s]']) == pytest.approx(0.0, abs=1e-9)
    assert float(values['mesh frequency [Hz]']) == pytest.approx(
        11 * 100.0 / (2 * math.pi), rel=1e-5)
    assert float(values['speed rate [rad/s^2]']) == pytest.approx(1.0, rel=1e-3)
    for key in ('pinion speed [rad/s]', 'pinion torque [N*m]', 'peak mesh force [N]',
                'contact margin [N]', 'time to critical [s]'):
        assert key in values


def test_benign_critical_does_not_warn():
    # The 250 rad/s critical peaks below kv_warn: crossing it stays OK.
    core = make_core(raise_dwell_s=0.0, trend_horizon_s=0.0)
    outs = ramp(core, 0.0, 4.0, 220.0, 280.0)
    assert all(o.level == Level.OK for o in outs)


def test_noisy_speed_at_band_edge_does_not_chatter():
    # Hover at the set-band edge (95 rad/s) with 1 rad/s noise for 20 s.
    core = make_core(raise_dwell_s=0.2, clear_dwell_s=1.0, trend_horizon_s=0.0,
                     kv_warn=1.7, kv_warn_clear=1.6, kv_error=2.0)
    outs = ramp(core, 0.0, 20.0, 95.0, 95.0, noise=1.0, seed=7)
    changes = [o.warning for o in outs if o.warning is not None and not o.warning.periodic]
    # One start-up OK, one WARN, and nothing more while hovering.
    assert len(changes) <= 2
    raw_crossings = sum(1 for a, b in zip(outs, outs[1:])
                        if (a.speed_rad_s >= 95.0) != (b.speed_rad_s >= 95.0))
    assert raw_crossings > 100


def test_early_warning_from_speed_trend():
    # 10 rad/s^2 towards the 95..105 band: with a 2 s horizon the early warning is raised
    # about 20 rad/s before the band edge, before the band alert.
    core = make_core(trend_horizon_s=2.0, trend_window_s=0.5, raise_dwell_s=0.1)
    outs = ramp(core, 0.0, 5.0, 50.0, 100.0)
    early = next(o for o in outs if STATE_APPROACHING in o.state)
    assert early.level == Level.WARN
    assert 74.0 <= early.speed_rad_s <= 78.0
    band = next(o for o in outs if STATE_CRITICAL_BAND in o.state)
    assert band.t_s > early.t_s
    assert 'reaching the band of critical speed 100' in early.warning.message
    values = dict(early.warning.values)
    assert 1.5 <= float(values['time to dangerous band [s]']) <= 2.0


def test_steady_speed_near_band_no_early_warning():
    core = make_core(trend_horizon_s=5.0, raise_dwell_s=0.0)
    outs = ramp(core, 0.0, 3.0, 85.0, 85.0, noise=0.2)
    assert all(o.level == Level.OK for o in outs)


def test_kv_error_and_contact_loss():
    core = make_core(raise_dwell_s=0.0, clear_dwell_s=0.0, trend_horizon_s=0.0)
    outs = ramp(core, 0.0, 0.1, 400.0, 400.0)
    out = outs[-1]
    assert out.level == Level.ERROR
    assert STATE_KV_ERROR in out.state and STATE_CONTACT_LOSS in out.state
    raised = next(o.warning for o in outs if o.warning and o.warning.level == Level.ERROR)
    assert 'contact loss predicted' in raised.message
    assert 'reached kv_error 2' in raised.message
    values = dict(core.values(0.1))
    assert float(values['contact margin [N]']) < 0.0
    out = ramp(core, 0.2, 0.3, 300.0, 300.0)[-1]
    assert out.level == Level.OK


def test_stale_after_timeout_and_recovery():
    core = make_core(input_timeout_s=0.5)
    ramp(core, 0.0, 1.0, 50.0, 50.0)
    assert core.diagnostics(1.4).level == Level.OK
    event = core.tick(1.51)
    assert event is not None and event.level == Level.STALE
    report = core.diagnostics(1.6)
    assert report.level == Level.STALE and report.state == (STATE_STALE,)
    assert 'speed' in report.message
    out = feed(core, 2.0, 50.0)
    assert out.level == Level.OK and out.warning.level == Level.OK


def test_torque_stops_is_stale_even_with_speed():
    core = make_core(input_timeout_s=0.5, max_pairing_age_s=0.05)
    ramp(core, 0.0, 0.5, 50.0, 50.0)
    for k in range(1, 200):
        core.on_speed(0.5 + k * 0.005, 50.0)
        out = core.step(0.5 + k * 0.005)
        assert out.kv is None or out.t_s - 0.5 <= 0.05
    assert out.level == Level.STALE
    assert 'torque' in core.diagnostics(out.t_s).message


@pytest.mark.parametrize('bad', [float('nan'), float('inf'), -float('inf'), 1e9])
def test_invalid_speed_publishes_nothing_and_reports(bad):
    # Without dwells one invalid sample is the alert (test_misleading_states: with them).
    core = make_core(raise_dwell_s=0.0, clear_dwell_s=0.0)
    feed(core, 0.0, 50.0)
    out = feed(core, 0.005, bad)
    assert out.kv is None and out.peak_force_n is None and out.pinion_force_n is None
    assert not out.publish
    assert out.level == Level.ERROR and out.state == (STATE_INVALID_INPUT,)
    report = core.diagnostics(0.005)
    assert 'invalid input: speed' in report.message
    assert dict(report.values)['invalid speed samples'] == '1'
    for _, value in report.values:
        assert 'nan' not in value.lower()
    assert feed(core, 0.01, 50.0).level == Level.OK


@pytest.mark.parametrize('bad', [float('nan'), float('inf'), 1e12])
def test_invalid_torque_publishes_nothing(bad):
    core = make_core(raise_dwell_s=0.0, clear_dwell_s=0.0)
    out = feed(core, 0.0, 50.0, bad)
    assert out.kv is None and not out.publish
    assert out.level == Level.ERROR
    assert 'torque' in out.warning.message


def test_out_of_range_speed_warns_without_values():
    core = make_core()
    out = feed(core, 0.0, 700.0)
    assert out.level == Level.WARN and out.state == (STATE_OUT_OF_RANGE,)
    assert out.kv is None and not out.publish
    assert 'out of range' in out.warning.message
    assert '10..600 rad/s, -1000..1000 N*m' in out.warning.message
    out = feed(core, 0.005, 5.0)
    assert out.state == (STATE_OUT_OF_RANGE,)


def test_light_load_is_a_defined_state_without_kv():
    core = make_core(light_load_torque_n_m=2.0, light_load_dwell_s=0.0)
    for torque in (0.0, 1.5, -1.9):
        out = feed(core, 0.0, 100.0, torque)
        assert out.kv is None
        assert math.isfinite(out.peak_force_n)
        assert out.level == Level.WARN and STATE_LIGHT_LOAD in out.state
        assert STATE_KV_ERROR not in out.state and STATE_CONTACT_LOSS not in out.state
        assert 'rattle risk' in core.diagnostics(0.0).message


def _hold(core, t0, t1, speed, torque):
    outs = []
    for k in range(int(round((t1 - t0) * RATE_HZ))):
        outs.append(feed(core, t0 + k / RATE_HZ, speed, torque))
    return outs


def test_light_load_warns_only_when_it_lasts_while_turning():
    core = make_core(light_load_torque_n_m=2.0, light_load_dwell_s=2.0, clear_dwell_s=1.0)
    # Torque through zero for 1 s (drive to overrun): K_v undefined, but no WARN.
    outs = _hold(core, 0.0, 1.0, 50.0, 0.5)
    assert all(o.kv is None and o.level == Level.OK for o in outs)
    outs = _hold(core, 1.0, 2.0, 50.0, 200.0)
    assert all(o.kv is not None and o.level == Level.OK for o in outs)
    # A light load that lasts while turning raises WARN after the dwell, not before.
    outs = _hold(core, 2.0, 5.0, 50.0, 0.5)
    raised = [o.t_s for o in outs if STATE_LIGHT_LOAD in o.state]
    assert raised and raised[0] == pytest.approx(4.0, abs=2.0 / RATE_HZ)
    # It clears after clear_dwell_s of load.
    outs = _hold(core, 5.0, 7.0, 50.0, 200.0)
    cleared = [o.t_s for o in outs if STATE_LIGHT_LOAD not in o.state]
    assert cleared and cleared[0] == pytest.approx(6.0, abs=2.0 / RATE_HZ)


def test_no_rattle_warning_below_the_turning_speed():
    # (The test surface starts at 10 rad/s; standstill itself is checked on the real one.)
    core = make_core(light_load_dwell_s=0.0, light_load_min_speed_rad_s=30.0,
                     trend_horizon_s=0.0)
    outs = _hold(core, 0.0, 3.0, 15.0, 0.0) + _hold(core, 3.0, 4.0, 29.0, 0.0)
    assert all(o.kv is None and o.level == Level.OK for o in outs)
    out = _hold(core, 4.0, 4.1, 40.0, 0.0)[-1]
    assert STATE_LIGHT_LOAD in out.state


def test_negative_torque_coast_flank_and_reverse_speed():
    core = make_core()
    feed(core, 0.0, 50.0, -200.0)
    assert dict(core.values(0.0))['flank'] == 'coast'
    feed(core, 0.005, -50.0, -200.0)
    values = dict(core.values(0.005))
    assert values['flank'] == 'drive'
    # Bands and margins use |speed|.
    assert float(values['margin to critical [rad/s]']) == pytest.approx(-50.0)
    core = make_core(raise_dwell_s=0.0, trend_horizon_s=0.0)
    out = ramp(core, 0.0, 0.2, -100.0, -100.0, torque=-200.0)[-1]
    assert STATE_CRITICAL_BAND in out.state


def test_decimation_publishes_every_nth():
    core = make_core(decimation=5)
    outs = ramp(core, 0.0, 0.5, 50.0, 50.0)
    flags = [o.publish for o in outs]
    assert sum(flags) == math.ceil(len(outs) / 5)
    assert flags[:6] == [True, False, False, False, False, True]


def test_periodic_warning_repeats_while_active():
    core = make_core(raise_dwell_s=0.0, warning_period_s=0.5, trend_horizon_s=0.0)
    outs = ramp(core, 0.0, 2.99, 100.0, 100.0)
    periodic = [o.warning.t_s for o in outs if o.warning is not None and o.warning.periodic]
    assert len(periodic) == 5
    gaps = [b - a for a, b in zip(periodic, periodic[1:])]
    assert gaps == pytest.approx([0.5] * 4, abs=1.0 / RATE_HZ)
    # An OK state is not repeated.
    core = make_core(warning_period_s=0.5)
    outs = ramp(core, 0.0, 3.0, 50.0, 50.0)
    assert sum(o.warning is not None for o in outs) == 1


def test_rpm_input_and_joint_state():
    core = make_core(speed_unit='rpm', raise_dwell_s=0.0)
    core.on_joint_state(0.0, 100.0 * 60.0 / (2.0 * math.pi), 200.0)
    out = core.step(0.0)
    assert out.speed_rad_s == pytest.approx(100.0)
    assert out.kv == pytest.approx(SdofSurface().kv_at(100.0))
    core.on_joint_state(0.005, None, 200.0)
    out = core.step(0.005)
    assert out.level == Level.ERROR and 'speed missing' in core.diagnostics(0.005).message


def test_runtime_reconfigure_applies_thresholds():
    core = make_core(raise_dwell_s=0.0, clear_dwell_s=0.0, trend_horizon_s=0.0)
    out = ramp(core, 0.0, 0.1, 90.0, 90.0)[-1]
    assert out.level == Level.OK  # K_v(90) = 1.39 < 1.5
    core.configure(core.config.with_values(kv_warn=1.3, kv_warn_clear=1.2))
    out = ramp(core, 0.2, 0.3, 90.0, 90.0)[-1]
    assert out.level == Level.WARN and STATE_KV_WARN in out.state


def test_clock_jump_back_resets():
    core = make_core(raise_dwell_s=0.0, trend_horizon_s=0.0)
    ramp(core, 100.0, 101.0, 100.0, 100.0)
    assert core.level == Level.WARN
    out = feed(core, 0.0, 50.0)
    assert core.resets == 1
    assert out.level == Level.OK
    # A tick clock running back restarts the core too.
    core.tick(200.0)
    core.tick(10.0)
    assert core.resets == 2


def test_samples_lagging_the_tick_clock_are_no_restart():
    """Samples at their header stamps may lag the clock the ticks read (a delayed burst)."""
    core = make_core(raise_dwell_s=0.0, trend_horizon_s=0.0, input_timeout_s=5.0)
    ramp(core, 100.0, 101.0, 100.0, 100.0)
    assert core.level == Level.WARN
    core.tick(103.0)
    # The burst measured from 101.02 s arrives after the 103 s tick: no restart.
    out = ramp(core, 101.02, 101.5, 100.0, 100.0)[-1]
    assert core.resets == 0
    assert out.level == Level.WARN


def test_deterministic():
    def run():
        core = make_core()
        outs = ramp(core, 0.0, 6.0, 60.0, 420.0, noise=0.5, seed=11)
        return [(o.level, o.state, o.kv, o.publish,
                 o.warning.message if o.warning else None) for o in outs]
    assert run() == run()


def test_diagnostics_changes_no_state_and_tick_reports_the_change():
    core = make_core(input_timeout_s=0.5)
    ramp(core, 0.0, 0.5, 50.0, 50.0)
    report = core.diagnostics(2.0)
    assert report.level == Level.STALE and report.state == (STATE_STALE,)
    assert dict(report.values)['state'] == STATE_STALE
    assert core.level == Level.OK
    event = core.tick(2.0)
    assert event is not None and event.level == Level.STALE and not event.periodic
    assert core.diagnostics(2.1).level == Level.STALE
