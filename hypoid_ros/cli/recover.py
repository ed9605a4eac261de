"""
The ``recover`` executable: finish an unfinished or damaged MCAP file and say what was lost.

The copying is :func:`hypoid_ros.bagio.recover.recover`; this module parses the command
line, prints the result and maps it to the exit status.

Exit status (README, "Exit codes"): 0 when the input was intact (a file cut short after
its last complete chunk counts as intact up to there), 1 when a damaged record was skipped
or repaired, when messages had no readable channel, or when the input is not MCAP, 2 on a
usage error.

    recover hypoid_2026_01_01-12_00_00_0.mcap [-o fixed.mcap] [--force]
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

from hypoid_ros.bagio.mcap_salvage import BagError
from hypoid_ros.bagio.recover import default_output, recover
from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, OneLineParser, USAGE


def _places(records) -> str:
    """Return the first five (offset, length, reason) of ``records`` and how many more."""
    where = ', '.join(f'byte {s.offset} ({s.length} B: {s.reason})' for s in records[:5])
    more = len(records) - 5
    return where + (f' and {more} more' if more > 0 else '')


def _lost(result) -> list:
    """One phrase per kind of loss; empty when everything readable was kept."""
    lost = []
    if result['skipped']:
        lost.append(f'skipped {len(result["skipped"])} damaged records at '
                    f'{_places(result["skipped"])}')
    if result['orphaned']:
        lost.append(f'{result["orphaned"]} messages left out: their channel is unreadable')
    if result['finished'] and result['stopped'] is not None:
        # A finished file has a footer: ending before it is damage, not a killed recorder.
        lost.append(f'lost everything after: {result["stopped"]}')
    return lost


def main(argv=None) -> int:
    """Command line entry point; returns the exit status."""
    parser = OneLineParser(
        prog='recover', description='Rewrite an unfinished (killed recorder) or damaged '
        'MCAP file into a finished one holding every readable chunk; damaged chunks are '
        'skipped and reported (exit status 1).')
    parser.add_argument('input', help='unfinished or damaged .mcap file')
    parser.add_argument('-o', '--output', help='output file (default: INPUT.recovered.mcap)')
    parser.add_argument('-f', '--force', action='store_true',
                        help='overwrite the output file if it exists')
    args, code = parser.parse_or_code(argv)
    if args is None:
        return code
    output = args.output or default_output(args.input)
    if os.path.abspath(output) == os.path.abspath(args.input):
        return fail('recover', 'output must differ from input', USAGE)
    if os.path.lexists(output) and not args.force:
        return fail('recover', f'{output} exists (use --force to overwrite)', USAGE)
    try:
        result = recover(args.input, output)
    except BagError as exc:
        return fail('recover', exc)
    except OSError as exc:
        return fail('recover', f'{exc.filename or output}: {exc.strerror or exc}')
    span = ''
    if result['messages']:
        span = f', log time {result["first_ns"]} .. {result["last_ns"]} ns'
    state = ('input was complete' if result['stopped'] is None
             else f'input stops: {result["stopped"]}')
    print(f'recover: {result["messages"]} messages on {result["channels"]} channels{span} '
          f'written to {output} ({state})')
    lost = _lost(result)
    repaired = result['repaired'] and (f'kept {len(result["repaired"])} chunks with a '
                                       f'damaged opcode at {_places(result["repaired"])}')
    if lost:
        return fail('recover', f'{args.input}: data lost: ' + '; '.join(
            lost + [repaired] if repaired else lost), FAILURE)
    if repaired:
        return fail('recover', f'{args.input}: damaged, nothing lost: {repaired}', FAILURE)
    return OK


if __name__ == '__main__':
    sys.exit(main())
