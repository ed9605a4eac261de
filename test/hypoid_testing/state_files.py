"""Damage state files for the tests of their faults: a real state, a checked restore, text."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

from hypoid_ros.durability.accumulator import Accumulator, MAX_BANDS
from hypoid_ros.durability.config import DurabilityConfig
from hypoid_ros.durability.state import restore_state, state_path
from hypoid_testing import durability_writer as writer

ASSET = 'truck_9/rear'


def saved_state(model, folder):
    """Return (path, payload) of a real state of ASSET in ``folder`` after 200 samples."""
    acc = Accumulator(model, DurabilityConfig())
    acc.update(*writer.stream(model, 0, 200))
    return state_path(str(folder), ASSET), acc.to_dict()


def restore_checked(model, path, band_count=MAX_BANDS):
    """Restore ASSET's state at ``path`` with the accumulator's check (band_count bands)."""
    acc = Accumulator(model, DurabilityConfig())
    return restore_state(path, ASSET,
                         check=lambda state: acc.load_dict(state, band_count=band_count))


def write_text(path, text):
    """Write ``text`` at ``path``, making its folder."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(text)


def saved_samples(folder, asset):
    """Return the sample count of ``asset``'s saved state in ``folder`` (it must restore)."""
    acc = Accumulator(writer.bundled_model(), DurabilityConfig())
    result = restore_state(state_path(str(folder), asset), asset, check=acc.load_dict)
    assert result.status == 'restored', result.message
    return acc.totals['samples']
