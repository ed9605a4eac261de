"""Surface test fixtures; the surface itself is the session's one build (test/conftest.py)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json

from hypoid_ros.common.paths import share_path
from hypoid_ros.surface import store
from hypoid_ros.surface.options import load_surface_options
import numpy as np
import pytest


@pytest.fixture(scope='session')
def surface_options():
    return load_surface_options(share_path('config', 'surface.yaml'))


@pytest.fixture(scope='module')
def parts(coarse_surface, tmp_path_factory):
    """Header (dict) and arrays of a valid saved surface."""
    path = tmp_path_factory.mktemp('surface') / 'surface.npz'
    store.save_surface(coarse_surface, path)
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files if name != 'header'}
        header = json.loads(str(archive['header']))
    return header, arrays


def _write_parts(path, header, arrays, fix_checksum=True):
    """
    Save a surface file from parts; by default with checksums matching them.

    The array checksum is set first: the header's covers it.
    """
    if fix_checksum and isinstance(header, dict):
        header = dict(header, array_sha256=store._array_digest(arrays))
        header['header_sha256'] = store._header_digest(header)
    np.savez(path, header=np.array(json.dumps(header)), **arrays)
    return path


@pytest.fixture(scope='session')
def write_parts():
    """Return ``write(path, header, arrays, fix_checksum=True)``: save a file from parts."""
    return _write_parts
