"""
Helpers shared by the test suite (importable through setup.cfg's pytest ``pythonpath``).

- ``env``: the one environment for ROS child processes (loopback, the run's private domain).
- ``readers``: independent MCAP readers (mcap_ros2, rosbags) and message comparison.
- ``surface_double``: an analytic single-mode surface with the real surface's interface.
- ``real_surface``: the bundled gear pair's surface, once per test session (the bundled
  file when current, else built).
- ``node_harness``: the monitor node and a probe node in one process over real DDS.
- ``waiting``: waiting for events with generous timeouts (never a wall-clock assertion).
- ``groups``: the pytest-xdist groups (tests sharing a worker).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.
