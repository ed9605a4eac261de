"""
Every header field and node array of a surface file is checked on load (theory 12.3).

Each spoiled file below carries checksums re-computed over the spoiled contents, so that
the content checks, not the checksums, must refuse it: with one line naming the file and
the field, as the loader's SurfaceError. A header edit with the old checksum fails that.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
import json
import math

from hypoid_ros.analysis.errors import AnalyzeError
from hypoid_ros.analysis.job import load_surface_for
from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics import config as dyn_config
from hypoid_ros.dynamics.critical_speed import STORED_FIELDS
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.surface import file_checks, store
from hypoid_ros.surface.location import load_configured_surface, surface_files, SurfaceLoadError
from hypoid_testing.real_surface import COARSE_OPTIONS, coarse_options
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _critical(field, value):
    def edit(header, arrays):
        header['critical_speeds'][0][field] = value
    return edit


def _flank(field, value):
    def edit(header, arrays):
        header['flanks']['drive'][field] = value
    return edit


def _metadata(value, *keys):
    def edit(header, arrays):
        target = header['metadata']
        for key in keys[:-1]:
            target = target[key]
        target[keys[-1]] = value
    return edit


def _header(field, value):
    def edit(header, arrays):
        header[field] = value
    return edit


def _node(name, index, value):
    def edit(header, arrays):
        arrays[name][index] = value
    return edit


def _short(name):
    def edit(header, arrays):
        arrays[name] = arrays[name][:-1]
    return edit


def _boundary_level_moved(header, arrays):
    levels = arrays['drive_separating_levels']
    levels[levels == 1.0] = 0.999


def _undefined_level_with_a_solver(header, arrays):
    solved = np.argwhere(arrays['coast_level_solver'] != 0)[0]
    arrays['coast_level_validity'][tuple(solved)] = 2.0  # VALID_UNDEFINED


def _lower_motion_above_the_node(header, arrays):
    node = tuple(np.argwhere(arrays['coast_level_solver'] != 0)[0])
    arrays['coast_level_two_motions'][node] = 1.0
    arrays['coast_level_lower_force_max_n'][node] = arrays['coast_level_force_max_n'][node] + 1.0


def _nested(depth):
    def edit(header, arrays):
        inner = []
        for _ in range(depth):
            inner = [inner]
        header['metadata']['notes'] = inner
    return edit


def _lower_min_above_max(prefix):
    def edit(header, arrays):
        arrays['coast_{}force_min_n'.format(prefix)][2, 3] = \
            arrays['coast_{}force_max_n'.format(prefix)][2, 3] + 1.0
    return edit


def _speeds_from_below_zero(header, arrays):
    arrays['speeds_rad_s'] = arrays['speeds_rad_s'] - 1.0


SPOILED = {
    # Critical speeds: each stored field of the build (theory 12.2).
    'string speed': (_critical('speed_rad_s', 'fast'), 'critical_speeds[0].speed_rad_s'),
    'zero speed': (_critical('speed_rad_s', 0.0), 'critical_speeds[0].speed_rad_s'),
    'string kv_peak': (_critical('kv_peak', 'high'), 'critical_speeds[0].kv_peak'),
    'kv_peak below 1': (_critical('kv_peak', 0.5), 'critical_speeds[0].kv_peak'),
    'NaN kv_peak_p95': (_critical('kv_peak_p95', math.nan), 'critical_speeds[0].kv_peak_p95'),
    'integer flank': (_critical('flank', 1), 'critical_speeds[0].flank'),
    'unknown flank': (_critical('flank', 'both'), 'critical_speeds[0].flank'),
    'null frequency': (_critical('frequency_hz', None), 'critical_speeds[0].frequency_hz'),
    'negative mode': (_critical('mode_index', -1), 'critical_speeds[0].mode_index'),
    'float harmonic': (_critical('harmonic', 2.5), 'critical_speeds[0].harmonic'),
    'zeroth harmonic': (_critical('harmonic', 0), 'critical_speeds[0].harmonic'),
    'numeric label': (_critical('mode_label', 3), 'critical_speeds[0].mode_label'),
    'overdamped mode': (_critical('damping_ratio', 1.0), 'critical_speeds[0].damping_ratio'),
    'energy share 2': (_critical('mesh_energy_fraction', 2.0),
                       'critical_speeds[0].mesh_energy_fraction'),
    # Flank constants and scalars.
    'zero g': (_flank('static_force_per_torque', 0.0), 'flanks.drive.static_force_per_torque'),
    'string floor': (_flank('floor_force_n', '200'), 'flanks.drive.floor_force_n'),
    'non-unit direction': (_flank('pinion_direction', [1.0, 1.0, 1.0]),
                           'flanks.drive.pinion_direction'),
    'zeta 1.5': (_header('zeta', 1.5), 'header field zeta'),
    'string teeth': (_header('pinion_teeth', '10'), 'header field pinion_teeth'),
    'string format version': (_header('format_version', str(store.FORMAT_VERSION)),
                              "has surface format version '{}'".format(store.FORMAT_VERSION)),
    # Metadata the package reads back.
    'string build time': (_metadata('slow', 'build_seconds'), 'metadata.build_seconds'),
    'numeric input hash': (_metadata(7, 'input_hash'), 'metadata.input_hash'),
    'list options': (_metadata([], 'options'), 'metadata.options'),
    'string levels': (_metadata('many', 'separating_error', 'drive', 'levels'),
                      'metadata.separating_error.drive.levels'),
    'unknown flank error': (_metadata({}, 'separating_error', 'left'),
                            'metadata.separating_error has unknown flank'),
    'deep header': (_nested(40), 'header nests deeper than'),
    # Node arrays of each flank (theory 12.4).
    'short separation torque': (_short('drive_separation_torque_n_m'),
                                'drive_separation_torque_n_m has shape'),
    'NaN separation torque': (_node('coast_separation_torque_n_m', 3, math.nan),
                              'coast_separation_torque_n_m holds a non-finite value'),
    'negative separation torque': (_node('drive_separation_torque_n_m', 4, -1.0),
                                   'drive_separation_torque_n_m = -1.0 N*m at index 4'),
    'validity code 3': (_node('drive_validity', (1, 2), 3.0), 'drive_validity holds code 3.0'),
    'validity code 0.5': (_node('coast_validity', (0, 1), 0.5), 'coast_validity holds code 0.5'),
    'short validity': (_short('coast_validity'), 'coast_validity has shape'),
    'impact code -1': (_node('coast_impact', (2, 2), -1.0), 'coast_impact holds code -1.0'),
    'NaN impact': (_node('drive_impact', (2, 2), math.nan), 'drive_impact holds a non-finite'),
    'separation 1.5': (_node('drive_separation_fraction', (3, 3), 1.5),
                       'drive_separation_fraction holds a share outside [0, 1]'),
    'negative separation': (_node('coast_separation_fraction', (3, 3), -0.1),
                            'coast_separation_fraction holds a share outside [0, 1]'),
    'NaN separation': (_node('drive_separation_fraction', (1, 1), math.nan),
                       'drive_separation_fraction holds a non-finite'),
    'short separation': (_short('drive_separation_fraction'),
                         'drive_separation_fraction has shape'),
    'NaN nonlinear force': (_node('drive_nonlinear_force_max_n', (1, 1), math.nan),
                            'drive_nonlinear_force_max_n holds a non-finite'),
    'short nonlinear force': (_short('coast_nonlinear_force_min_n'),
                              'coast_nonlinear_force_min_n has shape'),
    'linear min above max': (_lower_min_above_max(''),
                             'coast_force_min_n above coast_force_max_n at index (2, 3)'),
    'nonlinear min above max': (_lower_min_above_max('nonlinear_'),
                                'coast_nonlinear_force_min_n above coast_nonlinear_force_max_n'),
    'negative speeds': (_speeds_from_below_zero, 'speeds_rad_s starts at -1.0 rad/s'),
    # Separating levels (theory 12.4, format 8).
    'no boundary level': (_boundary_level_moved, 'the boundary 1 among them'),
    'levels out of order': (_node('coast_separating_levels', 0, 0.99),
                            'expected fractions of the separation torque, ascending'),
    'short level table': (_short('drive_level_force_max_n'),
                          'drive_level_force_max_n has shape'),
    'level table shape named': (_short('coast_level_validity'), '(speeds, levels)'),
    'level validity code 0': (_node('coast_level_validity', (2, 1), 0.0),
                              'coast_level_validity holds code 0.0'),
    'level impact code 5': (_node('drive_level_impact', (2, 1), 5.0),
                            'drive_level_impact holds code 5.0'),
    'level separation 2': (_node('drive_level_separation_fraction', (1, 1), 2.0),
                           'drive_level_separation_fraction holds a share outside [0, 1]'),
    'NaN level force': (_node('coast_level_force_min_n', (1, 1), math.nan),
                        'coast_level_force_min_n holds a non-finite'),
    'level min above max': (_node('drive_level_force_min_n', (1, 1), 1e9),
                            'drive_level_force_min_n above drive_level_force_max_n'),
    # The solver of record of the level nodes (theory 13.9, format 9).
    'level solver code 3': (_node('drive_level_solver', (2, 1), 3.0),
                            'drive_level_solver holds code 3.0'),
    'short level solver': (_short('coast_level_solver'), 'coast_level_solver has shape'),
    'level solver on an undefined node': (_undefined_level_with_a_solver,
                                          'disagrees with coast_level_validity'),
    # Two steady motions at a level node (theory 12.4, format 10).
    'two motions code 2': (_node('drive_level_two_motions', (2, 1), 2.0),
                           'drive_level_two_motions holds code 2.0'),
    'short two motions': (_short('coast_level_two_motions'),
                          'coast_level_two_motions has shape'),
    'NaN lower force': (_node('drive_level_lower_force_max_n', (1, 1), math.nan),
                        'drive_level_lower_force_max_n holds a non-finite'),
    'lower motion above the node': (_lower_motion_above_the_node,
                                    'coast_level_lower_force_max_n above '
                                    'coast_level_force_max_n'),
}


def _spoiled(parts, write_parts, path, edit):
    header, arrays = copy.deepcopy(parts)
    arrays = {name: np.array(values) for name, values in arrays.items()}
    edit(header, arrays)
    return write_parts(path, header, arrays)


def _refused(path, **kwargs):
    with pytest.raises(store.SurfaceError) as info:
        store.load_surface(path, **kwargs)
    message = str(info.value)
    assert message.startswith(str(path)) and '\n' not in message, message
    return message


def test_the_spoiled_parts_are_sound_before_the_edit(parts, write_parts, tmp_path):
    surface = store.load_surface(_spoiled(parts, write_parts, tmp_path / 'ok.npz',
                                          lambda header, arrays: None))
    assert surface.critical_speeds and surface.zeta == parts[0]['zeta']


@pytest.mark.parametrize('case', sorted(SPOILED))
def test_a_spoiled_field_is_refused_in_one_line_naming_it(parts, write_parts, tmp_path, case):
    edit, expected = SPOILED[case]
    message = _refused(_spoiled(parts, write_parts, tmp_path / 'spoiled.npz', edit))
    assert expected in message


def test_every_stored_critical_speed_field_has_a_check():
    assert set(file_checks.CRITICAL_SPEED_CHECKS) | {'flank'} == set(STORED_FIELDS)


def test_a_header_too_deep_to_parse_is_refused(parts, tmp_path):
    """Nesting past the parser's recursion limit: no checksum can be computed over it."""
    header, arrays = parts
    text = json.dumps(dict(header, metadata=dict(header['metadata'], notes='@')))
    text = text.replace('"@"', '[' * 100000 + ']' * 100000)
    path = tmp_path / 'deep.npz'
    np.savez(path, header=np.array(text), **arrays)
    assert 'header nests too deeply' in _refused(path)


@pytest.mark.parametrize('field,value', [('zeta', 0.03), ('pinion_teeth', 11)])
def test_a_header_edit_fails_the_header_checksum(parts, tmp_path, field, value):
    """A plausible value passes every content check: only the checksum finds the edit."""
    header, arrays = parts
    assert header[field] != value
    path = tmp_path / 'edited.npz'
    np.savez(path, header=np.array(json.dumps(dict(header, **{field: value}))), **arrays)
    assert 'its header does not match its checksum' in _refused(path)
    path = tmp_path / 'missing.npz'
    unsigned = {k: v for k, v in header.items() if k != 'header_sha256'}
    np.savez(path, header=np.array(json.dumps(unsigned)), **arrays)
    assert 'its header does not match its checksum' in _refused(path)


def test_a_spoiled_file_is_a_damaged_surface_where_it_is_loaded(parts, write_parts, tmp_path):
    """Refused by load_configured_surface (node, analyze) without a rebuild; rebuilt with one."""
    edit, expected = SPOILED['string kv_peak']
    gear_pair = share_path('config', 'gear_pair.yaml')
    options = tmp_path / 'coarse.yaml'
    options.write_text('surface:\n' + ''.join(
        '  {}: {}\n'.format(k, v) for k, v in COARSE_OPTIONS.items()))
    files = surface_files(gear_pair, str(tmp_path / 'surface.npz'), str(options))
    # The spoiled file of the configured gear pair and options: current but for the edit.
    pair = dyn_config.load_gear_pair(gear_pair)
    built = store.load_or_build(pair, files.surface_path, True, coarse_options())
    header, arrays = copy.deepcopy(parts)
    header['metadata'] = dict(header['metadata'], input_hash=built.metadata['input_hash'])
    _spoiled((header, arrays), write_parts, files.surface_path, edit)
    with pytest.raises(SurfaceLoadError) as info:
        load_configured_surface(files, allow_build=False)
    assert expected in str(info.value) and '\n' not in str(info.value)
    node = NodeConfig().with_values(gear_pair_path=gear_pair, allow_build=False,
                                    surface_path=files.surface_path,
                                    surface_options_path=files.options_path)
    with pytest.raises(AnalyzeError) as info:
        load_surface_for(node)
    assert expected in str(info.value) and '\n' not in str(info.value)
    warnings, logs = [], []
    surface = load_configured_surface(files, allow_build=True, log=logs.append,
                                      warn=warnings.append)
    assert len(warnings) == 1 and expected in warnings[0] and 'building' in warnings[0]
    assert surface.metadata['origin'] == 'built'
    assert expected in surface.metadata['rebuilt_damaged']
    assert store.load_surface(files.surface_path).critical_speeds == built.critical_speeds
