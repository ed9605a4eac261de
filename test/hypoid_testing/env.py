"""
The environment of every ROS process the suite starts.

DDS stays on loopback (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) in the run's private
domain: ``ROS_DOMAIN_ID`` as run.sh or the caller exported it, else one derived from the
pytest process id. Tests keep apart from each other with namespaces of their own and by
waiting for their child processes; a test that listens on absolute topics (``/clock``,
``/diagnostics``) of a child may give it a domain of its own. Fast DDS participants
announce themselves every 0.25 s and reliable writers send heartbeats every 0.1 s
(``dds_profile.xml``, unless the caller set a profile file): a process starting beside a
running one is found at once, and the last samples are acknowledged at once, instead of
at the next 3 s announcement or heartbeat.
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
from pathlib import Path
import sys
import tempfile
from typing import Optional

REPO_ROOT = Path(__file__).resolve().parents[2]
TEST_ROOT = REPO_ROOT / 'test'
# Fast DDS participants announce themselves every 0.25 s and reliable writers send a
# heartbeat every 0.1 s, not every 3 s: the file says why.
DDS_PROFILE = Path(__file__).resolve().parent / 'dds_profile.xml'


def setup_process_environment() -> None:
    """Set the DDS and ament variables in this process (before rclpy is imported)."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 90))
    os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(DDS_PROFILE))
    # The interpreter's prefix is an ament prefix (message definitions, this package's share).
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    if sys.prefix not in prefixes:
        os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join([sys.prefix] + prefixes)
    os.environ.setdefault('MPLBACKEND', 'Agg')
    # The monitor node records into $ROS_HOME by default: never into the real home from tests.
    os.environ['ROS_HOME'] = tempfile.mkdtemp(prefix='hypoid_ros_test_home_')


def domain_id() -> int:
    """Return the run's ROS domain."""
    return int(os.environ['ROS_DOMAIN_ID'])


def ros_env(domain: Optional[int] = None, **extra: str) -> dict:
    """
    Environment for a child process: loopback-only DDS in ``domain`` (the run's by default).

    The test helpers are importable in the child too (``python -m hypoid_testing...``).
    """
    env = dict(os.environ)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain_id() if domain is None else domain)
    env.setdefault('AMENT_PREFIX_PATH', sys.prefix)
    paths = [str(TEST_ROOT)] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p]
    env['PYTHONPATH'] = os.pathsep.join(paths)
    env['PYTHONUNBUFFERED'] = '1'
    env.update(extra)
    return env
