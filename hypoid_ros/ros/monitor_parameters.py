"""
The monitor node's parameters: declared from MonitorConfig and NodeConfig, updated live.

A set of updates is validated as a whole before rclpy stores it (a refused set changes
nothing) and applied to the node and its core once it has been stored.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.monitor.config import config_field_names, ConfigError, MonitorConfig
from hypoid_ros.params.node_config import hardware_id_of, NodeConfig
from hypoid_ros.params.params_file import is_builtin
from hypoid_ros.params.vibration_config import vibration_parameter_names
from hypoid_ros.ros.parameters import declare_config, parameter_overrides, split_updates
from rcl_interfaces.msg import SetParametersResult


class MonitorParameters:
    """Declares the node's parameters and keeps its configs in step with their updates."""

    def __init__(self, node):
        """Handle the parameters of ``node``, whose configs are ``node.monitor_config`` etc."""
        self._node = node
        self._apply = None

    def declare(self):
        """
        Declare every parameter; return the ``(MonitorConfig, NodeConfig)`` they give.

        :raises ConfigError: a parameter is refused (the message names it).
        """
        # Before the declarations: one of them may fail, and a typo is often the reason.
        self._warn_unknown_overrides()
        monitor_config = declare_config(self._node, MonitorConfig)
        return monitor_config, self._with_ids(declare_config(self._node, NodeConfig))

    def watch(self, apply) -> None:
        """Validate every later update; ``apply(monitor_config, node_config)`` once stored."""
        self._apply = apply
        self._node.add_on_set_parameters_callback(self._validate)
        self._node.add_post_set_parameters_callback(self._stored)

    def _warn_unknown_overrides(self) -> None:
        # A misspelt key in a params file is otherwise ignored without a word. Only a
        # warning: a `/**` params file shared by a whole stack carries other nodes' keys.
        node = self._node
        overrides = parameter_overrides(node)
        known = set(config_field_names(MonitorConfig)) | set(config_field_names(NodeConfig)) \
            | set(vibration_parameter_names())
        unknown = sorted(name for name in overrides
                         if name not in known and not node.has_parameter(name) and
                         not is_builtin(name))
        if unknown:
            node.get_logger().warning(
                f'parameters given but not used by this node: {", ".join(unknown)}')

    def _with_ids(self, node_config):
        """Return ``node_config`` with an empty hardware_id taken from the node's name."""
        return node_config.with_values(
            hardware_id=hardware_id_of(node_config, self._node.get_fully_qualified_name()))

    def _configs_with(self, parameters):
        monitor_updates, node_updates = split_updates(parameters, (MonitorConfig, NodeConfig))
        return (self._node.monitor_config.with_values(**monitor_updates),
                self._with_ids(self._node.node_config.with_values(**node_updates)))

    def _validate(self, parameters) -> SetParametersResult:
        """
        Refuse a set of updates that breaks a range or a relation (nothing applied).

        A relation is judged over the whole set, so a consistent pair (kv_warn with
        kv_warn_clear) is accepted in one atomic set; set one at a time, the refusal says
        which parameter to change with it or first.
        """
        try:
            self._configs_with(parameters)
        except ConfigError as exc:
            reason = str(exc)
            names = [p.name for p in parameters]
            if exc.field not in names:
                reason += (f' (this set changes {", ".join(names)}: set {exc.field} in the '
                           'same atomic set, or first)')
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _stored(self, parameters) -> None:
        """Apply updates the validation accepted, once rclpy has stored them."""
        try:
            monitor_config, node_config = self._configs_with(parameters)
        except ConfigError as exc:  # validated before; only a concurrent change gets here
            self._node.get_logger().error(f'parameter update not applied: {exc}')
            return
        self._apply(monitor_config, node_config)
