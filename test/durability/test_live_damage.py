"""
The node's live accumulation (LiveDamage fed MonitorCore outputs) against the offline pass.

The monitor core is stepped sample by sample as the node steps it, every output goes to
LiveDamage as the node hands it over, and the blocks are flushed at random ticks; the sums
must equal ``durability``'s single pass over ``analyze``'s arrays. Persistence: restore,
corrupt files set aside and reported, failing saves reported and retried; the damage rate
against the damage added over the window.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import concurrent.futures
import functools
import math
import os

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.common.levels import Level
from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.bands import band_per_sample
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.durability.live import LiveDamage, QUANTITIES, SECONDS_PER_HOUR
from hypoid_ros.durability.state import state_path
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
from hypoid_testing import durability_writer as writer
from hypoid_testing.env import REPO_ROOT
from mcap_ros2.reader import read_ros2_messages
import numpy as np
import pytest

pytestmark = pytest.mark.unit

ASSET = 'truck_7/rear'


def _joint_samples(name):
    """Return the bag's speed and torque as joint states: (times, speeds, torques)."""
    speeds, torques = {}, {}
    for message in read_ros2_messages(str(REPO_ROOT / 'bags' / f'{name}.mcap'),
                                      topics=['/pinion_speed', '/pinion_torque']):
        target = speeds if message.channel.topic == '/pinion_speed' else torques
        target[message.log_time_ns] = message.ros_msg.data
    times = sorted(speeds)
    return (np.array(times, dtype=np.float64) * 1e-9, np.array([speeds[t] for t in times]),
            np.array([torques[t] for t in times]))


def _live(model, surface, path, save_period_s=1.0, rate_window_s=10.0, background=False):
    return LiveDamage(model, DurabilityConfig(), surface, path, ASSET, save_period_s,
                      rate_window_s, background)


def _offline(model, surface, config, t, w, q):
    result = analyze_samples(surface, config, speed_times=t, speeds=w, torque_times=t,
                             torques=q, joint_state=True)
    band, _ = band_per_sample(surface, result.speed_rad_s)
    acc = Accumulator(model, DurabilityConfig())
    acc.update(result.t_s, result.speed_rad_s, result.torque_n_m, result.peak_force_n, band)
    return acc


def _assert_same(live, offline, rel=1e-9):
    for dynamic in (True, False):
        got, want = live.damage(dynamic), offline.damage(dynamic)
        for mode in MODE_NAMES:
            assert want[mode] > 0.0
            assert got[mode] == pytest.approx(want[mode], rel=rel), mode
    for b, dyn in offline.band_damage_dynamic.items():
        np.testing.assert_allclose(live.band_damage_dynamic[b], dyn, rtol=rel)
    np.testing.assert_allclose(live.ldd_time_s, offline.ldd_time_s, rtol=rel, atol=1e-12)
    np.testing.assert_allclose(live.rainflow.cycles(), offline.rainflow.cycles(), atol=1e-9)
    assert live.totals == pytest.approx(offline.totals, rel=rel)


@pytest.mark.parametrize('bag', ['resonance_dwell', 'runup'])
def test_core_outputs_in_random_blocks_equal_the_offline_pass(model, surface, tmp_path, bag):
    t, w, q = _joint_samples(bag)
    # Invalid and missing samples too: the node hands them over as the core returns them.
    w = w.copy()
    w[len(w) // 3] = math.nan
    q = q.copy()
    q[len(q) // 2] = 1e9          # beyond the sensor limit
    config = MonitorConfig()
    core = MonitorCore(surface, config)
    live = _live(model, surface, str(tmp_path / 'state.json'))
    rng = np.random.default_rng(11)
    ticks = set(rng.choice(np.arange(len(t)), len(t) // 50, replace=False).tolist())
    for k in range(len(t)):
        core.on_joint_state(float(t[k]), float(w[k]), float(q[k]))
        out = core.step(float(t[k]))
        live.add(out.t_s, out.speed_rad_s, out.torque_n_m, out.peak_force_n)
        if k in ticks:
            live.tick(float(t[k]))
    live.finish(float(t[-1]))
    offline = _offline(model, surface, config, t, w, q)
    assert live.accumulator.totals['samples'] == len(t)
    assert offline.totals['invalid_s'] > 0.0
    _assert_same(live.accumulator, offline)
    assert live.saves > 1
    # The published vector: rows QUANTITIES, columns MODE_NAMES.
    vector = np.reshape(live.vector(), (len(QUANTITIES), len(MODE_NAMES)))
    np.testing.assert_allclose(vector[0], list(offline.damage().values()), rtol=1e-9)
    np.testing.assert_allclose(vector[1], list(offline.damage(False).values()), rtol=1e-9)


def test_state_restores_and_continues_as_one_run(model, surface, tmp_path):
    path = state_path(str(tmp_path), ASSET)
    t, w, q, f = writer.stream(model, 0, 3000)
    first = _live(model, surface, path)
    assert first.restore.status == 'new'
    for k in range(2000):
        first.add(t[k], w[k], q[k], f[k])
    first.finish(t[1999])
    second = _live(model, surface, path)
    assert second.restore.status == 'restored'
    level, message, _ = second.report()
    assert level == Level.OK and 'restored' in message
    for k in range(2000, 3000):
        second.add(t[k], w[k], q[k], f[k])
    second.flush()
    band, _ = band_per_sample(surface, w)
    whole = Accumulator(model, DurabilityConfig())
    whole.update(t, w, q, f, band)
    _assert_same(second.accumulator, whole)


def test_corrupt_state_is_set_aside_and_reported_for_the_run(model, surface, tmp_path):
    path = state_path(str(tmp_path), ASSET)
    live = _live(model, surface, path)
    live.add(0.0, 300.0, 100.0, 3000.0)
    live.add(0.01, 300.0, 100.0, 3000.0)
    live.finish(0.01)
    with open(path, 'r+', encoding='utf-8') as stream:
        text = stream.read()
        stream.seek(0)
        stream.write(text.replace('"samples', '"sampleZ', 1))
    again = _live(model, surface, path)
    assert again.restore.status == 'corrupt'
    assert again.restore.moved_to == path + '.corrupt-1'
    assert os.path.exists(again.restore.moved_to)
    assert again.accumulator.totals['samples'] == 0
    again.tick(1.0)
    level, message, values = again.report()
    assert level == Level.WARN and 'checksum mismatch' in message and 'corrupt-1' in message
    assert dict(values)['state at start'] == 'corrupt'
    # Still WARN after later saves: the sums of this run are not the asset's whole life.
    again.tick(5.0)
    assert again.report()[0] == Level.WARN and os.path.exists(path)


def test_failing_saves_are_errors_and_retried(model, surface, tmp_path):
    blocker = tmp_path / 'blocked'
    blocker.write_text('a file where the state directory should be')
    live = _live(model, surface, state_path(str(blocker), ASSET))
    assert not live.tick(0.0)
    level, message, values = live.report()
    assert level == Level.ERROR and 'state not saved' in message
    assert dict(values)['save error'] != 'none'
    # Retried at the next tick, not only after the save period.
    blocker.unlink()
    assert live.tick(0.1)
    assert live.report()[0] == Level.OK and live.saves == 1


def test_background_saves_hold_the_state_when_due_and_report_their_errors(
        model, surface, tmp_path):
    """As the node saves: on a thread of their own, the outcome at the next tick."""
    blocker = tmp_path / 'blocked'
    blocker.write_text('a file where the state directory should be')
    path = state_path(str(blocker), ASSET)
    live = _live(model, surface, path, save_period_s=100.0, background=True)
    t, w, q, f = writer.stream(model, 0, 600)
    for k in range(300):
        live.add(t[k], w[k], q[k], f[k])
    assert live.tick(t[299])                     # started; it fails on the thread
    live.wait_saved()
    assert live.report()[0] == Level.ERROR and live.saves == 0
    blocker.unlink()
    assert live.tick(t[299])                     # a failed save is retried at the next tick
    for k in range(300, 600):
        live.add(t[k], w[k], q[k], f[k])
    live.wait_saved()
    assert not live.tick(t[599])                 # not due again within the period
    assert live.report()[0] == Level.OK and live.saves == 1
    # The file holds the state of when the save was due, not of when it was written.
    assert _restored_samples(path) == 300
    # finish waits for the thread and saves everything.
    assert live.finish(t[599])
    assert live.saves == 2 and _restored_samples(path) == 600


class _SlowDisk:
    """A writer of the saves whose writes end only when someone waits for them."""

    def submit(self, fn, *args):
        return _WriteInFlight(fn, args)

    def shutdown(self, wait=True):
        pass


class _WriteInFlight(concurrent.futures.Future):
    def __init__(self, fn, args):
        super().__init__()
        self._write = functools.partial(fn, *args)

    def exception(self, timeout=None):
        if not self.done():
            self.set_result(self._write())
        return super().exception(timeout)


def test_a_save_due_while_the_last_write_is_in_flight_waits_for_it(model, surface, tmp_path):
    """A disk slower than the save period delays the next save, never skips it."""
    path = str(tmp_path / 'state.json')
    live = _live(model, surface, path, save_period_s=1.0, background=True)
    live._writer = _SlowDisk()
    t, w, q, f = writer.stream(model, 0, 400)
    assert t[399] - t[199] >= 1.0
    for k in range(200):
        live.add(t[k], w[k], q[k], f[k])
    assert live.tick(t[199])                     # started; still being written
    for k in range(200, 400):
        live.add(t[k], w[k], q[k], f[k])
    assert live.tick(t[399])                     # due: waits for the first write, saves
    assert live.saves == 1
    live.wait_saved()
    assert live.saves == 2 and _restored_samples(path) == 400


def _restored_samples(path):
    from hypoid_ros.durability.state import restore_state
    acc = Accumulator(writer.bundled_model(), DurabilityConfig())
    assert restore_state(path, ASSET, check=acc.load_dict).status == 'restored'
    return acc.totals['samples']


def test_damage_rate_is_the_damage_added_over_the_window(model, surface, tmp_path):
    live = _live(model, surface, str(tmp_path / 'state.json'), rate_window_s=10.0)
    dt = 0.01
    n = 3000
    t = np.arange(n) * dt
    # Constant load for 20 s, then 10 s at rest (no damage).
    torque = np.where(t < 20.0, 150.0, 0.0)
    damage_at, rate_at = {}, {}
    for k in range(n):
        live.add(t[k], 300.0, torque[k], 1.2 * abs(torque[k]) * model.tangential_per_torque
                 / model.tangential_per_normal)
        if k % 10 == 0:
            live.tick(t[k])
            damage_at[k], rate_at[k] = live.totals(), live.rate_per_hour()
    # After 15 s: the damage of the 10 s before, per hour.
    k15, k5 = 1500, 500
    want = (damage_at[k15] - damage_at[k5]) * SECONDS_PER_HOUR / (t[k15] - t[k5])
    assert np.all(want > 0.0)
    np.testing.assert_allclose(rate_at[k15], want, rtol=1e-12)
    # The constant load's own damage per hour: per second of it, times 3600.
    per_s = damage_at[1000] - damage_at[900]
    np.testing.assert_allclose(want, per_s * SECONDS_PER_HOUR, rtol=1e-9)
    # Before the window is full: over the time since the start.
    np.testing.assert_allclose(rate_at[300], damage_at[300] * SECONDS_PER_HOUR / t[300],
                               rtol=1e-12)
    # 10 s after the load stopped the window holds no damage.
    live.tick(t[-1] + 1.0)
    assert np.all(live.rate_per_hour() == 0.0)
    # A clock that goes back (a replay restarted) starts the window again.
    live.tick(0.5)
    assert np.all(live.rate_per_hour() == 0.0)
