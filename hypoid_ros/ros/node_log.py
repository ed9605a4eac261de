"""The monitor node's log lines at a judged level, throttled by ``log_throttle_s``."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.levels import Level


def log_at(node, level: Level, text: str) -> None:
    """
    Log ``text`` on ``node``'s logger at the severity of ``level``.

    With ``node.node_config.log_throttle_s`` > 0, each severity logs at most once per that
    many seconds of the node clock.
    """
    throttle = node.node_config.log_throttle_s
    kw = {}
    if throttle > 0.0:
        kw = {'throttle_duration_sec': throttle,
              'throttle_time_source_type': node.get_clock()}
    logger = node.get_logger()
    # One call site per level, so a throttled WARN never hides an ERROR line.
    if level == Level.ERROR:
        logger.error(text, **kw)
    elif level in (Level.WARN, Level.STALE):
        logger.warning(text, **kw)
    else:
        logger.info(text, **kw)
