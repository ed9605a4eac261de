"""
The monitor node's process: rclpy set up, the node spun until a signal, everything finished.

The first SIGINT, SIGTERM or SIGHUP ends the spin; further signals are ignored until the
node has saved its damage state and finished its bag with a valid context
(:class:`ShutdownSignals`), then rclpy is shut down. Refusals are raised for the executable
(:mod:`hypoid_ros.cli.monitor`) to map to exit codes; start-up failures are logged as the
node's last line first.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import gc
import signal
import sys
from typing import Optional

from hypoid_ros.monitor.config import ConfigError
from hypoid_ros.ros import ros_args
from hypoid_ros.ros.monitor_node import MonitorNode, NODE_NAME
from hypoid_ros.ros.monitor_startup import StartupError
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

# The node process's GIL switch interval: Python's default, 5 ms. The executor, the
# judging thread (ros/judging_thread.py) and the MCAP recorder's writer thread share the
# GIL; at a short interval a thread that wants it takes it from the one working after that
# interval, so their work alternates in slices (a context switch each when they share a
# CPU) and a sample's judging is spread over the executor's and the writer's work. At 5 ms
# a thread keeps it until it waits (the judging thread for its next batch, the executor
# in rcl_wait) or 5 ms have passed: the executor waits for it at most the 5 samples a
# best-effort input queue holds at 1 kHz. Measured at 1 kHz
# on a loaded 2-core machine, the node on a CPU of its own, 5 ms against 20 us
# alternating in 4-6 rounds of 8 s, four runs: p99 latency 20 / 45 / 19 / 15 ms against
# 70 / 89 / 48 / 86 ms, p50 1.8-5.0 against 5.8-9.3 ms; samples answered 92.5 / 93.0 /
# 91.2 / 94.1 % against 93.2 / 90.7 / 95.0 / 92.6 %; the executor's holds above 0.5 ms
# (wall) 48 against 1003 of about 28,000 speed samples. The node judging on its executor
# at 20 us, as before the judging thread, in three of those runs: p99 72 / 91 / 48 ms.
SWITCH_INTERVAL_S = 5e-3
# Longest wait of the executor before it looks at the context again (s): a shutdown whose
# wake-up of the wait set is lost (a signal racing the executor) still ends the spin.
SPIN_WAIT_S = 0.5
SHUTDOWN_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
# The garbage collector's thresholds in the node's process once start-up is frozen out of it
# (Python's defaults: 700, 10, 10). At every sample the node keeps new container objects
# alive for a while (the MCAP chunk's message index, a (time, offset) tuple per message
# recorded; the speed trend's window): each young collection scans about
# as many as the first threshold, in whichever callback's allocation triggers it: up to
# 0.45 ms of CPU at 700 (the longest of a run 0.5-1.5 ms on a loaded machine). At 150 a
# collection scans a fifth of that, five times as often: the same work in shorter pauses
# (the longest of a run 0.16-0.58 ms there). A full collection also empties the
# interpreter's free lists (0.6-1.3 ms there, with only two hundred objects not frozen);
# the third threshold at 50 keeps it as rare as at the defaults (every 75,000 allocations
# net, against 70,000; 4-5 a minute at 1 kHz). Collecting at a moment of the node's
# choosing instead (the timer, the diagnostics thread) would not shorten a pause: a
# collection holds the interpreter lock on any thread, and the executor waits for it all
# the same. Every generation is still collected: the node's memory stays
# as it was (docs/durability.md, "What the speed rests on").
GC_THRESHOLDS = (150, 10, 50)


class ShutdownSignals:
    """
    Handlers of SIGINT, SIGTERM and SIGHUP that end the spin and leave the context alone.

    rclpy's own handlers (not installed: ``SignalHandlerOptions.NO``) shut the context down
    at once, so everything the node logs while it finishes (the saved damage state) would
    fail to reach /rosout ("publisher's context is invalid") and its final values could not
    be published; Python's default SIGINT handler would raise KeyboardInterrupt wherever
    the main thread is, for instance inside the recorder's close() when a second SIGINT
    arrives (the terminal's and ``ros2 launch``'s). These handlers never raise: they count
    the signals, the spin ends at the first, and the node finishes its damage state and
    its bag with a valid context before :func:`serve` shuts the context down.
    """

    def __init__(self, received=None):
        """Install the handlers; ``received``: signals noted before, kept in the same list."""
        self.received = [] if received is None else received
        for signum in SHUTDOWN_SIGNALS:
            signal.signal(signum, self._handle)

    def _handle(self, signum, frame) -> None:
        self.received.append(signum)

    @staticmethod
    def ignore_from_now_on() -> None:
        """
        Ignore the shutdown signals for the rest of the process.

        What is left after the node finished is the interpreter's exit, which puts Python
        handlers back to the default action (a late SIGINT would then end the process with
        -2). Ignored signals stay ignored.
        """
        for signum in SHUTDOWN_SIGNALS:
            signal.signal(signum, signal.SIG_IGN)


def spin_until_shutdown(node: Node, signals: ShutdownSignals) -> None:
    """Spin ``node`` on its own executor until a shutdown signal or a context shutdown."""
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    try:
        # A signal's handler runs when spin_once returns (SPIN_WAIT_S at the latest).
        while node.context.ok() and not signals.received:
            executor.spin_once(timeout_sec=SPIN_WAIT_S)
    except Exception:  # noqa: B902 - re-raised unless it is the shutdown race below
        # A shutdown of the context from outside the node can come while the executor
        # builds its next wait set; rclpy then raises an RCLError ("context is not
        # valid") instead of ExternalShutdownException. After a shutdown that is the
        # normal way out.
        if node.context.ok():
            raise


@dataclasses.dataclass(frozen=True)
class Outcome:
    """
    How a monitor process ended without a refusal.

    ``stopped_early``: the signal that stopped the start-up before the node started
    (nothing was started or recorded), else None; ``damage_not_saved``: the damage state
    could not be saved at shutdown (the node's log line says where).
    """

    stopped_early: Optional[int] = None
    damage_not_saved: bool = False


def serve(args=None, *, surface=None, received=None) -> Outcome:
    """
    Init rclpy, spin a MonitorNode until shutdown, finish it and shut rclpy down.

    :param args: the command line for rclpy (None: ``sys.argv``).
    :param surface: a Surface to use instead of the configured one (see MonitorNode).
    :param received: a list of the shutdown signals that arrived before this call (the
        executable notes them while the modules load); one there stops the start-up.
    :raises ros_args.RosArgsError: rcl refuses the ROS arguments.
    :raises ConfigError: a parameter is refused (logged as the node's fatal line).
    :raises StartupError: the surface or the rating cannot be loaded (logged likewise).
    :raises: one of :func:`ros_args.node_argument_errors`: the node refuses a ROS argument.
    """
    signals = ShutdownSignals(received)
    if signals.received:
        return Outcome(stopped_early=signals.received[0])
    try:
        # Parsed first: rcl would log its own error line before rclpy.init raises.
        ros_args.split_ros_args('monitor', sys.argv[1:] if args is None else args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except RuntimeError as exc:
        raise ros_args.RosArgsError(ros_args.describe_rcl_error(exc)) from None
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    node = None
    try:
        if signals.received:
            return Outcome(stopped_early=signals.received[0])
        node = MonitorNode(surface=surface)
        # What start-up built (surface, rating stress table, modules: some 10^5 objects)
        # lives as long as the node: out of the collector's passes, a full collection
        # takes a few milliseconds instead of 60-80 ms with the input samples waiting.
        gc.freeze()
        gc.set_threshold(*GC_THRESHOLDS)
        spin_until_shutdown(node, signals)
    except ExternalShutdownException:
        pass
    except (ConfigError, StartupError) as exc:
        rclpy.logging.get_logger(NODE_NAME).fatal(f'start-up failed: {exc}')
        raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
        ShutdownSignals.ignore_from_now_on()
    return Outcome(damage_not_saved=node is not None and node.final_save_failed)
