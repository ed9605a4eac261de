"""Independent MCAP readers (mcap_ros2, rosbags) and a comparison form of their messages."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import array
import pathlib

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader


def read_with_mcap_ros2(path):
    """Return [(topic, log_time, publish_time, decoded message)] in log-time order."""
    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        return [(channel.topic, message.log_time, message.publish_time, decoded)
                for _, channel, message, decoded in reader.iter_decoded_messages()]


def read_with_rosbags(path):
    """Return [(topic, log_time, message)] in log-time order, read by rosbags."""
    with AnyReader([pathlib.Path(path)]) as reader:
        return [(connection.topic, stamp, reader.deserialize(raw, connection.msgtype))
                for connection, stamp, raw in reader.messages()]


def plain(value, like=None):
    """
    Turn a message from rclpy, mcap_ros2 or rosbags into comparable plain data.

    Field names come from ``like``, an rclpy message of the same type (default: ``value``
    itself), because the readers' message classes differ in how they list their fields.
    """
    like = value if like is None else like
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, bytes):
        # rclpy gives byte fields as bytes of length 1, the readers as ints.
        return value[0] if len(value) == 1 else list(value)
    if isinstance(value, (list, tuple, array.array)) or hasattr(value, 'tolist'):
        items = value.tolist() if hasattr(value, 'tolist') else list(value)
        templates = list(like) if len(like) == len(items) else items
        return [plain(item, template) for item, template in zip(items, templates)]
    return {name: plain(getattr(value, name), getattr(like, name))
            for name in like.get_fields_and_field_types()}


def mcap_reader_messages(path, topics):
    """(topic, log, publish, sequence, payload) in the mcap reader's log-time order."""
    with open(path, 'rb') as stream:
        return [(c.topic, m.log_time, m.publish_time, m.sequence, bytes(m.data))
                for _, c, m in make_reader(stream, validate_crcs=True).iter_messages(
                    topics=topics, log_time_order=True)]


def fast_messages(path, topics):
    """Return the same tuples from the package bulk reader, merged by the ranks it reports."""
    from hypoid_ros.bagio import fast_mcap
    read = fast_mcap.read_channels(path, topics)
    items = []
    for topic, m in read.items():
        for i in range(len(m.log_time_ns)):
            items.append((int(m.rank[i]), (topic, int(m.log_time_ns[i]),
                                           int(m.publish_time_ns[i]), int(m.sequence[i]),
                                           m.payload(i))))
    assert sorted(r for r, _ in items) == list(range(len(items)))
    return [item for _, item in sorted(items)]


def bag_inputs(path):
    """
    Speed and torque of a bag as analyze_samples takes them, read with the mcap library.

    An independent reader (not the package's fast one); the order is the bag's arrival
    order of the two topics as KIND_SPEED (0) / KIND_TORQUE (1) codes.
    """
    import numpy as np
    data = {'/pinion_speed': ([], []), '/pinion_torque': ([], [])}
    order = []
    with open(path, 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages(topics=list(data)):
            times, values = data[channel.topic]
            times.append(message.log_time * 1e-9)
            # std_msgs/Float64 in little-endian CDR: 4-byte header, then the value.
            values.append(np.frombuffer(message.data[4:12], '<f8')[0])
            order.append(0 if channel.topic == '/pinion_speed' else 1)
    (st, sv), (tt, tv) = data['/pinion_speed'], data['/pinion_torque']
    return dict(speed_times=np.array(st), speeds=np.array(sv), torque_times=np.array(tt),
                torques=np.array(tv), order=np.array(order))


def bag_overview(path):
    """Return (header, summary, {topic: type}, {topic: message count}) of an MCAP file."""
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    counts = {c.topic: summary.statistics.channel_message_counts[c.id]
              for c in summary.channels.values()}
    return header, summary, topics, counts


def folder_counts(root):
    """Return {topic's last name: message count} of the one bag folder under ``root``."""
    from rosbags.rosbag2 import Reader
    (bag,) = [p for p in pathlib.Path(root).iterdir() if p.is_dir()]
    with Reader(bag) as reader:
        return {c.topic.rsplit('/', 1)[-1]: c.msgcount for c in reader.connections}
