"""
The ``metadata.yaml`` of a rosbag2 bag folder (format version 9, as ROS 2 Jazzy writes it).

``ros2 bag info``/``play`` and ``rosbags.rosbag2.Reader`` open a bag folder through this
file: the storage plugin, the relative file paths, per-topic metadata (type, serialization
format, offered QoS profiles as a YAML sequence, RIHS01 type description hash) with message
counts, and per-file start time, duration and message count (all times in nanoseconds).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import os
from typing import Dict, List

import yaml

VERSION = 9
STORAGE_IDENTIFIER = 'mcap'
ROS_DISTRO = 'jazzy'
FILE_NAME = 'metadata.yaml'


@dataclasses.dataclass(eq=False)
class FileSummary:
    """
    What one storage file holds: its name, first and last log time [ns], counts per topic.

    The recorder's writer thread keeps it up to date as it adds messages.
    """

    path: str
    start_ns: int = 0
    end_ns: int = 0
    message_count: int = 0
    counts: Dict[str, int] = dataclasses.field(default_factory=dict)

    def copy(self) -> 'FileSummary':
        """Return an independent snapshot."""
        return dataclasses.replace(self, counts=dict(self.counts))


def _time_span(files: List[FileSummary]):
    used = [f for f in files if f.message_count]
    if not used:
        return 0, 0
    start = min(f.start_ns for f in used)
    return start, max(f.end_ns for f in used) - start


def metadata_document(topics, files: List[FileSummary]) -> dict:
    """
    Build the metadata mapping of a bag from its topics and files.

    :param topics: TopicInfo-like objects (topic, type_name, offered_qos_profiles YAML text,
        type_hash), in the order the bag lists them.
    :param files: the bag's files, in recording order.
    """
    start, duration = _time_span(files)
    totals: Dict[str, int] = {}
    for f in files:
        for topic, count in f.counts.items():
            totals[topic] = totals.get(topic, 0) + count
    entries = []
    for info in topics:
        entries.append({
            'topic_metadata': {
                'name': info.topic,
                'type': info.type_name,
                'serialization_format': 'cdr',
                'offered_qos_profiles': yaml.safe_load(info.offered_qos_profiles) or [],
                'type_description_hash': info.type_hash,
            },
            'message_count': totals.get(info.topic, 0),
        })
    file_entries = []
    for f in files:
        f_start, f_duration = _time_span([f])
        file_entries.append({
            'path': os.path.basename(f.path),
            'starting_time': {'nanoseconds_since_epoch': f_start},
            'duration': {'nanoseconds': f_duration},
            'message_count': f.message_count,
        })
    return {'rosbag2_bagfile_information': {
        'version': VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': sum(totals.values()),
        'topics_with_message_count': entries,
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [os.path.basename(f.path) for f in files],
        'files': file_entries,
        'custom_data': None,
        'ros_distro': ROS_DISTRO,
    }}


def write_metadata(directory: str, topics, files: List[FileSummary]) -> str:
    """
    Write ``metadata.yaml`` into the bag folder ``directory`` atomically; return its path.

    The text goes to ``metadata.yaml.partial`` first, which then replaces the file, so a
    reader finds the previous complete version or the new one. A write that fails (a full
    disk: the partial file is empty or cut short) removes the partial file before the
    OSError propagates; ``metadata.yaml`` stays as it was.
    """
    path = os.path.join(directory, FILE_NAME)
    partial = path + '.partial'
    text = yaml.safe_dump(metadata_document(topics, files), default_flow_style=False,
                          sort_keys=False)
    try:
        with open(partial, 'w', encoding='utf-8') as stream:
            stream.write(text)
        os.replace(partial, path)
    except OSError:
        try:
            os.remove(partial)
        except OSError:
            pass        # never created, or the folder itself is gone
        raise
    return path
