"""
Order tracking against analytic references: amplitudes, noise, aliasing, resolution, smearing.

The synthetic run-ups (conftest.py) carry orders of known amplitude on a shaft angle known
in closed form; the tracker sees only the stamped blocks and the speed samples.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.vibration import order_spectrum as osp
from hypoid_ros.vibration.records import VibrationBlock
from hypoid_ros.vibration.settings import TrackingSettings
from hypoid_ros.vibration.tracking import OrderTracker, track_orders, UNOBSERVABLE
import numpy as np
import pytest
from scipy import ndimage

pytestmark = pytest.mark.unit

# Mesh harmonics of the 10-tooth pinion and their first sidebands, complex amplitudes.
COMPONENTS = {10: 1.0, 20: 0.6j, 30: -0.4, 9: 0.2, 11: 0.2 - 0.1j, 19: 0.15, 21: 0.15j,
              29: 0.1, 31: 0.1}


def _track(recording, settings=None):
    return track_orders(recording.blocks, recording.speed_t_ns, recording.speed_rpm,
                        recording.torque_n_m, settings)


def _amplitudes(out):
    return np.array([item.amplitude for item in out]), out[0].orders


def test_orders_of_a_noise_free_runup_are_exact(synthetic):
    out = _track(synthetic.make_runup(COMPONENTS, duration=4.0))
    amplitude, orders = _amplitudes(out)
    assert len(out) > 30
    truth = np.array([abs(COMPONENTS.get(int(q), 0.0)) for q in orders])
    # The method's own error (filter ripple 1e-4, spline interpolation): far below 0.5 %.
    assert np.abs(amplitude - truth).max() < 2e-4
    assert all(item.flank == 'drive' for item in out)


def test_amplitude_error_at_20_db_snr_is_the_noise_alone(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=10.0, snr_db=20.0, seed=7)
    settings = TrackingSettings()
    out = _track(rec, settings)
    amplitude, orders = _amplitudes(out)
    speed = np.array([abs(item.speed_rpm) for item in out])
    # White noise of one-sided density sigma^2 / (fs / 2) puts E|n|^2 = 2 PSD ENBW df into
    # an amplitude-scaled bin df = n / (60 R) wide (Hann ENBW 1.5); the in-phase half of it
    # is the amplitude's error.
    psd = rec.noise_sigma ** 2 / (0.5 * 20000.0)
    bin_hz = speed / 60.0 / settings.revolutions_per_block
    predicted = np.sqrt(2.0 * psd * 1.5 * bin_hz / 2.0)
    for j, order in enumerate(orders):
        c = abs(COMPONENTS.get(int(order), 0.0))
        if not c:
            continue
        error = amplitude[:, j] - c
        z = error / predicted
        assert 0.8 < z.std() < 1.2, (order, z.std())
        assert abs(z.mean()) < 3.5 / np.sqrt(len(z)), (order, z.mean())
    mesh = amplitude[:, list(orders).index(10.0)]
    assert np.sqrt(np.mean((mesh - 1.0) ** 2)) < 0.005


def test_a_component_above_the_angle_domain_nyquist_is_suppressed_not_folded(synthetic):
    # At 2000 rpm and 50 kHz, order 236 (7.9 kHz) is within the input's band but above the
    # angle-domain Nyquist order 128; unfiltered it folds onto order 256 - 236 = 20.
    rec = synthetic.make_runup({10: 1.0, 236: 1.0}, n0=2000.0, n1=2100.0, duration=2.0,
                               rate=50000.0, block=500)
    out = _track(rec)
    amplitude, orders = _amplitudes(out)
    j20 = list(orders).index(20.0)
    assert np.abs(amplitude[:, j20]).max() < 1e-3  # the 80 dB stopband: below 1e-4 x 10
    assert np.abs(amplitude[:, list(orders).index(10.0)] - 1.0).max() < 2e-4
    # The same resampling without the anti-alias filter shows the fold the filter prevents.
    samples = np.concatenate([b.samples for b in rec.blocks])
    revolutions = rec.n0 * np.arange(samples.size) / 50000.0 / 60.0
    revolutions += rec.alpha * (np.arange(samples.size) / 50000.0) ** 2 / 120.0
    grid = np.arange(2560) / 256.0 + 10.0
    positions = np.interp(grid, revolutions, np.arange(samples.size))
    raw = ndimage.map_coordinates(samples, positions[None, :], order=3)
    folded = osp.order_spectrum(raw, TrackingSettings())[200]
    assert folded > 0.5


def test_order_resolution_is_one_over_the_revolutions_per_block(synthetic):
    # R = 10: bins 0.1 order apart. An on-bin order 0.1 away leaks exactly half its
    # amplitude into the next Hann bin; 0.2 away (two bins) nothing.
    settings = TrackingSettings()
    base = synthetic.make_runup({10: 1.0}, duration=2.0)
    near = synthetic.make_runup({10.1: 1.0}, duration=2.0)
    apart = synthetic.make_runup({10: 1.0, 10.2: 1.0, 9.8: 1.0}, duration=2.0)
    j = list(settings.orders).index(10.0)
    a_near = _amplitudes(_track(near))[0][:, j]
    a_apart = _amplitudes(_track(apart))[0][:, j]
    a_base = _amplitudes(_track(base))[0][:, j]
    assert settings.order_resolution == 0.1
    assert np.abs(a_near - 0.5).max() < 2e-4
    assert np.abs(a_apart - a_base).max() < 2e-4


def test_speed_and_its_smearing_per_block(synthetic):
    rec = synthetic.make_runup({10: 1.0}, n0=4500.0, n1=9500.0, duration=4.0)
    settings = TrackingSettings()
    for item in _track(rec, settings):
        # Speed linear in time: the block's mean speed is the speed at its middle, and it
        # spans alpha x (block duration 60 R / n).
        mid = rec.speed_at(item.t_ns)
        assert item.speed_rpm == pytest.approx(mid, rel=1e-6)
        spread = rec.alpha * 60.0 * settings.revolutions_per_block / item.speed_rpm
        assert item.speed_spread_rpm == pytest.approx(spread, rel=1e-3)


def test_imu_orders_above_its_band_are_unobservable(synthetic):
    # An IMU at 2 kHz, one sample per message: trusted band 0.8 x 1 kHz = 800 Hz. At
    # 4500 rpm order 10 is 750 Hz, order 20 1500 Hz.
    rec = synthetic.make_runup({10: 1.0, 20: 0.5}, n0=4500.0, n1=4600.0, duration=2.0,
                               rate=2000.0, block=1)
    tracker = OrderTracker()
    out = []
    for t, n, q in zip(rec.speed_t_ns.tolist(), rec.speed_rpm.tolist(),
                       rec.torque_n_m.tolist()):
        tracker.add_speed(t, n, q)
        while rec.blocks and rec.blocks[0].stamp_ns <= t:
            out += tracker.add_block(rec.blocks.pop(0))
    out += tracker.flush()
    assert len(out) > 5
    orders = list(out[0].orders)
    for item in out:
        assert item.observable[orders.index(10.0)]
        assert item.amplitude[orders.index(10.0)] == pytest.approx(1.0, abs=2e-3)
        assert not item.observable[orders.index(20.0)]
        assert np.isnan(item.amplitude[orders.index(20.0)])
    assert tracker.state.condition == UNOBSERVABLE and '800 Hz' in tracker.state.message


def test_single_blocks_of_one_sample_give_the_same_orders(synthetic):
    rec = synthetic.make_runup(COMPONENTS, duration=1.5, snr_db=20.0)
    samples = np.concatenate([b.samples for b in rec.blocks])
    singles = [VibrationBlock(synthetic.EPOCH_NS + int(round(i * 1e9 / 20000.0)), 20000.0,
                              samples[i:i + 1]) for i in range(samples.size)]
    ref = _track(rec)
    one = track_orders(singles, rec.speed_t_ns, rec.speed_rpm, rec.torque_n_m)
    assert len(ref) == len(one) > 10
    for a, b in zip(ref, one):
        assert a.t_ns == b.t_ns
        np.testing.assert_allclose(a.amplitude, b.amplitude, rtol=1e-12, atol=1e-12)


def test_speed_noise_is_kept_from_walking_the_angle_away(synthetic):
    # 0.1 % random error on each 1 kHz speed sample (tacho jitter). Integrated as it is,
    # it walks the angle within a block and order 30 loses amplitude; the per-block
    # straight-line fit (the default) keeps it within 0.2 % on average, 0.7 % at worst.
    rec = synthetic.make_runup({10: 1.0, 20: 1.0, 30: 1.0}, duration=4.0)
    noisy = rec.speed_rpm * (1.0 + 1e-3 * np.random.default_rng(0).normal(
        size=rec.speed_rpm.size))
    errors = {}
    for degree in (0, 1):
        settings = TrackingSettings(speed_fit_degree=degree)
        out = track_orders(rec.blocks, rec.speed_t_ns, noisy, rec.torque_n_m, settings)
        order_30 = _amplitudes(out)[0][:, list(settings.orders).index(30.0)]
        errors[degree] = order_30 - 1.0
    assert abs(errors[1].mean()) < 0.002 and np.abs(errors[1]).max() < 0.007
    assert np.sqrt(np.mean(errors[0] ** 2)) > 2.0 * np.sqrt(np.mean(errors[1] ** 2))
