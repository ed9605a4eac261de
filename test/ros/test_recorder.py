"""McapRecorder: files as rosbag2 writes them, read back by two independent readers."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import errno
import math
import os
import pathlib
import re
import threading

from ament_index_python.packages import get_package_share_directory
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Vector3Stamped
from hypoid_ros.ros.mcap_recorder import CLOSE_ROTATIONS, McapRecorder
from hypoid_ros.ros.mcap_topics import offered_qos_yaml
from hypoid_ros.ros.ros2msg_schema import definition_text, SEPARATOR
from hypoid_testing.waiting import wait_for
from mcap.reader import make_reader
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
import yaml

pytestmark = pytest.mark.unit

T0 = 1_700_000_000_000_000_000


def _messages():
    """(topic, message, log time, publish time) covering nesting, strings and arrays."""
    out = []
    for i in range(20):
        stamp = T0 + i * 10_000_000
        out.append(('/pinion_speed', Float64(data=[0.0, -2.5, 1e300, math.inf][i % 4] + i),
                    stamp, stamp - 1000))
        joint = JointState(name=['pinion', 'gear'][: i % 3], position=[0.1 * i] * (i % 4),
                           velocity=[], effort=[float(i), -float(i)])
        joint.header.stamp.sec = 1_700_000_000 + i
        joint.header.stamp.nanosec = 999_999_999 - i
        joint.header.frame_id = 'pinion_link' if i % 2 else ''
        out.append(('/joint_states', joint, stamp + 1, stamp - 500))
        vector = Vector3Stamped()
        vector.header.frame_id = 'abcd'[: i % 5]
        vector.vector.x, vector.vector.y, vector.vector.z = i * 1.5, -i * 0.25, 1.0 / (i + 1)
        out.append(('/mesh_force', vector, stamp + 2, stamp + 2))
        if i % 5 == 0:
            array = DiagnosticArray()
            array.header.stamp.sec = i
            array.status = [
                DiagnosticStatus(level=DiagnosticStatus.WARN, name='monitor: K_v',
                                 message='near résonance', hardware_id='hypoid',
                                 values=[KeyValue(key='K_v [-]', value=f'{1 + i / 100}')]),
                DiagnosticStatus(level=DiagnosticStatus.OK, name='monitor: input')]
            out.append(('/diagnostics', array, stamp + 3, stamp + 3))
    return out


def _record(directory, messages, **options):
    recorder = McapRecorder(directory, **options)
    for topic, msg, log_time, publish_time in messages:
        assert recorder.write(topic, msg, log_time, publish_time)
    recorder.close()
    return recorder


def test_every_message_reads_back_equal_with_both_readers(tmp_path, ros_io):
    messages = _messages()
    recorder = _record(tmp_path, messages)
    stats = recorder.stats
    assert (stats.written, stats.dropped, stats.error) == (len(messages), 0, None)
    assert len(stats.files) == 1 and stats.current_file is None
    expected = sorted(messages, key=lambda item: item[2])

    decoded = ros_io.read_with_mcap_ros2(stats.files[0])
    assert [(t, lt, pt) for t, lt, pt, _ in decoded] == [(t, lt, pt) for t, _, lt, pt in expected]
    assert [ros_io.plain(m, like) for (*_, m), (_, like, _, _) in zip(decoded, expected)] == [
        ros_io.plain(m) for _, m, _, _ in expected]

    rosbags = ros_io.read_with_rosbags(stats.files[0])
    assert [(t, lt) for t, lt, _ in rosbags] == [(t, lt) for t, _, lt, _ in expected]
    assert [ros_io.plain(m, like) for (*_, m), (_, like, _, _) in zip(rosbags, expected)] == [
        ros_io.plain(m) for _, m, _, _ in expected]


def test_file_layout_follows_rosbag2(tmp_path):
    recorder = McapRecorder(tmp_path, prefix='run')
    recorder.add_topic('/pinion_speed', Float64, qos_profile_sensor_data)
    recorder.add_topic('/mesh_force', Vector3Stamped)
    recorder.write('/pinion_speed', Float64(data=1.0), T0)
    recorder.write('/mesh_force', Vector3Stamped(), T0 + 1)
    recorder.close()
    path = recorder.stats.files[0]
    assert re.fullmatch(r'run_\d{4}_\d\d_\d\d-\d\d_\d\d_\d\d_0\.mcap', os.path.basename(path))
    with open(path, 'rb') as stream:
        reader = make_reader(stream)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {'std_msgs/msg/Float64', 'geometry_msgs/msg/Vector3Stamped'}
    assert {s.encoding for s in schemas.values()} == {'ros2msg'}
    channels = {c.topic: c for c in summary.channels.values()}
    assert {c.message_encoding for c in channels.values()} == {'cdr'}
    assert summary.statistics.message_count == 2
    assert summary.statistics.channel_message_counts == {c.id: 1 for c in channels.values()}
    assert summary.chunk_indexes

    # Own text first, then each nested type once, depth first in sorted order, exactly as
    # rosbag2 concatenates the installed .msg files.
    text = schemas['geometry_msgs/msg/Vector3Stamped'].data.decode()
    parts = text.split('\n' + SEPARATOR + '\n')
    assert [p.split('\n', 1)[0] for p in parts[1:]] == [
        'MSG: geometry_msgs/Vector3', 'MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time']
    sources = [('geometry_msgs', 'Vector3Stamped'), ('geometry_msgs', 'Vector3'),
               ('std_msgs', 'Header'), ('builtin_interfaces', 'Time')]
    installed = [pathlib.Path(get_package_share_directory(pkg), 'msg', name + '.msg')
                 .read_text() for pkg, name in sources]
    # Each file's text kept whole (its final newline too), then a newline, the separator
    # line and the MSG: line before the next one.
    assert [parts[0]] + [p.split('\n', 1)[1] for p in parts[1:]] == installed
    assert text == definition_text('geometry_msgs/msg/Vector3Stamped')

    qos = channels['/pinion_speed'].metadata['offered_qos_profiles']
    assert qos == offered_qos_yaml(qos_profile_sensor_data)
    assert qos == (
        '- history: keep_last\n  depth: 5\n  reliability: best_effort\n'
        '  durability: volatile\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: automatic\n'
        '  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n'
        '  avoid_ros_namespace_conventions: false')
    assert yaml.safe_load(channels['/mesh_force'].metadata['offered_qos_profiles'])[0][
        'reliability'] == 'reliable'


def _read_all(ros_io, files):
    out = []
    for path in files:
        out.extend((t, lt, m.data) for t, lt, _, m in ros_io.read_with_mcap_ros2(path))
    return out


def test_rotation_by_size_keeps_every_message(tmp_path, ros_io):
    messages = [('/pinion_speed', Float64(data=float(i)), T0 + i * 1_000_000, None)
                for i in range(3000)]
    recorder = _record(tmp_path, messages, max_file_bytes=40_000, flush_period_s=0.05)
    files = recorder.stats.files
    assert len(files) >= 3
    assert all(os.path.getsize(f) <= 40_000 for f in files)
    assert _read_all(ros_io, files) == [(t, lt, m.data) for t, m, lt, _ in messages]
    assert [len(ros_io.read_with_rosbags(f)) for f in files] == [
        len(ros_io.read_with_mcap_ros2(f)) for f in files]


def test_rotation_by_duration_keeps_every_message(tmp_path, ros_io):
    messages = [('/pinion_speed', Float64(data=float(i)), T0 + i * 10_000_000, None)
                for i in range(350)]
    recorder = _record(tmp_path, messages, max_file_duration_s=1.0)
    files = recorder.stats.files
    assert len(files) == 4
    for path in files:
        times = [lt for _, lt, _, _ in ros_io.read_with_mcap_ros2(path)]
        assert times[-1] - times[0] < 1_000_000_000
    assert _read_all(ros_io, files) == [(t, lt, m.data) for t, m, lt, _ in messages]


def test_a_clock_jump_does_not_start_a_new_file(tmp_path, ros_io):
    # A node on sim time logs at 0 until /clock arrives, then at the bag's epoch.
    times = [0, 1_000_000] + [T0 + i * 10_000_000 for i in range(150)]
    messages = [('/pinion_speed', Float64(data=float(i)), t, None) for i, t in enumerate(times)]
    recorder = _record(tmp_path, messages, max_file_duration_s=1.0)
    files = recorder.stats.files
    # 0 and 1 ms, then 1.0 s of recorded time from T0 in the first file, the rest after.
    assert len(files) == 2
    assert [lt for _, lt, _, _ in ros_io.read_with_mcap_ros2(files[1])][0] == T0 + 1_000_000_000
    assert _read_all(ros_io, files) == [(t, lt, m.data) for t, m, lt, _ in messages]


class _StalledRecorder(McapRecorder):
    """Recorder whose writer thread waits for a signal before it drains the queue."""

    def __init__(self, *args, release, **kwargs):
        self.release = release
        super().__init__(*args, **kwargs)

    def _drain(self, *args, **kwargs):
        # Until released nothing leaves the queue, however the threads are scheduled.
        self.release.wait(60)
        return super()._drain(*args, **kwargs)


def test_full_queue_drops_and_counts(tmp_path, ros_io):
    release = threading.Event()
    recorder = _StalledRecorder(tmp_path, queue_size=100, release=release)
    accepted = [recorder.write('/pinion_speed', Float64(data=float(i)), T0 + i)
                for i in range(150)]
    assert accepted == [True] * 100 + [False] * 50
    assert recorder.stats.dropped == 50
    release.set()
    recorder.close()
    stats = recorder.stats
    assert (stats.written, stats.dropped) == (100, 50)
    assert [m.data for *_, m in ros_io.read_with_mcap_ros2(stats.files[0])] == [
        float(i) for i in range(100)]


def _write_many(recorder, count):
    """Write ``count`` messages; with a queue far smaller than ``count`` a blocking write hangs."""
    return [recorder.write('/pinion_speed', Float64(data=1.0), T0 + i) for i in range(count)]


def test_unwritable_directory_reports_error_without_raising(tmp_path):
    blocker = tmp_path / 'not_a_directory'
    blocker.write_text('')
    recorder = McapRecorder(blocker / 'bags', queue_size=8)
    assert wait_for(lambda: recorder.stats.error is not None)
    # Rejected at once: nothing queues up behind a writer that cannot write.
    assert not any(_write_many(recorder, 1000))
    recorder.close()
    stats = recorder.stats
    assert 'not_a_directory' in stats.error and stats.files == []
    assert (stats.written, stats.dropped) == (0, 1000)


class _FullDiskRecorder(McapRecorder):
    def _open_stream(self, path):
        return open('/dev/full', 'wb')


def test_full_disk_reports_error_and_keeps_returning(tmp_path):
    recorder = _FullDiskRecorder(tmp_path, flush_period_s=0.05, queue_size=8)
    recorder.write('/pinion_speed', Float64(data=1.0), T0)
    assert wait_for(lambda: recorder.stats.error is not None)
    assert 'No space left' in recorder.stats.error
    assert not any(_write_many(recorder, 1000))
    recorder.close()
    assert recorder.stats.written == 0 and recorder.stats.dropped == 1001


def test_write_rejects_without_raising(tmp_path):
    recorder = McapRecorder(tmp_path)
    assert recorder.write('/pinion_speed', Float64(data=1.0), T0)
    # A second type on a topic would not match the channel's schema.
    assert not recorder.write('/pinion_speed', JointState(), T0 + 1)
    assert not recorder.write('/other', object(), T0 + 2)
    recorder.close()
    assert not recorder.write('/pinion_speed', Float64(data=2.0), T0 + 3)
    stats = recorder.stats
    assert (stats.written, stats.dropped, stats.error) == (1, 3, None)


def _rihs01(type_name):
    """Return the RIHS01 type hash as rosbags computes it from its own type store."""
    from rosbags.typesys import get_typestore, Stores
    return get_typestore(Stores.ROS2_JAZZY).hash_rihs01(type_name)


def test_bag_folder_opens_with_rosbag2_reader(tmp_path, ros_io):
    from rosbags.rosbag2 import Reader
    messages = _messages()
    recorder = McapRecorder(tmp_path, prefix='node_log', max_file_bytes=3000,
                            flush_period_s=0.05)
    recorder.add_topic('/pinion_speed', Float64, qos_profile_sensor_data)
    for topic, msg, log_time, publish_time in messages:
        assert recorder.write(topic, msg, log_time, publish_time)
    recorder.close()
    stats = recorder.stats
    bag = pathlib.Path(stats.bag_directory)
    assert bag.parent == tmp_path and re.fullmatch(r'node_log_[\d_-]+', bag.name)
    assert len(stats.files) >= 2 and all(pathlib.Path(f).parent == bag for f in stats.files)
    assert sorted(p.name for p in bag.iterdir()) == sorted(
        [pathlib.Path(f).name for f in stats.files] + ['metadata.yaml'])

    with Reader(bag) as reader:
        assert reader.message_count == len(messages) == stats.written
        counts = {c.topic: c.msgcount for c in reader.connections}
        by_type = {c.topic: c for c in reader.connections}
        read = [(c.topic, t) for c, t, _ in reader.messages()]
    assert counts == {t: sum(1 for m in messages if m[0] == t) for t in counts}
    assert set(counts) == {m[0] for m in messages}
    assert read == [(t, lt) for t, _, lt, _ in sorted(messages, key=lambda m: m[2])]
    speed = by_type['/pinion_speed']
    assert speed.ext.offered_qos_profiles[0].reliability.name == 'BEST_EFFORT'
    assert speed.ext.offered_qos_profiles[0].depth == 5
    # The hash the bag names is the one rosbags computes from the type definition.
    assert speed.digest == _rihs01('std_msgs/msg/Float64')
    assert by_type['/mesh_force'].digest == _rihs01('geometry_msgs/msg/Vector3Stamped')
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())
    assert metadata['rosbag2_bagfile_information']['version'] == 9
    assert metadata['rosbag2_bagfile_information']['storage_identifier'] == 'mcap'
    assert metadata['rosbag2_bagfile_information']['relative_file_paths'] == [
        pathlib.Path(f).name for f in stats.files]
    # The folder as a whole reads like its files.
    assert [(t, lt) for t, lt, _ in ros_io.read_with_rosbags(bag)] == read
    with open(stats.files[0], 'rb') as stream:
        channels = make_reader(stream).get_summary().channels.values()
        assert {c.topic: c.metadata['topic_type_hash'] for c in channels}[
            '/pinion_speed'] == speed.digest


def test_offered_qos_can_follow_the_publishers(tmp_path):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    recorder = McapRecorder(tmp_path)
    recorder.add_topic('/pinion_speed', Float64, qos_profile_sensor_data)
    publishers = [QoSProfile(depth=7, reliability=ReliabilityPolicy.RELIABLE),
                  QoSProfile(depth=3, reliability=ReliabilityPolicy.BEST_EFFORT)]
    recorder.set_offered_qos('/pinion_speed', publishers)
    recorder.write('/pinion_speed', Float64(data=1.0), T0)
    recorder.close()
    with open(recorder.stats.files[0], 'rb') as stream:
        (channel,) = make_reader(stream).get_summary().channels.values()
    profiles = yaml.safe_load(channel.metadata['offered_qos_profiles'])
    assert [(p['depth'], p['reliability']) for p in profiles] == [
        (7, 'reliable'), (3, 'best_effort')]
    metadata = yaml.safe_load(
        (pathlib.Path(recorder.stats.bag_directory) / 'metadata.yaml').read_text())
    (topic,) = metadata['rosbag2_bagfile_information']['topics_with_message_count']
    assert topic['topic_metadata']['offered_qos_profiles'] == profiles


class _Disk:
    """A file system that can run full: writes raise ENOSPC while ``full`` is set."""

    def __init__(self):
        self.full = threading.Event()


class _DiskStream:
    def __init__(self, raw, disk):
        self._raw = raw
        self._disk = disk

    def write(self, data):
        if self._disk.full.is_set():
            raise OSError(28, 'No space left on device')
        return self._raw.write(data)

    def flush(self):
        if self._disk.full.is_set():
            raise OSError(28, 'No space left on device')
        self._raw.flush()

    def tell(self):
        return self._raw.tell()

    def close(self):
        self._raw.close()


class _FillingDiskRecorder(McapRecorder):
    retry_period_s = 0.05

    def __init__(self, *args, disk, **kwargs):
        self.disk = disk
        self.opens = 0
        super().__init__(*args, **kwargs)

    def _open_stream(self, path):
        self.opens += 1
        return _DiskStream(open(path, 'xb'), self.disk)


def test_disk_full_mid_recording_counts_match_what_readers_find(tmp_path, ros_io):
    disk = _Disk()
    recorder = _FillingDiskRecorder(tmp_path, disk=disk, flush_period_s=0.05)
    write = [0]

    def send(count):
        for _ in range(count):
            assert recorder.write('/pinion_speed', Float64(data=float(write[0])),
                                  T0 + write[0] * 1000)
            write[0] += 1
    send(100)
    assert wait_for(lambda: recorder.stats.written == 100)
    disk.full.set()
    send(50)
    assert wait_for(lambda: recorder.stats.error is not None)
    bag = pathlib.Path(recorder.stats.bag_directory)
    # Retries while the disk is full leave no empty file behind.
    opens = recorder.opens
    assert wait_for(lambda: recorder.opens >= opens + 3)
    assert sorted(p.suffix for p in bag.iterdir()) == ['.mcap', '.yaml']
    assert not recorder.write('/pinion_speed', Float64(data=-1.0), T0 - 1)
    disk.full.clear()
    assert wait_for(lambda: recorder.stats.error is None and
                    recorder.stats.current_file is not None)
    send(30)
    recorder.close()
    stats = recorder.stats
    assert (stats.written, stats.dropped) == (130, 51)
    first, second = stats.files
    # The file open at the failure keeps what was flushed, finished at close.
    values = [m.data for *_, m in ros_io.read_with_mcap_ros2(first)]
    values += [m.data for *_, m in ros_io.read_with_mcap_ros2(second)]
    assert values == [float(i) for i in range(100)] + [float(i) for i in range(150, 180)]
    assert [m.data for *_, m in ros_io.read_with_rosbags(bag)] == values
    metadata = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert [f['message_count'] for f in metadata['files']] == [100, 30]
    assert metadata['message_count'] == stats.written


def test_prefix_must_stay_inside_the_directory(tmp_path):
    for prefix in ('../escape', 'a/b', '', '..'):
        with pytest.raises(ValueError, match='prefix'):
            McapRecorder(tmp_path, prefix=prefix)
    assert list(tmp_path.iterdir()) == []


class _HeldAtRotationRecorder(McapRecorder):
    """Recorder whose writer thread, at its first rotation, waits until close() is called."""

    def __init__(self, *args, **kwargs):
        self.held = threading.Event()
        super().__init__(*args, **kwargs)

    def _open_stream(self, path):
        if self._folder.file_index:
            # The queue fills behind the held thread; close() finds it full.
            self.held.set()
            self._closing.wait(60)
        return super()._open_stream(path)


def test_close_with_a_full_queue_and_a_tiny_file_size_is_bounded(
        tmp_path, ros_io, monkeypatch):
    from hypoid_ros.ros import bag_folder
    metadata_writes = []

    def counted(*args, **kwargs):
        metadata_writes.append(args[0])
        return write_metadata(*args, **kwargs)
    write_metadata = bag_folder.write_metadata
    monkeypatch.setattr(bag_folder, 'write_metadata', counted)
    queue_size = 300
    # One byte: every message would go into a file of its own.
    recorder = _HeldAtRotationRecorder(tmp_path, max_file_bytes=1, queue_size=queue_size)
    sent = [recorder.write('/pinion_speed', Float64(data=float(i)), T0 + i)
            for i in range(2)]
    assert wait_for(lambda: recorder.held.is_set())
    sent += [recorder.write('/pinion_speed', Float64(data=float(i)), T0 + i)
             for i in range(2, queue_size + 3)]
    # The queue is full: the last write is refused.
    assert sent == [True] * (queue_size + 2) + [False]
    before_close = len(metadata_writes)
    closing = threading.Thread(target=recorder.close)
    closing.start()
    closing.join(120)       # a guard against a hang, not a timing assertion
    assert not closing.is_alive()
    stats = recorder.stats
    assert (stats.written, stats.dropped, stats.error) == (queue_size + 2, 1, None)
    # The rotation under way when close() came opens its file, the queue starts
    # CLOSE_ROTATIONS more and the rest goes into the last one; metadata.yaml is written
    # when each of them opens and once at the end (not once or twice per message).
    assert len(stats.files) == 2 + CLOSE_ROTATIONS
    assert len(metadata_writes) - before_close == CLOSE_ROTATIONS + 2
    values = [m.data for *_, m in ros_io.read_with_rosbags(stats.bag_directory)]
    assert values == [float(i) for i in range(queue_size + 2)]
    assert _read_all(ros_io, stats.files) == [
        ('/pinion_speed', T0 + i, float(i)) for i in range(queue_size + 2)]


class _FullDiskText:
    """A text file on a full disk: it is created empty and every write raises ENOSPC."""

    def __init__(self, path):
        self._raw = open(path, 'w', encoding='utf-8')

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self._raw.close()

    def write(self, text):
        raise OSError(errno.ENOSPC, 'No space left on device')


@pytest.mark.parametrize('failing', ['write', 'replace'])
def test_a_failed_metadata_write_leaves_no_partial_file(tmp_path, monkeypatch, failing):
    from hypoid_ros.bagio import bag_metadata
    recorder = McapRecorder(tmp_path)
    bag = pathlib.Path(recorder.stats.bag_directory)
    assert recorder.write('/pinion_speed', Float64(data=1.0), T0)
    if failing == 'write':
        monkeypatch.setattr(bag_metadata, 'open',
                            lambda path, *args, **kwargs: _FullDiskText(path), raising=False)
    else:
        def replace(source, target):
            raise OSError(errno.ENOSPC, 'No space left on device')
        monkeypatch.setattr(bag_metadata.os, 'replace', replace)
    with pytest.raises(OSError, match='No space'):
        bag_metadata.write_metadata(str(bag), [], [])
    assert sorted(p.name for p in bag.iterdir()) == [
        pathlib.Path(recorder.stats.files[0]).name, 'metadata.yaml']
    # The final write at close fails the same way: no error, and still no partial file.
    recorder.close()
    assert recorder.stats.error is None
    # The metadata.yaml written when the file opened stays as it was.
    assert sorted(p.name for p in bag.iterdir()) == [
        pathlib.Path(recorder.stats.files[0]).name, 'metadata.yaml']
