"""
A damage state file that cannot be trusted is refused, whatever is wrong with it.

Restored garbage (a valid checksum over NaN or negative damage, a band index of 1e12), a
state file that is a folder, a list or JSON nested 100,000 deep, a corrupt file in a folder
where it cannot be moved aside: each gives a defined 'corrupt' result and a fresh start,
never an exception. Saves create their temporary exclusively (a link standing at the old
temporary name is not written through), leave none behind when they fail, and the
temporaries of killed writers are removed at the next start.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import os

from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.live import LiveDamage
from hypoid_ros.durability.state import (
    restore_state, save_state, state_path, StateLockedError)
from hypoid_testing import durability_writer as writer
from hypoid_testing.state_files import ASSET, restore_checked, saved_state, write_text
from hypoid_testing.surface_double import SdofSurface
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture()
def saved(model, tmp_path):
    """(path, payload) of a real state after 200 samples."""
    return saved_state(model, tmp_path)


def _spoiled(payload, edit):
    state = json.loads(json.dumps(payload))
    edit(state)
    return state


@pytest.mark.parametrize('edit, reason', [
    (lambda s: s['damage_dynamic'][0].__setitem__(0, float('nan')), 'damage_dynamic'),
    (lambda s: s['damage_static'][1].__setitem__(1, -1e-9), 'damage_static'),
    (lambda s: s['ldd_time_s'][0][0].__setitem__(0, float('inf')), 'ldd_time_s'),
    (lambda s: s['totals'].__setitem__('time_s', -5.0), 'totals time_s'),
    (lambda s: s['totals'].__setitem__('samples', 2.5), 'totals samples'),
    (lambda s: s['totals'].pop('gap_s'), 'totals: keys'),
    (lambda s: s['band_damage_dynamic'].__setitem__('1000000000000', [0.0] * 4), 'band'),
    (lambda s: s['band_damage_static'].__setitem__('-2', [0.0] * 4), 'band -2'),
    (lambda s: s['band_damage_dynamic'].__setitem__('0', [float('nan')] * 4), 'of band 0'),
    (lambda s: s['rainflow']['matrix'][0].__setitem__(0, -1.0), 'rainflow matrix'),
    (lambda s: s['rainflow'].__setitem__('residue', [float('nan')]), 'rainflow residue'),
    (lambda s: s.__setitem__('last', [float('nan'), 0.0, 0.0, 0.0, -1]), 'last: time'),
    (lambda s: s.__setitem__('last', [1.0, 0.0, 0.0, 0.0, 10 ** 12]), 'last: band'),
    (lambda s: s.__setitem__('totals', [1, 2]), 'totals: a list'),
])
def test_a_checksummed_state_with_impossible_values_is_refused(model, saved, edit, reason):
    path, payload = saved
    # save_state writes a valid checksum over whatever it is given.
    save_state(path, ASSET, _spoiled(payload, edit))
    result = restore_checked(model, path)
    assert result.status == 'corrupt', result.message
    assert reason in result.message
    assert result.moved_to and os.path.exists(result.moved_to) and not os.path.exists(path)


def test_the_band_bound_is_the_surfaces_number_of_critical_speeds(model, saved):
    path, payload = saved
    state = _spoiled(payload, lambda s: s['band_damage_dynamic'].__setitem__('5', [0.0] * 4))
    save_state(path, ASSET, state)
    assert restore_checked(model, path, band_count=6).status == 'restored'
    save_state(path, ASSET, state)
    result = restore_checked(model, path, band_count=5)
    assert result.status == 'corrupt' and 'band 5 outside -1 .. 4' in result.message


def test_the_unspoiled_state_restores_to_the_same_sums(model, saved):
    path, payload = saved
    save_state(path, ASSET, payload)
    acc = Accumulator(model, DurabilityConfig())
    result = restore_state(path, ASSET, check=acc.load_dict)
    assert result.status == 'restored'
    assert acc.to_dict() == payload


def _document(payload_text):
    import hashlib
    return json.dumps({'format': 'hypoid_ros.durability/1', 'asset_id': ASSET,
                       'sha256': hashlib.sha256(payload_text.encode()).hexdigest(),
                       'payload': payload_text})


@pytest.mark.parametrize('make, reason', [
    (lambda p: os.makedirs(p), 'not readable as a state file'),
    (lambda p: write_text(p, '[1, 2, 3]'), 'not a hypoid_ros.durability/1 file'),
    (lambda p: write_text(p, _document('[1, 2, 3]')), 'payload is a list'),
    (lambda p: write_text(p, '[' * 100_000 + ']' * 100_000), 'RecursionError'),
    (lambda p: write_text(p, _document('{"a":' * 100_000 + '1' + '}' * 100_000)),
     'RecursionError'),
    (lambda p: write_text(p, '\xff\xfe not text'), 'not a valid state file'),
])
def test_a_state_file_of_the_wrong_kind_is_set_aside(model, tmp_path, make, reason):
    path = state_path(str(tmp_path), ASSET)
    make(path)
    result = restore_checked(model, path)
    assert result.status == 'corrupt' and reason in result.message, result.message
    assert result.moved_to and os.path.lexists(result.moved_to)
    assert not os.path.lexists(path)
    # The next start finds no file and begins anew.
    assert restore_checked(model, path).status == 'new'


def test_a_corrupt_file_that_cannot_be_moved_gives_a_fresh_start(
        model, tmp_path, monkeypatch):
    # A read-only folder: root ignores the permission bits, so the refusal of the rename is
    # what is reproduced.
    path = state_path(str(tmp_path), ASSET)
    write_text(path, 'not json')

    def refuse(src, dst):
        raise PermissionError(13, 'Permission denied', src)

    monkeypatch.setattr(os, 'replace', refuse)
    result = restore_checked(model, path)
    assert result.status == 'corrupt' and result.moved_to is None
    assert 'could not be moved aside (Permission denied)' in result.message
    live = LiveDamage(model, DurabilityConfig(), SdofSurface(), path, ASSET,
                      save_period_s=10.0, rate_window_s=10.0)
    assert live.restore.status == 'corrupt'
    assert live.accumulator.totals['samples'] == 0
    level, message, _ = live.report()
    assert 'state file not usable' in message


def test_a_link_at_the_old_temporary_name_is_not_written_through(saved, tmp_path):
    path, payload = saved
    target = tmp_path / 'elsewhere.txt'
    target.write_text('keep me')
    os.makedirs(os.path.dirname(path), exist_ok=True)
    os.symlink(target, f'{path}.tmp-{os.getpid()}')
    save_state(path, ASSET, payload)
    assert target.read_text() == 'keep me'
    assert json.loads(open(path, encoding='utf-8').read())['asset_id'] == ASSET


def test_a_failed_save_leaves_no_temporary(saved, monkeypatch):
    path, payload = saved
    save_state(path, ASSET, payload)
    before = open(path, encoding='utf-8').read()

    def disk_full(fd):
        raise OSError(28, 'No space left on device')

    monkeypatch.setattr(os, 'fsync', disk_full)
    with pytest.raises(OSError, match='No space left'):
        save_state(path, ASSET, dict(payload, extra=1))
    monkeypatch.undo()
    folder = os.path.dirname(path)
    assert sorted(os.listdir(folder)) == [os.path.basename(path)]
    assert open(path, encoding='utf-8').read() == before


def test_a_state_over_fewer_torque_bins_continues_with_its_sums(model, tmp_path):
    # The former default torque bins ended at 400 N m: such a state is carried over to the
    # wider bins, not set aside (its damage does not depend on the bins).
    narrow = DurabilityConfig(torque_edges_n_m=tuple(float(x) for x in range(0, 401, 20)))
    old = Accumulator(model, narrow)
    old.update(*writer.stream(model, 0, 300))
    path = state_path(str(tmp_path), ASSET)
    save_state(path, ASSET, old.to_dict())
    wide = Accumulator(model, DurabilityConfig())
    result = restore_state(path, ASSET, check=wide.load_dict)
    assert result.status == 'restored', result.message
    assert wide.damage_dynamic.tolist() == old.damage_dynamic.tolist()
    assert wide.totals == old.totals
    columns = old.ldd_time_s.shape[2]
    assert wide.ldd_time_s[:, :, :columns].tolist() == old.ldd_time_s.tolist()
    assert not wide.ldd_time_s[:, :, columns:].any()
    # Bins that do not extend the state's (another spacing) still refuse it.
    save_state(path, ASSET, old.to_dict())
    other = Accumulator(model, DurabilityConfig(
        torque_edges_n_m=tuple(float(x) for x in range(0, 821, 10))))
    result = restore_state(path, ASSET, check=other.load_dict)
    assert result.status == 'corrupt' and 'another durability configuration' in result.message


def test_the_node_side_takes_the_lock_and_gives_it_up_at_finish(model, tmp_path):
    path = state_path(str(tmp_path), 'axle 1')
    first = LiveDamage(model, DurabilityConfig(), SdofSurface(), path, 'axle 1',
                       save_period_s=10.0, rate_window_s=10.0, exclusive=True)
    with pytest.raises(StateLockedError):
        LiveDamage(model, DurabilityConfig(), SdofSurface(), path, 'axle 1',
                   save_period_s=10.0, rate_window_s=10.0, exclusive=True)
    assert first.finish(1.0)
    second = LiveDamage(model, DurabilityConfig(), SdofSurface(), path, 'axle 1',
                        save_period_s=10.0, rate_window_s=10.0, exclusive=True)
    assert second.restore.status == 'restored'
    assert json.loads(open(path, encoding='utf-8').read())['asset_id'] == 'axle 1'
    second.finish(2.0)


def test_the_former_default_state_is_adopted_once_and_never_over_a_state(
        model, saved, tmp_path):
    from hypoid_ros.durability.state import adopt_state, StateLock
    _, payload = saved
    old = state_path(str(tmp_path), 'hypoid_gear_pair')
    new = state_path(str(tmp_path), 'rear/hypoid_monitor')
    save_state(old, 'hypoid_gear_pair', payload)
    # Held by a running process (here: this one's lock): left alone.
    lock = StateLock(old)
    assert adopt_state(old, 'hypoid_gear_pair', new, 'rear/hypoid_monitor') == ''
    lock.release()
    message = adopt_state(old, 'hypoid_gear_pair', new, 'rear/hypoid_monitor')
    assert "continues as 'rear/hypoid_monitor'" in message
    assert not os.path.exists(old)
    acc = Accumulator(model, DurabilityConfig())
    assert restore_state(new, 'rear/hypoid_monitor', check=acc.load_dict).status == 'restored'
    assert acc.to_dict() == payload
    # Never over an existing state, and never from a file that is not the old asset's.
    save_state(old, 'hypoid_gear_pair', payload)
    assert adopt_state(old, 'hypoid_gear_pair', new, 'rear/hypoid_monitor') == ''
    other = state_path(str(tmp_path), 'front/hypoid_monitor')
    write_text(old, 'not a state')
    assert adopt_state(old, 'hypoid_gear_pair', other, 'front/hypoid_monitor') == ''
    assert os.path.exists(old) and not os.path.exists(other)
