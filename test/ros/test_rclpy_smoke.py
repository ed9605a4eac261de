"""Two nodes in two processes exchange messages over DDS on loopback."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os
import subprocess
import sys
import textwrap

from hypoid_testing.waiting import wait_for
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64

pytestmark = [pytest.mark.dds, pytest.mark.process]

# Reliable delivery, and the talker leaves only once the listener has acknowledged all.
TALKER = textwrap.dedent("""
    import sys, time
    import rclpy
    from rclpy.duration import Duration
    from std_msgs.msg import Float64
    rclpy.init()
    node = rclpy.create_node('smoke_talker')
    pub = node.create_publisher(Float64, 'smoke_chatter', 100)
    deadline = time.monotonic() + 60.0
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        time.sleep(0.05)
    for i in range(20):
        pub.publish(Float64(data=float(i)))
    ok = pub.wait_for_all_acked(Duration(seconds=60))
    node.destroy_node()
    rclpy.shutdown()
    sys.exit(0 if ok else 3)
""")


def test_two_nodes_exchange_messages_over_dds():
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    rclpy.init()
    try:
        node = rclpy.create_node('smoke_listener')
        received = []
        node.create_subscription(Float64, 'smoke_chatter', lambda m: received.append(m.data), 100)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        talker = subprocess.Popen([sys.executable, '-c', TALKER], env=dict(os.environ))
        wait_for(lambda: executor.spin_once(timeout_sec=0.1) or len(received) >= 20,
                 poll_s=0.0)
        assert talker.wait(timeout=120) == 0
        assert received == [float(i) for i in range(20)]
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
