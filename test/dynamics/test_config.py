"""Gear pair file: loading, SI conversion and validation errors (theory section 2)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
import math

from hypoid_ros.dynamics import config as cfg
import pytest
import yaml

pytestmark = pytest.mark.unit


@pytest.fixture(scope='module')
def raw():
    with open(cfg.default_config_path(), encoding='utf-8') as stream:
        return yaml.safe_load(stream)


def _load(data):
    return cfg.gear_pair_from_dict(data, source='test.yaml')


def test_default_file_loads_article_values(raw):
    pair = cfg.load_gear_pair()
    assert pair.pinion.teeth == raw['pinion']['teeth']
    assert pair.gear.teeth == raw['gear']['teeth']
    assert pair.pinion.mean_radius_m == pytest.approx(raw['pinion']['pitch_diameter_mm'] / 2e3)
    assert pair.gear.spiral_angle_rad == pytest.approx(
        math.radians(raw['gear']['spiral_angle_deg']))
    assert pair.offset_m == pytest.approx(raw['pair']['offset_mm'] * 1e-3)
    assert pair.mesh_stiffness_n_per_m == raw['pair']['mesh_stiffness_N_per_m']
    assert pair.excitation.te_amplitude_m[0] == pytest.approx(
        raw['assumed']['excitation']['transmission_error_um'][0] * 1e-6)
    assert pair.excitation.harmonics == len(pair.excitation.te_amplitude_m)
    # Every assumed value is listed as an assumption, nothing from the article is.
    fields = {a.field for a in pair.assumptions}
    assert 'assumed.pinion.bearing_span_mm' in fields
    assert 'assumed.excitation.transmission_error_um' in fields
    assert all(f.startswith('assumed.') for f in fields)


def test_config_is_frozen():
    pair = cfg.load_gear_pair()
    with pytest.raises(AttributeError):
        pair.pinion.mass_kg = 1.0


@pytest.mark.parametrize('path, value, field, accepted', [
    (('pinion', 'mass_kg'), -2.5, 'pinion.mass_kg', '[0.001, 100000.0] kg'),
    (('gear', 'pressure_angle_deg'), 45.0, 'gear.pressure_angle_deg', '(0.0, 45.0)'),
    (('pinion', 'pressure_angle_deg'), 0.0, 'pinion.pressure_angle_deg', '(0.0, 45.0)'),
    (('pinion', 'teeth'), 4, 'pinion.teeth', '[5, 200]'),
    (('pinion', 'teeth'), 10.5, 'pinion.teeth', 'integer'),
    (('assumed', 'excitation', 'harmonics'), 11, 'assumed.excitation.harmonics', '[1, 10]'),
    (('pair', 'mesh_stiffness_N_per_m'), '5.0e8', 'pair.mesh_stiffness_N_per_m',
     '5.0e+8'),
    (('pair', 'damping_ratio'), 1.5, 'pair.damping_ratio', '[0.0, 1.0)'),
    (('gear', 'polar_inertia_kg_m2'), True, 'gear.polar_inertia_kg_m2', 'a number'),
    (('options', 'dof_model'), '12dof', 'options.dof_model', '14dof'),
    (('pair', 'shaft_angle_deg'), 85.0, 'pair.shaft_angle_deg', '90.0'),
    (('pair', 'offset_mm'), 200.0, 'pair.offset_mm', 'gear mean radius'),
    (('assumed', 'pinion', 'bearing_span_mm'), 0.0, 'assumed.pinion.bearing_span_mm',
     '0.0'),
])
def test_invalid_value_names_field_value_and_range(raw, path, value, field, accepted):
    data = copy.deepcopy(raw)
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(cfg.ConfigError) as info:
        _load(data)
    error = info.value
    assert isinstance(error, ValueError)
    assert error.field == field
    assert error.value == value or error.value == pytest.approx(value)
    message = str(error)
    assert field in message and repr(error.value) in message and accepted in message


def test_missing_field_is_named(raw):
    data = copy.deepcopy(raw)
    del data['gear']['mass_kg']
    with pytest.raises(cfg.ConfigError) as info:
        _load(data)
    assert info.value.field == 'gear.mass_kg'
    assert 'missing' in str(info.value)


def test_unknown_field_is_rejected(raw):
    data = copy.deepcopy(raw)
    data['pinion']['mas_kg'] = 2.5
    with pytest.raises(cfg.ConfigError) as info:
        _load(data)
    assert info.value.field == 'pinion.mas_kg'


def test_harmonic_list_length_must_match(raw):
    data = copy.deepcopy(raw)
    data['assumed']['excitation']['harmonics'] = 3
    with pytest.raises(cfg.ConfigError) as info:
        _load(data)
    assert info.value.field == 'assumed.excitation.transmission_error_um'
    assert 'list of 3 numbers' in str(info.value)


def test_bad_list_item_is_named(raw):
    data = copy.deepcopy(raw)
    data['assumed']['excitation']['transmission_error_um'][2] = -1.0
    with pytest.raises(cfg.ConfigError) as info:
        _load(data)
    assert info.value.field == 'assumed.excitation.transmission_error_um[2]'


def test_root_cone_above_face_cone_is_rejected(raw):
    data = copy.deepcopy(raw)
    data['gear']['root_cone_angle_deg'] = 72.0
    with pytest.raises(cfg.ConfigError) as info:
        _load(data)
    assert info.value.field == 'gear.root_cone_angle_deg'


def test_not_a_mapping(tmp_path):
    path = tmp_path / 'list.yaml'
    path.write_text('- 1\n- 2\n')
    with pytest.raises(cfg.ConfigError) as info:
        cfg.load_gear_pair(path)
    assert str(path) in str(info.value)


def test_invalid_yaml(tmp_path):
    path = tmp_path / 'broken.yaml'
    path.write_text('pinion: [1, 2\n')
    with pytest.raises(cfg.ConfigError) as info:
        cfg.load_gear_pair(path)
    assert 'valid YAML' in str(info.value)
