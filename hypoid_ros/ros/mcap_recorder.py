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
In-process MCAP recorder writing bag folders as rosbag2's MCAP storage does.

A recording is a rosbag2 bag folder ``<directory>/<prefix>_<date-time>/`` holding
``<folder name>_<n>.mcap`` files and a ``metadata.yaml`` (``bag_metadata``), so
``ros2 bag info``/``play`` and ``rosbags.rosbag2.Reader`` open the folder. Files carry
profile ``ros2``, one ``ros2msg`` schema per type (``pkg/msg/Type``, full definition text),
``cdr`` channels with ``offered_qos_profiles`` and ``topic_type_hash`` metadata and
log/publish times in nanoseconds, so ``mcap_ros2`` and ``rosbags`` read each file too.

``McapRecorder.write_serialized`` only appends the CDR bytes (as a raw subscription hands
them over, or as a publisher sent them) to a bounded queue; a writer thread does the file
work, ends a chunk at least every ``flush_period_s`` (``mcap.writer.Writer.flush`` finishes
the open chunk), rotates files by size and duration and turns I/O failures into
``stats.error`` instead of exceptions, so a monitoring node keeps running on a full disk.
"""

import atexit
import collections
import dataclasses
import functools
import math
import os
import threading
import time

from hypoid_ros.bagio.bag_metadata import FileSummary, write_metadata
from hypoid_ros.bagio.recover import recover
from hypoid_ros.ros.ros2msg_schema import (
    cdr_length, definition_text, is_fixed_size, type_hash, type_name)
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

# Files the queue may still start once close() was called. Each rotation rewrites
# metadata.yaml, which lists every file: without a bound a tiny size limit and a full
# queue make the shutdown finish a file per message and rewrite a growing metadata.yaml
# for each. The last queue at the sizes NodeConfig allows (>= 4 MiB, >= 10 s) needs one
# or two; beyond the bound the rest goes into the last file, over the limits.
CLOSE_ROTATIONS = 8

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
    ``bag_directory`` is the bag folder (None until it could be created).
    """

    written: int
    dropped: int
    files: list
    error: str | None
    current_file: str | None
    bag_directory: str | None = None


class _OpenFile:
    """Writer-thread state of the file being written."""

    def __init__(self, path, stream, writer: Ros2McapWriter, max_bytes):
        self.path = path
        self.stream = stream
        self.writer = writer
        # Bytes (uncompressed, so an upper bound) the file may still take, and the log
        # time [ns] from which the next message goes into a new file.
        self.budget = max_bytes - stream.tell()
        self.deadline = math.inf
        self.channels = {}
        self.summary = FileSummary(path)
        # What reached the OS at the last flush: a failed file keeps only that.
        self.flushed = FileSummary(path)


class McapRecorder:
    """Record ROS 2 messages into rosbag2-compatible bag folders off the caller's thread."""

    #: Seconds between attempts to open a new file after an I/O failure.
    retry_period_s = 2.0

    def __init__(self, directory, *, prefix='hypoid', flush_period_s=1.0, queue_size=10000,
                 max_file_bytes=None, max_file_duration_s=None, chunk_size=1024 * 1024,
                 compression='zstd'):
        """
        Open the first file of a new bag folder in ``directory``, start the writer thread.

        A failure to create the folder or the file is not raised: it shows in
        ``stats.error`` at once and the writer thread retries every ``retry_period_s``.

        :param prefix: the bag folder is ``<prefix>_<date-time>`` (a plain name).
        :param flush_period_s: longest time (s) written data stays in memory; a killed
            process loses at most this much (``recover`` restores the rest).
        :param queue_size: messages waiting for the writer thread beyond which writes drop.
        :param max_file_bytes: start a new file once a file reaches about this size.
        :param max_file_duration_s: start a new file once the log times in a file span
            this long (s). What ``close`` drains from the queue starts at most
            ``CLOSE_ROTATIONS`` more files; the rest goes into the last one.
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
        if not prefix or os.path.basename(prefix) != prefix or prefix in ('.', '..'):
            raise ValueError(f'prefix must be a plain file name, got {prefix!r}')
        self._directory = os.fspath(directory)
        self._prefix = prefix
        self._flush_period_s = float(flush_period_s)
        self._queue_size = int(queue_size)
        self._max_file_bytes = math.inf if max_file_bytes is None else int(max_file_bytes)
        self._max_file_ns = (math.inf if max_file_duration_s is None
                             else int(max_file_duration_s * 1e9))
        self._chunk_size = int(chunk_size)
        self._compression = compression
        self._stamp = time.strftime('%Y_%m_%d-%H_%M_%S')
        self._bag = None
        self._base = None
        self._file_index = 0

        self._queue = collections.deque()
        self._topics = {}
        self._types = {}
        self._topics_lock = threading.Lock()
        self._counter_lock = threading.Lock()
        self._dropped = 0
        self._written = 0
        self._files = []
        self._summaries = []
        # Files given up after an I/O failure with flushed data in them (no summary yet).
        self._unfinished = []
        self._error = None
        self._accepting = True
        self._closed = False

        # Writer-thread state (the first file opens on the caller's thread, before it).
        self._open = None
        self._unflushed = 0
        self._next_open = 0.0
        self._close_rotations = 0

        self._closing = threading.Event()
        self._open_next()
        self._thread = threading.Thread(target=self._run, name='mcap_recorder', daemon=True)
        self._thread.start()
        atexit.register(self.close)

    # Caller side ---------------------------------------------------------------------------

    def add_topic(self, topic: str, msg_type, qos_profile=None) -> None:
        """
        Declare a topic: its schema and channel go into the files from its first message on.

        ``qos_profile``: the offered QoS (one profile or one per publisher); see
        ``set_offered_qos`` to replace it once the publishers are known. Raises TypeError
        for a class that is not a ROS 2 message and LookupError when its .msg definition
        is not installed; re-adding a topic with another type is a ValueError.
        """
        with self._topics_lock:
            known = self._types.get(topic)
            if known is not None:
                if known is not msg_type:
                    raise ValueError(f'topic {topic} already recorded as {known.__name__}')
                return
            self._topics[topic] = TopicInfo.for_type(topic, msg_type, qos_profile, hashed=True)
            self._types[topic] = msg_type

    def set_offered_qos(self, topic: str, qos_profiles, type_hash: str = '') -> None:
        """
        Record ``qos_profiles`` (the publishers' offered QoS) for ``topic`` from now on.

        Files whose channel of ``topic`` is already written keep the previous profiles;
        ``type_hash`` (RIHS01 string, e.g. as the graph reports it) replaces the installed
        one when given.
        """
        with self._topics_lock:
            info = self._topics[topic]
            self._topics[topic] = dataclasses.replace(
                info, offered_qos_profiles=offered_qos_yaml(qos_profiles),
                type_hash=type_hash or info.type_hash)

    def write_serialized(self, topic: str, data: bytes, log_time_ns: int,
                         publish_time_ns: int | None = None) -> bool:
        """Queue CDR ``data`` of the declared ``topic``; return False if dropped. Never raises."""
        if (not self._accepting or len(self._queue) >= self._queue_size or
                topic not in self._types):
            self._count_dropped(1)
            return False
        self._queue.append((topic, data, log_time_ns,
                            log_time_ns if publish_time_ns is None else publish_time_ns))
        return True

    def write(self, topic: str, msg, log_time_ns: int, publish_time_ns: int | None = None
              ) -> bool:
        """
        Serialize ``msg`` and queue it for ``topic``; return False if dropped. Never raises.

        An undeclared topic is declared with the message's type and the default QoS.
        """
        try:
            if not self._accepting or len(self._queue) >= self._queue_size:
                self._count_dropped(1)
                return False
            known = self._types.get(topic)
            if known is None:
                self.add_topic(topic, type(msg))
            elif known is not type(msg):
                self._count_dropped(1)
                return False
            return self.write_serialized(topic, serialize(msg), int(log_time_ns),
                                         None if publish_time_ns is None
                                         else int(publish_time_ns))
        except Exception:  # noqa: B902 - write must never raise into a callback
            self._count_dropped(1)
            return False

    def close(self) -> None:
        """
        Write what is queued, finish the file and the bag's metadata, stop the thread.

        Bounded work whatever the file limits: the queue (at most ``queue_size`` messages)
        starts at most ``CLOSE_ROTATIONS`` more files (the rest goes into the last one), so
        ``metadata.yaml`` is written at most ``CLOSE_ROTATIONS + 2`` times (once per file
        opened, a rotation under way included, and once at the end). Each write lists the
        files finished so far, whenever a crash comes.
        """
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
            current = self._open.path if self._open is not None else None
            return RecorderStats(self._written, self._dropped, list(self._files),
                                 self._error, current, self._bag)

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
            if (self._open is None and now >= self._next_open and
                    not self._closing.is_set()):
                self._open_next()
            busy = bool(queue)
            if busy:
                if self._open is None:
                    self._drop_queued()
                else:
                    self._drain()
            now = time.monotonic()
            if self._open is not None and now - last_flush >= self._flush_period_s:
                self._flush()
                last_flush = now
            if self._closing.is_set() and not queue:
                break
            if not busy:
                self._closing.wait(poll_s)
        self._finish_file()
        self._finish_unfinished()
        self._write_metadata()

    def _finish_unfinished(self) -> None:
        """Give the files left by I/O failures a summary, so the whole bag reads back."""
        for path in self._unfinished:
            try:
                # Everything up to the last complete chunk: what was flushed and counted.
                recover(path, path)
            except Exception:  # noqa: B902 - the file stays for the recover command
                pass
        self._unfinished = []

    def _drop_queued(self) -> None:
        count = 0
        queue = self._queue
        while queue:
            queue.popleft()
            count += 1
        self._count_dropped(count)

    def _drain(self) -> None:
        """Add every queued message to the open file, rotating files as the limits say."""
        queue = self._queue
        open_file = self._open
        add = open_file.writer.mcap_writer.add_message
        channels = open_file.channels
        summary = open_file.summary
        counts = summary.counts
        added = 0
        item = None
        try:
            while queue:
                item = queue.popleft()
                topic, data, log_time_ns, publish_time_ns = item
                size = len(data) + _MESSAGE_OVERHEAD
                if (log_time_ns >= open_file.deadline and size <= open_file.budget and
                        log_time_ns - summary.end_ns > self._max_file_ns):
                    # A clock jump (a sim clock starting, a pause longer than a whole file),
                    # not recorded time: the file's period starts again from here.
                    open_file.deadline = log_time_ns + self._max_file_ns
                if size > open_file.budget or log_time_ns >= open_file.deadline:
                    self._settle(summary, added)
                    added = 0
                    if summary.message_count and self._may_rotate():
                        if not self._rotate():
                            self._count_dropped(1)
                            return
                        open_file = self._open
                        add = open_file.writer.mcap_writer.add_message
                        channels = open_file.channels
                        summary = open_file.summary
                        counts = summary.counts
                open_file.budget -= size
                channel_id = channels.get(topic)
                if channel_id is None:
                    channel_id = self._register(open_file, topic)
                add(channel_id, log_time_ns, data, publish_time_ns, 0)
                if not summary.message_count and not added:
                    summary.start_ns = summary.end_ns = log_time_ns
                    open_file.deadline = log_time_ns + self._max_file_ns
                elif log_time_ns > summary.end_ns:
                    summary.end_ns = log_time_ns
                elif log_time_ns < summary.start_ns:
                    summary.start_ns = log_time_ns
                counts[topic] = counts.get(topic, 0) + 1
                added += 1
                item = None
        except Exception as exc:  # noqa: B902 - the thread must outlive any file failure
            if item is not None:
                self._count_dropped(1)
            self._settle(summary, added)
            added = 0
            self._fail(self._open.path if self._open is not None else None, exc)
        finally:
            self._settle(summary, added)

    def _settle(self, summary: FileSummary, added: int) -> None:
        """Count ``added`` messages (already in ``summary.counts``) as written, unflushed."""
        summary.message_count += added
        self._unflushed += added

    def _register(self, open_file, topic: str) -> int:
        with self._topics_lock:
            info = self._topics[topic]
        channel_id = open_file.writer.add_topic(info)
        open_file.channels[topic] = channel_id
        return channel_id

    def _may_rotate(self) -> bool:
        """Whether the queue may start another file (always, until close's budget is spent)."""
        if not self._closing.is_set():
            return True
        if self._close_rotations >= CLOSE_ROTATIONS:
            return False
        self._close_rotations += 1
        return True

    def _rotate(self) -> bool:
        if not self._finish_file():
            return False
        if self._open_next():
            return True     # its metadata.yaml lists the finished file as well
        self._write_metadata()
        return False

    def _next_path(self) -> str:
        if self._base is None:
            suffix = 0
            while True:
                base = f'{self._prefix}_{self._stamp}' + (f'-{suffix}' if suffix else '')
                if not os.path.exists(os.path.join(self._directory, base)):
                    break
                suffix += 1
            os.makedirs(os.path.join(self._directory, base))
            self._base = base
            with self._counter_lock:
                self._bag = os.path.join(self._directory, base)
        return os.path.join(self._bag, f'{self._base}_{self._file_index}.mcap')

    def _open_stream(self, path: str):
        """Create the file; its own method so a test can point it at a failing device."""
        return open(path, 'xb')

    def _open_next(self) -> bool:
        path = None
        stream = None
        try:
            os.makedirs(self._directory, exist_ok=True)
            path = self._next_path()
            stream = self._open_stream(path)
            writer = Ros2McapWriter(stream, chunk_size=self._chunk_size,
                                    compression=self._compression)
            # The header reaches the disk now: a full disk shows before any message is
            # accepted, and a file that cannot take its header is removed again.
            stream.flush()
        except Exception as exc:  # noqa: B902 - any failure here means no usable file
            self._discard(path, stream)
            self._fail(path or self._directory, exc)
            return False
        self._file_index += 1
        with self._counter_lock:
            self._open = _OpenFile(path, stream, writer, self._max_file_bytes)
            self._files.append(path)
            self._summaries.append(self._open.summary)
        self._accepting = not self._closed
        self._write_metadata()
        return True

    def _discard(self, path, stream) -> None:
        """Close and remove a file that holds no message (its name is used again)."""
        if stream is not None:
            try:
                stream.close()
            except OSError:
                pass
        if path is not None and os.path.isfile(path):
            try:
                os.remove(path)
            except OSError:
                pass

    def _flush(self) -> None:
        open_file = self._open
        try:
            open_file.writer.flush()
        except Exception as exc:  # noqa: B902 - see _drain
            self._fail(open_file.path, exc)
            return
        open_file.flushed = open_file.summary.copy()
        open_file.budget = self._max_file_bytes - open_file.stream.tell()
        with self._counter_lock:
            self._written += self._unflushed
            # Data reaches the disk again: the failure that was reported is over.
            self._error = None
        self._unflushed = 0

    def _finish_file(self) -> bool:
        open_file = self._open
        if open_file is None:
            return True
        try:
            open_file.writer.finish()
            open_file.stream.close()
        except Exception as exc:  # noqa: B902 - see _drain
            self._fail(open_file.path, exc)
            return False
        with self._counter_lock:
            self._written += self._unflushed
            self._open = None
        self._unflushed = 0
        return True

    def _write_metadata(self) -> None:
        if self._bag is None:
            return
        with self._topics_lock:
            topics = list(self._topics.values())
        try:
            write_metadata(self._bag, topics, list(self._summaries))
        except OSError:
            # A full disk: the next rotation or the close writes it again.
            pass

    def _fail(self, path, exc: Exception) -> None:
        """Give up the current file: count what it held as dropped, report, retry later."""
        reason = getattr(exc, 'strerror', None) or str(exc) or type(exc).__name__
        open_file = self._open
        with self._counter_lock:
            self._error = f'cannot write {path}: {reason}'
            self._dropped += self._unflushed
            self._open = None
        self._unflushed = 0
        self._accepting = False
        self._next_open = time.monotonic() + self.retry_period_s
        if open_file is None:
            return
        if open_file.flushed.message_count == 0:
            # Nothing of it reached the disk: remove it and write its name again later,
            # so a full disk does not leave an empty file per retry.
            self._discard(open_file.path, open_file.stream)
            with self._counter_lock:
                self._files.remove(open_file.path)
                self._summaries = [summary for summary in self._summaries
                                   if summary is not open_file.summary]
            self._file_index -= 1
            return
        # What was flushed stays; close() (or the recover command) finishes the file, and
        # the bag lists only that.
        self._unfinished.append(open_file.path)
        index = next(i for i, summary in enumerate(self._summaries)
                     if summary is open_file.summary)
        with self._counter_lock:
            self._summaries[index] = open_file.flushed
        try:
            open_file.stream.close()
        except OSError:
            pass
        self._write_metadata()
