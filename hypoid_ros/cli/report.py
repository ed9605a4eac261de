"""
``report``: a gear engineer's report of a hypoid pair (``ros2 run hypoid_ros report``).

Prints the report of :mod:`hypoid_ros.validation.model_report` (geometry, static loads,
natural frequencies, critical speeds, K_v beside the article's table and the standards,
the K_v bounds and the assumptions in use); ``--plot DIR`` writes its plots.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import sys

from hypoid_ros.cli.exit_codes import OneLineParser, UsageError
from hypoid_ros.dynamics import config as cfg
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.rating.data import rating_file
from hypoid_ros.validation.model_report import write_plots, write_report


def _parser():
    parser = OneLineParser(
        prog='report',
        description='Dynamic load report of a hypoid gear pair (docs/theory.md).')
    parser.add_argument('config', nargs='?', default=None,
                        help='gear pair YAML file (default: the package config/gear_pair.yaml)')
    parser.add_argument('--dof', choices=cfg.DOF_MODELS, default=None,
                        help='model size (default: options.dof_model of the file)')
    parser.add_argument('--damping', choices=cfg.DAMPING_MODELS, default=None,
                        help='damping reading (default: assumed.damping_model of the file)')
    parser.add_argument('--ratio', choices=cfg.RATIO_CHOICES, default=None,
                        help='ratio identity: keep the data or derive the pinion radius')
    parser.add_argument('--torque', type=float, default=None, metavar='N_M',
                        help='pinion torque (N m; default: pair.load_torque_N_m)')
    parser.add_argument('--speed-max', type=float, default=10000.0, metavar='RPM',
                        help='upper end of the speed range (rpm, default 10000)')
    parser.add_argument('--plot', metavar='DIR', default=None,
                        help='write kv_vs_speed.png and campbell.png into DIR')
    parser.add_argument('--rating', metavar='FILE', default=None,
                        help='rating YAML for the ISO 10300 / AGMA 2003 K_v comparison '
                             '(default: config/rating/gear_pair_rating.yaml with the '
                             'default gear pair, none otherwise)')
    return parser


def _rating_data(args):
    """Load the rating data the comparison uses, or None (see the --rating help)."""
    from hypoid_ros.rating.data import load_rating_data
    if args.rating:
        return load_rating_data(args.rating)
    if args.config is None:
        return load_rating_data(rating_file())
    return None


def main(argv=None):
    """Run the report; returns the process exit code (0 ok, 2 bad arguments or input)."""
    args, code = _parser().parse_or_code(argv)
    if args is None:
        return code
    try:
        if not args.speed_max > 0.0 or not math.isfinite(args.speed_max):
            raise UsageError('--speed-max must be a positive number of rpm')
        if args.torque is not None and not math.isfinite(args.torque):
            raise UsageError('--torque must be a finite number')
        config = cfg.load_gear_pair(args.config)
        if args.ratio:
            from dataclasses import replace
            config = replace(config, ratio_identity=args.ratio)
        analysis = GearPairAnalysis(config, dof_model=args.dof, damping_model=args.damping,
                                    warn=False)
        torque = config.load_torque_n_m if args.torque is None else args.torque
        if torque == 0.0:
            raise UsageError('--torque must be non-zero (K_v is referenced to the load)')
        try:
            rating_data = _rating_data(args)
        except cfg.ConfigError as exc:
            raise UsageError('invalid rating data: {}'.format(exc))
        result = write_report(sys.stdout, analysis, torque, args.speed_max, rating_data)
        if args.plot:
            paths = write_plots(args.plot, analysis, *result, speed_max=args.speed_max,
                                torque=torque)
            print()
            for path in paths:
                print('wrote {}'.format(path))
    except UsageError as exc:
        sys.stderr.write('report: error: {}\n'.format(exc))
        return 2
    except cfg.ConfigError as exc:
        sys.stderr.write('report: error: invalid gear pair data: {}\n'.format(exc))
        return 2
    except OSError as exc:
        sys.stderr.write('report: error: {}: {}\n'.format(
            exc.filename or args.config or args.plot, exc.strerror or exc))
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
