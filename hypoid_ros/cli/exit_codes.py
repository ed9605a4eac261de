"""
One exit-code policy and one-line error messages for every executable of the package.

Exit codes (README, "Exit codes"):

* 0 ``OK``: the job was done completely.
* 1 ``FAILURE``: a runtime failure, an unreadable or damaged input file, or data lost
  (``recover`` skipped damaged chunks).
* 2 ``USAGE``: a usage or configuration error: bad command line or ``--ros-args``, a
  parameter, gear pair, surface options or params file that is refused.

Error messages are one line (:mod:`hypoid_ros.common.messages`).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import argparse
import sys

from hypoid_ros.common.errors import ConfigurationError, InputDataError
from hypoid_ros.common.messages import one_line

OK = 0
FAILURE = 1
USAGE = 2


def fail(prog: str, message, code: int = FAILURE) -> int:
    """Print ``prog: message`` as one line on stderr; return ``code`` for ``main``."""
    print('{}: {}'.format(prog, one_line(message)), file=sys.stderr, flush=True)
    return code


class UsageError(Exception):
    """A command line the executable refuses (exit ``USAGE``), said in one line."""


class OneLineParser(argparse.ArgumentParser):
    """Argument errors as :class:`UsageError` (one line on stderr, no usage dump)."""

    def error(self, message):
        raise UsageError(message)

    def parse_or_code(self, argv, check=None):
        """
        Parse ``argv``: ``(args, None)``, or ``(None, exit code)`` when there is nothing to run.

        ``check(parser, args)``, when given, refuses combinations of arguments by
        ``parser.error``. The exit code is 0 after ``--help`` and ``USAGE`` for a refused
        command line, which is said in one line on stderr.
        """
        try:
            args = self.parse_args(argv)
            if check is not None:
                check(self, args)
            return args, None
        except SystemExit as exc:  # --help
            return None, int(exc.code or 0)
        except UsageError as exc:
            sys.stderr.write('{}: error: {}\n'.format(self.prog, one_line(exc)))
            return None, USAGE


def run_tool(prog, run, args) -> int:
    """
    Run a tool's job ``run(args)``; its refusals as one line and an exit status.

    The one policy of the executables: a ConfigurationError exits ``USAGE``, an
    InputDataError ``FAILURE`` (hypoid_ros.common.errors), Ctrl-C 130.
    """
    try:
        return run(args)
    except ConfigurationError as exc:
        return fail(prog, f'error: {exc}', USAGE)
    except InputDataError as exc:
        return fail(prog, f'error: {exc}', FAILURE)
    except KeyboardInterrupt:
        return 130
