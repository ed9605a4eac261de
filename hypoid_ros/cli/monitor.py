"""
The ``monitor`` executable: the monitor node, with a signal during start-up ending it quietly.

The node's modules import rclpy, numpy, scipy and the message packages, which takes a second
or two; Python's default handlers would end a Ctrl-C (or ``ros2 launch``'s SIGINT) in that
time with a KeyboardInterrupt traceback, and SIGTERM with -15. :func:`main` imports nothing
heavy first: it notes SIGINT and SIGTERM from its first instruction on (a handler that
raises could break a C extension's initialisation half way), and the node's process
(:mod:`hypoid_ros.ros.monitor_process`) takes the noted signals over with its own handlers
and stops before it starts anything.

Exit codes (README, "Exit codes"): 0 after a signal, also during start-up; 1 when start-up
fails (surface, rating) or the damage state could not be saved at shutdown; 2 for a
refused command line, ``--ros-args`` or parameter.

    monitor [-h] [--ros-args -p NAME:=VALUE ... | --params-file FILE]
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
import os
import signal
import sys


def main(args=None) -> int:
    """Console script ``monitor``; returns the exit code."""
    received = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, frame: received.append(number))
    code = _main(args, received)
    exit_on_signal(code)
    return code


def exit_on_signal(code):
    """
    From here on the process only ends: a signal ends it at once with ``code``.

    After the node has stopped, the interpreter still tears down rclpy, DDS and the modules;
    on a busy machine that can outlast ``ros2 launch``'s 5 s between SIGINT and SIGTERM,
    and with the default handler back in place SIGTERM would end an orderly exit with -15.
    Everything the node writes is written and closed by now; only stdio is flushed.
    """
    def finish(number, frame):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, finish)


def _main(args, received) -> int:
    from hypoid_ros.cli.exit_codes import OneLineParser
    argv = list(sys.argv[1:] if args is None else args)
    # Before --ros-args only the help flags are ours; everything after belongs to ROS.
    ours = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    parser = OneLineParser(prog='monitor', add_help=False)
    parser.add_argument('-h', '--help', action=_HelpAction, nargs=0)
    _, code = parser.parse_or_code(ours)
    if code is not None:
        return code
    return run(args, received=received)


class _HelpAction(argparse.Action):
    """``-h``: the node's usage and every parameter with its default, then exit 0."""

    def __call__(self, parser, namespace, values, option_string=None):
        print(usage())
        parser.exit(0)


def run(args=None, *, surface=None, received=None) -> int:
    """
    Run the monitor node until shutdown; return the process exit code.

    :param args: the command line for rclpy (None: ``sys.argv``).
    :param surface: a Surface to use instead of the configured one.
    :param received: shutdown signals noted before the call (see :func:`main`).
    """
    from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, USAGE
    from hypoid_ros.monitor.config import ConfigError
    from hypoid_ros.ros import monitor_process, ros_args
    from hypoid_ros.ros.monitor_startup import StartupError
    try:
        outcome = monitor_process.serve(args, surface=surface, received=received)
    except ros_args.RosArgsError as exc:
        return fail('monitor', f'--ros-args: {exc}', USAGE)
    except ConfigError:
        return USAGE        # the node's fatal log line names the parameter
    except StartupError:
        return FAILURE      # the node's fatal log line says why
    except ros_args.node_argument_errors() as exc:
        # Refused by the node, not by rcl's parser: said like the parser's refusals.
        return fail('monitor', f'--ros-args: {ros_args.describe_rcl_error(exc)}', USAGE)
    if outcome.stopped_early is not None:
        print(f'monitor: {signal.Signals(outcome.stopped_early).name} during start-up: '
              'stopped before the node started', file=sys.stderr, flush=True)
        return OK
    # Recorded damage lost: the node's log line says where.
    return FAILURE if outcome.damage_not_saved else OK


def usage() -> str:
    """Return the ``monitor --help`` text: invocation and every parameter with its default."""
    from dataclasses import fields, MISSING
    from hypoid_ros.monitor.config import MonitorConfig
    from hypoid_ros.params.node_config import NodeConfig
    lines = [
        'usage: monitor [-h] [--ros-args -p NAME:=VALUE ... | --params-file FILE]',
        '',
        'Live K_v, dynamic mesh force and resonance warnings from pinion speed and torque.',
        'Subscribes to pinion_speed, pinion_torque (std_msgs/Float64) or joint_states;',
        'publishes dynamic_load_factor, dynamic_mesh_force, pinion_mesh_force,',
        'resonance_warning, fatigue_damage and /diagnostics. Parameters (ros2 run',
        'hypoid_ros monitor --ros-args --params-file config/monitor.yaml):',
    ]
    for cls in (NodeConfig, MonitorConfig):
        for f in fields(cls):
            default = f.default if f.default is not MISSING else ''
            description = f.metadata.get('description', '')
            lines.append('  {:<28s} {!r:<14} {}'.format(f.name, default, description))
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
