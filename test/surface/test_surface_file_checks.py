"""A surface file is checked on load even when its checksum matches (theory 12.3)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json

from hypoid_ros.surface import store
import numpy as np
import pytest

pytestmark = pytest.mark.unit


@pytest.fixture
def write(write_parts):
    """Save a surface file from parts (test/surface/conftest.py)."""
    return write_parts


def refused(path):
    with pytest.raises(store.SurfaceError) as info:
        store.load_surface(path)
    message = str(info.value)
    assert str(path) in message and '\n' not in message
    return message


def test_valid_parts_load(parts, write, tmp_path):
    header, arrays = parts
    surface = store.load_surface(write(tmp_path / 'ok.npz', header, arrays))
    assert np.array_equal(surface.speeds_rad_s, arrays['speeds_rad_s'])


def test_decreasing_speed_axis_with_matching_checksum(parts, write, tmp_path):
    header, arrays = parts
    bad = dict(arrays, speeds_rad_s=arrays['speeds_rad_s'][::-1].copy())
    assert 'speeds_rad_s is not strictly increasing' in refused(
        write(tmp_path / 'speeds.npz', header, bad))


def test_repeated_torque_node(parts, write, tmp_path):
    header, arrays = parts
    torques = arrays['drive_torques_n_m'].copy()
    torques[2] = torques[1]
    bad = dict(arrays, drive_torques_n_m=torques)
    assert 'drive_torques_n_m is not strictly increasing' in refused(
        write(tmp_path / 'torques.npz', header, bad))


def test_non_finite_force(parts, write, tmp_path):
    header, arrays = parts
    forces = arrays['coast_force_min_n'].copy()
    forces[3, 4] = np.nan
    message = refused(write(tmp_path / 'nan.npz', header, dict(arrays, coast_force_min_n=forces)))
    assert 'coast_force_min_n holds a non-finite value' in message and '(3, 4)' in message


def test_table_shape_mismatch(parts, write, tmp_path):
    header, arrays = parts
    bad = dict(arrays, drive_force_max_n=arrays['drive_force_max_n'][:, :-1].copy())
    assert 'drive_force_max_n has shape' in refused(write(tmp_path / 'shape.npz', header, bad))


def test_bounds_out_of_order(parts, write, tmp_path):
    header, arrays = parts
    bounds = arrays['coast_force_max_bounds_n'].copy()
    bounds[0, 5, 6] = bounds[1, 5, 6] + 1.0
    message = refused(write(tmp_path / 'order.npz', header,
                            dict(arrays, coast_force_max_bounds_n=bounds)))
    assert 'coast_force_max_bounds_n has percentiles out of order' in message
    assert '(5, 6)' in message


def test_bounds_shape_and_share(parts, write, tmp_path):
    header, arrays = parts
    bad = dict(arrays, drive_force_max_bounds_n=arrays['drive_force_max_bounds_n'][:2].copy())
    assert 'drive_force_max_bounds_n has shape' in refused(
        write(tmp_path / 'bounds.npz', header, bad))
    share = arrays['drive_bound_separating'].copy()
    share[1, 1] = 1.5
    assert 'drive_bound_separating holds a share outside [0, 1]' in refused(
        write(tmp_path / 'share.npz', header, dict(arrays, drive_bound_separating=share)))


def test_text_array(parts, write, tmp_path):
    header, arrays = parts
    bad = dict(arrays, speeds_rad_s=np.array(['a', 'b']))
    assert 'speeds_rad_s holds' in refused(write(tmp_path / 'text.npz', header, bad, False))


@pytest.mark.parametrize('field', ['zeta', 'pinion_teeth', 'flanks', 'critical_speeds',
                                   'metadata', 'array_sha256'])
def test_missing_header_field_is_named(parts, write, tmp_path, field):
    header, arrays = parts
    bad = {k: v for k, v in header.items() if k != field}
    if field == 'array_sha256':
        # A header checksum over the header without it: the field check finds it missing.
        bad['header_sha256'] = store._header_digest(bad)
    path = write(tmp_path / 'header.npz', bad, arrays, fix_checksum=(field != 'array_sha256'))
    assert 'header lacks field ' + field in refused(path)


def test_missing_flank_field_is_named(parts, write, tmp_path):
    header, arrays = parts
    flanks = json.loads(json.dumps(header['flanks']))
    del flanks['coast']['floor_force_n']
    path = write(tmp_path / 'flank.npz', dict(header, flanks=flanks), arrays)
    assert 'flanks.coast lacks field floor_force_n' in refused(path)


@pytest.mark.parametrize('header', [[1, 2, 3], 'text', 7])
def test_non_object_header(parts, write, tmp_path, header):
    _, arrays = parts
    assert 'header is a JSON' in refused(write(tmp_path / 'list.npz', header, arrays))


def test_npy_renamed_npz(tmp_path):
    path = tmp_path / 'array.npz'
    with open(path, 'wb') as stream:
        np.save(stream, np.arange(5.0))
    assert 'single numpy array' in refused(path)


def test_missing_stiffness_factors_are_refused(parts, write, tmp_path):
    """Format version 3 carries the stiffness factors of the bound beyond the range (12.5)."""
    header, arrays = parts
    bad = {k: v for k, v in arrays.items() if k != 'coast_stiffness_factor_max'}
    assert 'lacks arrays coast_stiffness_factor_max' in refused(
        write(tmp_path / 'factors.npz', header, bad, fix_checksum=False))


def test_non_positive_stiffness_factor_is_refused(parts, write, tmp_path):
    header, arrays = parts
    low = arrays['drive_stiffness_factor_min'].copy()
    low[5] = 0.0
    message = refused(write(tmp_path / 'low.npz', header,
                            dict(arrays, drive_stiffness_factor_min=low)))
    assert 'drive_stiffness_factor_min = 0.0' in message and 'index 5' in message
    high = arrays['drive_stiffness_factor_max'].copy()
    high[7] = arrays['drive_stiffness_factor_min'][7] * 0.5
    message = refused(write(tmp_path / 'high.npz', header,
                            dict(arrays, drive_stiffness_factor_max=high)))
    assert 'expected 0 < min <= max' in message and 'index 7' in message


def test_stiffness_factor_of_the_wrong_shape_is_refused(parts, write, tmp_path):
    header, arrays = parts
    bad = dict(arrays, coast_stiffness_factor_min=arrays['coast_stiffness_factor_min'][:-1])
    assert 'coast_stiffness_factor_min has shape' in refused(
        write(tmp_path / 'shape.npz', header, bad))
