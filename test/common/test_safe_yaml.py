"""Bounded YAML loading and bounded error quoting, for every configuration reader."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.messages import one_line, quote
from hypoid_ros.dynamics import config as dyn_config
from hypoid_ros.monitor.config import ConfigError as MonitorConfigError, MonitorConfig
from hypoid_ros.rating.data import load_rating_data, RatingDataError
from hypoid_ros.surface.options import load_surface_options, SurfaceOptionsError
import pytest
import yaml

pytestmark = pytest.mark.unit


def alias_bomb(levels=9, key='pinion'):
    """Billion laughs: 9 levels of 9 aliases describe 9**9 (387 million) strings."""
    lines = ['a0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]']
    for level in range(1, levels):
        refs = ', '.join(['*a{}'.format(level - 1)] * 9)
        lines.append('a{}: &a{} [{}]'.format(level, level, refs))
    lines.append('{}: *a{}'.format(key, levels - 1))
    return '\n'.join(lines) + '\n'


def test_alias_bomb_is_refused_before_construction():
    text = alias_bomb()
    assert len(text) < 500
    with pytest.raises(safe_yaml.YamlError) as info:
        safe_yaml.load(text, 'bomb.yaml')
    message = str(info.value)
    assert message.startswith('bomb.yaml: refused: more than 100000 values')
    assert len(message) < 200


def test_recursive_alias_is_refused():
    with pytest.raises(safe_yaml.YamlError) as info:
        safe_yaml.load('a: &x [1, *x]\n', 'loop.yaml')
    assert 'recursive alias' in str(info.value)


def test_aliases_below_the_limit_load_like_safe_load():
    text = alias_bomb(levels=3)  # 9**3 strings, 820 nodes once expanded
    assert safe_yaml.load(text, 'ok.yaml') == yaml.safe_load(text)
    with open(dyn_config.default_config_path(), encoding='utf-8') as stream:
        expected = yaml.safe_load(stream)
    assert safe_yaml.load_file(dyn_config.default_config_path()) == expected


def test_limit_counts_expanded_nodes():
    # 2 levels: root mapping, 2 keys, a0 list of 9 + 1, a1 list of 1 + 9 * 10, key: 1 + 91.
    text = alias_bomb(levels=2)
    expanded = 1 + (1 + 10) + (1 + 1 + 9 * 10) + (1 + 1 + 9 * 10)
    assert safe_yaml.load(text, 'x', max_nodes=expanded) is not None
    with pytest.raises(safe_yaml.YamlError):
        safe_yaml.load(text, 'x', max_nodes=expanded - 1)


def test_non_utf8_and_invalid_yaml_are_one_line():
    with pytest.raises(safe_yaml.YamlError) as info:
        safe_yaml.load(b'pinion:\n  teeth: \xff\xfe\x00\n', 'latin.yaml')
    assert str(info.value).startswith('latin.yaml: not a UTF-8 text file')
    with pytest.raises(safe_yaml.YamlError) as info:
        safe_yaml.load('a: [1, 2\n', 'broken.yaml')
    assert str(info.value).startswith('broken.yaml: not valid YAML (line 2)')
    assert '\n' not in str(info.value)


def test_gear_pair_alias_bomb_and_binary_file(tmp_path):
    bomb = tmp_path / 'bomb.yaml'
    bomb.write_text(alias_bomb())
    with pytest.raises(dyn_config.ConfigError) as info:
        dyn_config.load_gear_pair(bomb)
    assert str(bomb) in str(info.value) and 'refused' in str(info.value)
    binary = tmp_path / 'pair.yaml'
    binary.write_bytes(b'\x89PNG\r\n\x1a\n\xff\xd8\xff')
    with pytest.raises(dyn_config.ConfigError) as info:
        dyn_config.load_gear_pair(binary)
    assert 'not a UTF-8 text file' in str(info.value)


def test_rating_file_alias_bomb_and_binary_file(tmp_path):
    bomb = tmp_path / 'rating.yaml'
    bomb.write_text(alias_bomb(key='rating'))
    with pytest.raises(RatingDataError) as info:
        load_rating_data(bomb)
    assert 'refused' in str(info.value) and len(str(info.value)) < 300
    bomb.write_bytes(b'rating:\n  name: \xe9\n')
    with pytest.raises(RatingDataError) as info:
        load_rating_data(bomb)
    assert 'not a UTF-8 text file' in str(info.value)


def test_surface_options_alias_bomb(tmp_path):
    bomb = tmp_path / 'surface.yaml'
    bomb.write_text(alias_bomb(key='surface'))
    with pytest.raises(SurfaceOptionsError) as info:
        load_surface_options(bomb)
    assert 'refused' in str(info.value) and len(str(info.value)) < 300


def test_error_messages_quote_a_bounded_part_of_a_value():
    huge = ['lol'] * 10**6
    with pytest.raises(MonitorConfigError) as info:
        MonitorConfig.from_mapping({'kv_warn': huge})
    assert 'kv_warn' in str(info.value) and len(str(info.value)) < 200
    with pytest.raises(dyn_config.ConfigError) as info:
        dyn_config.gear_pair_from_dict({'pinion': 'x' * 10**6}, source='big.yaml')
    assert len(str(info.value)) < 300
    assert quote('abc') == "'abc'"
    assert len(quote('y' * 10**6)) == 80
    assert quote(list(range(1000))) == '<list of 1000 items>'
    assert one_line('a\nb   c') == 'a b c'
