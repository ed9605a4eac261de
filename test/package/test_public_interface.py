"""
The public interface, listed: executables and their options, parameters, file formats.

A reorganisation of the code may move anything but these; this list makes a dropped or
renamed executable, option, parameter or format a failing test. Topics and message types
are listed where a real node shows them (test/ros/test_node_interface.py).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import ast
import importlib
from pathlib import Path
import subprocess
import sys

import pytest

pytestmark = pytest.mark.process

# Executable -> the options its --help lists.
EXECUTABLES = {
    'analyze': ('--all-bands', '--durability', '--durability-options', '--fleet',
                '--gear-pair',
                '--joint-name', '--joint-states', '--namespace', '--no-parquet', '--no-plot',
                '--no-progress', '--node-name', '--output-dir', '--params', '--part-mb',
                '--rating', '--scheduler', '--speed-topic', '--surface', '--torque-topic',
                '--workers'),
    'build_surface': ('--force', '--options', '--output', '--plot'),
    'calibrate': ('--gear-pair', '--no-plot', '--output', '--plot', '--transfer-gain'),
    'durability': ('--axle-ratio', '--durability', '--joint-name', '--joint-states', '--json',
                   '--no-plot', '--output-dir', '--params', '--rating', '--rolling-radius',
                   '--speed-topic', '--torque-topic'),
    'make_fleet': ('--assets', '--cycles', '--output-dir', '--seed'),
    'make_sample_bags': ('--drive-cycle', '--dwell-speed-rpm', '--only', '--output-dir'),
    'monitor': ('--ros-args', '--params-file'),
    'rating': ('--json',),
    'recover': ('--force', '--output'),
    'replay': ('--clock', '--delay', '--loop', '--rate', '--ros-args', '--topics',
               '--wait-for-subscribers'),
    'report': ('--damping', '--dof', '--plot', '--rating', '--ratio', '--speed-max',
               '--torque'),
    'validation_report': ('--output', '--plots'),
}
MONITOR_PARAMETERS = (
    'speed_unit', 'max_pairing_age_s', 'input_timeout_s', 'speed_limit_rad_s',
    'torque_limit_n_m', 'light_load_torque_n_m', 'light_load_min_speed_rad_s',
    'light_load_dwell_s', 'kv_warn', 'kv_warn_clear', 'kv_error', 'kv_error_clear',
    'band_statistic', 's_h_warn', 's_h_error', 's_f_warn', 's_f_error',
    'amplitude_warn_fraction', 'criteria_clear_fraction', 'separation_alert',
    'separation_min_speed_rad_s', 'band_set_zeta_multiple', 'band_clear_zeta_multiple',
    'raise_dwell_s', 'clear_dwell_s', 'trend_horizon_s', 'trend_window_s',
    'trend_min_rate_rad_s2', 'decimation', 'warning_period_s')
NODE_PARAMETERS = (
    'input_mode', 'joint_name', 'frame_id', 'hardware_id', 'input_qos', 'stamp_source',
    'input_loss_warn_percent', 'input_rate_window_s', 'max_stamp_offset_s', 'gear_pair_path',
    'surface_path', 'surface_options_path', 'allow_build', 'log_throttle_s',
    'diagnostics_period_s', 'mcap_enabled', 'mcap_directory', 'mcap_prefix', 'mcap_topics',
    'mcap_flush_period_s', 'mcap_queue_size', 'mcap_max_file_bytes',
    'mcap_max_file_duration_s', 'damage_enabled', 'asset_id', 'damage_state_directory',
    'damage_save_period_s', 'damage_flush_period_s', 'damage_rate_window_s', 'rating_path',
    'damage_options_path')
VIBRATION_PARAMETERS = (
    'vibration_enabled', 'vibration_topic', 'imu_topic', 'imu_axis', 'imu_sample_rate_hz',
    'vibration_cut_bin_rpm', 'vibration_transfer_path', 'vibration_warn_ratio')


@pytest.fixture(scope='module')
def console_scripts():
    """Return setup.py's CONSOLE_SCRIPTS (name -> 'module:function'), read without running it."""
    tree = ast.parse((Path(__file__).resolve().parents[2] / 'setup.py').read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and node.targets[0].id == 'CONSOLE_SCRIPTS':
            return ast.literal_eval(node.value)
    raise AssertionError('setup.py has no CONSOLE_SCRIPTS')


def test_every_executable_is_installed(console_scripts):
    assert sorted(console_scripts) == sorted(EXECUTABLES)
    for name, target in console_scripts.items():
        module, function = target.split(':')
        assert module.startswith('hypoid_ros.cli.'), (name, 'every main() lives in cli/')
        assert callable(getattr(importlib.import_module(module), function)), name


@pytest.mark.parametrize('name', sorted(EXECUTABLES))
def test_every_option_is_offered(console_scripts, name):
    module = console_scripts[name].split(':')[0]
    result = subprocess.run([sys.executable, '-m', module, '--help'], capture_output=True,
                            text=True, timeout=120)
    text = result.stdout + result.stderr
    assert result.returncode == 0, text
    missing = [option for option in EXECUTABLES[name] if option not in text]
    assert not missing, f'{name} --help lacks {missing}'


def test_every_parameter_is_declared():
    from hypoid_ros.monitor.config import config_field_names, MonitorConfig
    from hypoid_ros.params.node_config import NodeConfig
    assert config_field_names(MonitorConfig) == MONITOR_PARAMETERS
    assert config_field_names(NodeConfig) == NODE_PARAMETERS
    from hypoid_ros.params.vibration_config import (
        TRACKING_PREFIX, tracking_fields, VibrationConfig, vibration_parameter_names)
    assert config_field_names(VibrationConfig) == VIBRATION_PARAMETERS
    # The tracker's settings, each under the prefix (the names are the settings' own).
    assert vibration_parameter_names() == VIBRATION_PARAMETERS + tuple(
        TRACKING_PREFIX + f.name for f in tracking_fields())


def test_readme_lists_every_column():
    from hypoid_ros.analysis.writers import COLUMNS
    readme = (Path(__file__).resolve().parents[2] / 'README.md').read_text(encoding='utf-8')
    for name, unit, meaning in COLUMNS:
        assert f'| `{name}` | {unit or "text"} | {meaning} |' in readme, name


def test_file_formats():
    from hypoid_ros.analysis.writers import CSV_COLUMNS
    from hypoid_ros.durability.state import FORMAT
    from hypoid_ros.surface.store import FORMAT_VERSION
    assert FORMAT_VERSION == 12  # levels above the boundary s = 1 (theory 12.3, 12.4)
    assert FORMAT == 'hypoid_ros.durability/1'
    assert CSV_COLUMNS[:7] == ('time_s', 'speed_rad_s', 'torque_n_m', 'kv', 'peak_force_n',
                               'level', 'state')
