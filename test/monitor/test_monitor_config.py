"""MonitorConfig / NodeConfig validation: every error names the field."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import fields

from hypoid_ros.monitor.config import ConfigError, KV_OFF, MonitorConfig
from hypoid_ros.params.node_config import NodeConfig
import pytest

pytestmark = pytest.mark.unit


def test_defaults_are_valid_and_frozen():
    cfg = MonitorConfig()
    # K_v thresholds are off by default; the criteria of what harms the gear are on.
    assert cfg.kv_warn == KV_OFF and cfg.kv_error == KV_OFF
    assert 0.0 < cfg.s_h_error <= cfg.s_h_warn and 0.0 < cfg.s_f_error <= cfg.s_f_warn
    assert cfg.amplitude_warn_fraction > 0.0 and cfg.separation_alert
    on = MonitorConfig(kv_warn=1.5, kv_error=2.0)
    assert on.kv_warn_clear <= on.kv_warn < on.kv_error
    with pytest.raises(AttributeError):
        cfg.kv_warn = 3.0
    NodeConfig()


@pytest.mark.parametrize('name,value', [
    ('kv_warn', 0.5),
    ('kv_error', 0.99),
    ('s_h_warn', -0.1),
    ('amplitude_warn_fraction', 200.0),
    ('separation_min_speed_rad_s', -1.0),
    ('input_timeout_s', 0.0),
    ('decimation', 0),
    ('raise_dwell_s', -1.0),
    ('speed_limit_rad_s', float('nan')),
    ('torque_limit_n_m', float('inf')),
    ('speed_unit', 'deg_s'),
])
def test_out_of_range_value_names_field(name, value):
    with pytest.raises(ConfigError) as err:
        MonitorConfig().with_values(**{name: value})
    assert err.value.field_name == name and err.value.value is value
    # The message names the field, the value and what is accepted.
    assert str(err.value).startswith(f'{name} = {value!r}: expected ')
    assert err.value.accepted in str(err.value)


@pytest.mark.parametrize('values,field_name', [
    ({'kv_warn': 1.5, 'kv_warn_clear': 1.6}, 'kv_warn_clear'),
    ({'kv_warn': 1.5, 'kv_error': 1.5}, 'kv_error'),
    ({'kv_error': 2.0, 'kv_error_clear': 2.1}, 'kv_error_clear'),
    ({'s_h_warn': 1.1, 's_h_error': 1.2}, 's_h_error'),
    ({'s_f_error': 1.6}, 's_f_error'),
    ({'band_clear_zeta_multiple': 0.5}, 'band_clear_zeta_multiple'),
    ({'max_pairing_age_s': 1.0}, 'max_pairing_age_s'),
])
def test_relations_between_fields(values, field_name):
    with pytest.raises(ConfigError) as err:
        MonitorConfig().with_values(**values)
    assert err.value.field_name == field_name


def test_types_checked_ints_promoted_bools_refused():
    assert MonitorConfig(kv_error=3).kv_error == 3.0
    assert isinstance(MonitorConfig(kv_error=3).kv_error, float)
    with pytest.raises(ConfigError, match='decimation'):
        MonitorConfig(decimation=2.0)
    with pytest.raises(ConfigError, match='kv_warn'):
        MonitorConfig(kv_warn=True)
    with pytest.raises(ConfigError, match='input_timeout_s'):
        MonitorConfig(input_timeout_s='1')


def test_from_mapping_refuses_unknown_keys():
    cfg = MonitorConfig.from_mapping({'kv_warn': 1.6, 'kv_warn_clear': 1.55})
    assert cfg.kv_warn == 1.6
    with pytest.raises(ConfigError) as err:
        MonitorConfig.from_mapping({'kv_wran': 1.6})
    assert err.value.field_name == 'kv_wran'


def test_node_config_checks():
    with pytest.raises(ConfigError, match='mcap_topics'):
        NodeConfig(mcap_topics=('pinion_speed', 'cmd_vel'))
    with pytest.raises(ConfigError, match='joint_name'):
        NodeConfig(input_mode='joint_state', joint_name='')
    with pytest.raises(ConfigError, match='input_mode'):
        NodeConfig(input_mode='twist')
    assert NodeConfig(mcap_topics=['pinion_speed']).mcap_topics == ('pinion_speed',)


def test_every_field_documented_and_ranged():
    for cls in (MonitorConfig, NodeConfig):
        for f in fields(cls):
            assert f.metadata['description'], f.name
            if f.type in (float, int, 'float', 'int'):
                assert f.metadata['low'] is not None and f.metadata['high'] is not None, f.name


@pytest.mark.parametrize('prefix', ['../escape', 'a/b', '..', ''])
def test_mcap_prefix_cannot_leave_the_directory(prefix):
    with pytest.raises(ConfigError, match='mcap_prefix'):
        NodeConfig(mcap_prefix=prefix)


@pytest.mark.parametrize('name, value, least', [
    ('mcap_max_file_bytes', 1, '4194304 bytes'),
    ('mcap_max_file_bytes', 4 * 1024 * 1024 - 1, '4194304 bytes'),
    ('mcap_max_file_duration_s', 0.5, '10 s'),
])
def test_mcap_rotation_has_a_lower_bound(name, value, least):
    # A 1-byte rotation made one file per message (700 files and a metadata.yaml rewrite
    # each); 0 still switches the rotation off.
    with pytest.raises(ConfigError, match=f'{name}.*0 \\(no rotation\\) or at least {least}'):
        NodeConfig(**{name: value})
    assert getattr(NodeConfig(**{name: 0}), name) == 0
    assert NodeConfig(mcap_max_file_bytes=4 * 1024 * 1024).mcap_max_file_bytes == 4194304
