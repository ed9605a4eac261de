"""
A rosbag2 bag folder is one recording: its MCAP files read as one, in recording order.

The recorder's rotation (and ``ros2 bag record``'s) splits a run into several files of one
folder whose ``metadata.yaml`` lists them (``relative_file_paths``); ``ros2 bag play``
takes the folder as one bag, and so do ``analyze``, ``durability`` and ``replay``. A folder
without ``metadata.yaml`` is no bag folder: a directory of bags.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
from typing import Callable, List, Optional, Sequence

from hypoid_ros.bagio.bag_metadata import FILE_NAME
from hypoid_ros.bagio.chunk_ranges import join_parts
from hypoid_ros.bagio.fast_mcap import ChannelMessages, read_channels, topic_channels
from hypoid_ros.bagio.mcap_reading import BagError, read_summary
from hypoid_ros.common import safe_yaml
import numpy as np


def is_bag_folder(path: str) -> bool:
    """Whether ``path`` is a rosbag2 bag folder (a directory with ``metadata.yaml``)."""
    return os.path.isfile(os.path.join(path, FILE_NAME))


def bag_folder_files(path: str) -> Optional[List[str]]:
    """
    Return the MCAP files of the bag folder ``path`` in recording order, or None.

    None when ``path`` is not a directory with a ``metadata.yaml``. BagError (one line) for
    a metadata file that lists no file, a path outside the folder, or a listed file that
    is missing.
    """
    if not is_bag_folder(path):
        return None
    meta = os.path.join(path, FILE_NAME)
    try:
        document = safe_yaml.load_file(meta)
    except (OSError, safe_yaml.YamlError) as exc:
        raise BagError(f'{meta}: {exc}') from None
    info = document.get('rosbag2_bagfile_information') if isinstance(document, dict) else None
    names = info.get('relative_file_paths') if isinstance(info, dict) else None
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise BagError(f'{meta}: rosbag2_bagfile_information.relative_file_paths lists no '
                       'file')
    files = []
    for name in names:
        if os.path.isabs(name) or os.path.normpath(name).split(os.sep)[0] == os.pardir:
            raise BagError(f'{meta}: {name!r} is outside the bag folder')
        file = os.path.join(path, name)
        if not os.path.isfile(file):
            raise BagError(f'{meta}: lists {name}, which is not in the folder')
        files.append(file)
    return files


def read_folder_channels(files: Sequence[str], topics_of: Callable[[object], List[str]]):
    """
    Return (the first file's summary, the messages of the topics over all files).

    ``topics_of(summary)`` names the topics (and checks them) against the first file's
    summary; a later file without one of them (nothing was published on it while that file
    was open) contributes no message to it. The messages are joined as one file's
    (hypoid_ros.bagio.chunk_ranges.join_parts: log-time order, ranks across the files).
    """
    summaries = [read_summary(f)[1] for f in files]
    topics = topics_of(summaries[0])
    read = []
    for file, summary in zip(files, summaries):
        present = [t for t in topics if t in topic_channels(summary)]
        read.append(read_channels(file, present, summary) if present else {})
    for topic in topics:
        like = next(r[topic] for r in read if topic in r)     # the first file has it
        for r in read:
            r.setdefault(topic, _no_messages(like))
    return summaries[0], join_parts(read)


def _no_messages(like: ChannelMessages) -> ChannelMessages:
    """Return no messages of the channel of ``like`` (payloads of its shape)."""
    payloads = (like.payloads[:0] if isinstance(like.payloads, np.ndarray) else [])
    return ChannelMessages(like.topic, like.schema_name, like.log_time_ns[:0],
                           like.publish_time_ns[:0], like.sequence[:0], like.rank[:0],
                           payloads)
