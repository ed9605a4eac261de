"""
``calibrate RESONANCES``: fit the gear pair to identified resonances, write the calibrated file.

Reads the identified resonances (YAML or JSON, docs/calibration.md section 6), fits the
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

from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, OneLineParser, run_tool


def _parser():
    parser = OneLineParser(
        prog='calibrate',
        description='Calibrate the gear pair model (mesh stiffness, damping ratio) to '
                    'resonances identified in a run-up or coast-down (docs/calibration.md).')
    parser.add_argument('resonances', help='YAML or JSON file of identified resonances')
    parser.add_argument('--gear-pair', default=None,
                        help="gear pair YAML file (default: the resonance file's "
                        '`gear_pair`, else the bundled example pair)')
    parser.add_argument('-o', '--output', default=None,
                        help='calibrated gear pair file to write (default: '
                        '<gear pair>.calibrated.yaml beside the original)')
    parser.add_argument('--plot', default=None, metavar='PNG',
                        help='plot to write (default: the output with .png)')
    parser.add_argument('--no-plot', action='store_true', help='write no plot')
    parser.add_argument('--transfer-gain', type=float, default=None, metavar='GAIN',
                        help='housing transfer gain [m/s^2 per N] known from elsewhere: '
                        "the peak amplitudes then fit the TE scale (needs the file's "
                        '`torques_n_m`)')
    return parser


def _run(args):
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    from hypoid_ros.dynamics.config import default_config_path, load_gear_pair
    from hypoid_ros.vibration.calibrated_file import calibrated_path, write_calibrated
    from hypoid_ros.vibration.calibration import calibrate
    from hypoid_ros.vibration.calibration_report import plot_calibration, table_lines
    from hypoid_ros.vibration.resonance_file import load_resonance_file, to_resonances
    loaded = load_resonance_file(args.resonances)
    gear_pair = args.gear_pair or loaded.gear_pair_path or default_config_path()
    try:
        config = load_gear_pair(gear_pair)
    except OSError as exc:
        return fail('calibrate', 'error: {}: {}'.format(gear_pair, exc.strerror or exc), 2)
    resonances = to_resonances(loaded.entries, GearPairAnalysis(config, warn=False))
    calibration = calibrate(config, resonances, transfer_gain=args.transfer_gain,
                            torques_n_m=loaded.torques_n_m)
    output = args.output or calibrated_path(gear_pair)
    try:
        written = write_calibrated(calibration, gear_pair, output)
        print('\n'.join(table_lines(calibration)))
        print('wrote', written)
        if not args.no_plot:
            png = args.plot or os.path.splitext(output)[0] + '.png'
            print('wrote', plot_calibration(calibration, png))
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
