# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The ``monitor`` executable: a signal during start-up ends it quietly, with exit code 0.

The node's module imports rclpy, numpy, scipy and the message packages, which takes a second
or two; Python's default handlers would end a Ctrl-C (or ``ros2 launch``'s SIGINT) in that
time with a KeyboardInterrupt traceback, and SIGTERM with -15. This module imports nothing
heavy: it notes SIGINT and SIGTERM from the first instruction on (a handler that raises
could break a C extension's initialisation half way), and the node's run takes the noted
signals over with its own handlers and stops before it starts anything.
"""

import signal
import sys


def main(args=None) -> int:
    """Console script ``monitor`` (see :func:`hypoid_ros.ros.monitor_node.main`)."""
    received = []
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda number, frame: received.append(number))
    from hypoid_ros.ros import monitor_node
    return monitor_node.main(args, received=received)


if __name__ == '__main__':
    sys.exit(main())
