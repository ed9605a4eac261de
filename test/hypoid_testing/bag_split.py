"""A recording split into a rosbag2 bag folder, as the recorder's rotation leaves one."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer
import yaml


def split_bag(source: Path, folder: Path, names):
    """Write the messages of source into names by thirds of their log times."""
    with open(source, 'rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        messages = [(channel, message) for _, channel, message in reader.iter_messages()]
    t0, t1 = messages[0][1].log_time, messages[-1][1].log_time
    folder.mkdir(parents=True)
    writers = []
    for name in names:
        writer = Writer(str(folder / name), compression=CompressionType.ZSTD)
        writer.start(profile='ros2', library='test')
        ids = {}
        for sid, schema in summary.schemas.items():
            ids[sid] = writer.register_schema(schema.name, schema.encoding, schema.data)
        for cid, channel in summary.channels.items():
            writer.register_channel(channel.topic, channel.message_encoding,
                                    ids[channel.schema_id], channel.metadata)
        writers.append(writer)
    for channel, message in messages:
        part = min(len(names) - 1, (message.log_time - t0) * len(names) // (t1 - t0 + 1))
        writers[part].add_message(channel.id, message.log_time, message.data,
                                  message.publish_time, message.sequence)
    for writer in writers:
        writer.finish()
    (folder / 'metadata.yaml').write_text(yaml.safe_dump({'rosbag2_bagfile_information': {
        'version': 9, 'storage_identifier': 'mcap', 'relative_file_paths': list(names)}}))
    return folder
