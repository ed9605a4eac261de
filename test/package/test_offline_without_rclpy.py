"""The offline tools run where rclpy cannot be imported, and load no node module."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import os
import pathlib
import subprocess
import sys

from hypoid_testing import groups
import pytest

# The child processes are command-line tools without rclpy: spread over the workers.
pytestmark = [pytest.mark.process, groups.no_dds]
REPO_ROOT = pathlib.Path(__file__).resolve().parents[2]

# Run in a child interpreter: a meta-path finder refuses rclpy (and the ROS message packages
# it would bring), then the tools run and report which modules got loaded.
_CHILD = r"""
import importlib.abc, json, sys

BLOCKED = ('rclpy', 'rosidl_runtime_py', 'std_msgs', 'sensor_msgs')


class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ImportError(f'{name} is not installed here')
        return None


sys.meta_path.insert(0, Refuse())
try:
    import rclpy  # noqa: F401
    raise SystemExit('the import hook did not work')
except ImportError:
    pass
statuses = {}
for name, argv in json.loads(sys.argv[1]):
    module = __import__(f'hypoid_ros.cli.{name}', fromlist=['main'])
    statuses[' '.join([name] + argv)] = module.main(argv)
loaded = sorted(m for m in sys.modules
                if m.startswith('hypoid_ros.ros') or m.split('.')[0] in BLOCKED)
print(json.dumps({'statuses': statuses, 'loaded': loaded}))
"""


@pytest.fixture(scope='module')
def surface_copy(tmp_path_factory):
    """Return a current surface file of the bundled gear pair (private copy)."""
    from hypoid_testing.real_surface import bundled_copy
    return bundled_copy(tmp_path_factory.mktemp('surface'))


def _joint_state_bag(path):
    from mcap.writer import Writer
    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import JointState
    with open(path, 'wb') as stream:
        writer = Writer(stream, chunk_size=4000)
        writer.start('ros2', 'test')
        schema = writer.register_schema('sensor_msgs/msg/JointState', 'ros2msg', b'')
        channel = writer.register_channel('/joint_states', 'cdr', schema)
        for k in range(400):
            t = 10**9 + k * 10**7
            msg = JointState(name=['pinion'], velocity=[100.0 + k], effort=[200.0])
            writer.add_message(channel, t, serialize_message(msg), t, k)
        writer.finish()


def test_offline_tools_without_rclpy(tmp_path, surface_copy):
    bag = str(REPO_ROOT / 'bags' / 'runup.mcap')
    joints = str(tmp_path / 'joints.mcap')
    _joint_state_bag(joints)
    cut = tmp_path / 'cut.mcap'
    data = pathlib.Path(bag).read_bytes()
    cut.write_bytes(data[:len(data) // 2])
    out = str(tmp_path / 'out')
    runs = [
        ('analyze', [bag, '--output-dir', out, '--surface', surface_copy]),
        ('analyze', [joints, '--output-dir', out, '--surface', surface_copy,
                     '--joint-states', '/joint_states', '--no-plot']),
        ('recover', [str(cut), '-o', str(tmp_path / 'fixed.mcap')]),
        # Fleet mode: the LocalCluster's worker processes import only what a task needs.
        ('analyze', [bag, joints, '--output-dir', str(tmp_path / 'fleet'), '--surface',
                     surface_copy, '--no-plot', '--workers', '1', '--no-progress']),
    ]
    env = dict(os.environ)
    proc = subprocess.run([sys.executable, '-c', _CHILD, json.dumps(runs)],
                          capture_output=True, text=True, env=env, cwd=str(tmp_path),
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    # The modules of hypoid_ros/ros an offline tool uses: the params-file reader (plain
    # YAML, no rclpy) and the node's configuration it reads into (rclpy-free); no node
    # module, nothing of rclpy or the message packages.
    assert set(report['loaded']) <= {'hypoid_ros.ros', 'hypoid_ros.params.params_file',
                                     'hypoid_ros.params.node_config'}, report['loaded']
    assert list(report['statuses'].values()) == [0, 0, 0, 1], proc.stdout + proc.stderr
    assert (tmp_path / 'out' / 'runup_analysis.csv').stat().st_size > 100_000
    assert (tmp_path / 'out' / 'joints_analysis.csv').read_text().count('\n') == 401
    assert (tmp_path / 'fixed.mcap').stat().st_size > 0
    # The JointState bag fails in fleet mode (no /pinion_speed): reported, not fatal.
    assert 'fleet: 2 bags, 1 analysed, 1 failed' in proc.stdout
    assert (tmp_path / 'fleet' / 'fleet.parquet').exists()
