"""``validation_report``: regenerate docs/validation.md and its plots from the code."""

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

from hypoid_ros.cli.exit_codes import OneLineParser
from hypoid_ros.validation.report import ALL_PLOT_FILES, generate


def _parser():
    parser = OneLineParser(
        prog='validation_report',
        description='Regenerate the validation report (Markdown) and its plots from the '
                    'code: dynamics validation cases, surface accuracy, comparison with the '
                    "article's K_v table.")
    parser.add_argument('--output', default=os.path.join('docs', 'validation.md'),
                        help='Markdown file to write (default: docs/validation.md)')
    parser.add_argument('--plots', default=os.path.join('docs', 'img'),
                        help='directory for the PNG plots (default: docs/img)')
    return parser


def main(argv=None, surface=None):
    """
    Regenerate the report; return the exit code (0 every case passed, 1 a case failed).

    ``surface``: a surface already built from the bundled configuration (generate's).
    """
    args, code = _parser().parse_or_code(argv)
    if args is None:
        return code
    _, results = generate(args.output, args.plots, surface)
    failed = [r for r in results if not r.passed]
    sys.stdout.write('wrote {} and {} plots in {}\n'.format(args.output, len(ALL_PLOT_FILES),
                                                            args.plots))
    for result in failed:
        sys.stdout.write('FAILED: {} {}\n'.format(result.title, result.variant))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
