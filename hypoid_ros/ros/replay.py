"""
Bag replay over rclpy: what a bag offers (Playlist) and its paced publishing (Player).

Any ``ros2msg``/``cdr`` MCAP whose message types are installed plays: the sample bags, the
node's own recordings, rosbag2's. Messages go out as recorded (serialized CDR, no decoding),
each at its log time scaled by the rate; a Player with a clock rate publishes ``/clock``
from the bag time (a Playlist then leaves a recorded ``/clock`` out, so there is one time
source). Message types are resolved only through installed interface packages
(``pkg/msg/Type``, :mod:`hypoid_ros.ros.interface_types`); each payload is checked to
deserialize as its type before it is published, and one that does not is left out and
counted. The ``replay`` executable is :mod:`hypoid_ros.cli.replay`.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import time

from hypoid_ros.bagio.bag_folder import bag_folder_files
from hypoid_ros.bagio.mcap_reading import BagError, iter_messages, read_summary
from hypoid_ros.ros import ros_args
from hypoid_ros.ros.interface_types import resolve_message_type
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock

NODE_NAME = 'hypoid_replay'
CLOCK_TOPIC = '/clock'
# Longest sleep between checks for shutdown (s): keeps Ctrl-C and SIGTERM prompt.
_SLICE_S = 0.05
# Publisher queue: a second of messages at the playback rate, within these bounds.
_MIN_DEPTH = 10
_MAX_DEPTH = 1000


class Playlist:
    """What a bag offers for replay: topics, their types and QoS, and its time span."""

    def __init__(self, path: str, topics=None, exclude=()):
        """
        Read the summary of ``path``; raise BagError when nothing can be played.

        ``path``: an MCAP file, or a rosbag2 bag folder, played as one run over its files in
        recording order (hypoid_ros.bagio.bag_folder), as ``ros2 bag play`` takes it.
        """
        self.path = path
        self.files = bag_folder_files(path) or [path]
        summaries = [read_summary(f)[1] for f in self.files]
        stats = [s.statistics for s in summaries if s.statistics is not None and
                 s.statistics.message_count]
        if not stats:
            raise BagError(f'{path}: no messages')
        self.start_ns = min(s.message_start_time for s in stats)
        self.end_ns = max(s.message_end_time for s in stats)
        duration_s = max((self.end_ns - self.start_ns) / 1e9, 1e-9)
        # Each topic's channel as its first file has it, its messages over all files.
        channels, counts = {}, {}
        for summary in summaries:
            for channel in sorted(summary.channels.values(), key=lambda c: c.id):
                channels.setdefault(channel.topic, (channel, summary))
                if summary.statistics is not None:
                    counts[channel.topic] = counts.get(channel.topic, 0) + (
                        summary.statistics.channel_message_counts.get(channel.id, 0))
        if topics:
            missing = sorted(set(topics) - set(channels))
            if missing:
                raise BagError(f'{path}: no topic {", ".join(missing)} in the bag')
        self.topics = {}
        for topic, (channel, summary) in channels.items():
            if (topics and topic not in topics) or topic in exclude:
                continue
            schema = summary.schemas.get(channel.schema_id)
            if channel.message_encoding != 'cdr' or schema is None:
                raise BagError(f'{path}: {topic} is not a ROS 2 (cdr) channel')
            try:
                msg_type = resolve_message_type(schema.name)
            except LookupError as exc:
                raise BagError(f'{path}: {topic}: {exc}') from None
            self.topics[topic] = (msg_type, counts.get(topic, 0) / duration_s,
                                  channel.metadata.get('offered_qos_profiles', ''))
        if not self.topics:
            raise BagError(f'{path}: no topic left to play')
        self.duration_s = (self.end_ns - self.start_ns) / 1e9


def publisher_qos(offered_yaml: str, rate_hz: float, rate: float):
    """Reliable QoS holding about a second of messages; transient local if so recorded."""
    depth = int(min(_MAX_DEPTH, max(_MIN_DEPTH, math.ceil(rate_hz * rate))))
    durability = DurabilityPolicy.VOLATILE
    if offered_yaml and 'transient_local' in offered_yaml and 'volatile' not in offered_yaml:
        durability = DurabilityPolicy.TRANSIENT_LOCAL
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE,
                      durability=durability)


class Player:
    """Publishes a Playlist on a node, paced by the monotonic clock."""

    def __init__(self, node, playlist: Playlist, rate: float, clock_hz):
        """Create one publisher per topic (and for /clock when ``clock_hz`` is set)."""
        self.node = node
        self.playlist = playlist
        self.rate = rate
        self.clock_period_s = None if not clock_hz else 1.0 / clock_hz
        self.publishers = {
            topic: node.create_publisher(msg_type, topic,
                                         publisher_qos(offered, topic_rate, rate))
            for topic, (msg_type, topic_rate, offered) in playlist.topics.items()}
        self.clock_publisher = None
        self.clock_msg = Clock()
        if self.clock_period_s:
            self.clock_publisher = node.create_publisher(
                Clock, CLOCK_TOPIC, publisher_qos('', clock_hz, 1.0))
        self.published = 0
        # Payloads that do not deserialize as their type: count, and the first one's place.
        self.invalid = 0
        self.first_invalid = None

    def wait_for_subscribers(self, timeout_s: float) -> bool:
        """Wait until every topic has a subscriber, up to ``timeout_s``; return success."""
        deadline = time.monotonic() + timeout_s
        pubs = list(self.publishers.values())
        while self.node.context.ok():
            if all(p.get_subscription_count() > 0 for p in pubs):
                return True
            if time.monotonic() >= deadline:
                return False
            time.sleep(_SLICE_S)
        return False

    def _publish_clock(self, bag_ns: int) -> None:
        self.clock_msg.clock.sec, self.clock_msg.clock.nanosec = divmod(int(bag_ns), 10**9)
        self.clock_publisher.publish(self.clock_msg)

    def _sleep_until(self, wall_target: float, wall_start: float) -> bool:
        """Sleep until ``wall_target``, publishing /clock ticks on the way; False on shutdown."""
        while self.node.context.ok():
            now = time.monotonic()
            if self.clock_publisher is not None and now >= self._next_tick:
                self._publish_clock(self.playlist.start_ns +
                                    (now - wall_start) * self.rate * 1e9)
                self._next_tick += self.clock_period_s
                if self._next_tick < now:
                    self._next_tick = now + self.clock_period_s
                continue
            if now >= wall_target:
                return True
            wake = wall_target
            if self.clock_publisher is not None:
                wake = min(wake, self._next_tick)
            time.sleep(min(_SLICE_S, max(0.0, wake - now)))
        return False

    def hold(self, seconds: float) -> bool:
        """
        Wait ``seconds`` before playing, /clock (when on) standing at the bag's start.

        Subscribers on simulated time then have a clock before the first message: a
        sample that comes before any /clock has no time the node can give it.
        """
        wall_start = time.monotonic()
        if self.clock_publisher is None:
            return self._sleep_until(wall_start + seconds, wall_start)
        while self.node.context.ok():
            self._publish_clock(self.playlist.start_ns)
            now = time.monotonic()
            if now >= wall_start + seconds:
                return True
            time.sleep(min(self.clock_period_s, wall_start + seconds - now))
        return False

    def play_once(self) -> bool:
        """Play the bag from start to end; False if interrupted by shutdown."""
        start_ns = self.playlist.start_ns
        wall_start = time.monotonic()
        self._next_tick = wall_start
        topics = list(self.publishers)
        for _, channel, message in (m for f in self.playlist.files
                                    for m in iter_messages(f, topics)):
            target = wall_start + (message.log_time - start_ns) / 1e9 / self.rate
            if not self._sleep_until(target, wall_start):
                return False
            if not self._valid(channel.topic, message):
                continue
            self.publishers[channel.topic].publish(message.data)
            self.published += 1
        return True

    def _valid(self, topic, message) -> bool:
        """Whether the payload deserializes as the topic's type; counted when not."""
        # Ctrl-C inside the call cuts it short with an error of its own (a TypeError from
        # the binding), at times before the context reports the shutdown: a payload is bad
        # only when refused twice with the context up; after a shutdown the next wait ends
        # play.
        for _ in range(2):
            try:
                deserialize_message(message.data, self.playlist.topics[topic][0])
                return True
            except Exception:  # noqa: B902 - rclpy raises RMWError or other runtime errors
                if not self.node.context.ok():
                    return False
        self.invalid += 1
        if self.first_invalid is None:
            self.first_invalid = (topic, message.log_time)
        return False

    def wait_for_acks(self, timeout_s: float) -> None:
        """Give reliable subscribers time to receive the last messages."""
        for publisher in self.publishers.values():
            try:
                publisher.wait_for_all_acked(Duration(seconds=timeout_s))
            except Exception:  # noqa: B902 - best effort at the end of playback
                pass


class ReplaySession:
    """
    The rclpy of one replay: init with the ROS arguments, a node with a Player, shutdown.

    Entering initialises rclpy and creates the node and its Player (returned); leaving
    destroys the node and shuts rclpy down. Ctrl-C (KeyboardInterrupt) and a shutdown from
    outside end the ``with`` block quietly. Raises
    :class:`~hypoid_ros.ros.ros_args.RosArgsError` for ROS arguments rcl refuses and one of
    :func:`~hypoid_ros.ros.ros_args.node_argument_errors` for those the node refuses.
    """

    def __init__(self, argv, playlist: Playlist, rate: float, clock_hz):
        """Keep what the session needs; nothing starts before ``with``."""
        self._argv = list(argv)
        self._playlist = playlist
        self._rate = rate
        self._clock_hz = clock_hz
        self._node = None

    def __enter__(self) -> Player:
        ros_args.init('replay', self._argv)
        try:
            self._node = Node(NODE_NAME)
            return Player(self._node, self._playlist, self._rate, self._clock_hz)
        except BaseException:
            self._close()
            raise

    def __exit__(self, exc_type, exc, traceback) -> bool:
        self._close()
        return exc_type is not None and issubclass(
            exc_type, (KeyboardInterrupt, ExternalShutdownException))

    def _close(self) -> None:
        node, self._node = self._node, None
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
