# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Offline analysis of a bag: the monitor core over its speed and torque, without DDS.

    analyze bags/wltc_class3b.mcap --output-dir out --params config/monitor.yaml

Prints a summary (time in each resonance band, maximum K_v, warnings, contact-loss events,
light-load time, invalid/stale/out-of-range counts) and writes ``<stem>_analysis.csv`` (one
row per output sample) and ``<stem>_analysis.png`` (speed, torque and K_v over time, WARN
spans yellow, ERROR red). Samples reach the core in the bag's log-time order with their log
times, as the node receives a replay with ``use_sim_time``. Errors are one line on stderr
and exit status 1 (2 for bad arguments).
"""

import argparse
import csv
import os
import sys
import time

from hypoid_ros.cli_errors import fail, FAILURE, USAGE
from hypoid_ros.conventions import RPM_TO_RAD_S
from hypoid_ros.monitor.config import (
    ConfigError, INPUT_MODE_JOINT_STATE, MonitorConfig, NodeConfig)
from hypoid_ros.monitor.core import Level
from hypoid_ros.ros.mcap_reading import BagError, read_summary
from hypoid_ros.ros.params_file import (
    fully_qualified_name, load_node_configs, MONITOR_NODE_NAME, ParamsFileError)
import numpy as np

FLOAT64_TYPE = 'std_msgs/msg/Float64'
JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
CSV_COLUMNS = ('time_s', 'speed_rad_s', 'torque_nm', 'kv', 'peak_force_n', 'level', 'state')


class AnalyzeError(Exception):
    """A user-facing failure: ``str()`` is the one-line message."""


class ParamsError(AnalyzeError):
    """An invalid params file or parameter value: a configuration error (exit status 2)."""


def _parse(argv):
    parser = argparse.ArgumentParser(
        prog='analyze', description='Run the resonance monitor over an MCAP bag, offline.')
    parser.add_argument('bag', help='.mcap file (ros2msg schemas, cdr messages)')
    parser.add_argument('--output-dir', default='.', help='where the CSV and PNG go '
                        '(default: the current directory)')
    parser.add_argument('--params', metavar='FILE', help='params file, as the node takes '
                        'it with --params-file (entries for --node-name in --namespace)')
    parser.add_argument('--node-name', default=MONITOR_NODE_NAME, help='node name the '
                        f'params file is read for (default {MONITOR_NODE_NAME})')
    parser.add_argument('--namespace', default='/', help='node namespace the params file '
                        'is read for (default /)')
    parser.add_argument('--speed-topic', default='/pinion_speed', help='std_msgs/Float64 '
                        'pinion speed (default /pinion_speed)')
    parser.add_argument('--torque-topic', default='/pinion_torque', help='std_msgs/Float64 '
                        'pinion torque (default /pinion_torque)')
    parser.add_argument('--joint-states', metavar='TOPIC', help='read speed and torque from '
                        'sensor_msgs/JointState on TOPIC instead')
    parser.add_argument('--joint-name', metavar='NAME', help='joint of --joint-states '
                        '(default: joint_name of the params, pinion)')
    parser.add_argument('--gear-pair', metavar='FILE', help='gear pair YAML (default: the '
                        'bundled one)')
    parser.add_argument('--surface', metavar='FILE', help='response surface file (built '
                        'there when missing or stale)')
    parser.add_argument('--no-plot', action='store_true', help='do not write the PNG')
    args = parser.parse_args(argv)
    if args.joint_name is not None and not args.joint_states:
        parser.error('--joint-name needs --joint-states')
    return args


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


def _decoded(path, topic, decode, messages, *decode_args):
    """``decode(messages, *decode_args)``; AnalyzeError when a payload is not valid CDR."""
    try:
        return decode(messages, *decode_args)
    except RuntimeError as exc:  # rclpy's RMWError from the CDR deserializer
        from hypoid_ros.ros.ros_args import describe_rcl_error
        raise AnalyzeError(f'{path}: {topic}: a message payload is not valid CDR of '
                           f'{messages.schema_name} ({describe_rcl_error(exc)})') from None


def read_inputs(path: str, args, node_config: NodeConfig):
    """
    Read the inputs of the monitor from a bag.

    Returns (kwargs for analyze_samples, reading time [s]).
    """
    from hypoid_ros.ros import fast_mcap
    t0 = time.perf_counter()
    _, summary = read_summary(path)
    types = _channel_types(summary)
    listing = ', '.join(f'{t} ({types[t]})' for t in sorted(types)) or 'none'
    joint_mode = bool(args.joint_states) or node_config.input_mode == INPUT_MODE_JOINT_STATE
    if joint_mode:
        topic = args.joint_states or '/joint_states'
        wanted = {topic: JOINT_STATE_TYPE}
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
    messages = fast_mcap.read_channels(path, list(wanted), summary)
    for topic, m in messages.items():
        if len(m.log_time_ns) == 0:
            raise AnalyzeError(f'{path}: no messages on {topic}')
    if joint_mode:
        from sensor_msgs.msg import JointState
        m = messages[topic]
        name = args.joint_name or node_config.joint_name
        times, velocity, effort, v_missing, e_missing = [], [], [], [], []
        decoded = _decoded(path, topic, fast_mcap.decode_messages, m, JointState)
        for t_ns, msg in zip(m.log_time_ns.tolist(), decoded):
            if name not in msg.name:
                # The node skips such a message (and counts it); so does the analysis.
                continue
            i = msg.name.index(name)
            times.append(t_ns * 1e-9)
            v_missing.append(i >= len(msg.velocity))
            e_missing.append(i >= len(msg.effort))
            velocity.append(msg.velocity[i] if i < len(msg.velocity) else np.nan)
            effort.append(msg.effort[i] if i < len(msg.effort) else np.nan)
        if not times:
            raise AnalyzeError(f'{path}: no joint {name!r} in {topic}')
        times = np.array(times)
        inputs = dict(speed_times=times, speeds=np.array(velocity), torque_times=times,
                      torques=np.array(effort), joint_state=True,
                      speed_missing=np.array(v_missing), torque_missing=np.array(e_missing))
    else:
        s, q = messages[args.speed_topic], messages[args.torque_topic]
        # The node's clock: integer nanoseconds times 1e-9, as MonitorNode computes it.
        speed_times = s.log_time_ns.astype(np.float64) * 1e-9
        torque_times = q.log_time_ns.astype(np.float64) * 1e-9
        ranks = np.concatenate([s.rank, q.rank])
        kinds = np.concatenate([np.zeros(s.rank.size, np.int8), np.ones(q.rank.size, np.int8)])
        speeds = _decoded(path, args.speed_topic, fast_mcap.decode_float64, s)
        torques = _decoded(path, args.torque_topic, fast_mcap.decode_float64, q)
        inputs = dict(speed_times=speed_times, speeds=speeds,
                      torque_times=torque_times, torques=torques,
                      order=kinds[np.argsort(ranks, kind='stable')])
    return inputs, time.perf_counter() - t0


def load_surface_for(node_config: NodeConfig):
    """Load the surface the node would use with this configuration (built where allowed)."""
    from hypoid_ros.surface.location import (
        load_configured_surface, surface_files, SurfaceLoadError)
    files = surface_files(node_config.gear_pair_path, node_config.surface_path,
                          node_config.surface_options_path)
    try:
        return load_configured_surface(files, node_config.allow_build)
    except SurfaceLoadError as exc:
        raise AnalyzeError(str(exc)) from None


def _num(x: float) -> str:
    return '' if x != x else repr(float(x))


def write_csv(path: str, result) -> None:
    """One row per output sample; empty cells where a value is not defined."""
    names = {int(v): Level(v).name for v in Level}
    state_text = [','.join(s) for s in result.states]
    with open(path, 'w', newline='', encoding='utf-8') as stream:
        writer = csv.writer(stream)
        writer.writerow(CSV_COLUMNS)
        writer.writerows(
            (repr(t), _num(w), _num(q), _num(k), _num(f), names[lv], state_text[si])
            for t, w, q, k, f, lv, si in zip(
                result.t_s.tolist(), result.speed_rad_s.tolist(), result.torque_nm.tolist(),
                result.kv.tolist(), result.peak_force_n.tolist(), result.level.tolist(),
                result.state_index.tolist()))


def write_plot(path: str, result, title: str) -> None:
    """Speed [rpm], torque [N*m] and K_v over time; WARN spans yellow, ERROR red."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    t = result.t_s - (result.t_s[0] if len(result) else 0.0)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(11, 7.5))
    series = ((result.speed_rad_s / RPM_TO_RAD_S, 'pinion speed [rpm]'),
              (result.torque_nm, 'pinion torque [N*m]'),
              (result.kv, 'K_v [-]'))
    for ax, (y, label) in zip(axes, series):
        ax.plot(t, y, lw=0.7, color='tab:blue')
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        for level, color in ((Level.WARN, 'gold'), (Level.ERROR, 'red')):
            mask = result.level == int(level)
            if mask.any():
                ax.fill_between(t, 0, 1, where=mask, step='post', color=color, alpha=0.3,
                                lw=0, transform=ax.get_xaxis_transform(),
                                label=level.name)
    axes[0].set_title(title)
    handles, labels = axes[2].get_legend_handles_labels()
    if handles:
        axes[2].legend(loc='upper right')
    axes[-1].set_xlabel('bag time [s]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    args = _parse(argv)
    try:
        return _run(args)
    except ParamsError as exc:
        return fail('analyze', f'error: {exc}', USAGE)
    except (AnalyzeError, BagError) as exc:
        return fail('analyze', f'error: {exc}', FAILURE)
    except KeyboardInterrupt:
        return 130


def _run(args) -> int:
    from hypoid_ros.monitor.offline import analyze_samples
    from hypoid_ros.monitor.offline_summary import format_summary, summarize
    monitor_config, node_config = MonitorConfig(), NodeConfig()
    if args.params:
        monitor_config, node_config = load_params(args.params, args.node_name,
                                                  args.namespace)
    try:
        if args.gear_pair:
            node_config = node_config.with_values(gear_pair_path=args.gear_pair)
        if args.surface:
            node_config = node_config.with_values(surface_path=args.surface)
        if args.joint_states:
            node_config = node_config.with_values(
                input_mode=INPUT_MODE_JOINT_STATE,
                joint_name=args.joint_name or node_config.joint_name)
    except ConfigError as exc:
        raise ParamsError(str(exc)) from None
    if not os.path.isfile(args.bag):
        # check_mcap gives the same answer; saying it before building a surface is kinder.
        read_summary(args.bag)
    inputs, read_s = read_inputs(args.bag, args, node_config)
    surface = load_surface_for(node_config)
    t0 = time.perf_counter()
    result = analyze_samples(surface, monitor_config, **inputs)
    core_s = time.perf_counter() - t0
    summary = summarize(result, surface, monitor_config)
    stem = os.path.splitext(os.path.basename(args.bag))[0]
    try:
        os.makedirs(args.output_dir, exist_ok=True)
        csv_path = os.path.join(args.output_dir, f'{stem}_analysis.csv')
        write_csv(csv_path, result)
        png_path = os.path.join(args.output_dir, f'{stem}_analysis.png')
        if not args.no_plot:
            write_plot(png_path, result, os.path.basename(args.bag))
    except OSError as exc:
        raise AnalyzeError(f'{args.output_dir}: {exc.strerror or exc}') from None
    print(format_summary(summary, f'analysis of {args.bag}'))
    duration = summary.end_s - summary.start_s
    speed = f', {duration / (read_s + core_s):.0f}x real time' if read_s + core_s > 0 else ''
    print(f'analysis: reading {read_s * 1e3:.1f} ms, monitor core {core_s * 1e3:.1f} ms'
          f'{speed}')
    print(f'wrote {csv_path}' + ('' if args.no_plot else f' and {png_path}'))
    return 0


if __name__ == '__main__':
    sys.exit(main())
