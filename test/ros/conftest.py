"""Fixtures for node tests: an rclpy context, the monitor node and a probe node."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import itertools
import os

import pytest

_counter = itertools.count()


@pytest.fixture
def ros_context():
    import rclpy
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        yield context
    finally:
        context.try_shutdown()


@pytest.fixture
def namespace():
    # A namespace per test keeps late DDS traffic of one test out of the next one, and
    # checks that every topic name is relative.
    return f'/hypoid_test_{os.getpid()}_{next(_counter)}'


@pytest.fixture
def harness_factory(ros_context, namespace):
    """
    Make monitor-node harnesses (surface: the analytic double unless given); close them.

    The K_v thresholds are on (hypoid_testing.kv_config) unless ``params`` say otherwise:
    the analytic double has no rating, so K_v is what its bands are judged by.

    The pairing window is the input timeout (0.5 s), not the shipped 50 ms: ``send_synced``
    waits for the node between the torque and the speed, and on a busy machine that wait
    can outlast 50 ms; a pair split by it is a scheduling accident, not what a test asks.
    """
    from hypoid_testing.kv_config import KV_ON
    from hypoid_testing.node_harness import Harness
    from hypoid_testing.surface_double import SdofSurface
    made = []

    def make(surface=None, safety=None, **params):
        h = Harness(ros_context, namespace, surface or SdofSurface(), safety,
                    **{**KV_ON, 'max_pairing_age_s': 0.5, **params})
        made.append(h)
        h.wait_connected()
        return h
    yield make
    for h in made:
        h.close()
