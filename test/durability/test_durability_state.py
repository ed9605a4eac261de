"""Persistent state: atomic save, restore, corrupt files set aside, SIGKILL of a writer."""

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
import signal
import subprocess
import sys

from hypoid_ros.durability.accumulator import Accumulator
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.damage import DamageModel
from hypoid_ros.durability.state import (
    AssetIdError, PeriodicSaver, restore_state, save_state, state_path)
from hypoid_testing import durability_writer as writer
from hypoid_testing import groups
import numpy as np
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = groups.no_dds


def _run_and_kill(path, interval_s, samples):
    """Start the writer, SIGKILL it once it printed ``samples``; return the last count."""
    proc = subprocess.Popen([sys.executable, '-m', 'hypoid_testing.durability_writer', path,
                             str(interval_s)], stdout=subprocess.PIPE, text=True,
                            env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    last = 0
    try:
        for line in proc.stdout:
            last = int(line.split()[1])
            if last >= samples:
                break
        proc.send_signal(signal.SIGKILL)
        rest = proc.communicate(timeout=60)[0]
    finally:
        if proc.poll() is None:
            proc.kill()
    for line in rest.splitlines():
        if line.startswith('at '):
            last = int(line.split()[1])
    assert proc.returncode == -signal.SIGKILL
    return last


def _fresh(model):
    return Accumulator(model, DurabilityConfig())


@pytest.mark.process
def test_sigkill_loses_at_most_one_interval_and_resumes(model, tmp_path):
    path = state_path(str(tmp_path), writer.ASSET)
    interval_s = 0.5
    per_interval = int(round(interval_s / writer.DT_S))
    last = _run_and_kill(path, interval_s, 1500)
    acc = _fresh(model)
    result = restore_state(path, writer.ASSET, check=acc.load_dict)
    assert result.status == 'restored', result.message
    acc.load_dict(result.payload)
    restored = acc.totals['samples']
    # Killed after a chunk was saved but before it was printed: one chunk ahead at most.
    assert last - per_interval - writer.CHUNK <= restored <= last + writer.CHUNK
    # Resuming from the restored state equals one uninterrupted run.
    stop = restored + 700
    acc.update(*writer.stream(model, restored, stop))
    whole = _fresh(model)
    whole.update(*writer.stream(model, 0, stop))
    assert acc.damage() == pytest.approx(whole.damage(), rel=1e-9)
    assert acc.damage(False) == pytest.approx(whole.damage(False), rel=1e-9)
    np.testing.assert_allclose(acc.ldd_revolutions, whole.ldd_revolutions, rtol=1e-9)
    np.testing.assert_allclose(acc.rainflow.cycles(), whole.rainflow.cycles(), atol=1e-9)


@pytest.mark.process
def test_sigkill_during_saves_never_leaves_a_corrupt_file(model, tmp_path):
    path = state_path(str(tmp_path), writer.ASSET)
    # Interval 0: a save after every chunk, so the kill is likely to land inside one.
    for samples in (300, 700):
        _run_and_kill(path, 0.0, samples)
        result = restore_state(path, writer.ASSET, check=_fresh(model).load_dict)
        assert result.status == 'restored', result.message


@pytest.mark.unit
def test_corrupt_files_are_set_aside_and_reported(model, tmp_path):
    acc = _fresh(model)
    acc.update(*writer.stream(model, 0, 200))
    path = state_path(str(tmp_path), 'truck_7/front')
    assert path == os.path.join(str(tmp_path), 'truck_7', 'front.durability.json')
    assert restore_state(path, 'truck_7/front').status == 'new'
    save_state(path, 'truck_7/front', acc.to_dict())
    good = open(path, encoding='utf-8').read()

    def spoil(text):
        with open(path, 'w', encoding='utf-8') as stream:
            stream.write(text)

    document = json.loads(good)
    document['payload'] = document['payload'].replace('"samples":200', '"samples":201')
    cases = [(good[:len(good) // 2], 'not a valid state file'),
             (json.dumps(document), 'checksum mismatch'),
             ('', 'not a valid state file')]
    for n, (text, reason) in enumerate(cases, start=1):
        spoil(text)
        result = restore_state(path, 'truck_7/front', check=_fresh(model).load_dict)
        assert result.status == 'corrupt' and reason in result.message
        assert result.moved_to == f'{path}.corrupt-{n}' and os.path.exists(result.moved_to)
        assert not os.path.exists(path)
    # Another asset's file, and a state accumulated over other bins.
    spoil(good)
    assert 'belongs to asset' in restore_state(path, 'truck_7/rear').message
    spoil(good)
    other = Accumulator(model, DurabilityConfig(max_gap_s=2.0))
    result = restore_state(path, 'truck_7/front', check=other.load_dict)
    assert result.status == 'corrupt' and 'configuration' in result.message
    spoil(good)
    other = Accumulator(DamageModel(model.data, 'none'), DurabilityConfig())
    result = restore_state(path, 'truck_7/front', check=other.load_dict)
    assert result.status == 'corrupt' and 'other rating data' in result.message
    spoil(good)
    restored = _fresh(model)
    result = restore_state(path, 'truck_7/front', check=restored.load_dict)
    restored.load_dict(result.payload)
    assert restored.damage() == acc.damage() and restored.totals == acc.totals


@pytest.mark.unit
def test_assets_have_their_own_files_and_saver_interval(model, tmp_path):
    a = state_path(str(tmp_path), 'v1/rear')
    b = state_path(str(tmp_path), 'v1/front')
    assert a != b
    with pytest.raises(AssetIdError, match='asset_id'):
        state_path(str(tmp_path), '')
    # Any other id names a file inside the folder, each its own: the id is kept as given,
    # the file name derived from it.
    odd = ('../x', 'v1//rear', 'v 1', '/abs', '..', '.', 'a%20b', 'a b', 'π/axle', 'a/')
    paths = [state_path(str(tmp_path), asset) for asset in odd]
    assert len(set(paths)) == len(odd)
    for path in paths:
        inside = os.path.relpath(os.path.realpath(path), os.path.realpath(tmp_path))
        assert not inside.startswith('..') and not os.path.isabs(inside), path
        assert all(part not in ('', '.', '..') for part in inside.split(os.sep)), path
    assert paths[2] == os.path.join(str(tmp_path), 'v%201.durability.json')
    assert paths[0] == os.path.join(str(tmp_path), '%2E.', 'x.durability.json')
    # The ids of the former rule keep their file names.
    assert state_path(str(tmp_path), 'truck_0042/rear.v2') == os.path.join(
        str(tmp_path), 'truck_0042', 'rear.v2.durability.json')
    saves = []
    saver = PeriodicSaver(a, 'v1/rear', lambda: saves.append(1) or {'n': len(saves)}, 2.0)
    done = [saver.maybe_save(t) for t in (0.0, 1.0, 1.9, 2.0, 3.9, 4.1)]
    assert done == [True, False, False, True, False, True]
    assert restore_state(a, 'v1/rear').payload == {'n': 3}
    assert restore_state(b, 'v1/front').status == 'new'
