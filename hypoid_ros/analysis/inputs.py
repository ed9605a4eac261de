"""
The monitor's inputs read from a bag as the node receives them, and its params as it takes them.

Samples keep the bag's log-time order and their log times, as the node receives a replay
with ``use_sim_time``; joint states get the stamps the node's ``stamp_source`` gives them.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import sys
import time

from hypoid_ros.analysis.errors import AnalyzeError, ParamsError
from hypoid_ros.bagio import cdr, fast_mcap
from hypoid_ros.bagio.bag_folder import bag_folder_files, read_folder_channels
from hypoid_ros.bagio.mcap_reading import read_summary
from hypoid_ros.monitor.config import ConfigError
from hypoid_ros.monitor.sample_time import sample_times_ns
# Params files are read as the node reads them (no rclpy: a YAML reader of its own).
from hypoid_ros.params.node_config import INPUT_MODE_JOINT_STATE, NodeConfig
from hypoid_ros.params.params_file import (
    fully_qualified_name, load_node_configs, MONITOR_NODE_NAME, ParamsFileError)
import numpy as np

FLOAT64_TYPE = 'std_msgs/msg/Float64'
JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'


def load_params(path: str, node_name: str = MONITOR_NODE_NAME, namespace: str = '/'):
    """
    Return (MonitorConfig, NodeConfig) from a params file, as the node takes them.

    The entries for this node (by name and namespace, ``/**`` and other wildcards) apply
    in file order; keys the node does not know are warned about on stderr (a stack-wide
    file carries other nodes' keys). AnalyzeError names the file and the field.
    """
    try:
        monitor, node, unknown = load_node_configs(path, node_name, namespace)
    except ParamsFileError as exc:
        raise ParamsError(str(exc)) from None
    except ConfigError as exc:
        raise ParamsError(f'{path}: {exc}') from None
    if unknown:
        print(f'analyze: warning: {path}: parameters given but not used by '
              f'{fully_qualified_name(node_name, namespace)}: {", ".join(unknown)}',
              file=sys.stderr)
    return monitor, node


def _channel_types(summary):
    out = {}
    for channel in summary.channels.values():
        schema = summary.schemas.get(channel.schema_id)
        out.setdefault(channel.topic, schema.name if schema is not None else '')
    return out


def _decoded(path, topic, decode, messages):
    """Return ``decode(messages)``; AnalyzeError when a payload is not valid CDR."""
    try:
        return decode(messages)
    except cdr.CdrError as exc:
        raise AnalyzeError(f'{path}: {topic}: a message payload is not valid CDR of '
                           f'{messages.schema_name} ({exc})') from None


def input_topics(path: str, summary, args, node_config: NodeConfig) -> list:
    """
    Return the topics the monitor's inputs are read from, checked against the bag.

    Speed and torque (std_msgs/Float64), or the joint states in joint-state mode.
    AnalyzeError names a topic the bag lacks or one of another type.
    """
    types = _channel_types(summary)
    listing = ', '.join(f'{t} ({types[t]})' for t in sorted(types)) or 'none'
    if _joint_mode(args, node_config):
        wanted = {args.joint_states or '/joint_states': JOINT_STATE_TYPE}
    else:
        wanted = {args.speed_topic: FLOAT64_TYPE, args.torque_topic: FLOAT64_TYPE}
    missing = [t for t in wanted if t not in types]
    if missing:
        raise AnalyzeError(f'{path}: no topic {", ".join(missing)} in the bag; it has: '
                           f'{listing}')
    for topic, expected in wanted.items():
        if types[topic] != expected:
            raise AnalyzeError(f'{path}: {topic} is {types[topic] or "without a schema"}, '
                               f'expected {expected}')
    return list(wanted)


def _joint_mode(args, node_config: NodeConfig) -> bool:
    return bool(args.joint_states) or node_config.input_mode == INPUT_MODE_JOINT_STATE


def read_bag(path: str, args, node_config: NodeConfig, summary=None):
    """
    Return (MCAP summary, messages of the input topics) of a bag file or a bag folder.

    A rosbag2 bag folder is one run over its files (hypoid_ros.bagio.bag_folder; the
    summary is its first file's). ``summary``: the file's, when already read.
    """
    files = bag_folder_files(path)
    if files is not None:
        return read_folder_channels(
            files, lambda first: input_topics(path, first, args, node_config))
    if summary is None:
        _, summary = read_summary(path)
    wanted = input_topics(path, summary, args, node_config)
    return summary, fast_mcap.read_channels(path, wanted, summary)


def read_inputs(path: str, args, node_config: NodeConfig, summary=None, messages=None):
    """
    Read the inputs of the monitor from a bag.

    ``summary``: the bag's MCAP summary when already read; ``messages``: the input topics'
    messages when already read (``fast_mcap.read_channels``'s result, or the parts of a
    large file joined by ``chunk_ranges.join_parts``). Returns (kwargs for
    analyze_samples, reading time [s]).
    """
    t0 = time.perf_counter()
    if messages is None:
        summary, messages = read_bag(path, args, node_config, summary)
    wanted = input_topics(path, summary, args, node_config)
    joint_mode = _joint_mode(args, node_config)
    for topic, m in messages.items():
        if len(m.log_time_ns) == 0:
            raise AnalyzeError(f'{path}: no messages on {topic}')
    if joint_mode:
        topic = wanted[0]
        m = messages[topic]
        name = args.joint_name or node_config.joint_name
        try:
            kept, velocity, effort, v_missing, e_missing, stamps = cdr.joint_samples(
                [m.payload(i) for i in range(len(m.log_time_ns))], name)
        except (cdr.CdrError, UnicodeDecodeError) as exc:
            raise AnalyzeError(f'{path}: {topic}: a message payload is not valid CDR of '
                               f'{JOINT_STATE_TYPE} ({exc})') from None
        if not kept.size:
            raise AnalyzeError(f'{path}: no joint {name!r} in {topic}')
        # The node skips a message without the joint (and counts it); so does the analysis.
        # The time the node gives each sample: its header stamp where set and plausible
        # against the clock at arrival (the log time), as the node's stamp_source says.
        times_ns, _ = sample_times_ns(stamps, m.log_time_ns[kept], node_config.stamp_source,
                                      node_config.max_stamp_offset_s)
        times = times_ns.astype(np.float64) * 1e-9
        inputs = dict(speed_times=times, speeds=velocity, torque_times=times,
                      torques=effort, joint_state=True,
                      speed_missing=v_missing, torque_missing=e_missing)
    else:
        s, q = messages[args.speed_topic], messages[args.torque_topic]
        # The node's clock: integer nanoseconds times 1e-9, as MonitorNode computes it.
        speed_times = s.log_time_ns.astype(np.float64) * 1e-9
        torque_times = q.log_time_ns.astype(np.float64) * 1e-9
        inputs = dict(speed_times=speed_times,
                      speeds=_decoded(path, args.speed_topic, fast_mcap.decode_float64, s),
                      torque_times=torque_times,
                      torques=_decoded(path, args.torque_topic, fast_mcap.decode_float64, q),
                      order=fast_mcap.arrival_kinds(s, q))
    return inputs, time.perf_counter() - t0
