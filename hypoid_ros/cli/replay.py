"""
Play an MCAP bag's topics with their recorded timing, like ``ros2 bag play``.

Any ``ros2msg``/``cdr`` MCAP whose message types are installed plays: the sample bags, the
node's own recordings, rosbag2's. Messages go out as recorded (serialized CDR, no decoding),
each at its log time scaled by ``--rate``; ``--clock`` publishes ``/clock`` from the bag
time (and then leaves a recorded ``/clock`` out, so there is one time source).

Message types are resolved only through installed interface packages (``pkg/msg/Type``,
:mod:`hypoid_ros.ros.interface_types`); each payload is checked to deserialize as its type
before it is published, and one that does not is left out and reported (exit status 1).
Arguments after ``--ros-args`` go to rcl: remapping (``-r /pinion_speed:=/speed``), a
namespace (``-r __ns:=/vehicle``), parameters (``-p use_sim_time:=true``), log levels.

    replay bags/wltc_class3b.mcap --rate 10 --clock 50 --topics /pinion_speed /pinion_torque \
        --ros-args -r __ns:=/vehicle
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import sys

from hypoid_ros.bagio.mcap_reading import BagError
from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, OneLineParser, USAGE
from hypoid_ros.ros import ros_args
from hypoid_ros.ros.replay import CLOCK_TOPIC, Playlist, ReplaySession


def _parse(argv):
    """Return ``(args, None)``, or ``(None, exit code)`` after --help or a refused line."""
    parser = OneLineParser(
        prog='replay', description='Play an MCAP bag with its recorded timing.',
        usage='%(prog)s [options] bag [--ros-args ROS_ARGS ...]',
        epilog='Arguments after --ros-args go to ROS: -r FROM:=TO remaps a topic, '
        '-r __ns:=/NS sets the namespace, -p NAME:=VALUE sets a parameter.')
    parser.add_argument('bag', help='.mcap file (ros2msg schemas, cdr messages) or a rosbag2 '
                        'bag folder (one run over its files)')
    parser.add_argument('--rate', type=float, default=1.0,
                        help='playback speed factor (default 1.0)')
    parser.add_argument('--clock', type=float, nargs='?', const=40.0, default=None,
                        metavar='HZ', help='publish /clock from the bag time at HZ '
                        '(default 40 Hz); a recorded /clock is then not played')
    parser.add_argument('-l', '--loop', action='store_true', help='play again and again')
    parser.add_argument('--topics', nargs='+', metavar='TOPIC', help='play only these topics')
    parser.add_argument('-d', '--delay', type=float, default=0.0,
                        help='seconds to wait before playing, /clock (with --clock) standing '
                        'at the bag start meanwhile (default 0)')
    parser.add_argument('--wait-for-subscribers', type=float, nargs='?', const=10.0,
                        default=None, metavar='TIMEOUT',
                        help='before playing, wait until each topic has a subscriber '
                        '(at most TIMEOUT s, default 10)')
    return parser.parse_or_code(argv, check=_check)


def _check(parser, args) -> None:
    """Refuse values the player cannot use (``parser.error``)."""
    if not args.rate > 0:
        parser.error('--rate must be > 0')
    if args.clock is not None and not args.clock > 0:
        parser.error('--clock HZ must be > 0')
    if args.delay < 0:
        parser.error('--delay must be >= 0')


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (README, "Exit codes")."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        own = ros_args.split_ros_args('replay', argv)
    except ros_args.RosArgsError as exc:
        return fail('replay', f'--ros-args: {exc}', USAGE)
    args, code = _parse(own)
    if args is None:
        return code
    exclude = (CLOCK_TOPIC,) if args.clock else ()
    try:
        playlist = Playlist(args.bag, args.topics, exclude)
    except BagError as exc:
        return fail('replay', exc)
    status = OK
    try:
        with ReplaySession(argv, playlist, args.rate, args.clock) as player:
            print(f'replay: {args.bag}: {len(playlist.topics)} topics, '
                  f'{playlist.duration_s:.3f} s of bag time at rate {args.rate:g}', flush=True)
            if args.wait_for_subscribers is not None:
                if not player.wait_for_subscribers(args.wait_for_subscribers):
                    print('replay: not every topic has a subscriber; playing anyway',
                          file=sys.stderr, flush=True)
            if args.delay:
                player.hold(args.delay)
            while player.play_once() and args.loop:
                pass
            player.wait_for_acks(2.0)
            print(f'replay: {player.published} messages published', flush=True)
            if player.invalid:
                topic, log_time = player.first_invalid
                status = fail('replay', f'{args.bag}: {player.invalid} messages left out: '
                              'their payload is not valid CDR of the topic type (first: '
                              f'{topic} at log time {log_time} ns)', FAILURE)
    except ros_args.RosArgsError as exc:
        status = fail('replay', f'--ros-args: {exc}', USAGE)
    except BagError as exc:
        status = fail('replay', exc)
    except ros_args.node_argument_errors() as exc:
        status = fail('replay', f'--ros-args: {ros_args.describe_rcl_error(exc)}', USAGE)
    return status


if __name__ == '__main__':
    sys.exit(main())
