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
In-process MCAP recorder writing files as rosbag2's MCAP storage does.

Files carry profile ``ros2``, one ``ros2msg`` schema per type (``pkg/msg/Type``, full
definition text), ``cdr`` channels with ``offered_qos_profiles`` metadata and log/publish
times in nanoseconds, so ``ros2 bag play``/``info``, ``mcap_ros2`` and ``rosbags`` read them.

``McapRecorder.write`` only serializes and appends to a bounded queue; a writer thread does
the file work, ends a chunk at least every ``flush_period_s`` (``mcap.writer.Writer.flush``
finishes the open chunk), rotates files by size and duration and turns I/O failures into
``stats.error`` instead of exceptions, so a monitoring node keeps running on a full disk.
"""

import atexit
import collections
import dataclasses
import os
import threading
import time

from hypoid_ros.ros.ros2msg_schema import cdr_length, definition_text, is_fixed_size, type_name
from mcap.writer import CompressionType, Writer
from rclpy.serialization import serialize_message

LIBRARY = 'hypoid_ros'
PROFILE = 'ros2'
SCHEMA_ENCODING = 'ros2msg'
MESSAGE_ENCODING = 'cdr'

# rmw reports an infinite duration as this pair; rosbag2 stores what the rmw reports.
_INFINITE_SEC = 9223372036
_INFINITE_NSEC = 854775807
# Bytes a Message record adds to its payload inside a chunk (opcode, length, channel id,
# sequence, two times) plus its message-index entry: keeps the file-size estimate honest.
_MESSAGE_OVERHEAD = 1 + 8 + 2 + 4 + 8 + 8 + 16

_COMPRESSION = {
    'zstd': CompressionType.ZSTD,
    'lz4': CompressionType.LZ4,
    'none': CompressionType.NONE,
}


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
    from rclpy.qos import QoSProfile
    return QoSProfile(depth=10)


@dataclasses.dataclass(frozen=True)
class TopicInfo:
    """What an MCAP file needs to know about a topic: its type, schema text and QoS."""

    topic: str
    type_name: str
    definition: str
    offered_qos_profiles: str

    @classmethod
    def for_type(cls, topic: str, msg_type, qos_profile=None) -> 'TopicInfo':
        """Describe ``topic`` carrying ``msg_type``, resolving the installed .msg text."""
        name = type_name(msg_type)
        qos = default_qos_profile() if qos_profile is None else qos_profile
        return cls(topic, name, definition_text(name), offered_qos_yaml(qos))


class Ros2McapWriter:
    """Synchronous writer of one rosbag2-style MCAP file (schemas, channels, messages)."""

    def __init__(self, stream, *, chunk_size: int = 1024 * 1024, compression: str = 'zstd',
                 library: str = LIBRARY):
        """Start a file on the binary ``stream`` (left open by ``finish``)."""
        self._stream = stream
        self._writer = Writer(stream, chunk_size=chunk_size,
                              compression=_COMPRESSION[compression])
        self._writer.start(profile=PROFILE, library=library)
        self._schema_ids = {}
        self._channel_ids = {}
        self._pending_bytes = 0
        self.message_count = 0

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
            info.topic, MESSAGE_ENCODING, schema_id,
            {'offered_qos_profiles': info.offered_qos_profiles})
        self._channel_ids[info.topic] = channel_id
        return channel_id

    def add_message(self, channel_id: int, data: bytes, log_time_ns: int,
                    publish_time_ns: int, sequence: int = 0) -> None:
        """Append one serialized (CDR) message to the open chunk."""
        self._writer.add_message(channel_id, log_time_ns, data, publish_time_ns, sequence)
        self._pending_bytes += len(data) + _MESSAGE_OVERHEAD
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


@dataclasses.dataclass(frozen=True)
class RecorderStats:
    """
    A snapshot of the recorder's counters.

    ``written`` counts messages handed to the OS (flushed), ``dropped`` those lost to a full
    queue, a closed recorder or a failed file; ``error`` is None while recording works.
    """

    written: int
    dropped: int
    files: list
    error: str | None
    current_file: str | None


class McapRecorder:
    """Record ROS 2 messages into rosbag2-compatible MCAP files off the caller's thread."""

    #: Seconds between attempts to open a new file after an I/O failure.
    retry_period_s = 2.0

    def __init__(self, directory, *, prefix='hypoid', flush_period_s=1.0, queue_size=10000,
                 max_file_bytes=None, max_file_duration_s=None, chunk_size=1024 * 1024,
                 compression='zstd'):
        """
        Start the writer thread; the first file opens in ``directory`` right away.

        :param flush_period_s: longest time (s) written data stays in memory; a killed
            process loses at most this much (``recover`` restores the rest).
        :param queue_size: messages waiting for the writer thread beyond which ``write``
            drops.
        :param max_file_bytes: start a new file once a file reaches about this size.
        :param max_file_duration_s: start a new file once the log times in a file span
            this long (s).
        :param chunk_size: chunk size (bytes, uncompressed) at which a chunk ends early.
        :param compression: chunk compression, ``zstd`` (as rosbag2), ``lz4`` or ``none``.
        """
        if flush_period_s <= 0:
            raise ValueError(f'flush_period_s must be > 0, got {flush_period_s}')
        if queue_size < 1:
            raise ValueError(f'queue_size must be >= 1, got {queue_size}')
        if max_file_bytes is not None and max_file_bytes <= 0:
            raise ValueError(f'max_file_bytes must be > 0, got {max_file_bytes}')
        if max_file_duration_s is not None and max_file_duration_s <= 0:
            raise ValueError(f'max_file_duration_s must be > 0, got {max_file_duration_s}')
        if compression not in _COMPRESSION:
            raise ValueError(f'compression must be one of {sorted(_COMPRESSION)}')
        self._directory = os.fspath(directory)
        self._prefix = prefix
        self._flush_period_s = float(flush_period_s)
        self._queue_size = int(queue_size)
        self._max_file_bytes = max_file_bytes
        self._max_file_ns = (None if max_file_duration_s is None
                             else int(max_file_duration_s * 1e9))
        self._rotates = max_file_bytes is not None or max_file_duration_s is not None
        self._chunk_size = int(chunk_size)
        self._compression = compression
        self._stamp = time.strftime('%Y_%m_%d-%H_%M_%S')
        self._base = None
        self._file_index = 0

        self._queue = collections.deque()
        self._topics = {}
        # topic -> (message class, whether serialize_message may return more bytes than
        # the CDR stream of that class, see ros2msg_schema.cdr_length).
        self._types = {}
        self._topics_lock = threading.Lock()
        self._counter_lock = threading.Lock()
        self._dropped = 0
        self._written = 0
        self._files = []
        self._error = None
        self._accepting = True
        self._closed = False

        # Writer-thread state.
        self._stream = None
        self._file = None
        self._file_path = None
        self._file_start_ns = None
        self._unflushed = 0
        self._next_open = 0.0

        self._closing = threading.Event()
        self._thread = threading.Thread(target=self._run, name='mcap_recorder', daemon=True)
        self._thread.start()
        atexit.register(self.close)

    # Caller side ---------------------------------------------------------------------------

    def add_topic(self, topic: str, msg_type, qos_profile=None) -> None:
        """
        Declare a topic: its schema and channel go into every file from now on.

        Raises TypeError for a class that is not a ROS 2 message and LookupError when its
        .msg definition is not installed; re-adding a topic with another type is a
        ValueError.
        """
        with self._topics_lock:
            known = self._types.get(topic)
            if known is not None:
                if known[0] is not msg_type:
                    raise ValueError(f'topic {topic} already recorded as {known[0].__name__}')
                return
            info = TopicInfo.for_type(topic, msg_type, qos_profile)
            self._topics[topic] = info
            self._types[topic] = (msg_type, not is_fixed_size(msg_type))

    def write(self, topic: str, msg, log_time_ns: int, publish_time_ns: int | None = None
              ) -> bool:
        """
        Queue ``msg`` for ``topic``; return False if it was dropped. Never raises.

        An undeclared topic is declared with the message's type and the default QoS.
        """
        try:
            if not self._accepting or len(self._queue) >= self._queue_size:
                self._count_dropped(1)
                return False
            entry = self._types.get(topic)
            if entry is None or entry[0] is not type(msg):
                self.add_topic(topic, type(msg))
                entry = self._types[topic]
            data = serialize_message(msg)
            if entry[1]:
                length = cdr_length(msg)
                if length is not None and length < len(data):
                    data = data[:length]
            log_time_ns = int(log_time_ns)
            publish_time_ns = log_time_ns if publish_time_ns is None else int(publish_time_ns)
            self._queue.append((topic, data, log_time_ns, publish_time_ns))
            return True
        except Exception:  # noqa: B902 - write must never raise into a callback
            self._count_dropped(1)
            return False

    def close(self) -> None:
        """Write what is queued, finish the file (summary, statistics) and stop the thread."""
        if self._closed:
            return
        self._closed = True
        self._accepting = False
        self._closing.set()
        self._thread.join()
        try:
            atexit.unregister(self.close)
        except Exception:  # noqa: B902 - unregistering is best effort at shutdown
            pass

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    @property
    def stats(self) -> RecorderStats:
        """Counters, files written so far, the current file and the last error (or None)."""
        with self._counter_lock:
            return RecorderStats(self._written, self._dropped, list(self._files),
                                 self._error, self._file_path)

    def _count_dropped(self, count: int) -> None:
        with self._counter_lock:
            self._dropped += count

    # Writer thread -------------------------------------------------------------------------

    def _run(self) -> None:
        poll_s = min(0.01, self._flush_period_s / 10.0)
        last_flush = time.monotonic()
        queue = self._queue
        while True:
            now = time.monotonic()
            if (self._file is None and now >= self._next_open and
                    not self._closing.is_set()):
                self._open_next()
            batch = 0
            while queue:
                item = queue.popleft()
                batch += 1
                if self._file is None:
                    self._count_dropped(1)
                    continue
                self._write_item(item)
            now = time.monotonic()
            if self._file is not None and now - last_flush >= self._flush_period_s:
                self._flush()
                last_flush = now
            if self._closing.is_set() and not queue:
                break
            if batch == 0:
                self._closing.wait(poll_s)
        self._finish_file()
        with self._counter_lock:
            self._file_path = None

    def _next_path(self) -> str:
        if self._base is None:
            suffix = 0
            while True:
                base = f'{self._prefix}_{self._stamp}' + (f'-{suffix}' if suffix else '')
                if not os.path.exists(os.path.join(self._directory, base + '_0.mcap')):
                    break
                suffix += 1
            self._base = base
        path = os.path.join(self._directory, f'{self._base}_{self._file_index}.mcap')
        self._file_index += 1
        return path

    def _open_stream(self, path: str):
        """Create the file; its own method so a test can point it at a failing device."""
        return open(path, 'xb')

    def _open_next(self) -> bool:
        path = None
        try:
            os.makedirs(self._directory, exist_ok=True)
            path = self._next_path()
            stream = self._open_stream(path)
        except OSError as exc:
            self._fail(path or self._directory, exc)
            return False
        try:
            writer = Ros2McapWriter(stream, chunk_size=self._chunk_size,
                                    compression=self._compression)
            with self._topics_lock:
                topics = list(self._topics.values())
            for info in topics:
                writer.add_topic(info)
        except Exception as exc:  # noqa: B902 - any failure here means no usable file
            self._fail(path, exc)
            stream.close()
            return False
        self._stream = stream
        self._file = writer
        self._file_start_ns = None
        self._accepting = not self._closed
        with self._counter_lock:
            self._files.append(path)
            self._file_path = path
        return True

    def _write_item(self, item) -> None:
        topic, data, log_time_ns, publish_time_ns = item
        try:
            if self._file_start_ns is None:
                self._file_start_ns = log_time_ns
            elif self._rotates and self._rotation_due(len(data), log_time_ns):
                if not self._finish_file() or not self._open_next():
                    self._count_dropped(1)
                    return
                self._file_start_ns = log_time_ns
            channel_id = self._file.add_topic(self._topics[topic])
            self._file.add_message(channel_id, data, log_time_ns, publish_time_ns)
            self._unflushed += 1
        except Exception as exc:  # noqa: B902 - the thread must outlive any file failure
            self._count_dropped(1)
            self._fail(self._file_path, exc)

    def _rotation_due(self, size: int, log_time_ns: int) -> bool:
        if self._file.message_count == 0:
            return False
        if (self._max_file_bytes is not None and
                self._file.size_estimate() + size + _MESSAGE_OVERHEAD > self._max_file_bytes):
            return True
        return (self._max_file_ns is not None and
                log_time_ns - self._file_start_ns >= self._max_file_ns)

    def _flush(self) -> None:
        try:
            self._file.flush()
        except Exception as exc:  # noqa: B902 - see _write_item
            self._fail(self._file_path, exc)
            return
        with self._counter_lock:
            self._written += self._unflushed
            # Data reaches the disk again: the failure that was reported is over.
            self._error = None
        self._unflushed = 0

    def _finish_file(self) -> bool:
        if self._file is None:
            return True
        try:
            self._file.finish()
            self._stream.close()
        except Exception as exc:  # noqa: B902 - see _write_item
            self._fail(self._file_path, exc)
            return False
        with self._counter_lock:
            self._written += self._unflushed
        self._unflushed = 0
        self._file = None
        self._stream = None
        return True

    def _fail(self, path, exc: Exception) -> None:
        """Give up the current file: count what it held as dropped, report, retry later."""
        reason = getattr(exc, 'strerror', None) or str(exc) or type(exc).__name__
        with self._counter_lock:
            self._error = f'cannot write {path}: {reason}'
            self._dropped += self._unflushed
        self._unflushed = 0
        self._accepting = False
        self._next_open = time.monotonic() + self.retry_period_s
        if self._stream is not None:
            try:
                self._stream.close()
            except OSError:
                pass
        self._stream = None
        self._file = None
        with self._counter_lock:
            self._file_path = None
