"""``make_fleet``: write a synthetic fleet of bags (:mod:`hypoid_ros.fleet.synthetic`)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import sys

from hypoid_ros.cli.exit_codes import fail, OK, OneLineParser
from hypoid_ros.fleet.synthetic import CYCLES, write_fleet


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    parser = OneLineParser(prog='make_fleet', description='Write a synthetic fleet of bags: '
                           'the bundled cycles at per-asset speed and torque scales.')
    parser.add_argument('--output-dir', required=True, help='directory to write into')
    parser.add_argument('--assets', type=int, default=40, help='number of bags (default 40)')
    parser.add_argument('--seed', type=int, default=0, help='seed of the per-asset scales')
    parser.add_argument('--cycles', nargs='+', choices=CYCLES, default=list(CYCLES),
                        help='bundled cycles to take in turn (default: all three)')
    args, code = parser.parse_or_code(argv)
    if args is None:
        return code
    try:
        paths = write_fleet(args.output_dir, args.assets, args.seed, tuple(args.cycles))
    except (OSError, ValueError) as exc:
        return fail('make_fleet', f'error: {exc}')
    print(f'wrote {len(paths)} bags under {args.output_dir}')
    return OK


if __name__ == '__main__':
    sys.exit(main())
