"""
Synchronous writer of one rosbag2-style MCAP file.

Files carry profile ``ros2``, one ``ros2msg`` schema per type (``pkg/msg/Type``, full
definition text), ``cdr`` channels with ``offered_qos_profiles`` and ``topic_type_hash``
metadata (:class:`~hypoid_ros.ros.mcap_topics.TopicInfo`) and log/publish times in
nanoseconds, so ``mcap_ros2`` and ``rosbags`` read each file.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.ros.mcap_topics import TopicInfo
from mcap.writer import CompressionType, Writer

LIBRARY = 'hypoid_ros'
PROFILE = 'ros2'
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'

# Bytes a Message record adds to its payload inside a chunk (opcode, length, channel id,
# sequence, two times) plus its message-index entry: keeps the file-size estimate honest.
MESSAGE_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8 + 16

COMPRESSION = {
    'zstd': CompressionType.ZSTD,
    'lz4': CompressionType.LZ4,
    'none': CompressionType.NONE,
}


class Ros2McapWriter:
    """Synchronous writer of one rosbag2-style MCAP file (schemas, channels, messages)."""

    def __init__(self, stream, *, chunk_size: int = 1024 * 1024, compression: str = 'zstd',
                 library: str = LIBRARY):
        """Start a file on the binary ``stream`` (left open by ``finish``)."""
        self._stream = stream
        self._writer = Writer(stream, chunk_size=chunk_size,
                              compression=COMPRESSION[compression])
        self._writer.start(profile=PROFILE, library=library)
        self._schema_ids = {}
        self._channel_ids = {}
        self._pending_bytes = 0
        self.message_count = 0

    @property
    def mcap_writer(self) -> Writer:
        """Return the underlying ``mcap.writer.Writer`` (for callers adding many messages)."""
        return self._writer

    def add_topic(self, info: TopicInfo) -> int:
        """Register the schema (once per type) and the channel of a topic; return its id."""
        channel_id = self._channel_ids.get(info.topic)
        if channel_id is not None:
            return channel_id
        schema_id = self._schema_ids.get(info.type_name)
        if schema_id is None:
            schema_id = self._writer.register_schema(
                info.type_name, SCHEMA_ENCODING, info.definition.encode('utf-8'))
            self._schema_ids[info.type_name] = schema_id
        channel_id = self._writer.register_channel(
            info.topic, MESSAGE_ENCODING, schema_id, info.channel_metadata())
        self._channel_ids[info.topic] = channel_id
        return channel_id

    def add_message(self, channel_id: int, data: bytes, log_time_ns: int,
                    publish_time_ns: int, sequence: int = 0) -> None:
        """Append one serialized (CDR) message to the open chunk."""
        self._writer.add_message(channel_id, log_time_ns, data, publish_time_ns, sequence)
        self._pending_bytes += len(data) + MESSAGE_OVERHEAD
        self.message_count += 1

    def flush(self) -> None:
        """End the open chunk and hand everything written so far to the OS."""
        self._writer.flush()
        self._pending_bytes = 0

    def size_estimate(self) -> int:
        """Bytes in the file so far plus those of the open chunk (before compression)."""
        return self._stream.tell() + self._pending_bytes

    def finish(self) -> None:
        """Write the last chunk, the summary (schemas, channels, statistics, indexes)."""
        self._writer.finish()
        self._stream.flush()
        self._pending_bytes = 0
