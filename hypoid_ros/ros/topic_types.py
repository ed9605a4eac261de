"""
A topic offered or taken only in another message type: the endpoints never match.

DDS matches a subscription only with publishers of its own type; a publisher of, say,
``std_msgs/msg/Float32`` on ``pinion_speed`` is never matched and never heard from, and
without this check the node would only report its input as missing. The same holds for a
subscriber of an output in another type. Pure: the node gives the types the ROS graph
lists for the topic's publishers or subscribers.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Iterable, Optional


def type_mismatch(topic: str, expected: str, offered: Iterable[str]) -> Optional[str]:
    """
    Return the log line when ``topic`` has publishers, none of type ``expected``.

    :param offered: the message types of the topic's publishers (one per publisher).
    """
    types = sorted(set(offered))
    if not types or expected in types:
        return None
    return (f'{topic}: no publisher of {expected} (this node subscribes with it); offered '
            f'only as {", ".join(types)}, which never matches')


def subscriber_type_mismatch(topic: str, own_type: str, taken: Iterable[str]) -> Optional[str]:
    """Return the log line when ``topic`` has subscribers of a type other than ours."""
    others = sorted(set(taken) - {own_type})
    if not others:
        return None
    return (f'{topic}: subscribed to as {", ".join(others)}, which never matches (this node '
            f'publishes {own_type})')
