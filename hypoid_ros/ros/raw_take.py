"""
Take a waiting message from a subscription outside the executor: the one non-public call.

rclpy 7.1 (Jazzy) offers no public way to take a message from a subscription: ``Subscription``
exposes ``topic_name``, ``msg_type``, ``raw``, ``callback``, ``get_publisher_count`` and
``handle``, whose object is the private extension's ``_rclpy.Subscription``; the executors
take through their private ``_take_subscription`` (which calls ``handle.take_message``);
the public ``rclpy.wait_for_message`` calls ``handle.take_message`` as well, but creates and
destroys a subscription each time; ``Executor.spin_once`` cannot be entered from a callback;
``rclpy.experimental.EventsExecutor`` would lower the cost of each wake-up only for nodes
spun by it, not for a node added to someone else's executor. So the monitor's draining
(hypoid_ros.ros.monitor_inputs) takes through ``handle`` here and nowhere else.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.


def take_raw(subscription):
    """
    Return ``(CDR bytes, message info)`` of the next waiting message, or None.

    ``subscription`` must be raw (``create_subscription(..., raw=True)``). Raises
    ``InvalidHandle`` when the subscription is being destroyed.
    """
    handle = subscription.handle
    with handle:
        return handle.take_message(subscription.msg_type, True)
