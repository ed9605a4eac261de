"""The housing vibration's parameters: defaults, validation naming the parameter, params files."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.params.params_file import load_node_configs, load_vibration_config
from hypoid_ros.params.vibration_config import (
    tracking_fields, TRACKING_PREFIX, tracking_settings, vibration_parameter_names,
    VibrationConfig, with_pinion_teeth)
from hypoid_ros.vibration.settings import TrackingSettings
import pytest

pytestmark = pytest.mark.unit


def test_vibration_is_off_by_default_on_the_documented_topics():
    config = VibrationConfig()
    assert config.vibration_enabled is False
    assert (config.vibration_topic, config.imu_topic, config.imu_axis) == (
        'housing_vibration', '', 'x')
    assert config.vibration_transfer_path == ''


@pytest.mark.parametrize('values, field', [
    ({'imu_axis': 'w'}, 'imu_axis'),
    ({'vibration_warn_ratio': 0.5}, 'vibration_warn_ratio'),
    ({'vibration_warn_ratio': float('nan')}, 'vibration_warn_ratio'),
    ({'imu_sample_rate_hz': 1.0}, 'imu_sample_rate_hz'),
    ({'vibration_cut_bin_rpm': 0.0}, 'vibration_cut_bin_rpm'),
    ({'vibration_enabled': 'yes'}, 'vibration_enabled'),
    ({'vibration_enabled': True, 'vibration_topic': '', 'imu_topic': ''}, 'vibration_topic'),
])
def test_a_refused_value_names_its_parameter(values, field):
    with pytest.raises(ConfigError) as info:
        VibrationConfig.from_mapping(values)
    assert info.value.field == field


def test_the_imu_alone_is_an_input():
    config = VibrationConfig.from_mapping({'vibration_enabled': True, 'vibration_topic': '',
                                           'imu_topic': 'imu/data'})
    assert config.imu_topic == 'imu/data'


def test_every_tracking_setting_but_the_teeth_is_a_parameter_with_the_prefix():
    names = {f.name for f in tracking_fields()}
    assert 'pinion_teeth' not in names and 'revolutions_per_block' in names
    assert names | {'pinion_teeth'} == set(TrackingSettings.__dataclass_fields__)
    assert f'{TRACKING_PREFIX}revolutions_per_block' in vibration_parameter_names()
    assert 'vibration_topic' in vibration_parameter_names()


def test_tracking_settings_take_the_teeth_of_the_gear_pair_and_name_the_parameter():
    settings = tracking_settings({TRACKING_PREFIX + 'revolutions_per_block': 20,
                                  'kv_warn': 1.5}, pinion_teeth=12)
    assert (settings.pinion_teeth, settings.revolutions_per_block) == (12, 20)
    with pytest.raises(ConfigError) as info:
        tracking_settings({TRACKING_PREFIX + 'revolutions_per_block': 0}, 10)
    assert info.value.field == TRACKING_PREFIX + 'revolutions_per_block'
    with pytest.raises(ConfigError) as info:
        tracking_settings({TRACKING_PREFIX + 'revolutions': 4}, 10)
    assert info.value.field == TRACKING_PREFIX + 'revolutions'
    # A relation the teeth break (too few samples per revolution for order 3 z + 2).
    with pytest.raises(ConfigError) as info:
        with_pinion_teeth(TrackingSettings(samples_per_revolution=128), 40)
    assert info.value.field == TRACKING_PREFIX + 'samples_per_revolution'


def test_a_params_file_gives_the_nodes_vibration_settings(tmp_path):
    path = tmp_path / 'monitor.yaml'
    path.write_text('hypoid_monitor:\n  ros__parameters:\n    vibration_enabled: true\n'
                    '    imu_topic: imu\n    imu_axis: z\n'
                    '    vibration_tracking:\n      revolutions_per_block: 16\n'
                    '      window: flattop\n')
    config, settings = load_vibration_config(str(path), 'hypoid_monitor', pinion_teeth=10)
    assert config.vibration_enabled and (config.imu_topic, config.imu_axis) == ('imu', 'z')
    assert (settings.revolutions_per_block, settings.window) == (16, 'flattop')
    # The node's other reader does not report them as parameters it ignores.
    assert load_node_configs(str(path), 'hypoid_monitor')[2] == []
    path.write_text('hypoid_monitor:\n  ros__parameters:\n    vibration_warn_ratio: 2\n')
    with pytest.raises(ConfigError) as info:
        load_vibration_config(str(path), 'hypoid_monitor', pinion_teeth=10)
    assert info.value.field == 'vibration_warn_ratio'
