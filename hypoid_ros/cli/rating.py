"""
``rating FILE``: ISO 10300 Method B1 and AGMA 2003 rating of a bevel or hypoid pair.

Prints every intermediate value with its equation number (``--json``: the same as JSON).
Exit codes: 0 ok, 2 bad arguments or bad rating data (one line on stderr naming the key
and the accepted range).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import math
import sys

from hypoid_ros.cli.exit_codes import OneLineParser
from hypoid_ros.rating.data import load_rating_data, RatingDataError
from hypoid_ros.rating.data import rating_file
from hypoid_ros.rating.rate import rate

# The headline values printed at the end of the text trace.
_SUMMARY_KEYS = ('F_mt1_N', 'n_E1_rpm', 'N', 'speed_range', 'K_v_method_b', 'K_v_method_c',
                 'K_v_agma', 'sigma_H_MPa', 'sigma_F1_MPa', 'sigma_F2_MPa', 'S_H', 'S_F1',
                 'S_F2')


def _parser():
    parser = OneLineParser(
        prog='rating',
        description='ISO 10300 Method B1 and AGMA 2003 rating of a bevel or hypoid gear '
                    'pair (docs/rating.md).')
    parser.add_argument('file', nargs='?', default=None,
                        help='rating YAML file (default: the package '
                             'config/rating/gear_pair_rating.yaml)')
    parser.add_argument('--json', action='store_true',
                        help='print the summary and the whole trace as JSON')
    return parser


def _jsonable(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def main(argv=None):
    """Run the rating; return the process exit code (0 ok, 2 bad arguments or data)."""
    args, code = _parser().parse_or_code(argv)
    if args is None:
        return code
    path = rating_file(args.file)
    try:
        summary, trace = rate(load_rating_data(path))
    except RatingDataError as exc:
        sys.stderr.write('rating: error: invalid rating data: {}\n'.format(exc))
        return 2
    except OSError as exc:
        sys.stderr.write('rating: error: {}: {}\n'.format(path, exc.strerror or exc))
        return 2
    except (ValueError, ArithmeticError) as exc:
        # Data that pass the range checks but give no real geometry (e.g. a tip inside
        # the base circle).
        sys.stderr.write('rating: error: {}: the data give no valid gear geometry: {}\n'
                         .format(path, exc))
        return 2
    if args.json:
        out = {key: _jsonable(value) for key, value in summary.items()}
        out['trace'] = [{k: _jsonable(v) for k, v in row.items()} for row in trace.as_dicts()]
        json.dump(out, sys.stdout, indent=1)
        sys.stdout.write('\n')
        return 0
    sys.stdout.write('ISO 10300 Method B1 / AGMA 2003 rating of {}\n'.format(path))
    for line in trace.lines():
        sys.stdout.write(line + '\n')
    sys.stdout.write('\n== Summary\n')
    for key in _SUMMARY_KEYS:
        value = summary[key]
        shown = value if isinstance(value, str) or value is None else '{:.6g}'.format(value)
        sys.stdout.write('  {:<16} {}\n'.format(key, shown))
    return 0


if __name__ == '__main__':
    sys.exit(main())
