"""
A large MCAP file read in parts: ranges of chunks planned from the summary, parts joined.

Each part is ``fast_mcap.read_channels(path, topics, summary, chunks=(start, stop))``, so
parts can be read in parallel (one task each); ``join_parts`` puts them back together into
exactly what one ``read_channels`` of the whole file returns: each channel in log-time
order, ties in file order, and the ranks of the merged order across channels.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Dict, List, Sequence, Tuple

from hypoid_ros.bagio.fast_mcap import ChannelMessages, sorted_chunks, topic_channels
import numpy as np


def plan_ranges(summary, topics: Sequence[str], part_bytes: int) -> List[Tuple[int, int]]:
    """
    Return (start, stop) ranges of ``sorted_chunks(summary)`` of about ``part_bytes`` each.

    Only the compressed size of chunks that hold one of ``topics`` (or have no message
    index to tell) counts; a range ends after the chunk that reaches ``part_bytes``.
    A file without chunk indexes is one range, (0, 0).
    """
    if part_bytes <= 0:
        raise ValueError(f'part_bytes {part_bytes}: must be > 0')
    wanted = {topic_channels(summary).get(t) for t in topics}
    ranges, start, size = [], 0, 0
    indexes = sorted_chunks(summary)
    for k, index in enumerate(indexes):
        offsets = index.message_index_offsets
        if not offsets or not wanted.isdisjoint(offsets):
            size += index.chunk_length
        if size >= part_bytes:
            ranges.append((start, k + 1))
            start, size = k + 1, 0
    if start < len(indexes) or not ranges:
        ranges.append((start, len(indexes)))
    return ranges


def _join_payloads(pieces: list):
    if all(isinstance(p, np.ndarray) for p in pieces) and len(
            {p.shape[1:] for p in pieces}) == 1:
        return np.concatenate(pieces)
    return [bytes(r) if isinstance(p, np.ndarray) else r for p in pieces for r in p]


def _in_sequence(parts: List[Dict[str, ChannelMessages]]) -> bool:
    """Whether every part's messages come at or after all of the previous part's."""
    last = 0
    for part in parts:
        times = [m.log_time_ns for m in part.values() if m.log_time_ns.size]
        if not times:
            continue
        if min(int(t[0]) for t in times) < last:
            return False
        last = max(int(t[-1]) for t in times)
    return True


def join_parts(parts: List[Dict[str, ChannelMessages]]) -> Dict[str, ChannelMessages]:
    """
    Join parts read from consecutive chunk ranges, in file order, into the whole file's.

    When the parts follow one another in log time (the usual recording) the arrays are
    concatenated and the ranks offset. Otherwise the merged order is rebuilt: by log time,
    ties by part (file order) and within a part by its rank (log time, then file order).
    """
    topics = list(parts[0])
    joined = {}
    for topic in topics:
        pieces = [p[topic] for p in parts]
        joined[topic] = ChannelMessages(
            topic, pieces[0].schema_name,
            np.concatenate([m.log_time_ns for m in pieces]),
            np.concatenate([m.publish_time_ns for m in pieces]),
            np.concatenate([m.sequence for m in pieces]),
            np.zeros(0, np.int64), _join_payloads([m.payloads for m in pieces]))
    if _in_sequence(parts):
        offsets = np.cumsum([0] + [sum(m.rank.size for m in p.values()) for p in parts])
        for topic in topics:
            rank = np.concatenate([p[topic].rank + offsets[k] for k, p in enumerate(parts)])
            joined[topic] = joined[topic]._replace(rank=rank)
        return joined
    # Keys of every message of every channel: (log time, part, rank within the part).
    log = np.concatenate([joined[t].log_time_ns for t in topics])
    part = np.concatenate([np.repeat(np.arange(len(parts)), [p[t].rank.size for p in parts])
                           for t in topics])
    local = np.concatenate([p[t].rank for t in topics for p in parts])
    rank = np.empty(log.size, np.int64)
    rank[np.lexsort((local, part, log))] = np.arange(log.size, dtype=np.int64)
    start = 0
    for topic in topics:
        m = joined[topic]
        mine = rank[start:start + m.log_time_ns.size]
        start += m.log_time_ns.size
        order = np.argsort(mine, kind='stable')
        payloads = (m.payloads[order] if isinstance(m.payloads, np.ndarray)
                    else [m.payloads[i] for i in order.tolist()])
        joined[topic] = m._replace(
            log_time_ns=m.log_time_ns[order], publish_time_ns=m.publish_time_ns[order],
            sequence=m.sequence[order], rank=mine[order], payloads=payloads)
    return joined
