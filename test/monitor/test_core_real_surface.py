"""MonitorCore over the real response surface of the bundled gear pair."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import (
    MonitorCore, STATE_BEYOND_RANGE, STATE_CRITICAL_BAND, STATE_LIGHT_LOAD, STATE_OK,
    STATE_OUT_OF_RANGE)
from hypoid_testing.kv_config import KV_ON
from hypoid_testing.real_surface import dangerous_critical, loading
import pytest

pytestmark = pytest.mark.unit

RATE_HZ = 500.0


def test_kv_and_forces_equal_the_surface(real_surface):
    _, surface = real_surface
    core = MonitorCore(surface, MonitorConfig())
    t = 0.0
    for speed in (0.0, 50.0, 330.0, 412.0, 700.0, -300.0):
        for torque in (30.0, 250.0, -120.0):
            t += 0.002
            core.on_torque(t, torque)
            core.on_speed(t, speed)
            out = core.step(t)
            ref = surface.query(speed, torque)
            assert ref.ok
            assert out.kv == ref.kv and out.peak_force_n == ref.peak_force_n
            assert out.pinion_force_n == tuple(ref.pinion_force_n)
            assert dict(core.values(t))['flank'] == ref.flank


def _ramp(surface, cfg, torque, start=360.0, stop=470.0):
    """``start`` -> ``stop`` rad/s at 20 rad/s^2 and constant ``torque``; the core's outputs."""
    core = MonitorCore(surface, cfg)
    outs = []
    for k in range(int((stop - start) / 20.0 * RATE_HZ) + 1):
        t = k / RATE_HZ
        core.on_torque(t, torque)
        core.on_speed(t, start + 20.0 * t)
        outs.append(core.step(t))
    return outs


def test_ramp_through_a_real_critical_speed(real_surface):
    _, surface = real_surface
    cfg = MonitorConfig(**KV_ON).with_values(trend_horizon_s=0.0, raise_dwell_s=0.05,
                                             clear_dwell_s=0.3)
    (crit,) = dangerous_critical(surface, cfg.kv_warn, 360.0, 470.0, 'drive')
    # The band of this mode, from its own damping ratio.
    half = crit.damping_ratio * crit.speed_rad_s
    # At 10 N*m on its flank the surface predicts K_v above kv_warn at this critical speed.
    torque = loading(crit, 10.0)
    assert surface.query(crit.speed_rad_s, torque).kv >= cfg.kv_warn
    outs = _ramp(surface, cfg, torque)
    band = [o for o in outs if STATE_CRITICAL_BAND in o.state]
    assert band
    assert crit.speed_rad_s - half <= band[0].speed_rad_s <= crit.speed_rad_s - half + 2.0
    assert band[-1].speed_rad_s >= crit.speed_rad_s + cfg.band_clear_zeta_multiple * half
    assert STATE_CRITICAL_BAND not in outs[-1].state
    raised = next(o.warning for o in band if o.warning is not None)
    assert f'harmonic {crit.harmonic}' in raised.message
    assert crit.mode_label in raised.message


def test_band_is_judged_at_the_current_torque(real_surface):
    """The same band at 100 N*m, where the predicted K_v stays below kv_warn: no WARN."""
    _, surface = real_surface
    cfg = MonitorConfig(**KV_ON).with_values(trend_horizon_s=0.0, raise_dwell_s=0.05,
                                             clear_dwell_s=0.3)
    (crit,) = dangerous_critical(surface, cfg.kv_warn, 360.0, 470.0, 'drive')
    assert surface.query(crit.speed_rad_s, loading(crit, 100.0)).kv < cfg.kv_warn
    outs = _ramp(surface, cfg, loading(crit, 100.0))
    assert all(o.state == (STATE_OK,) for o in outs)


def test_the_other_flanks_band_raises_nothing(real_surface):
    """Only the loaded flank's modes count: a band dangerous on coast only is silent on drive."""
    _, surface = real_surface
    # By the nominal peaks: by the P95 the drive twin is dangerous too.
    cfg = MonitorConfig(**KV_ON).with_values(trend_horizon_s=0.0, raise_dwell_s=0.05,
                                             clear_dwell_s=0.3, band_statistic='nominal')
    (crit,) = dangerous_critical(surface, cfg.kv_warn, 300.0, 370.0)
    assert crit.flank == 'coast'
    # The drive flank's critical of the same mode and harmonic is not dangerous.
    (twin,) = [c for c in surface.critical_speeds if c.flank == 'drive'
               and (c.mode_index, c.harmonic) == (crit.mode_index, crit.harmonic)]
    assert abs(twin.speed_rad_s / crit.speed_rad_s - 1.0) < crit.damping_ratio
    assert twin.kv_peak < cfg.kv_warn
    start, stop = crit.speed_rad_s * 0.85, crit.speed_rad_s * 1.15
    coast = _ramp(surface, cfg, loading(crit, 10.0), start, stop)
    assert any(STATE_CRITICAL_BAND in o.state for o in coast)
    drive = _ramp(surface, cfg, -loading(crit, 10.0), start, stop)
    assert all(STATE_CRITICAL_BAND not in o.state for o in drive)


def test_band_statistic_p95_raises_a_band_the_nominal_does_not(real_surface):
    """A band below kv_warn by its nominal peak but above by its P95 (theory 14.5)."""
    _, surface = real_surface
    # Judged by K_v (off by default): the P95 statistic at work on the K_v criterion.
    nominal = MonitorConfig(**KV_ON).with_values(trend_horizon_s=0.0, raise_dwell_s=0.05,
                                                 clear_dwell_s=0.3, band_statistic='nominal')
    p95 = nominal.with_values(band_statistic='p95')
    assert MonitorConfig().band_statistic == 'p95'
    by_p95 = dangerous_critical(surface, p95.kv_warn, 300.0, 370.0, 'drive', 'p95')
    assert not dangerous_critical(surface, p95.kv_warn, 300.0, 370.0, 'drive')
    (crit,) = by_p95
    # A torque node at which the surface predicts K_v below kv_warn there, its P95 above.
    torques = [loading(crit, t) for t in surface.tables[crit.flank].torques_n_m[1:]]
    torque = next(t for t in torques
                  if surface.query(crit.speed_rad_s, t).kv < p95.kv_warn
                  <= surface.query(crit.speed_rad_s, t).kv_p95)
    start, stop = crit.speed_rad_s * 0.9, crit.speed_rad_s * 1.1
    assert any(STATE_CRITICAL_BAND in o.state for o in _ramp(surface, p95, torque, start, stop))
    assert all(STATE_CRITICAL_BAND not in o.state
               for o in _ramp(surface, nominal, torque, start, stop))


def test_diagnostics_show_the_p95_beside_the_nominal(real_surface):
    _, surface = real_surface
    core = MonitorCore(surface, MonitorConfig())
    core.on_torque(0.0, 100.0)
    core.on_speed(0.0, 837.8)
    core.step(0.0)
    values = dict(core.values(0.0))
    sample = surface.query(837.8, 100.0)
    assert sample.kv_p95 > sample.kv
    assert values['K_v P95 [-]'] == f'{sample.kv_p95:.6g}'
    assert values['peak mesh force P95 [N]'] == f'{sample.peak_force_p95_n:.6g}'
    nearest = surface.nearest_critical(837.8)
    assert values['nearest critical K_v peak P95 [-]'] == f'{nearest.kv_peak_p95:.6g}'


def test_standstill_light_load_and_beyond_range(real_surface):
    _, surface = real_surface
    core = MonitorCore(surface, MonitorConfig())
    core.on_torque(0.0, 0.0)
    core.on_speed(0.0, 0.0)
    out = core.step(0.0)
    # At standstill nothing rattles: no WARN, but K_v is not defined without load.
    assert out.state == (STATE_OK,) and out.kv is None
    assert math.isfinite(out.peak_force_n)
    turning = MonitorCore(surface, MonitorConfig().with_values(light_load_dwell_s=0.0))
    turning.on_torque(0.0, 0.0)
    turning.on_speed(0.0, 300.0)
    out = turning.step(0.0)
    assert STATE_LIGHT_LOAD in out.state and out.kv is None
    core.on_torque(0.01, 100.0)
    core.on_speed(0.01, surface.speed_range_rad_s[1] * 1.1)
    out = core.step(0.01)
    assert out.level == Level.WARN and out.state == (STATE_OUT_OF_RANGE,)
    # A torque beyond the range at a speed inside it: the bound, published and flagged.
    torque = surface.torque_range_n_m[0] * 1.1
    core.on_torque(0.02, torque)
    core.on_speed(0.02, 300.0)
    out = core.step(0.02)
    assert out.level == Level.WARN and out.state == (STATE_BEYOND_RANGE,)
    assert out.kv == surface.query(300.0, torque).kv and out.kv >= 1.0
    assert out.peak_force_n == surface.query(300.0, torque).peak_force_n


@pytest.mark.parametrize('torque', [5e-310, -5e-310, 1e-12, 0.0])
def test_margins_at_a_vanishing_torque_are_not_reported(real_surface, torque):
    from hypoid_ros.common.paths import share_path
    # At a subnormal torque F_bar is 1e-306 N: the contact margin in per cent of it and the
    # separation ratio F_bar / (F_bar - F_min) (1e-310) mean nothing; the sample is light
    # load and says so (8017 rpm is in the mesh mode's band: its band alert stands).
    from hypoid_ros.monitor.tooth_safety import ToothSafety
    _, surface = real_surface
    safety = ToothSafety.from_file(share_path('config', 'rating', 'gear_pair_rating.yaml'))
    core = MonitorCore(surface, MonitorConfig(), safety)
    speed = 8017.0 * math.pi / 30.0
    for k in range(20):
        core.on_joint_state(0.01 * k, speed, torque)
        core.step(0.01 * k)
    report = core.diagnostics(0.2)
    values = dict(report.values)
    assert report.level != Level.ERROR, report.message
    assert values['light load'] == 'true'
    assert values['contact margin [%]'] == 'n/a'
    for key, value in values.items():
        if 'margin' in key:
            assert value not in ('inf', '-inf', 'nan'), (key, value)
    margin = values['governing margin [-]']
    assert margin == 'n/a' or float(margin) > 1e-3, (values['governing criterion'], margin)


def test_a_sample_where_two_steady_motions_coexist_is_judged_on_the_larger_and_says_so(
        real_surface):
    """
    Coast, 8134 rpm, 3.93 N*m: a rattle beside the periodic orbit (theory 12.4).

    The core publishes the surface's peak force there, the larger motion's (about three
    times the orbit's 542 N), and /diagnostics says that two steady motions coexist; at a
    torque where contact holds it says they do not.
    """
    _, surface = real_surface
    speed = -8134.0 * math.pi / 30.0
    for torque, two in ((-3.93, 'true'), (-100.0, 'false')):
        core = MonitorCore(surface, MonitorConfig())
        core.on_torque(0.0, torque)
        core.on_speed(0.0, speed)
        out = core.step(0.0)
        sample = surface.query(speed, torque)
        assert sample.two_motions == (two == 'true')
        assert out.peak_force_n == sample.peak_force_n
        assert dict(core.values(0.0))['two steady motions'] == two
    assert surface.query(speed, -3.93).peak_force_n > 1400.0
