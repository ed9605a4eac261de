"""
Offline analysis of bags: the monitor core over their speed and torque, without DDS.

    analyze bags/wltc_class3b.mcap --output-dir out --params config/monitor.yaml
    analyze fleet/ 'logs/*/*.mcap' --output-dir out --workers 2
    analyze fleet/ --output-dir out --scheduler tcp://scheduler-host:8786

Prints a summary (time in each resonance band, maximum K_v, warnings, contact-loss events,
light-load time, invalid/stale/out-of-range counts) and writes ``<stem>_analysis.csv`` (one
row per output sample) and ``<stem>_analysis.png`` (speed, torque and K_v over time, WARN
spans yellow, ERROR red). A bag with housing vibration (LaserScan ``/housing_vibration``,
or ``--vibration-topic`` / ``--imu-topic``) is also order-tracked: ``<stem>_orders.csv``,
``<stem>_resonances.csv``, ``<stem>_order_map.png``, ``<stem>_order_cuts.png`` and one
printed line per resonance (README, Housing vibration). Samples reach the core in the
bag's log-time order with their log times, as the node receives a replay with
``use_sim_time``. Errors are one line on stderr
and exit status 1 (2 for bad arguments or an invalid params file).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import replace
import math
import os
import sys

from hypoid_ros.analysis.durability_run import durability_config
from hypoid_ros.analysis.errors import AnalyzeError, ParamsError
from hypoid_ros.analysis.inputs import load_params
from hypoid_ros.analysis.job import (
    analyze_file, DEFAULT_PART_MB, DurabilityJob, FileJob, FileReport, load_surface_for)
from hypoid_ros.analysis.vibration_inputs import DEFAULT_VIBRATION_TOPIC
from hypoid_ros.analysis.vibration_run import params_vibration_job, VibrationJob
from hypoid_ros.bagio.bag_folder import is_bag_folder
from hypoid_ros.bagio.mcap_reading import read_summary
from hypoid_ros.bagio.vibration_cdr import AXES
from hypoid_ros.cli.exit_codes import OneLineParser, run_tool
from hypoid_ros.common.paths import ANALYSIS_DIR, default_output_dir
from hypoid_ros.monitor.config import ConfigError, MonitorConfig
from hypoid_ros.params.node_config import INPUT_MODE_JOINT_STATE, NodeConfig
from hypoid_ros.params.params_file import MONITOR_NODE_NAME
from hypoid_ros.rating.data import rating_file


def _parser():
    parser = OneLineParser(
        prog='analyze', description='Run the resonance monitor over MCAP bags, offline.')
    parser.add_argument('bags', nargs='+', metavar='BAG', help='.mcap files (ros2msg '
                        'schemas, cdr messages), rosbag2 bag folders (one run over their '
                        'files), directories of them or glob patterns; more than one bag is '
                        'analysed as a fleet on Dask')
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
    parser.add_argument('--no-plot', action='store_true', help='do not write the PNGs')
    parser.add_argument('--all-bands', action='store_true', help='list every critical band '
                        'in the printed summary (default: the bands the bag visited or '
                        'could breach at its torques, at most 15, smallest margin first)')
    parser.add_argument('--no-parquet', action='store_true', help='do not write the '
                        'per-sample Parquet table')
    vibration = parser.add_argument_group(
        'housing vibration (tracked when the bag has the topic; README, Housing vibration)')
    vibration.add_argument('--vibration-topic', metavar='TOPIC', help='sensor_msgs/LaserScan '
                           'blocks of housing acceleration (default '
                           f'{DEFAULT_VIBRATION_TOPIC}; given: the bag must have it)')
    vibration.add_argument('--imu-topic', metavar='TOPIC', help='read the housing '
                           'acceleration from sensor_msgs/Imu on TOPIC instead (one sample '
                           'per message; orders above its anti-alias limit are NaN)')
    vibration.add_argument('--imu-axis', choices=AXES, default='x', help="axis of the Imu's "
                           'linear_acceleration (default x)')
    vibration.add_argument('--no-vibration', action='store_true', help='do not track the '
                           'housing vibration even when the bag has it')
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
    return parser


def _check(parser, args):
    if args.workers is not None and args.workers < 1:
        parser.error(f'--workers {args.workers}: must be at least 1')
    if not (args.part_mb >= 0.0 and math.isfinite(args.part_mb)):
        parser.error(f'--part-mb {args.part_mb!r}: expected a number >= 0')
    if args.workers is not None and args.scheduler:
        parser.error('--workers applies to the LocalCluster, not to --scheduler')
    if args.joint_name is not None and not args.joint_states:
        parser.error('--joint-name needs --joint-states')
    if args.imu_topic and args.vibration_topic:
        parser.error('--imu-topic and --vibration-topic: give one vibration input')
    if args.no_vibration and (args.imu_topic or args.vibration_topic):
        parser.error('--no-vibration with a vibration topic')
    for given, name in ((args.durability_options, '--durability-options'),
                        (args.rating, '--rating')):
        if given is not None and not args.durability:
            parser.error(f'{name} needs --durability')


def _parse(argv):
    """Return the arguments of ``argv``; UsageError (one line) for a refused command line."""
    parser = _parser()
    args = parser.parse_args(argv)
    _check(parser, args)
    return args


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
        durability = DurabilityJob(durability_config(args.durability_options),
                                   os.path.abspath(rating_file(args.rating)))
        durability.damage_model()   # a bad rating file is a usage error, before any bag
    return FileJob(monitor_config, node_config, args.output_dir, args.speed_topic,
                   args.torque_topic, args.joint_states or '', args.joint_name or '',
                   not args.no_plot, not args.no_parquet, durability,
                   int(args.part_mb * 2**20), _vibration_job(args, node_config))


def _vibration_job(args, node_config):
    if args.no_vibration:
        return None
    given = args.imu_topic or args.vibration_topic
    if args.params:
        # The node's vibration parameters (topics, axis, the tracker's settings); the
        # command line's topic and axis come first.
        job = params_vibration_job(args.params, args.node_name, args.namespace,
                                   node_config.gear_pair_path)
        if given:
            job = replace(job, topic=given, required=True, imu_axis=args.imu_axis)
        return job
    return VibrationJob(topic=given or DEFAULT_VIBRATION_TOPIC, required=bool(given),
                        imu_axis=args.imu_axis)


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    args, code = _parser().parse_or_code(argv, _check)
    return code if args is None else run_tool('analyze', _run, args)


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
        args.bags[0]) and (not os.path.isdir(args.bags[0]) or is_bag_folder(args.bags[0]))
    fleet_mode = not single or args.fleet or args.scheduler or args.workers
    if args.output_dir is None:
        # Never loose files in the current directory: a folder per bag below ./analysis.
        args.output_dir = default_output_dir(None if fleet_mode or not paths else paths[0])
    job = job_from_args(args)
    if fleet_mode:
        from hypoid_ros.fleet.runner import run_fleet_cli
        return run_fleet_cli(paths, job, args)
    bag = paths[0]
    if not (os.path.isfile(bag) or is_bag_folder(bag)):
        # check_mcap gives the same answer; saying it before building a surface is kinder.
        read_summary(bag)
    report = analyze_file(bag, job, lambda: load_surface_for(job.node_config))
    _print_report(report, args.all_bands)
    return 0


def _print_report(report: FileReport, all_bands: bool = False) -> None:
    from hypoid_ros.analysis.summary import format_summary
    summary, read_s, core_s = report.summary, report.read_s, report.core_s
    print(format_summary(summary, f'analysis of {report.path}', all_bands))
    if report.durability is not None:
        from hypoid_ros.cli.durability import format_summary as durability_summary
        # Without the list of files: the line below names them all.
        print(durability_summary(report.durability, report.path).rsplit('\n', 1)[0])
    duration = summary.end_s - summary.start_s
    speed = f', {duration / (read_s + core_s):.0f}x real time' if read_s + core_s > 0 else ''
    if report.vibration is not None:
        from hypoid_ros.analysis.vibration_run import summary_lines
        print('\n'.join(summary_lines(report.vibration)))
    print(f'analysis: reading {read_s * 1e3:.1f} ms, monitor core {core_s * 1e3:.1f} ms'
          f'{speed}')
    print('wrote ' + ', '.join(report.written))


if __name__ == '__main__':
    sys.exit(main())
