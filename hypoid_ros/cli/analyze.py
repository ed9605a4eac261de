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
Offline analysis of bags: the monitor core over their speed and torque, without DDS.

    analyze bags/wltc_class3b.mcap --output-dir out --params config/monitor.yaml
    analyze fleet/ 'logs/*/*.mcap' --output-dir out --workers 2
    analyze fleet/ --output-dir out --scheduler tcp://scheduler-host:8786

Prints a summary (time in each resonance band, maximum K_v, warnings, contact-loss events,
light-load time, invalid/stale/out-of-range counts) and writes ``<stem>_analysis.csv`` (one
row per output sample) and ``<stem>_analysis.png`` (speed, torque and K_v over time, WARN
spans yellow, ERROR red). Samples reach the core in the bag's log-time order with their log
times, as the node receives a replay with ``use_sim_time``. Errors are one line on stderr
and exit status 1 (2 for bad arguments or an invalid params file).
"""

import argparse
import csv
from dataclasses import dataclass
import math
import os
import sys
import time
from typing import Optional

from hypoid_ros.bagio import cdr, fast_mcap
from hypoid_ros.bagio.mcap_reading import BagError, read_summary
from hypoid_ros.cli.exit_codes import fail, FAILURE, USAGE
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.levels import Level
from hypoid_ros.common.paths import ANALYSIS_DIR, default_output_dir
from hypoid_ros.monitor.config import ConfigError, MonitorConfig
from hypoid_ros.monitor.sample_time import sample_times_ns
# Params files are read as the node reads them (no rclpy: a YAML reader of its own).
from hypoid_ros.params.node_config import INPUT_MODE_JOINT_STATE, NodeConfig
from hypoid_ros.params.params_file import (
    fully_qualified_name, load_node_configs, MONITOR_NODE_NAME, ParamsFileError)
import numpy as np

FLOAT64_TYPE = 'std_msgs/msg/Float64'
JOINT_STATE_TYPE = 'sensor_msgs/msg/JointState'
DEFAULT_PART_MB = 256
CSV_COLUMNS = ('time_s', 'speed_rad_s', 'torque_n_m', 'kv', 'peak_force_n', 'level', 'state')


class AnalyzeError(Exception):
    """A user-facing failure: ``str()`` is the one-line message."""


class ParamsError(AnalyzeError):
    """An invalid params file or parameter value: a configuration error (exit status 2)."""


def _parse(argv):
    parser = argparse.ArgumentParser(
        prog='analyze', description='Run the resonance monitor over MCAP bags, offline.')
    parser.add_argument('bags', nargs='+', metavar='BAG', help='.mcap files (ros2msg '
                        'schemas, cdr messages), directories of them or glob patterns; '
                        'more than one file is analysed as a fleet on Dask')
    parser.add_argument('--output-dir', help='where the CSV, Parquet and PNG go (default: '
                        f'{ANALYSIS_DIR}/<bag stem> for one bag, {ANALYSIS_DIR} for a fleet)')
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
    parser.add_argument('--no-parquet', action='store_true', help='do not write the '
                        'per-sample Parquet table')
    durability = parser.add_argument_group('durability (the outputs of the durability command)')
    durability.add_argument('--durability', action='store_true', help='also write each '
                            "bag's load spectrum, rainflow matrix and fatigue damage as "
                            '`durability` does; in a fleet table, the damage sums and '
                            'damage per km')
    durability.add_argument('--durability-options', metavar='FILE', help='YAML mapping of '
                            'durability options (bins, max_gap_s, below_endurance)')
    durability.add_argument('--rating', metavar='FILE', help='rating data YAML of the gear '
                            'pair, for the damage and the tooth stress alerts (default: '
                            'config/rating/gear_pair_rating.yaml; for the alerts, '
                            'rating_path of the params first)')
    fleet = parser.add_argument_group('fleet (several inputs, on dask.distributed)')
    fleet.add_argument('--scheduler', metavar='ADDRESS', help='address of a running Dask '
                       'scheduler (e.g. tcp://10.0.0.5:8786); default: an in-process '
                       'LocalCluster. Its workers need hypoid_ros installed and the bags at '
                       'the same paths')
    fleet.add_argument('--workers', type=int, metavar='N', help='LocalCluster worker '
                       'processes (default: the CPU count)')
    fleet.add_argument('--fleet', action='store_true', help='fleet outputs even for a '
                       'single file')
    fleet.add_argument('--no-progress', action='store_true', help='no progress bar')
    fleet.add_argument('--part-mb', type=float, default=DEFAULT_PART_MB, metavar='MB',
                       help='a bag larger than this is read in parts of about MB of '
                       'chunks, one task each, and analysed once (default %(default)g; '
                       '0: one task per bag)')
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error(f'--workers {args.workers}: must be at least 1')
    if not (args.part_mb >= 0.0 and math.isfinite(args.part_mb)):
        parser.error(f'--part-mb {args.part_mb!r}: expected a number >= 0')
    if args.workers is not None and args.scheduler:
        parser.error('--workers applies to the LocalCluster, not to --scheduler')
    if args.joint_name is not None and not args.joint_states:
        parser.error('--joint-name needs --joint-states')
    for given, name in ((args.durability_options, '--durability-options'),
                        (args.rating, '--rating')):
        if given is not None and not args.durability:
            parser.error(f'{name} needs --durability')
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


def read_inputs(path: str, args, node_config: NodeConfig, summary=None, messages=None):
    """
    Read the inputs of the monitor from a bag.

    ``summary``: the bag's MCAP summary when already read; ``messages``: the input topics'
    messages when already read (``fast_mcap.read_channels``'s result, or the parts of a
    large file joined by ``chunk_ranges.join_parts``). Returns (kwargs for
    analyze_samples, reading time [s]).
    """
    t0 = time.perf_counter()
    if summary is None:
        _, summary = read_summary(path)
    wanted = input_topics(path, summary, args, node_config)
    joint_mode = _joint_mode(args, node_config)
    if messages is None:
        messages = fast_mcap.read_channels(path, wanted, summary)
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
                result.t_s.tolist(), result.speed_rad_s.tolist(), result.torque_n_m.tolist(),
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
              (result.torque_n_m, 'pinion torque [N*m]'),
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


@dataclass(frozen=True)
class DurabilityJob:
    """The durability outputs of each bag: options and rating data file."""

    config: object            # hypoid_ros.durability.config.DurabilityConfig
    rating_path: str

    def damage_model(self):
        """Return the DamageModel (built once per process)."""
        from hypoid_ros.cli.durability import damage_model_for
        return damage_model_for(self.rating_path, self.config.below_endurance)


@dataclass(frozen=True)
class FileJob:
    """Everything the analysis of one file needs (picklable: it travels to Dask workers)."""

    monitor_config: MonitorConfig
    node_config: NodeConfig
    output_dir: str
    speed_topic: str = '/pinion_speed'
    torque_topic: str = '/pinion_torque'
    joint_states: str = ''
    joint_name: str = ''
    plot: bool = True
    parquet: bool = True
    durability: Optional[DurabilityJob] = None
    # A fleet bag larger than this is read in parts of about this much compressed chunk
    # data, one task each, then analysed once (0: never).
    part_bytes: int = DEFAULT_PART_MB * 2**20


@dataclass
class FileReport:
    """What ``analyze_file`` found and wrote for one bag."""

    path: str
    result: object            # hypoid_ros.analysis.offline.AnalysisResult
    summary: object           # hypoid_ros.analysis.summary.Summary
    read_s: float
    core_s: float
    written: list
    durability: Optional[dict] = None   # durability_report's result with --durability
    mcap_summary: object = None         # the bag's MCAP summary (channels, metadata index)


def job_from_args(args) -> FileJob:
    """Build the FileJob of the command line (params file, gear pair, surface, topics)."""
    monitor_config, node_config = MonitorConfig(), NodeConfig()
    if args.params:
        monitor_config, node_config = load_params(args.params, args.node_name,
                                                  args.namespace)
    try:
        if args.gear_pair:
            node_config = node_config.with_values(gear_pair_path=args.gear_pair)
        if args.surface:
            node_config = node_config.with_values(surface_path=args.surface)
        if args.rating:
            node_config = node_config.with_values(rating_path=args.rating)
        if args.joint_states:
            node_config = node_config.with_values(
                input_mode=INPUT_MODE_JOINT_STATE,
                joint_name=args.joint_name or node_config.joint_name)
    except ConfigError as exc:
        raise ParamsError(str(exc)) from None
    durability = None
    if args.durability:
        from hypoid_ros.cli.durability import default_rating_path, durability_config
        durability = DurabilityJob(durability_config(args.durability_options),
                                   os.path.abspath(args.rating or default_rating_path()))
        durability.damage_model()   # a bad rating file is a usage error, before any bag
    return FileJob(monitor_config, node_config, args.output_dir, args.speed_topic,
                   args.torque_topic, args.joint_states or '', args.joint_name or '',
                   not args.no_plot, not args.no_parquet, durability,
                   int(args.part_mb * 2**20))


def write_parquet(path: str, result) -> None:
    """Write the per-sample table of write_csv, typed (NaN where a value is undefined)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    names = {int(v): Level(v).name for v in Level}
    state_text = [','.join(s) for s in result.states]
    table = pa.table({
        'time_s': result.t_s, 'speed_rad_s': result.speed_rad_s,
        'torque_n_m': result.torque_n_m, 'kv': result.kv, 'peak_force_n': result.peak_force_n,
        'level': pa.array([names[v] for v in result.level.tolist()]).dictionary_encode(),
        'state': pa.array([state_text[i] for i in result.state_index.tolist()]
                          ).dictionary_encode()})
    pq.write_table(table, path)


def analyze_file(path: str, job: FileJob, get_surface, mcap_summary=None,
                 messages=None) -> FileReport:
    """
    Analyse one bag and write its outputs; the single path of serial and fleet analysis.

    ``get_surface()`` returns the response surface; it is called after the bag is read, so
    a bag that cannot be analysed is reported before any surface build. ``mcap_summary``
    and ``messages``: see read_inputs (a large file read in parts). Raises AnalyzeError or
    BagError (one line, naming the file) for a file that cannot be analysed.
    """
    from hypoid_ros.analysis.offline import analyze_samples
    from hypoid_ros.analysis.summary import summarize
    from hypoid_ros.monitor.tooth_safety import load_tooth_safety, RatingLoadError
    t0 = time.perf_counter()
    if mcap_summary is None:
        _, mcap_summary = read_summary(path)
    summary_s = time.perf_counter() - t0
    inputs, read_s = read_inputs(path, job, job.node_config, mcap_summary, messages)
    read_s += summary_s
    surface = get_surface()
    try:
        # As the node: the rating of the gear pair, checked against the surface.
        safety = load_tooth_safety(job.node_config.rating_path, surface)
    except RatingLoadError as exc:
        raise AnalyzeError(str(exc)) from None
    t0 = time.perf_counter()
    result = analyze_samples(surface, job.monitor_config, safety=safety, **inputs)
    core_s = time.perf_counter() - t0
    summary = summarize(result, surface, job.monitor_config, safety)
    stem = os.path.splitext(os.path.basename(path))[0]
    written = []
    try:
        os.makedirs(job.output_dir, exist_ok=True)
        base = os.path.join(job.output_dir, f'{stem}_analysis')
        write_csv(base + '.csv', result)
        written.append(base + '.csv')
        if job.parquet:
            write_parquet(base + '.parquet', result)
            written.append(base + '.parquet')
        if job.plot:
            write_plot(base + '.png', result, os.path.basename(path))
            written.append(base + '.png')
    except OSError as exc:
        raise AnalyzeError(f'{job.output_dir}: {exc.strerror or exc}') from None
    durability = None
    if job.durability is not None:
        from hypoid_ros.cli.durability import file_durability
        durability = file_durability(job.output_dir, stem, result, surface,
                                     job.durability.damage_model(), job.durability.config,
                                     plots=job.plot)
        written.extend(durability['files'])
    return FileReport(path, result, summary, read_s, core_s, written, durability,
                      mcap_summary)


def run_tool(prog, run, args) -> int:
    """Run an offline tool's job; its errors as one line and the exit-code policy."""
    try:
        return run(args)
    except ParamsError as exc:
        return fail(prog, f'error: {exc}', USAGE)
    except (AnalyzeError, BagError) as exc:
        return fail(prog, f'error: {exc}', FAILURE)
    except KeyboardInterrupt:
        return 130


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    return run_tool('analyze', _run, _parse(argv))


def _run(args) -> int:
    from hypoid_ros.common.allocator import retain_freed_memory
    from hypoid_ros.fleet.inputs import expand_inputs, InputError
    retain_freed_memory()
    try:
        paths = expand_inputs(args.bags)
    except InputError as exc:
        raise AnalyzeError(str(exc)) from None
    # One plain file: the serial analysis with its printed summary; anything else a fleet.
    single = len(args.bags) == 1 and len(paths) == 1 and paths[0] == os.path.normpath(
        args.bags[0]) and not os.path.isdir(args.bags[0])
    fleet_mode = not single or args.fleet or args.scheduler or args.workers
    if args.output_dir is None:
        # Never loose files in the current directory: a folder per bag below ./analysis.
        args.output_dir = default_output_dir(None if fleet_mode or not paths else paths[0])
    job = job_from_args(args)
    if fleet_mode:
        from hypoid_ros.fleet.runner import run_fleet_cli
        return run_fleet_cli(paths, job, args)
    bag = paths[0]
    if not os.path.isfile(bag):
        # check_mcap gives the same answer; saying it before building a surface is kinder.
        read_summary(bag)
    report = analyze_file(bag, job, lambda: load_surface_for(job.node_config))
    _print_report(report)
    return 0


def _print_report(report: FileReport) -> None:
    from hypoid_ros.analysis.summary import format_summary
    summary, read_s, core_s = report.summary, report.read_s, report.core_s
    print(format_summary(summary, f'analysis of {report.path}'))
    if report.durability is not None:
        from hypoid_ros.cli.durability import format_summary as durability_summary
        # Without the list of files: the line below names them all.
        print(durability_summary(report.durability, report.path).rsplit('\n', 1)[0])
    duration = summary.end_s - summary.start_s
    speed = f', {duration / (read_s + core_s):.0f}x real time' if read_s + core_s > 0 else ''
    print(f'analysis: reading {read_s * 1e3:.1f} ms, monitor core {core_s * 1e3:.1f} ms'
          f'{speed}')
    print('wrote ' + ', '.join(report.written))


if __name__ == '__main__':
    sys.exit(main())
