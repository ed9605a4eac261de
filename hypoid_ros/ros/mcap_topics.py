"""
What a recording needs to know about each topic: type, ``ros2msg`` schema text, QoS, hash.

``offered_qos_profiles`` is written as rosbag2 Jazzy writes it, the schema is the installed
``.msg`` definition (:mod:`hypoid_ros.ros.ros2msg_schema`), and :class:`TopicRegistry` holds
the declared topics for the threads of a recorder.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import functools
import threading

from hypoid_ros.ros.ros2msg_schema import (
    cdr_length, definition_text, is_fixed_size, type_hash, type_name)
from rclpy.qos import QoSProfile
from rclpy.serialization import serialize_message

# rmw reports an infinite duration as this pair; rosbag2 stores what the rmw reports.
_INFINITE_SEC = 9223372036
_INFINITE_NSEC = 854775807


def _duration_yaml(duration) -> str:
    nanoseconds = getattr(duration, 'nanoseconds', 0)
    if nanoseconds <= 0 or nanoseconds >= _INFINITE_SEC * 10**9 + _INFINITE_NSEC:
        # Unspecified (0) means "rmw default", which Fast DDS reports as infinite.
        sec, nsec = _INFINITE_SEC, _INFINITE_NSEC
    else:
        sec, nsec = divmod(nanoseconds, 10**9)
    return f'\n    sec: {sec}\n    nsec: {nsec}'


# What a "system default" policy resolves to in the rmw, which is what a recording of the
# live graph would show.
_SYSTEM_DEFAULTS = {
    'history': 'keep_last',
    'reliability': 'reliable',
    'durability': 'volatile',
    'liveliness': 'automatic',
}


def _policy_name(kind: str, policy) -> str:
    name = getattr(policy, 'name', None)
    if not name:
        return 'unknown'
    name = name.lower()
    return _SYSTEM_DEFAULTS[kind] if name == 'system_default' else name


def offered_qos_yaml(qos_profiles) -> str:
    """
    Return ``offered_qos_profiles`` for rclpy QoS profiles, as rosbag2 Jazzy writes it.

    rosbag2 (QoS serialization version 9) dumps a YAML sequence with policy names as rmw
    spells them (``keep_last``, ``reliable``, ``volatile``, ``automatic``) and durations as
    ``sec``/``nsec`` maps. System-default policies and unspecified durations are written as
    the rmw resolves them (keep_last, reliable, volatile, automatic; infinite).
    """
    if not isinstance(qos_profiles, (list, tuple)):
        qos_profiles = [qos_profiles]
    items = []
    for qos in qos_profiles:
        avoid = 'true' if qos.avoid_ros_namespace_conventions else 'false'
        items.append('\n'.join((
            '- history: ' + _policy_name('history', qos.history),
            f'  depth: {int(qos.depth)}',
            '  reliability: ' + _policy_name('reliability', qos.reliability),
            '  durability: ' + _policy_name('durability', qos.durability),
            '  deadline:' + _duration_yaml(qos.deadline),
            '  lifespan:' + _duration_yaml(qos.lifespan),
            '  liveliness: ' + _policy_name('liveliness', qos.liveliness),
            '  liveliness_lease_duration:' + _duration_yaml(qos.liveliness_lease_duration),
            '  avoid_ros_namespace_conventions: ' + avoid)))
    return '\n'.join(items)


def default_qos_profile():
    """Return the profile assumed when none is given: rclpy's default, reliable, depth 10."""
    return QoSProfile(depth=10)


@functools.lru_cache(maxsize=None)
def _may_pad(msg_type) -> bool:
    return not is_fixed_size(msg_type)


def serialize(msg) -> bytes:
    """
    Return the CDR bytes of ``msg`` as a subscription receives them.

    ``serialize_message`` may return a buffer longer than the CDR stream for types with
    sequences or strings (see ros2msg_schema.cdr_length); the extra bytes are cut, so what
    is published and what is recorded is exactly the message.
    """
    data = serialize_message(msg)
    if _may_pad(type(msg)):
        length = cdr_length(msg)
        if length is not None and length < len(data):
            data = data[:length]
    return data


@dataclasses.dataclass(frozen=True)
class TopicInfo:
    """What an MCAP file needs to know about a topic: type, schema text, QoS, type hash."""

    topic: str
    type_name: str
    definition: str
    offered_qos_profiles: str
    type_hash: str = ''

    @classmethod
    def for_type(cls, topic: str, msg_type, qos_profile=None, *, hashed: bool = False
                 ) -> 'TopicInfo':
        """
        Describe ``topic`` carrying ``msg_type``, resolving the installed .msg text.

        ``qos_profile``: one rclpy QoS profile or a list of them (one per publisher);
        ``hashed``: also look up the RIHS01 type hash (``topic_type_hash``).
        """
        name = type_name(msg_type)
        qos = default_qos_profile() if qos_profile is None else qos_profile
        return cls(topic, name, definition_text(name), offered_qos_yaml(qos),
                   type_hash(name) if hashed else '')

    def channel_metadata(self) -> dict:
        """Return the channel metadata map as rosbag2's MCAP storage writes it."""
        metadata = {'offered_qos_profiles': self.offered_qos_profiles}
        if self.type_hash:
            metadata['topic_type_hash'] = self.type_hash
        return metadata


class TopicRegistry:
    """The topics declared for recording, shared by the caller's and the writer's thread."""

    def __init__(self):
        """Start with no topic."""
        self._lock = threading.Lock()
        self._infos = {}
        self._types = {}

    def add(self, topic: str, msg_type, qos_profile=None) -> None:
        """
        Declare a topic: its schema and channel go into the files from its first message on.

        ``qos_profile``: the offered QoS (one profile or one per publisher); see
        ``set_offered_qos`` to replace it once the publishers are known. Raises TypeError
        for a class that is not a ROS 2 message and LookupError when its .msg definition
        is not installed; re-adding a topic with another type is a ValueError.
        """
        with self._lock:
            known = self._types.get(topic)
            if known is not None:
                if known is not msg_type:
                    raise ValueError(f'topic {topic} already recorded as {known.__name__}')
                return
            self._infos[topic] = TopicInfo.for_type(topic, msg_type, qos_profile, hashed=True)
            self._types[topic] = msg_type

    def set_offered_qos(self, topic: str, qos_profiles, type_hash: str = '') -> None:
        """
        Record ``qos_profiles`` (the publishers' offered QoS) for ``topic`` from now on.

        Files whose channel of ``topic`` is already written keep the previous profiles;
        ``type_hash`` (RIHS01 string, e.g. as the graph reports it) replaces the installed
        one when given.
        """
        with self._lock:
            info = self._infos[topic]
            self._infos[topic] = dataclasses.replace(
                info, offered_qos_profiles=offered_qos_yaml(qos_profiles),
                type_hash=type_hash or info.type_hash)

    def type_of(self, topic: str):
        """Return the message type declared for ``topic`` (None: not declared)."""
        return self._types.get(topic)

    def info(self, topic: str) -> TopicInfo:
        """Return the TopicInfo of a declared topic."""
        with self._lock:
            return self._infos[topic]

    def infos(self) -> list:
        """Return the TopicInfo of every declared topic."""
        with self._lock:
            return list(self._infos.values())
