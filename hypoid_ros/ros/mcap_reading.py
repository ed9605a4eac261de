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
Reading MCAP files for replay and recovery, with one-line errors instead of tracebacks.

A finished file (footer and summary) is read through its index; an unfinished or damaged
one is walked record by record by :mod:`hypoid_ros.ros.mcap_salvage`.
"""

import os
import struct

from mcap.exceptions import McapError
from mcap.reader import make_reader

MAGIC = struct.pack('<8B', 137, 77, 67, 65, 80, 48, 13, 10)

# Anything a damaged file can make the mcap reader raise while decoding records.
_DECODE_ERRORS = (McapError, EOFError, OSError, ValueError, KeyError, IndexError,
                  struct.error, UnicodeDecodeError, RuntimeError, MemoryError)


class BagError(Exception):
    """A file that cannot be read as MCAP; ``str()`` is a one-line explanation."""


def check_mcap(path: str) -> bool:
    """
    Check that ``path`` is an MCAP file; return whether it is finished (ends in magic).

    Raises BagError for a missing, unreadable, empty or non-MCAP file.
    """
    try:
        size = os.path.getsize(path)
        with open(path, 'rb') as stream:
            head = stream.read(len(MAGIC))
            if size >= 2 * len(MAGIC):
                stream.seek(size - len(MAGIC))
                tail = stream.read(len(MAGIC))
            else:
                tail = b''
    except OSError as exc:
        raise BagError(f'{path}: {exc.strerror or exc}') from None
    if head != MAGIC:
        raise BagError(f'{path}: not an MCAP file')
    return tail == MAGIC


def read_summary(path: str):
    """Return the summary (schemas, channels, statistics) of a finished MCAP file."""
    if not check_mcap(path):
        raise BagError(f'{path}: unfinished MCAP file (no footer); run recover on it first')
    try:
        with open(path, 'rb') as stream:
            reader = make_reader(stream)
            header = reader.get_header()
            summary = reader.get_summary()
    except _DECODE_ERRORS as exc:
        raise BagError(f'{path}: corrupt MCAP file ({_describe(exc)})') from None
    if summary is None:
        raise BagError(f'{path}: MCAP file without a summary section')
    return header, summary


def iter_messages(path: str, topics=None):
    """
    Yield (schema, channel, message) of a finished file in log-time order.

    Raises BagError if the file turns out to be damaged part way.
    """
    try:
        with open(path, 'rb') as stream:
            # Chunk CRCs checked: a damaged chunk can still decompress, into wrong messages.
            reader = make_reader(stream, validate_crcs=True)
            for item in reader.iter_messages(topics=topics, log_time_order=True):
                yield item
    except _DECODE_ERRORS as exc:
        raise BagError(f'{path}: corrupt MCAP file ({_describe(exc)})') from None


def _describe(exc: Exception) -> str:
    if type(exc).__name__ == 'EndOfFile' or isinstance(exc, (struct.error, EOFError)):
        return 'record cut short (file truncated or damaged)'
    text = str(exc).strip().splitlines()
    return f'{type(exc).__name__}: {text[0]}' if text else type(exc).__name__
