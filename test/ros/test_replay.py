"""replay over real DDS (loopback, private domains 42-45): order, content, /clock, errors."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import signal
import subprocess
import sys
import threading
import time

from hypoid_ros.analysis.sample_traces import Trace
from hypoid_ros.ros.replay import Playlist
from hypoid_ros.ros.sample_bags import EPOCH_NS, write_bag
from hypoid_testing.bag_split import split_bag
from hypoid_testing.waiting import wait_for
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

pytestmark = [pytest.mark.dds, pytest.mark.process]

SAMPLES = 101  # 2 s of bag time at 50 Hz


@pytest.fixture(scope='module')
def small_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('replay') / 'small.mcap'
    values = np.arange(SAMPLES, dtype=float)
    write_bag(str(path), Trace(values, -values))
    return path


class Listener:
    """A real rclpy subscriber in its own context, spinning in a thread."""

    def __init__(self, domain_id):
        self.context = rclpy.context.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('replay_listener', context=self.context)
        self.received = {'/pinion_speed': [], '/pinion_torque': [], '/clock': []}
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        for topic in ('/pinion_speed', '/pinion_torque'):
            self.node.create_subscription(Float64, topic, self._saver(topic, 'data'), qos)
        self.node.create_subscription(Clock, '/clock', self._saver('/clock', 'clock'), qos)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _saver(self, topic, field):
        def save(msg):
            value = getattr(msg, field)
            if field == 'clock':
                value = value.sec * 10**9 + value.nanosec
            self.received[topic].append((time.monotonic(), value))
        return save

    def _spin(self):
        while self.running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.02)

    def close(self):
        self.running = False
        self.thread.join(5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _replay(ros_io, domain_id, *args, **popen):
    return subprocess.Popen([sys.executable, '-m', 'hypoid_ros.cli.replay', *args],
                            env=ros_io.ros_env(domain_id), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **popen)


def test_replay_delivers_all_in_order_at_rate_with_clock(small_bag, ros_io):
    listener = Listener(42)
    try:
        player = _replay(ros_io, 42, str(small_bag), '--rate', '2', '--clock', '50',
                         '--wait-for-subscribers', '20')
        out, err = player.communicate(timeout=120)
        # Acknowledged by DDS before the player exits; taken by the callbacks soon after.
        wait_for(lambda: len(listener.received['/pinion_speed']) >= SAMPLES and
                 len(listener.received['/pinion_torque']) >= SAMPLES)
    finally:
        listener.close()
    assert player.returncode == 0, err
    speed = listener.received['/pinion_speed']
    torque = listener.received['/pinion_torque']
    assert [v for _, v in speed] == [float(i) for i in range(SAMPLES)]
    assert [v for _, v in torque] == [-float(i) for i in range(SAMPLES)]
    # The pacing itself is checked on a virtual clock (test_replay_pacing.py); here /clock
    # arrives generated from the bag time (not the recorded 10 Hz ticks, left out), in order.
    clock = [v for _, v in listener.received['/clock']]
    assert clock and clock == sorted(clock)
    assert all(EPOCH_NS <= c <= EPOCH_NS + 2_100_000_000 for c in clock)
    assert any(c % 100_000_000 for c in clock), 'only the recorded 10 Hz /clock values'
    assert 'messages published' in out


def test_replays_a_bag_folder_as_one_run(small_bag, ros_io, tmp_path):
    # A recording the rotation split: three files of one folder, named so that their sorted
    # order is not the recording order (metadata.yaml gives it), played as the whole bag.
    folder = split_bag(small_bag, tmp_path / 'run', ('c.mcap', 'a.mcap', 'b.mcap'))
    whole, split = Playlist(str(small_bag)), Playlist(str(folder))
    assert (split.start_ns, split.end_ns, split.topics) == (
        whole.start_ns, whole.end_ns, whole.topics)
    listener = Listener(43)
    try:
        player = _replay(ros_io, 43, str(folder), '--rate', '4', '--wait-for-subscribers', '20')
        out, err = player.communicate(timeout=120)
        wait_for(lambda: len(listener.received['/pinion_speed']) >= SAMPLES and
                 len(listener.received['/pinion_torque']) >= SAMPLES)
    finally:
        listener.close()
    assert player.returncode == 0, err
    assert [v for _, v in listener.received['/pinion_speed']] == [
        float(i) for i in range(SAMPLES)]
    assert [v for _, v in listener.received['/pinion_torque']] == [
        -float(i) for i in range(SAMPLES)]


def test_loop_with_topic_selection_until_interrupted(small_bag, ros_io):
    listener = Listener(43)
    try:
        player = _replay(ros_io, 43, str(small_bag), '--rate', '10', '--loop',
                         '--topics', '/pinion_speed', '--wait-for-subscribers', '20')
        assert wait_for(lambda: len(listener.received['/pinion_speed']) >= 2 * SAMPLES + 10)
        player.send_signal(signal.SIGINT)
        out, err = player.communicate(timeout=60)
    finally:
        listener.close()
    assert player.returncode == 0, err
    values = [v for _, v in listener.received['/pinion_speed']]
    assert values[:2 * SAMPLES] == [float(i) for i in range(SAMPLES)] * 2
    assert listener.received['/pinion_torque'] == []
    assert listener.received['/clock'] == []  # recorded /clock not selected
    assert 'Traceback' not in err


def _bad_files(tmp_path, small_bag):
    data = small_bag.read_bytes()
    files = {
        'not_mcap': b'time_s,speed_kmh\n0,0.0\n',
        'truncated': data[: len(data) // 2],
        'empty': b'',
    }
    # A damaged chunk in an otherwise intact file: found only while playing.
    broken = bytearray(data)
    broken[200:260] = bytes(60)
    files['corrupt_chunk'] = bytes(broken)
    paths = {}
    for name, content in files.items():
        paths[name] = tmp_path / f'{name}.mcap'
        paths[name].write_bytes(content)
    paths['missing'] = tmp_path / 'missing.mcap'
    return paths


def _refused_in_one_line(name, path, code, err):
    assert code == 1, (name, err)
    assert 'Traceback' not in err, name
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('replay: '), (name, err)
    assert str(path) in lines[0], name


def test_bad_files_fail_with_one_line(tmp_path, small_bag, ros_io, capsys):
    from hypoid_ros.cli import replay as replay_cli
    paths = _bad_files(tmp_path, small_bag)
    # The damaged chunk is found while playing: the executable, its node up.
    corrupt = paths.pop('corrupt_chunk')
    player = _replay(ros_io, 44, str(corrupt), '--rate', '100')
    _, err = player.communicate(timeout=120)
    _refused_in_one_line('corrupt_chunk', corrupt, player.returncode, err)
    # The others are refused while the bag is opened, before rclpy starts: replay's main()
    # here says the same as its process (a start-up each, 0.8 s, added nothing).
    for name, path in paths.items():
        code = replay_cli.main([str(path), '--rate', '100'])
        _refused_in_one_line(name, path, code, capsys.readouterr().err)
        assert not rclpy.ok(), name


def test_unknown_topic_and_type_rejected(tmp_path, small_bag, ros_io):
    player = _replay(ros_io, 44, str(small_bag), '--topics', '/nope')
    _, err = player.communicate(timeout=120)
    assert player.returncode == 1 and '/nope' in err and 'Traceback' not in err


def test_replays_a_log_written_by_the_recorder(tmp_path, ros_io):
    """Files the node records (McapRecorder) play back like the sample bags."""
    from diagnostic_msgs.msg import DiagnosticStatus
    from hypoid_ros.ros.mcap_recorder import McapRecorder
    recorder = McapRecorder(str(tmp_path), prefix='node_log', flush_period_s=0.1)
    recorder.add_topic('/dynamic_load_factor', Float64)
    recorder.add_topic('/resonance_warning', DiagnosticStatus)
    start = EPOCH_NS
    for k in range(50):
        t = start + k * 20_000_000
        assert recorder.write('/dynamic_load_factor', Float64(data=1.0 + k / 100.0), t, t)
        if k % 10 == 0:
            status = DiagnosticStatus(level=DiagnosticStatus.WARN, name='hypoid_monitor',
                                      message=f'warning {k}')
            assert recorder.write('/resonance_warning', status, t, t)
    recorder.close()
    (log,) = recorder.stats.files
    context = rclpy.context.Context()
    rclpy.init(context=context, domain_id=45)
    received = {'kv': [], 'warnings': []}
    try:
        node = rclpy.create_node('recorded_listener', context=context)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        node.create_subscription(Float64, '/dynamic_load_factor',
                                 lambda m: received['kv'].append(m.data), qos)
        node.create_subscription(DiagnosticStatus, '/resonance_warning',
                                 lambda m: received['warnings'].append(m.message), qos)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        player = _replay(ros_io, 45, log, '--rate', '5', '--wait-for-subscribers', '20')
        wait_for(lambda: executor.spin_once(timeout_sec=0.02) or player.poll() is not None,
                 poll_s=0.0)
        # What is still in flight after the player has gone (it waited for the acks).
        wait_for(lambda: executor.spin_once(timeout_sec=0.02) or (
            len(received['kv']) >= 50 and len(received['warnings']) >= 5), poll_s=0.0)
        out, err = player.communicate(timeout=60)
        executor.shutdown()
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
    assert player.returncode == 0, err
    assert received['kv'] == [1.0 + k / 100.0 for k in range(50)]
    assert received['warnings'] == [f'warning {k}' for k in range(0, 50, 10)]


def _one_line_failure(player, code):
    out, err = player.communicate(timeout=30)
    assert player.returncode == code, err
    assert 'Traceback' not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('replay: '), err
    return out, lines[0]


def test_ros_args_remap_topic_and_node_name(small_bag, ros_io):
    listener = Listener(45)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    listener.received['/remapped_speed'] = []
    listener.node.create_subscription(
        Float64, '/remapped_speed', listener._saver('/remapped_speed', 'data'), qos)
    names = set()
    try:
        # --rate before --ros-args is replay's; -r after it is a ROS remapping rule.
        player = _replay(ros_io, 45, str(small_bag), '--rate', '4', '--topics',
                         '/pinion_speed', '--wait-for-subscribers', '20', '--ros-args',
                         '-r', '/pinion_speed:=/remapped_speed', '-r', '__node:=renamed_player')
        deadline = time.monotonic() + 60
        while player.poll() is None and time.monotonic() < deadline:
            names.update(listener.node.get_node_names())
            time.sleep(0.05)
        out, err = player.communicate(timeout=30)
        time.sleep(0.2)
    finally:
        listener.close()
    assert player.returncode == 0, err
    assert [v for _, v in listener.received['/remapped_speed']] == [
        float(i) for i in range(SAMPLES)]
    assert listener.received['/pinion_speed'] == []
    assert 'renamed_player' in names and 'hypoid_replay' not in names


@pytest.mark.parametrize('ros_args', [['-r', 'nonsense'], ['-p', 'no_value'],
                                      ['--params-file', '/nonexistent/params.yaml'],
                                      ['-p', 'use_sim_time:=abc']])
def test_malformed_ros_args_give_one_line_and_exit_2(small_bag, ros_io, ros_args):
    player = _replay(ros_io, 44, str(small_bag), '--ros-args', *ros_args)
    _, line = _one_line_failure(player, 2)
    assert line.startswith('replay: --ros-args: ') and ' at /' not in line


def _bag_with_schema(path, schema_name, payloads):
    from mcap.writer import Writer
    with open(path, 'wb') as stream:
        writer = Writer(stream)
        writer.start('ros2', 'test')
        schema = writer.register_schema(schema_name, 'ros2msg', b'float64 data')
        channel = writer.register_channel('/pinion_speed', 'cdr', schema)
        for k, payload in enumerate(payloads):
            writer.add_message(channel, EPOCH_NS + k, payload, EPOCH_NS + k)
        writer.finish()
    return path


def test_schema_names_never_import_arbitrary_modules(tmp_path, ros_io, capsys):
    from hypoid_ros.cli import replay as replay_cli
    payload = serialize_message(Float64(data=1.0))
    names = ('this/msg/Foo', 'this/Foo', 'os/msg/path', 'std_msgs/msg/NoSuchType',
             'std_msgs/srv/Float64')
    # The executable, in a fresh interpreter: `import this` would print the Zen.
    bag = _bag_with_schema(tmp_path / 'foreign.mcap', names[0], [payload])
    out, line = _one_line_failure(_replay(ros_io, 44, str(bag)), 1)
    assert 'Zen of Python' not in out + line
    assert str(bag) in line and 'this' in line
    # Every name, refused while the bag is opened: replay's main() here, and no module of
    # that name imported into this process either (a start-up each added nothing).
    assert 'this' not in sys.modules
    for name in names:
        bag = _bag_with_schema(tmp_path / 'foreign.mcap', name, [payload])
        assert replay_cli.main([str(bag)]) == 1
        out, err = capsys.readouterr()
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('replay: '), err
        assert 'Zen of Python' not in out + err and 'Traceback' not in err
        assert str(bag) in lines[0] and name.split('/')[0] in lines[0]
        assert 'this' not in sys.modules and 'os.msg' not in sys.modules


def test_invalid_cdr_payload_is_left_out_and_reported(tmp_path, ros_io):
    good = serialize_message(Float64(data=7.5))
    bag = _bag_with_schema(tmp_path / 'short.mcap', 'std_msgs/msg/Float64',
                           [good[:6], good, b''])
    listener = Listener(46)
    try:
        player = _replay(ros_io, 46, str(bag), '--wait-for-subscribers', '20')
        out, line = _one_line_failure(player, 1)
        time.sleep(0.2)
    finally:
        listener.close()
    assert '2 messages left out' in line and 'not valid CDR' in line and str(bag) in line
    assert '1 messages published' in out
    assert [v for _, v in listener.received['/pinion_speed']] == [7.5]
