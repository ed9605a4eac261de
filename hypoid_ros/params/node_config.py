"""
What the monitor node wires: inputs, frames, surface files, diagnostics and recording.

The monitor's own thresholds live in :class:`hypoid_ros.monitor.config.MonitorConfig`; this
file holds the node's side, declared the same way (field metadata become the parameter
descriptors). It imports no rclpy: the offline tools read a params file into it too.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import os
from typing import Tuple

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.monitor.config import config_param, ValidatedConfig
from hypoid_ros.monitor.sample_time import STAMP_SOURCES

INPUT_QOS_SENSOR_DATA = 'sensor_data'
INPUT_QOS_RELIABLE = 'reliable'
# Least rotation size and time of the MCAP files: four of the recorder's 1 MiB chunks, 10 s.
MIN_FILE_BYTES = 4 * 1024 * 1024
MIN_FILE_DURATION_S = 10
INPUT_MODE_FLOAT64 = 'float64'
INPUT_MODE_JOINT_STATE = 'joint_state'

# Topics the node can record, by their relative names (plus the absolute /diagnostics).
RECORDABLE_TOPICS = (
    'pinion_speed',
    'pinion_torque',
    'joint_states',
    'dynamic_load_factor',
    'dynamic_mesh_force',
    'pinion_mesh_force',
    'resonance_warning',
    'fatigue_damage',
    'housing_vibration',
    'housing_imu',
    'vibration_orders',
    '/diagnostics',
)


@dataclass(frozen=True)
class NodeConfig(ValidatedConfig):
    """What the ROS node wires: inputs, frames, surface files, diagnostics and recording."""

    input_mode: str = config_param(
        INPUT_MODE_FLOAT64, 'float64: pinion_speed and pinion_torque (std_msgs/Float64); '
        'joint_state: velocity and effort of joint_name on joint_states',
        read_only=True, choices=(INPUT_MODE_FLOAT64, INPUT_MODE_JOINT_STATE))
    joint_name: str = config_param(
        'pinion', 'Joint whose velocity and effort are the pinion speed and torque '
        '(joint_state mode)', read_only=True)
    frame_id: str = config_param(
        'pinion_mesh', 'frame_id of pinion_mesh_force: origin at the mean mesh point, x '
        'tangential (pinion rotation), y radial (out of the pinion axis), z along the '
        "pitch-cone generator, away from the pinion's apex")
    hardware_id: str = config_param(
        '', 'hardware_id of the /diagnostics and resonance_warning statuses (the monitored '
        "gear set); empty: the node's fully qualified name without the leading '/', e.g. "
        'rear/hypoid_monitor, so that namespaced monitors differ')
    input_qos: str = config_param(
        'sensor_data', 'QoS of the input subscriptions: sensor_data (best effort, keeps the '
        'latest few) or reliable (a queue of 1000 samples, nothing lost while the node keeps '
        'up within it)', read_only=True, choices=(INPUT_QOS_SENSOR_DATA, INPUT_QOS_RELIABLE))
    stamp_source: str = config_param(
        'header', 'Time of a joint_states sample: its header stamp (header, when set and '
        'within max_stamp_offset_s of the clock) or its arrival (arrival); float64 inputs '
        'have no stamp and always use arrival', read_only=True, choices=STAMP_SOURCES)
    input_loss_warn_percent: float = config_param(
        1.0, 'WARN on /diagnostics when more than this share [%] of the samples of an input '
        'topic sent in the last input_rate_window_s was lost (publisher sequence gaps)',
        low=0.0, high=100.0)
    input_rate_window_s: float = config_param(
        1.0, 'Window [s] of the node clock over which input rate and loss are reported',
        low=0.05, high=600.0, read_only=True)
    max_stamp_offset_s: float = config_param(
        1.0, 'Largest accepted |header stamp - clock at arrival| (s); beyond it the arrival '
        'time is used and counted on /diagnostics', low=1e-3, high=3600.0)
    gear_pair_path: str = config_param(
        '', 'Gear pair YAML; empty: config/gear_pair.yaml of the package share',
        read_only=True)
    surface_path: str = config_param(
        '', 'Response surface file; empty: the bundled surface for the bundled gear pair, '
        'else <gear pair name>_surface.npz next to the gear pair file (or in '
        '~/.cache/hypoid_ros when that directory is read-only)', read_only=True)
    surface_options_path: str = config_param(
        '', 'YAML with the surface: block (coverage, resolution); empty: '
        'config/surface.yaml of the package share', read_only=True)
    allow_build: bool = config_param(
        True, 'Build the surface at start-up when the cache is missing or stale',
        read_only=True)
    log_throttle_s: float = config_param(
        1.0, 'Shortest time [s] between two log lines of the same kind (node clock); 0: no '
        'throttling', low=0.0, high=3600.0)
    diagnostics_period_s: float = config_param(
        0.5, 'Period [s] of /diagnostics (at most 1 s so aggregators never see it stale)',
        low=0.05, high=1.0, read_only=True)
    mcap_enabled: bool = config_param(
        True, 'Record topics to a rosbag2 MCAP bag folder from inside the node',
        read_only=True)
    mcap_directory: str = config_param(
        '', 'Directory of the bag folders (created if missing); empty: '
        '$ROS_HOME/hypoid_ros/mcap, ROS_HOME defaulting to ~/.ros', read_only=True)
    mcap_prefix: str = config_param(
        'hypoid_monitor', 'Bag folder name prefix (<prefix>_<date-time>; a plain name)',
        read_only=True)
    mcap_topics: Tuple[str, ...] = config_param(
        list(RECORDABLE_TOPICS), 'Topics to record (relative names, plus /diagnostics)',
        read_only=True, subset_of=RECORDABLE_TOPICS)
    mcap_flush_period_s: float = config_param(
        1.0, 'Longest time [s] recorded data stays in memory before it is written out',
        low=0.01, high=3600.0, read_only=True)
    mcap_queue_size: int = config_param(
        10000, 'Messages the recorder queues before it drops (never blocks the node)',
        low=1, high=10000000, read_only=True)
    mcap_max_file_bytes: int = config_param(
        256 * 1024 * 1024, 'Rotate to a new MCAP file past this size [bytes]; 0: no size '
        f'rotation, else at least {MIN_FILE_BYTES}', low=0, high=2 ** 62, read_only=True)
    mcap_max_file_duration_s: float = config_param(
        600.0, 'Rotate to a new MCAP file after this time [s]; 0: no time rotation, else at '
        f'least {MIN_FILE_DURATION_S:g}', low=0.0, high=1e7, read_only=True)

    damage_enabled: bool = config_param(
        True, 'Accumulate the load spectrum and fatigue damage (docs/durability.md), publish '
        'them on fatigue_damage and /diagnostics and persist them per asset_id',
        read_only=True)
    asset_id: str = config_param(
        '', 'Asset whose damage this node accumulates, e.g. truck_0042/rear (parts of '
        "letters, digits, '_', '.', '-' separated by '/'); empty: hardware_id", read_only=True)
    damage_state_directory: str = config_param(
        '', 'Directory of the damage state files (<asset_id>.durability.json); empty: '
        '$ROS_HOME/hypoid_ros/durability, ROS_HOME defaulting to ~/.ros', read_only=True)
    damage_save_period_s: float = config_param(
        5.0, 'Period [s] of the node clock between saves of the damage state (also saved at '
        'shutdown; a killed node loses at most this much)', low=0.1, high=3600.0,
        read_only=True)
    damage_flush_period_s: float = config_param(
        1.0, 'Period [s] of the node clock between accumulations of the samples taken, as '
        'one block each (a block costs about a millisecond whatever its length; the input '
        'samples behind it wait)', low=0.1, high=60.0, read_only=True)
    damage_rate_window_s: float = config_param(
        60.0, 'Window [s] of the node clock over which the damage rate (per hour) is taken',
        low=1.0, high=1e6, read_only=True)
    rating_path: str = config_param(
        '', 'ISO 10300 rating data YAML of the gear pair (tooth stress alerts, S-N curves of '
        'the damage); empty: config/rating/gear_pair_rating.yaml of the package share',
        read_only=True)
    damage_options_path: str = config_param(
        '', 'YAML mapping of the durability options (bins, max_gap_s, below_endurance; '
        'docs/durability.md section 8); empty: the defaults', read_only=True)

    def _check_relations(self) -> None:
        # Every rotation finishes a file and rewrites the bag's metadata.yaml, which lists
        # every file: a file of a few chunks, or a few seconds, at the least, so that the
        # files stay few and the rotations, also those of the shutdown's drain, cheap.
        for name, least, unit in (('mcap_max_file_bytes', MIN_FILE_BYTES, ' bytes'),
                                  ('mcap_max_file_duration_s', MIN_FILE_DURATION_S, ' s')):
            value = getattr(self, name)
            if 0 < value < least:
                raise ConfigError(name, value, f'0 (no rotation) or at least {least}{unit}')
        if self.input_mode == INPUT_MODE_JOINT_STATE and not self.joint_name:
            raise ConfigError('joint_name', self.joint_name, 'a joint name in joint_state mode')
        prefix = self.mcap_prefix
        if not prefix or prefix in ('.', '..') or '/' in prefix or os.sep in prefix:
            raise ConfigError(
                'mcap_prefix', prefix, 'a plain file name (no path separator, not "." or '
                '".."), so the bag folder stays inside mcap_directory')


def default_hardware_id(fully_qualified_name):
    """Return the hardware_id (and asset) of a node of default parameters: its name, no '/'."""
    return fully_qualified_name.lstrip('/')


def hardware_id_of(config, fully_qualified_name):
    """Return ``config``'s hardware_id, or the default of the node if it is empty."""
    return config.hardware_id or default_hardware_id(fully_qualified_name)
