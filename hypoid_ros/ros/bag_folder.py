"""
The recorder's bag folder on the writer thread: its files, their rotation and failures.

A recording is a rosbag2 bag folder ``<directory>/<prefix>_<date-time>/`` holding
``<folder name>_<n>.mcap`` files and a ``metadata.yaml`` (``bag_metadata``), rewritten at
each rotation so that it lists every file finished so far whenever a crash comes. An I/O
failure gives the current file up: what reached the disk stays and gets its summary at
close (:func:`hypoid_ros.bagio.recover.recover`), an empty file is removed, and a new file
is tried every ``retry_period_s``.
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
import os
import threading
import time

from hypoid_ros.bagio.bag_metadata import FileSummary, write_metadata
from hypoid_ros.bagio.recover import recover
from hypoid_ros.ros.ros2_mcap_writer import Ros2McapWriter


class RecorderCounters:
    """Messages handed to the OS and dropped, and the last error: read by any thread."""

    def __init__(self):
        """Start at zero; ``lock`` also guards the folder's lists read for the stats."""
        self.lock = threading.Lock()
        self.written = 0
        self.dropped = 0
        self.error = None
        # Writer thread only: messages added to the open file since its last flush.
        self.unflushed = 0

    def drop(self, count: int) -> None:
        """Count ``count`` messages as lost."""
        with self.lock:
            self.dropped += count


class OpenFile:
    """Writer-thread state of the file being written."""

    def __init__(self, path, stream, writer: Ros2McapWriter, max_bytes):
        """Keep the file's stream and writer; its budget starts at ``max_bytes``."""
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


class BagFolder:
    """Opens, flushes, finishes and rotates the files of one bag folder (writer thread)."""

    def __init__(self, directory: str, prefix: str, *, topics, counters: RecorderCounters,
                 open_stream, on_usable, max_file_bytes, chunk_size: int, compression: str,
                 retry_period_s: float):
        """
        Name the bag folder ``<prefix>_<date-time>`` in ``directory``; create nothing yet.

        ``topics``: the recorder's TopicRegistry (for metadata.yaml); ``open_stream(path)``
        creates a file; ``on_usable(bool)`` says whether a file is open to take messages.
        """
        self._directory = directory
        self._prefix = prefix
        self._topics = topics
        self._counters = counters
        self._open_stream = open_stream
        self._on_usable = on_usable
        self._max_file_bytes = max_file_bytes
        self._chunk_size = chunk_size
        self._compression = compression
        self._retry_period_s = retry_period_s
        self._stamp = time.strftime('%Y_%m_%d-%H_%M_%S')
        self._base = None
        self.bag = None
        self.file_index = 0
        self.open = None
        self.files = []
        self._summaries = []
        # Files given up after an I/O failure with flushed data in them (no summary yet).
        self._unfinished = []
        # Monotonic time [s] before which no new file is tried after a failure.
        self.next_open = 0.0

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
            with self._counters.lock:
                self.bag = os.path.join(self._directory, base)
        return os.path.join(self.bag, f'{self._base}_{self.file_index}.mcap')

    def open_next(self) -> bool:
        """Open the next file of the folder (the folder too, the first time); False: failed."""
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
            self.fail(path or self._directory, exc)
            return False
        self.file_index += 1
        with self._counters.lock:
            self.open = OpenFile(path, stream, writer, self._max_file_bytes)
            self.files.append(path)
            self._summaries.append(self.open.summary)
        self._on_usable(True)
        self.write_metadata()
        return True

    def rotate(self) -> bool:
        """Finish the open file and open the next; False when either fails."""
        if not self.finish_file():
            return False
        if self.open_next():
            return True     # its metadata.yaml lists the finished file as well
        self.write_metadata()
        return False

    def flush(self) -> None:
        """End the open chunk and hand the open file's data to the OS."""
        open_file = self.open
        try:
            open_file.writer.flush()
        except Exception as exc:  # noqa: B902 - the thread must outlive any file failure
            self.fail(open_file.path, exc)
            return
        open_file.flushed = open_file.summary.copy()
        open_file.budget = self._max_file_bytes - open_file.stream.tell()
        counters = self._counters
        with counters.lock:
            counters.written += counters.unflushed
            # Data reaches the disk again: the failure that was reported is over.
            counters.error = None
        counters.unflushed = 0

    def finish_file(self) -> bool:
        """Write the open file's summary and close it (none open: nothing to do)."""
        open_file = self.open
        if open_file is None:
            return True
        try:
            open_file.writer.finish()
            open_file.stream.close()
        except Exception as exc:  # noqa: B902 - the thread must outlive any file failure
            self.fail(open_file.path, exc)
            return False
        counters = self._counters
        with counters.lock:
            counters.written += counters.unflushed
            self.open = None
        counters.unflushed = 0
        return True

    def close(self) -> None:
        """Finish the open file and the files given up, then write metadata.yaml."""
        self.finish_file()
        self._finish_unfinished()
        self.write_metadata()

    def _finish_unfinished(self) -> None:
        """Give the files left by I/O failures a summary, so the whole bag reads back."""
        for path in self._unfinished:
            try:
                # Everything up to the last complete chunk: what was flushed and counted.
                recover(path, path)
            except Exception:  # noqa: B902 - the file stays for the recover command
                pass
        self._unfinished = []

    def write_metadata(self) -> None:
        """Write metadata.yaml for the files so far (a full disk: the next write retries)."""
        if self.bag is None:
            return
        try:
            write_metadata(self.bag, self._topics.infos(), list(self._summaries))
        except OSError:
            # A full disk: the next rotation or the close writes it again.
            pass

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

    def fail(self, path, exc: Exception) -> None:
        """Give up the current file: count what it held as dropped, report, retry later."""
        reason = getattr(exc, 'strerror', None) or str(exc) or type(exc).__name__
        open_file = self.open
        counters = self._counters
        with counters.lock:
            counters.error = f'cannot write {path}: {reason}'
            counters.dropped += counters.unflushed
            self.open = None
        counters.unflushed = 0
        self._on_usable(False)
        self.next_open = time.monotonic() + self._retry_period_s
        if open_file is None:
            return
        if open_file.flushed.message_count == 0:
            # Nothing of it reached the disk: remove it and write its name again later,
            # so a full disk does not leave an empty file per retry.
            self._discard(open_file.path, open_file.stream)
            with counters.lock:
                self.files.remove(open_file.path)
                self._summaries = [summary for summary in self._summaries
                                   if summary is not open_file.summary]
            self.file_index -= 1
            return
        # What was flushed stays; close() (or the recover command) finishes the file, and
        # the bag lists only that.
        self._unfinished.append(open_file.path)
        index = next(i for i, summary in enumerate(self._summaries)
                     if summary is open_file.summary)
        with counters.lock:
            self._summaries[index] = open_file.flushed
        try:
            open_file.stream.close()
        except OSError:
            pass
        self.write_metadata()
