"""
The monitor node's live fatigue damage: spectrum and Miner sums per asset, persisted.

Wraps :class:`hypoid_ros.durability.live.LiveDamage` (the accumulation shared with the
offline ``durability`` tool) for the node. Every output sample of the monitor core is
taken (:meth:`DamageOutput.add`, a list append, on the node's judging thread); every
``damage_flush_period_s`` of the node clock the node's tick hands them as a block to a
thread of the damage's own, which accumulates them, updates the damage rate and saves the
state every ``damage_save_period_s`` (the judging does not wait for it);
with each /diagnostics it also publishes (the values as of the last flush; the message
goes out with /diagnostics, from the diagnostics thread's guard condition:
:meth:`DamageOutput.prepared`):

- ``fatigue_damage`` (std_msgs/Float64MultiArray): 4 x 4 values, row-major; rows
  ``damage_dynamic``, ``damage_kv1`` (Miner sums, dynamic mesh force and K_v = 1),
  ``rate_dynamic_per_h``, ``rate_kv1_per_h`` (damage per hour of the node clock over
  ``damage_rate_window_s``); columns ``pitting_pinion``, ``pitting_wheel``,
  ``bending_pinion``, ``bending_wheel``. The layout's two dimensions carry those names in
  their labels (``quantity: ...``, ``mode: ...``).
- the /diagnostics status ``<node name>: fatigue damage`` with the same values as text
  (repr, full precision), the asset id, the state file and what was found in it at start.

At shutdown :meth:`DamageOutput.finish` accumulates what is left, saves the state and
records ``fatigue_damage`` once more (published too if the context is still up), so the
last message of a recording is the final state. The state file is
``<damage_state_directory>/<asset_id>.durability.json``; one found unusable at start is
moved aside (``*.corrupt-<n>``), logged and reported WARN on /diagnostics for the whole run.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import collections
from concurrent.futures import ThreadPoolExecutor
import functools
import os
import threading
from typing import NamedTuple

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.common.levels import Level
from hypoid_ros.durability.config import DurabilityConfigError, load_durability_config
from hypoid_ros.durability.damage import DamageModel, MODE_NAMES
from hypoid_ros.durability.live import LiveDamage, QUANTITIES
from hypoid_ros.durability.rainflow_count import MISSING, rainflow_installed
from hypoid_ros.durability.state import adopt_state, AssetIdError, state_path
from hypoid_ros.monitor.core import DiagnosticReport
from hypoid_ros.params.node_config import default_hardware_id
from hypoid_ros.ros import diagnostics as diag
from hypoid_ros.ros.graph_check import NO_PUBLISHER_EVENTS
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

TOPIC = 'fatigue_damage'
DAMAGE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def default_state_directory() -> str:
    """Return ``$ROS_HOME/hypoid_ros/durability`` (``ROS_HOME`` defaults to ``~/.ros``)."""
    ros_home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    return os.path.join(ros_home, 'hypoid_ros', 'durability')


def asset_id_of(node_config) -> str:
    """Return the asset id the node accumulates for: ``asset_id``, else ``hardware_id``."""
    return node_config.asset_id or node_config.hardware_id


def damage_layout():
    """Return the labelled layout of the ``fatigue_damage`` array (rows x modes)."""
    n = len(MODE_NAMES)
    return [MultiArrayDimension(label='quantity: ' + ' '.join(QUANTITIES),
                                size=len(QUANTITIES), stride=len(QUANTITIES) * n),
            MultiArrayDimension(label='mode: ' + ' '.join(MODE_NAMES), size=n, stride=n)]


# The asset every node accumulated for before the hardware_id defaulted to the node's name.
FORMER_DEFAULT_ASSET = 'hypoid_gear_pair'


def _live_damage(node_config, surface, default_asset):
    """
    Build the LiveDamage of the node's parameters; ConfigError names the field.

    ``default_asset``: the asset id a node of default parameters has (its name); such a
    node whose state file does not exist yet continues the state of the former default
    asset. Returns (LiveDamage, what was adopted or '').
    """
    from hypoid_ros.rating.data import rating_file
    asset_id = asset_id_of(node_config)
    directory = node_config.damage_state_directory or default_state_directory()
    try:
        path = state_path(directory, asset_id)
    except AssetIdError:
        field = 'asset_id' if node_config.asset_id else 'hardware_id (as asset_id)'
        raise ConfigError(field, asset_id, 'a name of the asset (not empty)') from None
    adopted = ''
    if asset_id == default_asset and asset_id != FORMER_DEFAULT_ASSET:
        adopted = adopt_state(state_path(directory, FORMER_DEFAULT_ASSET),
                              FORMER_DEFAULT_ASSET, path, asset_id)
    try:
        config = load_durability_config(node_config.damage_options_path)
    except DurabilityConfigError as exc:
        raise ConfigError('damage_options_path', node_config.damage_options_path,
                          f'a readable durability options file ({exc})') from None
    rating_path = rating_file(node_config.rating_path)
    try:
        stat = os.stat(rating_path)
        model = _damage_model(os.path.abspath(rating_path), stat.st_mtime_ns, stat.st_size,
                              config.below_endurance)
    except OSError as exc:
        raise ConfigError('rating_path', rating_path,
                          f'a readable rating file ({exc.strerror or exc})') from None
    # Periodic saves on a thread of their own: a save's fsync would hold up the samples.
    return LiveDamage(model, config, surface, path, asset_id,
                      node_config.damage_save_period_s, node_config.damage_rate_window_s,
                      background=True, exclusive=True), adopted


@functools.lru_cache(maxsize=4)
def _damage_model(path, mtime_ns, size, below_endurance):
    """
    Return the DamageModel of a rating file, built once per file version in a process.

    Its stress table takes about two seconds to build; several nodes in one process (and
    the tests) share it. The model is immutable once built.
    """
    from hypoid_ros.rating.data import load_rating_data
    return DamageModel(load_rating_data(path), below_endurance)


class _Latest(NamedTuple):
    """The values of the last flush as the node publishes them."""

    data: bytes                     # fatigue_damage, serialized
    status: diag.StatusReport       # the /diagnostics status


class DamageOutput:
    """The node's damage publisher, diagnostics status and persistence (or nothing)."""

    def __init__(self, node, publish_bytes):
        """
        Build the accumulation from ``node.node_config`` and restore the asset's state.

        ``publish_bytes(name, publisher, data, t_ns)`` publishes and records serialized
        output (hypoid_ros.ros.monitor_outputs.MonitorOutputs.publish_bytes).

        :raises ConfigError: asset id, options file or rating data not usable.
        """
        self.node = node
        self._publish_bytes = publish_bytes
        self.live = None
        self.publisher = None
        self._missing = None
        if not node.node_config.damage_enabled:
            return
        if not rainflow_installed():
            # A broken install: the node monitors, with its damage off and saying why.
            self._missing = diag.core_status(
                diag.status_name(node.get_name(), diag.TASK_FATIGUE_DAMAGE),
                node.node_config.hardware_id,
                DiagnosticReport(Level.WARN, f'fatigue damage off: {MISSING}', (), ()))
            node.get_logger().warning(f'fatigue damage off: {MISSING}')
            return
        self.live, adopted = _live_damage(
            node.node_config, node.surface,
            default_hardware_id(node.get_fully_qualified_name()))
        self._lock = threading.Lock()
        self._status_name = diag.status_name(node.get_name(), diag.TASK_FATIGUE_DAMAGE)
        self._msg = Float64MultiArray()
        self._msg.layout.dim = damage_layout()
        self._logged_error = ''
        self._flush_period_s = node.node_config.damage_flush_period_s
        self._last_flush_s = None
        # The accumulation runs on a thread of its own (see tick); the flushes in flight.
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix='damage_flush')
        self._flushing = collections.deque()
        self._latest = self._values()
        # No default QoS event handlers: the node's graph check reports what they would.
        self.publisher = node.create_publisher(Float64MultiArray, TOPIC, DAMAGE_QOS,
                                               event_callbacks=NO_PUBLISHER_EVENTS)
        restore = self.live.restore
        logger = node.get_logger()
        if adopted:
            logger.info(f'fatigue damage: {adopted}')
        if restore.status == 'corrupt':
            logger.error(f'fatigue damage of {self.live.asset_id}: {restore.message}; the '
                         'sums start from zero')
        else:
            logger.info(f'fatigue damage of {self.live.asset_id}: {restore.message}')

    def endpoints(self):
        """Return the (recordable name, publisher) pairs for the recorder."""
        return [(TOPIC, self.publisher)] if self.publisher is not None else []

    def add(self, out) -> None:
        """Take a MonitorOutput of the core (every sample, published or not)."""
        if self.live is not None:
            with self._lock:
                self.live.add(out.t_s, out.speed_rad_s, out.torque_n_m, out.peak_force_n)

    def tick(self, t_ns: int) -> None:
        """
        Accumulate every ``damage_flush_period_s`` (at the node's tick, its judging thread).

        The samples taken since the last flush go as one block to a thread of the node's
        damage, which accumulates them and prepares what the diagnostics ticks publish (the
        status report, the message serialized): a block costs one to a few milliseconds,
        mostly per call, and every input sample behind it would wait that long. Here the
        tick only hands the block over (under the lock :meth:`add` takes). A block is due
        after the period, and when the clock went back (a replay started again); one due
        while the previous one is still being accumulated queues behind it, so that the
        blocks and the saves follow the node clock, not the machine's speed. The state is
        saved at a block when ``damage_save_period_s`` has passed since the last save.
        """
        if self.live is None:
            return
        now_s = t_ns * 1e-9
        last = self._last_flush_s
        due = last is None or not (0.0 <= now_s - last < self._flush_period_s)
        self._collect(wait=False)
        if due:
            with self._lock:
                block = self.live.take()
            self._flushing.append(self._worker.submit(self._flush, block, now_s))
            self._last_flush_s = now_s

    def prepared(self) -> tuple:
        """
        Return the outputs due with a /diagnostics: ((name, publisher, CDR bytes),) or ().

        The fatigue_damage of the last flush, serialized by the damage's thread; the
        diagnostics thread's guard condition publishes it after that /diagnostics, so that
        the node's tick, which gathers the /diagnostics values, does not publish too.
        """
        if self.live is None:
            return ()
        return ((TOPIC, self.publisher, self._latest.data),)

    def _flush(self, block, now_s) -> None:
        """Accumulate ``block`` and prepare the published values (the damage's thread)."""
        self.live.tick(now_s, block)
        self._latest = self._values()

    def _collect(self, wait) -> None:
        """Take the outcomes of the ended flushes in order (``wait``: of every one)."""
        flushing = self._flushing
        while flushing and (wait or flushing[0].done()):
            flushing.popleft().result()     # re-raises a failure of the accumulation
            self._log_save_error()

    def finish(self) -> bool:
        """Accumulate what is left, save, publish the final values; return whether it saved."""
        if self.live is None:
            return True
        t_ns = self.node.get_clock().now().nanoseconds
        # The block in flight first: the samples keep their order.
        self._worker.shutdown(wait=True)
        self._collect(wait=True)
        with self._lock:
            saved = self.live.finish(t_ns * 1e-9)
            self._latest = self._values()
        logger = self.node.get_logger()
        if saved:
            logger.info(f'fatigue damage state saved to {self.live.state_file}')
        else:
            logger.error(f'fatigue damage state not saved: {self.live.save_error}')
        self._publish(t_ns)
        self.live = None
        return saved

    def _values(self) -> '_Latest':
        live = self.live
        self._msg.data = live.vector()
        level, message, values = live.report()
        status = diag.StatusReport(self._status_name, self.node.node_config.hardware_id,
                                   level, message, values)
        return _Latest(serialize_message(self._msg), status)

    def _publish(self, t_ns: int) -> None:
        self._publish_bytes(TOPIC, self.publisher, self._latest.data, t_ns)

    def _log_save_error(self) -> None:
        # Once when saving starts failing and once when it works again.
        error = self.live.save_error
        if error == self._logged_error:
            return
        if error:
            self.node.get_logger().error(f'fatigue damage state not saved: {error} '
                                         '(retrying at every tick)')
        else:
            self.node.get_logger().info(f'fatigue damage state saved again to '
                                        f'{self.live.state_file}')
        self._logged_error = error

    def statuses(self) -> list:
        """Return the damage StatusReport for /diagnostics in a list (empty when it is off)."""
        if self._missing is not None:
            return [self._missing]
        if self.live is None:
            return []
        return [self._latest.status]
