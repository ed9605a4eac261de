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

Collaborators: the topics and their QoS and schemas (:mod:`hypoid_ros.ros.mcap_topics`),
the writer of one file (:mod:`hypoid_ros.ros.ros2_mcap_writer`) and the folder's files,
their rotation and failures (:mod:`hypoid_ros.ros.bag_folder`).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import atexit
import collections
import dataclasses
import math
import os
import threading
import time

from hypoid_ros.bagio.bag_metadata import FileSummary
from hypoid_ros.ros.bag_folder import BagFolder, RecorderCounters
from hypoid_ros.ros.mcap_topics import (
    default_qos_profile, offered_qos_yaml, serialize, TopicInfo, TopicRegistry)
from hypoid_ros.ros.ros2_mcap_writer import COMPRESSION, MESSAGE_OVERHEAD, Ros2McapWriter

# What other modules of the package import from here.
__all__ = ['CLOSE_ROTATIONS', 'default_qos_profile', 'McapRecorder', 'offered_qos_yaml',
           'RecorderStats', 'Ros2McapWriter', 'serialize', 'TopicInfo']

# Files the queue may still start once close() was called. Each rotation rewrites
# metadata.yaml, which lists every file: without a bound a tiny size limit and a full
# queue make the shutdown finish a file per message and rewrite a growing metadata.yaml
# for each. The last queue at the sizes NodeConfig allows (>= 4 MiB, >= 10 s) needs one
# or two; beyond the bound the rest goes into the last file, over the limits.
CLOSE_ROTATIONS = 8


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


def _check_arguments(prefix, flush_period_s, queue_size, max_file_bytes,
                     max_file_duration_s, compression) -> None:
    """Raise ValueError naming the first argument of McapRecorder that is refused."""
    if flush_period_s <= 0:
        raise ValueError(f'flush_period_s must be > 0, got {flush_period_s}')
    if queue_size < 1:
        raise ValueError(f'queue_size must be >= 1, got {queue_size}')
    if max_file_bytes is not None and max_file_bytes <= 0:
        raise ValueError(f'max_file_bytes must be > 0, got {max_file_bytes}')
    if max_file_duration_s is not None and max_file_duration_s <= 0:
        raise ValueError(f'max_file_duration_s must be > 0, got {max_file_duration_s}')
    if compression not in COMPRESSION:
        raise ValueError(f'compression must be one of {sorted(COMPRESSION)}')
    if not prefix or os.path.basename(prefix) != prefix or prefix in ('.', '..'):
        raise ValueError(f'prefix must be a plain file name, got {prefix!r}')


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
        _check_arguments(prefix, flush_period_s, queue_size, max_file_bytes,
                         max_file_duration_s, compression)
        self._flush_period_s = float(flush_period_s)
        self._queue_size = int(queue_size)
        self._max_file_ns = (math.inf if max_file_duration_s is None
                             else int(max_file_duration_s * 1e9))
        self._queue = collections.deque()
        self._topics = TopicRegistry()
        self._counters = RecorderCounters()
        self._accepting = True
        self._closed = False
        self._close_rotations = 0
        self._closing = threading.Event()
        self._folder = BagFolder(
            os.fspath(directory), prefix, topics=self._topics, counters=self._counters,
            open_stream=self._open_stream, on_usable=self._usable,
            max_file_bytes=math.inf if max_file_bytes is None else int(max_file_bytes),
            chunk_size=int(chunk_size), compression=compression,
            retry_period_s=self.retry_period_s)
        # The first file opens on the caller's thread, before the writer thread starts.
        self._folder.open_next()
        self._thread = threading.Thread(target=self._run, name='mcap_recorder', daemon=True)
        self._thread.start()
        atexit.register(self.close)

    # Caller side ---------------------------------------------------------------------------

    def add_topic(self, topic: str, msg_type, qos_profile=None) -> None:
        """Declare a topic (see :meth:`hypoid_ros.ros.mcap_topics.TopicRegistry.add`)."""
        self._topics.add(topic, msg_type, qos_profile)

    def set_offered_qos(self, topic: str, qos_profiles, type_hash: str = '') -> None:
        """Record the publishers' offered QoS for ``topic`` (see TopicRegistry)."""
        self._topics.set_offered_qos(topic, qos_profiles, type_hash)

    def write_serialized(self, topic: str, data: bytes, log_time_ns: int,
                         publish_time_ns: int | None = None, sequence: int = 0) -> bool:
        """
        Queue CDR ``data`` of the declared ``topic``; return False if dropped. Never raises.

        ``sequence``: the Message record's sequence number (MCAP: uint32; 0 when unknown),
        e.g. the publisher's sequence number of a received sample, so that the file shows
        which samples never arrived.
        """
        if (not self._accepting or len(self._queue) >= self._queue_size or
                self._topics.type_of(topic) is None):
            self._counters.drop(1)
            return False
        self._queue.append((topic, data, log_time_ns,
                            log_time_ns if publish_time_ns is None else publish_time_ns,
                            sequence & 0xFFFFFFFF))
        return True

    def write(self, topic: str, msg, log_time_ns: int, publish_time_ns: int | None = None
              ) -> bool:
        """
        Serialize ``msg`` and queue it for ``topic``; return False if dropped. Never raises.

        An undeclared topic is declared with the message's type and the default QoS.
        """
        try:
            if not self._accepting or len(self._queue) >= self._queue_size:
                self._counters.drop(1)
                return False
            known = self._topics.type_of(topic)
            if known is None:
                self.add_topic(topic, type(msg))
            elif known is not type(msg):
                self._counters.drop(1)
                return False
            return self.write_serialized(topic, serialize(msg), int(log_time_ns),
                                         None if publish_time_ns is None
                                         else int(publish_time_ns))
        except Exception:  # noqa: B902 - write must never raise into a callback
            self._counters.drop(1)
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
        counters, folder = self._counters, self._folder
        with counters.lock:
            current = folder.open.path if folder.open is not None else None
            return RecorderStats(counters.written, counters.dropped, list(folder.files),
                                 counters.error, current, folder.bag)

    def _open_stream(self, path: str):
        """Create the file; its own method so a test can point it at a failing device."""
        return open(path, 'xb')

    def _usable(self, usable: bool) -> None:
        """Whether writes are accepted: a file is open to take them and close() not called."""
        self._accepting = usable and not self._closed

    # Writer thread -------------------------------------------------------------------------

    def _run(self) -> None:
        poll_s = min(0.01, self._flush_period_s / 10.0)
        last_flush = time.monotonic()
        queue = self._queue
        folder = self._folder
        while True:
            now = time.monotonic()
            if (folder.open is None and now >= folder.next_open and
                    not self._closing.is_set()):
                folder.open_next()
            busy = bool(queue)
            if busy:
                if folder.open is None:
                    self._drop_queued()
                else:
                    self._drain()
            now = time.monotonic()
            if folder.open is not None and now - last_flush >= self._flush_period_s:
                folder.flush()
                last_flush = now
            if self._closing.is_set() and not queue:
                break
            if not busy:
                self._closing.wait(poll_s)
        folder.close()

    def _drop_queued(self) -> None:
        count = 0
        queue = self._queue
        while queue:
            queue.popleft()
            count += 1
        self._counters.drop(count)

    def _drain(self) -> None:
        """Add every queued message to the open file, rotating files as the limits say."""
        queue = self._queue
        folder = self._folder
        open_file = folder.open
        add = open_file.writer.mcap_writer.add_message
        channels = open_file.channels
        summary = open_file.summary
        counts = summary.counts
        added = 0
        item = None
        try:
            while queue:
                item = queue.popleft()
                topic, data, log_time_ns, publish_time_ns, sequence = item
                size = len(data) + MESSAGE_OVERHEAD
                if (log_time_ns >= open_file.deadline and size <= open_file.budget and
                        log_time_ns - summary.end_ns > self._max_file_ns):
                    # A clock jump (a sim clock starting, a pause longer than a whole file),
                    # not recorded time: the file's period starts again from here.
                    open_file.deadline = log_time_ns + self._max_file_ns
                if size > open_file.budget or log_time_ns >= open_file.deadline:
                    self._settle(summary, added)
                    added = 0
                    if summary.message_count and self._may_rotate():
                        if not folder.rotate():
                            self._counters.drop(1)
                            return
                        open_file = folder.open
                        add = open_file.writer.mcap_writer.add_message
                        channels = open_file.channels
                        summary = open_file.summary
                        counts = summary.counts
                open_file.budget -= size
                channel_id = channels.get(topic)
                if channel_id is None:
                    channel_id = self._register(open_file, topic)
                add(channel_id, log_time_ns, data, publish_time_ns, sequence)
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
                self._counters.drop(1)
            self._settle(summary, added)
            added = 0
            folder.fail(folder.open.path if folder.open is not None else None, exc)
        finally:
            self._settle(summary, added)

    def _settle(self, summary: FileSummary, added: int) -> None:
        """Count ``added`` messages (already in ``summary.counts``) as written, unflushed."""
        summary.message_count += added
        self._counters.unflushed += added

    def _register(self, open_file, topic: str) -> int:
        channel_id = open_file.writer.add_topic(self._topics.info(topic))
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
