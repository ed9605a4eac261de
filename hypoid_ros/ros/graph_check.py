"""
The node's endpoints that can never match a peer: another message type or incompatible QoS.

The monitor node creates its publishers and subscriptions without rclpy's default QoS
event handlers (:data:`NO_PUBLISHER_EVENTS`, :data:`NO_SUBSCRIPTION_EVENTS`): each handler
is a waitable that the executor visits at every wake-up, two per endpoint at about 5 us
each, which at 1 kHz input is several per cent of a core. :class:`GraphCheck` reports what
those handlers would have logged from the ROS graph instead, one topic per timer tick: a
peer whose QoS is incompatible (``rclpy.qos.qos_check_compatible``), and a topic offered
or taken only in another message type (which DDS reports nowhere: the endpoints never
match). Each finding is logged once, when it appears or changes.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
from typing import Iterable, Optional, Tuple

from hypoid_ros.ros.ros2msg_schema import type_name
from hypoid_ros.ros.topic_types import subscriber_type_mismatch, type_mismatch
from rclpy.duration import Duration
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.qos import qos_check_compatible, QoSCompatibility

NO_PUBLISHER_EVENTS = PublisherEventCallbacks(use_default_callbacks=False)
NO_SUBSCRIPTION_EVENTS = SubscriptionEventCallbacks(use_default_callbacks=False)
# The graph gives an unbounded deadline, lifespan or lease as DDS's 'infinite' (2^31 - 1 s
# and more), which rcl's check takes for a bound: such a duration is compared as unset.
UNBOUNDED_NS = (2**31 - 1) * 10**9
DURATIONS = ('deadline', 'lifespan', 'liveliness_lease_duration')


def qos_mismatch(topic: str, own_qos, peers: Iterable[Tuple[str, object]],
                 own_is_publisher: bool) -> Optional[str]:
    """
    Return the log line when some of ``topic``'s peers have QoS incompatible with ours.

    :param peers: (node name, QoS profile) of each publisher of the topic (we subscribe)
        or each subscriber (we publish), as the ROS graph lists them.
    """
    bad = []
    for name, qos in peers:
        offered, requested = (own_qos, qos) if own_is_publisher else (qos, own_qos)
        compatibility, reason = qos_check_compatible(_bounded(offered), _bounded(requested))
        if compatibility == QoSCompatibility.ERROR:
            bad.append(f'{name} ({_reason(reason)})')
    if not bad:
        return None
    peer = 'subscriber' if own_is_publisher else 'publisher'
    return (f'{topic}: QoS incompatible with {peer}{"s" if len(bad) > 1 else ""} '
            f'{"; ".join(sorted(bad))}: never matched')


def _bounded(qos):
    unbounded = [name for name in DURATIONS if getattr(qos, name).nanoseconds >= UNBOUNDED_NS]
    if not unbounded:
        return qos
    qos = copy.copy(qos)
    for name in unbounded:
        setattr(qos, name, Duration())
    return qos


def _reason(text: str) -> str:
    # rcl's text reads 'ERROR: Volatile publisher and transient local subscription;' for
    # each policy at fault.
    parts = [part.strip() for part in text.split(';')]
    return '; '.join(part[len('ERROR:'):].strip() if part.startswith('ERROR:') else part
                     for part in parts if part)


class GraphCheck:
    """
    Round-robin check of a node's endpoints against the ROS graph; logs each finding once.

    :param node: the rclpy node; :param subscriptions: its subscriptions (checked against
        the topics' publishers); :param publishers: its publishers (against subscribers);
    :param log: called with each new finding (a line of text).
    """

    def __init__(self, node, subscriptions, publishers, log):
        self._node = node
        self._endpoints = [(s, False) for s in subscriptions] + [(p, True) for p in publishers]
        self._log = log
        self._next = 0
        self.findings = {}      # topic -> the lines last found (empty: none)

    def step(self) -> None:
        """Check the next endpoint (one graph look-up)."""
        if not self._endpoints:
            return
        endpoint, is_publisher = self._endpoints[self._next]
        self._next = (self._next + 1) % len(self._endpoints)
        self.check(endpoint, is_publisher)

    def check(self, endpoint, is_publisher: bool) -> None:
        """Check one endpoint now; log what is new."""
        node = self._node
        topic = endpoint.topic_name
        own_type = type_name(endpoint.msg_type)
        if is_publisher:
            peers = node.get_subscriptions_info_by_topic(topic)
            type_line = subscriber_type_mismatch(topic, own_type, [p.topic_type for p in peers])
        else:
            peers = node.get_publishers_info_by_topic(topic)
            type_line = type_mismatch(topic, own_type, [p.topic_type for p in peers])
        same_type = [p for p in peers if p.topic_type == own_type]
        qos_line = qos_mismatch(
            topic, endpoint.qos_profile,
            [(_full_name(p), p.qos_profile) for p in same_type], is_publisher)
        lines = tuple(line for line in (type_line, qos_line) if line is not None)
        known = self.findings.get(topic, ())
        for line in lines:
            if line not in known:
                self._log(line)
        self.findings[topic] = lines


def _full_name(info) -> str:
    namespace = info.node_namespace.rstrip('/')
    return f'{namespace}/{info.node_name}'
