"""
``--ros-args`` handling shared by the executables, with one-line errors.

rcl parses the ROS arguments (remapping, namespace, parameters, params files, log levels);
a malformed rule or an unreadable params file becomes :class:`RosArgsError`, whose text is
rcl's explanation without its source locations, instead of a traceback from
``rclpy.init``. What rcl accepts but a node refuses when it is created (``-p
use_sim_time:=abc``, a node name remapped to an invalid one) is in
:func:`node_argument_errors`, for the executables to report in one line as well.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import re

from hypoid_ros.common.messages import one_line

# rcl appends ", at /path/file.c:123" for each frame of its error stack.
_LOCATION = re.compile(r',? at [^,]*\.[ch](?:pp)?:\d+')
_PREFIX = re.compile(r'^(failed to initialize rcl: |Failed to parse ROS arguments: )')


class RosArgsError(ValueError):
    """Arguments after ``--ros-args`` that rcl refuses; ``str()`` is one line."""


def describe_rcl_error(exc) -> str:
    """Return the rcl message of ``exc`` as one line, without file:line locations."""
    text = _PREFIX.sub('', _LOCATION.sub('', str(exc)).strip())
    return one_line(text)


def node_argument_errors():
    """
    Return the rclpy exceptions a Node raises at creation for ROS arguments it refuses.

    A parameter override of the wrong type (``use_sim_time:=abc``, which every node
    declares) and remapped names that are not valid.
    """
    from rclpy.exceptions import NameValidationException, ParameterException
    return (ParameterException, NameValidationException)


def split_ros_args(prog: str, argv):
    """
    Return ``argv`` without its ROS arguments (those after ``--ros-args``).

    The ROS arguments are parsed by rcl on the way, so a malformed rule raises
    :class:`RosArgsError` before anything starts.
    """
    from rclpy.utilities import remove_ros_args
    try:
        return remove_ros_args(args=[prog] + list(argv))[1:]
    except RuntimeError as exc:  # rclpy's RCLInvalidROSArgsError
        raise RosArgsError(describe_rcl_error(exc)) from None


def init(prog: str, argv, **kwargs) -> None:
    """``rclpy.init`` with ``[prog] + argv``; RosArgsError instead of rcl's RCLError."""
    import rclpy
    try:
        rclpy.init(args=[prog] + list(argv), **kwargs)
    except RuntimeError as exc:
        raise RosArgsError(describe_rcl_error(exc)) from None
