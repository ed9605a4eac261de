"""
``calibrate RESONANCES`` or ``calibrate BAG...``: fit the gear pair to identified resonances.

Reads the identified resonances (YAML or JSON, docs/calibration.md section 6), or
identifies them in the housing vibration of bags (a run-up and a coast-down, as
``analyze`` does: README, Housing vibration), fits the
mesh stiffness scale and damping ratio, writes the calibrated gear pair file beside the
original (``<name>.calibrated.yaml``), prints the before/after table and writes the plot
of predicted against measured critical speeds. Exit codes: 0 done, 2 a refused file or
field (one line naming it), 1 a file that cannot be written.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import sys

from hypoid_ros.analysis.vibration_inputs import DEFAULT_VIBRATION_TOPIC
from hypoid_ros.bagio.vibration_cdr import AXES
from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, OneLineParser, run_tool


def _parser():
    parser = OneLineParser(
        prog='calibrate',
        description='Calibrate the gear pair model (mesh stiffness, damping ratio) to '
                    'resonances identified in a run-up or coast-down (docs/calibration.md).')
    parser.add_argument('inputs', nargs='+', metavar='INPUT',
                        help='a YAML or JSON file of identified resonances, or the bags '
                        '(.mcap files or bag folders) of a run-up and a coast-down: their '
                        'housing vibration is order-tracked and the resonances identified '
                        'as analyze does')
    parser.add_argument('--gear-pair', default=None,
                        help="gear pair YAML file (default: the resonance file's "
                        '`gear_pair`, else the bundled example pair)')
    parser.add_argument('-o', '--output', default=None,
                        help='calibrated gear pair file to write (default: '
                        '<gear pair>.calibrated.yaml beside the original)')
    parser.add_argument('--plot', default=None, metavar='PNG',
                        help='plot to write (default: the output with .png)')
    parser.add_argument('--no-plot', action='store_true', help='write no plot')
    parser.add_argument('--output-dir', default=None, metavar='DIR',
                        help='write the calibrated file and the plot into DIR (default: '
                        'beside the gear pair file)')
    parser.add_argument('--build-surface', action='store_true',
                        help='then build the response surface of the calibrated file, '
                        'where the monitor looks for it (beside the file)')
    bags = parser.add_argument_group('bags (README, Housing vibration)')
    bags.add_argument('--vibration-topic', default=DEFAULT_VIBRATION_TOPIC, metavar='TOPIC',
                      help='sensor_msgs/LaserScan (or Imu) topic of the housing '
                      f'acceleration (default {DEFAULT_VIBRATION_TOPIC})')
    bags.add_argument('--imu-axis', choices=AXES, default='x',
                      help='linear_acceleration axis of an Imu topic (default x)')
    bags.add_argument('--joint-states', default='/joint_states', metavar='TOPIC',
                      help='sensor_msgs/JointState speed reference, by header stamp '
                      '(default /joint_states)')
    bags.add_argument('--joint-name', default='pinion', help='joint of --joint-states '
                      '(default pinion)')
    bags.add_argument('--speed-topic', default=None, metavar='TOPIC',
                      help='read the speed from std_msgs/Float64 [rad/s] on TOPIC (and the '
                      'torque from --torque-topic) instead of the joint states')
    bags.add_argument('--torque-topic', default='/pinion_torque', metavar='TOPIC',
                      help='std_msgs/Float64 torque with --speed-topic (default '
                      '/pinion_torque)')
    parser.add_argument('--transfer-gain', type=float, default=None, metavar='GAIN',
                        help='housing transfer gain [m/s^2 per N] known from elsewhere: '
                        "the peak amplitudes then fit the TE scale (needs the file's "
                        '`torques_n_m`)')
    return parser


def _is_bag(path):
    from hypoid_ros.bagio.bag_folder import is_bag_folder
    return path.endswith('.mcap') or is_bag_folder(path)


def _from_bags(args, config):
    from hypoid_ros.analysis.bag_calibration import calibrate_bags
    from hypoid_ros.analysis.vibration_inputs import SpeedSource
    from hypoid_ros.analysis.vibration_run import summary_lines, VibrationJob
    if args.speed_topic:
        speed = SpeedSource(joint_states=None, speed_topic=args.speed_topic,
                            torque_topic=args.torque_topic)
    else:
        speed = SpeedSource(joint_states=args.joint_states, joint_name=args.joint_name)
    job = VibrationJob(topic=args.vibration_topic, required=True, imu_axis=args.imu_axis)
    found = calibrate_bags(args.inputs, config, job, speed, args.transfer_gain)
    for path, run in zip(args.inputs, found.runs):
        print('{}:'.format(path))
        print('\n'.join(summary_lines(run)))
    return found.calibration


def _from_file(args, config):
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    from hypoid_ros.vibration.calibration import calibrate
    from hypoid_ros.vibration.resonance_file import to_resonances
    resonances = to_resonances(args.loaded.entries, GearPairAnalysis(config, warn=False))
    return calibrate(config, resonances, transfer_gain=args.transfer_gain,
                     torques_n_m=args.loaded.torques_n_m)


def _run(args):
    from hypoid_ros.dynamics.config import default_config_path, load_gear_pair
    from hypoid_ros.vibration.calibrated_file import calibrated_path, write_calibrated
    from hypoid_ros.vibration.calibration_report import plot_calibration, table_lines
    from hypoid_ros.vibration.housing_path_file import housing_path_path, write_housing_path
    from hypoid_ros.vibration.resonance_file import load_resonance_file
    bags = all(_is_bag(path) for path in args.inputs)
    if not bags and len(args.inputs) > 1:
        return fail('calibrate', 'error: one resonance file, or bags only: {}'.format(
            ' '.join(args.inputs)), 2)
    listed = None
    if not bags:
        args.loaded = load_resonance_file(args.inputs[0])
        listed = args.loaded.gear_pair_path
    gear_pair = args.gear_pair or listed or default_config_path()
    try:
        config = load_gear_pair(gear_pair)
    except OSError as exc:
        return fail('calibrate', 'error: {}: {}'.format(gear_pair, exc.strerror or exc), 2)
    calibration = (_from_bags if bags else _from_file)(args, config)
    output = args.output or calibrated_path(gear_pair)
    if args.output_dir and not args.output:
        output = os.path.join(args.output_dir, os.path.basename(output))
    try:
        if args.output_dir:
            os.makedirs(args.output_dir, exist_ok=True)
        written = write_calibrated(calibration, gear_pair, output)
        print('\n'.join(table_lines(calibration)))
        print('wrote', written)
        if calibration.path.gain is not None:
            # The node's vibration_transfer_path: the measured orders against the model's.
            print('wrote', write_housing_path(housing_path_path(written),
                                              calibration.path.path()))
        if not args.no_plot:
            png = args.plot or os.path.splitext(output)[0] + '.png'
            print('wrote', plot_calibration(calibration, png))
        if args.build_surface:
            from hypoid_ros.analysis.bag_calibration import build_calibrated_surface
            from hypoid_ros.cli.build_surface import ProgressBar
            print('wrote', build_calibrated_surface(written, ProgressBar()))
    except OSError as exc:
        return fail('calibrate', 'error: {}: {}'.format(exc.filename or output,
                                                        exc.strerror or exc), FAILURE)
    return OK


def main(argv=None):
    """Run the calibration; return the exit code (0 ok, 1 write failure, 2 refused input)."""
    args, code = _parser().parse_or_code(argv)
    if args is None:
        return code
    return run_tool('calibrate', _run, args)


if __name__ == '__main__':
    sys.exit(main())
