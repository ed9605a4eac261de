"""
What the monitor node loads before it can start: the response surface and the rating.

Failures that leave nothing to monitor are :class:`StartupError` (the message says why) or
:class:`~hypoid_ros.monitor.config.ConfigError` (a parameter is refused, named).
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

from hypoid_ros.monitor.config import ConfigError
from hypoid_ros.monitor.tooth_safety import load_tooth_safety, RatingLoadError
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.surface.location import load_configured_surface, surface_files, SurfaceLoadError


class StartupError(RuntimeError):
    """Start-up cannot complete (configuration, gear pair or surface); the message says why."""


def default_mcap_directory() -> str:
    """Return ``$ROS_HOME/hypoid_ros/mcap`` (``ROS_HOME`` defaults to ``~/.ros``)."""
    ros_home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return os.path.join(ros_home, 'hypoid_ros', 'mcap')


def load_surface(config: NodeConfig, logger=None):
    """Load the response surface named by ``config`` (building it where allowed)."""
    files = surface_files(config.gear_pair_path, config.surface_path,
                          config.surface_options_path)
    try:
        return load_configured_surface(files, config.allow_build,
                                       log=logger.info if logger is not None else None,
                                       warn=logger.warning if logger is not None else None)
    except SurfaceLoadError as exc:
        raise StartupError(str(exc)) from exc


def load_surface_and_safety(config: NodeConfig, logger):
    """
    Return ``(surface, tooth safety)`` named by ``config``.

    :raises ConfigError: ``rating_path`` cannot be read.
    :raises StartupError: the surface cannot be loaded or built, or the rating data is
        refused.
    """
    surface = load_surface(config, logger)
    try:
        safety = load_tooth_safety(config.rating_path, surface)
    except RatingLoadError as exc:
        if exc.unreadable:
            raise ConfigError('rating_path', config.rating_path,
                              f'a readable rating data file ({exc})') from None
        raise StartupError(str(exc)) from exc
    return surface, safety
