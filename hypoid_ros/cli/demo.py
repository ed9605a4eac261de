"""
The main job of ``bash run.sh demo``: the whole chain on the bundled example gear pair.

1. a short model summary (mesh mode, its critical speeds, the main resonance);
2. the monitor node as a subprocess, on simulated time, recording to MCAP;
3. a bundled bag replayed into it faster than real time;
4. every change of ``resonance_warning`` printed as it arrives;
5. the node stopped with SIGINT, and its MCAP log read back (topics, message counts);
6. the offline analysis (``analyze``) of the recorded log: summary, CSV and plots.

Steps 2-6 run for two scenarios at the shipped alert thresholds (SCENARIOS): the run-up at
100 N*m, which raises no alert, and a full-load pass through the main resonance, where the
dynamics breach the contact-stress WARN threshold in the resonance's band: the node raises
the alert, says which criterion, band and margin, and clears it past the band. The demo
ends with what happened in each. ``--bag`` runs one bag instead.

Outputs go to ``out/demo/`` of the repository (``--output-dir`` to change it), a folder
per scenario: ``mcap/`` (the node's log), ``report/`` (the offline analysis),
``monitor.log``, ``replay.log`` and ``durability/``.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import argparse
import datetime
import glob
import os
import shutil
import signal
import subprocess
import sys
import time
from typing import NamedTuple

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Bag seconds per wall second: the run-up passes four critical bands in 20 s of wall time.
DEFAULT_RATE = 10.0
# /clock ticks per wall second: at the default rate one tick per 20 ms of bag time, so the
# node stamps each 50 Hz sample with its own time (the trend and dwell times need that).
CLOCK_TICKS_PER_BAG_SECOND = 50.0
# Longest waits (s): start-up includes a surface build when the bundled file is stale.
NODE_START_TIMEOUT_S = 60.0
NODE_STOP_TIMEOUT_S = 15.0
_LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}
# Parameters of the demo, given to the node and to the offline analysis alike: none of them
# is an alert threshold (the demo runs at the shipped ones, docs/rating.md section 13). At
# 10x a scheduling hiccup of 5 ms is 50 ms of simulated time between a torque and its
# speed: the pairing age is widened so that it does not show up as unpaired samples (the
# bag's pairs are simultaneous, so the offline result is the same), and the input timeout,
# 0.5 s of simulated time being 50 ms of a busy machine's wall time, so that a /clock tick
# delivered before the samples of its time (another topic: DDS keeps no order between
# topics) does not read as stale input.
DEMO_PARAMS = (('max_pairing_age_s', 0.2), ('input_timeout_s', 3.0))


class DemoError(RuntimeError):
    """A step of the demo failed; the message says which and why."""


class Scenario(NamedTuple):
    """A bundled bag the demo replays, and what it shows."""

    name: str
    bag: str
    what: str


SCENARIOS = (
    Scenario('runup', 'runup.mcap', 'the run-up 0-10,000 rpm at 100 N*m: a light load for '
             'this pair, every band passed without an alert'),
    Scenario('full_load_pass', 'full_load_pass.mcap', 'a full-load pass through the main '
             'resonance (7000-9000 rpm at 510 N*m, 0.80 of the rated torque, as a sports car '
             'at wide-open throttle near top speed): the dynamics in its band breach the '
             'contact-stress WARN threshold that the load alone keeps'),
)


def _parse(argv):
    parser = argparse.ArgumentParser(
        prog='demo', description='End-to-end demo: model summary, live monitor on a replayed '
        'bag, its MCAP log and the offline analysis.')
    parser.add_argument('--output-dir', default=os.path.join(_ROOT, 'out', 'demo'),
                        help='where the MCAP log and the report go (default: out/demo)')
    parser.add_argument('--bag', default=None,
                        help='one bag to replay instead of the two scenarios (the bundled '
                        'run-up and full-load pass)')
    parser.add_argument('--rate', type=float, default=DEFAULT_RATE,
                        help=f'replay speed factor (default {DEFAULT_RATE:g})')
    args = parser.parse_args(argv)
    if not args.rate > 0:
        parser.error('--rate must be > 0')
    return args


def ros_environment():
    """Keep DDS on loopback in a private domain, and make the venv an ament prefix."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    # A domain of its own, so a demo next to other runs on the machine does not cross-talk.
    os.environ.setdefault('ROS_DOMAIN_ID', str(10 + os.getpid() % 90))
    prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    if sys.prefix not in prefixes:
        os.environ['AMENT_PREFIX_PATH'] = os.pathsep.join([sys.prefix] + prefixes)
    os.environ.setdefault('MPLBACKEND', 'Agg')


def model_summary(out=sys.stdout):
    """Print the mesh mode, its critical speeds with K_v, and the main resonance."""
    from hypoid_ros.cli.make_sample_bags import main_resonance
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    analysis = GearPairAnalysis(warn=False)
    torque = analysis.config.load_torque_n_m
    modes = analysis.modes()
    mesh_share = modes.energy['mesh']
    mesh = max(range(modes.count), key=lambda r: mesh_share[r])
    criticals = [c for c in analysis.critical_speeds((0.0, 10000.0)) if c.mode_index == mesh]
    kv = analysis.kv([c.speed_rpm for c in criticals], torque)
    main = main_resonance(torque)
    out.write(f'Model: {analysis.source_config.source} ({analysis.dof_model}, '
              f'{analysis.damping_model} damping)\n')
    out.write(f'  mesh mode: {modes.frequencies_hz[mesh]:.1f} Hz ({modes.labels[mesh]}, '
              f'{mesh_share[mesh]:.0%} of its strain energy in the mesh)\n')
    out.write(f'  its critical speeds in 0-10,000 rpm, K_v at {torque:g} N*m:\n')
    for c, k in zip(criticals, kv):
        out.write(f'    h={c.harmonic:<2d} {c.speed_rpm:8.1f} rpm ({c.speed_rad_s:6.1f} rad/s)  '
                  f'K_v {k:.3f}\n')
    out.write(f'  main resonance: {main.speed_rpm:.1f} rpm (mesh harmonic {main.harmonic})\n')
    out.flush()


def write_params(path):
    """Write DEMO_PARAMS as a ROS 2 params file (the node's and analyze's format)."""
    lines = ['/**:', '  ros__parameters:'] + [f'    {k}: {v!r}' for k, v in DEMO_PARAMS]
    with open(path, 'w') as f:
        f.write('\n'.join(lines) + '\n')
    return path


def _child_env():
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(
        [_ROOT] + [p for p in [env.get('PYTHONPATH')] if p])
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    return env


def _tail(path, lines=15):
    try:
        with open(path, errors='replace') as f:
            return ''.join(f.readlines()[-lines:])
    except OSError:
        return ''


class Child:
    """A subprocess whose output goes to a log file; stopped by signal, never left behind."""

    def __init__(self, name, cmd, log_path):
        self.name = name
        self.log_path = log_path
        self._log = open(log_path, 'w')
        self.proc = subprocess.Popen(cmd, env=_child_env(), stdout=self._log,
                                     stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)

    def running(self):
        return self.proc.poll() is None

    def stop(self, timeout_s=NODE_STOP_TIMEOUT_S):
        """SIGINT (a node finishes its MCAP file on it), then SIGTERM, SIGKILL at the last."""
        for sig in (signal.SIGINT, signal.SIGTERM):
            if not self.running():
                break
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                continue
        if self.running():
            self.proc.kill()
            self.proc.wait()
        self._log.close()
        return self.proc.returncode

    def failure(self, what):
        return DemoError(f'{what} (exit code {self.proc.returncode}); last lines of '
                         f'{self.log_path}:\n{_tail(self.log_path)}')


def _bag_start_ns(bag):
    from hypoid_ros.bagio.mcap_reading import read_summary
    _, summary = read_summary(bag)
    return summary.statistics.message_start_time


class WarningPrinter:
    """Subscribes to resonance_warning and prints one line per state change."""

    def __init__(self, node, origin_ns, out=sys.stdout):
        from diagnostic_msgs.msg import DiagnosticStatus
        from hypoid_ros.ros.monitor_node import WARNING_QOS
        self.node = node
        self.origin_ns = origin_ns
        self.out = out
        self.changes = []
        # The node's QoS (reliable, transient local): the current state arrives on joining.
        self.sub = node.create_subscription(
            DiagnosticStatus, 'resonance_warning', self._on_warning, WARNING_QOS)

    def _on_warning(self, msg):
        values = {kv.key: kv.value for kv in msg.values}
        if values.get('repeat') == 'true':
            return
        level = msg.level[0] if isinstance(msg.level, bytes) else int(msg.level)
        now_ns = self.node.get_clock().now().nanoseconds
        t_s = (now_ns - self.origin_ns) * 1e-9
        name = _LEVELS.get(level, str(level))
        speed = values.get('pinion speed [rpm]', 'n/a')
        self.changes.append((t_s, name, msg.message, speed))
        kv = values.get('K_v [-]', 'n/a')
        # The state before the first /clock tick (the node's start-up) has no bag time.
        # The UTC time of day is what the offline summary prints next to its times.
        when = f'{"-":>7} s {"":12}'
        if t_s >= 0.0:
            day = datetime.datetime.fromtimestamp(now_ns * 1e-9, datetime.timezone.utc)
            when = f'{t_s:7.2f} s {day.strftime("%H:%M:%S.%f")[:12]}'
        self.out.write(f'  [sim {when}] {name:<5} {msg.message}  '
                       f'(speed {speed} rpm, K_v {kv})\n')
        self.out.flush()


def summarize_log(path, out=sys.stdout):
    """Print the topics of a finished MCAP log with their message counts; return them."""
    from mcap.reader import make_reader
    with open(path, 'rb') as f:
        summary = make_reader(f).get_summary()
    if summary is None or summary.statistics is None:
        raise DemoError(f'{path}: MCAP log without summary (not finished)')
    stats = summary.statistics
    counts = {}
    for cid, channel in summary.channels.items():
        counts[channel.topic] = stats.channel_message_counts.get(cid, 0)
    span = (stats.message_end_time - stats.message_start_time) * 1e-9
    out.write(f'MCAP log: {path}\n  {stats.message_count} messages over {span:.1f} s of '
              'sim time:\n')
    for topic in sorted(counts):
        channel = next(c for c in summary.channels.values() if c.topic == topic)
        schema = summary.schemas[channel.schema_id].name
        out.write(f'    {topic:<22} {schema:<38} {counts[topic]:>7}\n')
    out.flush()
    return counts


def offline_report(log_path, report_dir, params, out=sys.stdout):
    """Run the offline analysis (``analyze``) on the recorded log into ``report_dir``."""
    from hypoid_ros.cli import analyze as analyze_cli
    out.write(f'Offline analysis of {log_path} (analyze):\n')
    out.flush()
    code = analyze_cli.main([log_path, '--output-dir', report_dir, '--params', params])
    sys.stdout.flush()
    if code != 0:
        raise DemoError(f'analyze exited with {code}')
    files = sorted(os.listdir(report_dir)) if os.path.isdir(report_dir) else []
    out.write(f'Report files in {report_dir}: {", ".join(files) or "none"}\n')


def _spin_until(executor, done, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() > deadline:
            raise DemoError(f'timed out after {timeout_s:g} s: {what}')
        executor.spin_once(timeout_sec=0.05)


def live_run(bag, args, out_dir, out=sys.stdout):
    """
    Run steps 2-5 (node, replay, warnings, stop) for ``bag``.

    Returns (the path of the node's log, the state changes printed: (sim time, level, message,
    pinion speed [rpm] as text)).
    """
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    mcap_dir = os.path.join(out_dir, 'mcap')
    os.makedirs(mcap_dir, exist_ok=True)
    # Logs (bag folders) and reports of earlier runs would be mistaken for this run's.
    for old in glob.glob(os.path.join(mcap_dir, 'demo_*', '')):
        shutil.rmtree(old)
    for old in glob.glob(os.path.join(mcap_dir, '*.mcap')) + glob.glob(
            os.path.join(out_dir, 'report', 'demo_*_analysis.*')):
        os.remove(old)
    # The demo's asset starts from zero at every run (a vehicle's node keeps its state).
    state_dir = os.path.join(out_dir, 'durability')
    shutil.rmtree(state_dir, ignore_errors=True)
    origin_ns = _bag_start_ns(bag)
    clock_hz = CLOCK_TICKS_PER_BAG_SECOND * args.rate
    children = []
    # Signals stay with Python (KeyboardInterrupt), so the children are always stopped below.
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = rclpy.create_node('hypoid_demo', parameter_overrides=[
            Parameter('use_sim_time', Parameter.Type.BOOL, True)])
        printer = WarningPrinter(node, origin_ns, out)
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        monitor = Child('monitor', [
            sys.executable, '-m', 'hypoid_ros.cli.monitor', '--ros-args',
            '-p', 'use_sim_time:=true', '-p', 'mcap_enabled:=true',
            '--params-file', args.params, '-p', f'mcap_directory:={mcap_dir}',
            '-p', 'mcap_prefix:=demo', '-p', f'damage_state_directory:={state_dir}'],
            os.path.join(out_dir, 'monitor.log'))
        children.append(monitor)
        demo_params = ', '.join(f'{k} {v:g}' for k, v in DEMO_PARAMS)
        out.write(f'\nMonitor node started (pid {monitor.proc.pid}, ROS_DOMAIN_ID '
                  f'{os.environ["ROS_DOMAIN_ID"]}, log {monitor.log_path}); waiting for it\n')
        out.flush()

        def ready():
            if not monitor.running():
                raise monitor.failure('the monitor node stopped during start-up')
            return printer.sub.get_publisher_count() > 0 and node.count_subscribers(
                '/pinion_speed') > 0
        _spin_until(executor, ready, NODE_START_TIMEOUT_S, 'monitor node start-up')

        out.write(f'Replaying {bag} at {args.rate:g}x (/clock at {clock_hz:g} Hz; the shipped '
                  f'alert thresholds; {demo_params}); resonance_warning changes:\n')
        out.flush()
        replay = Child('replay', [
            sys.executable, '-m', 'hypoid_ros.cli.replay', bag, '--rate', str(args.rate),
            '--clock', str(clock_hz), '--wait-for-subscribers', '10'],
            os.path.join(out_dir, 'replay.log'))
        children.append(replay)
        out.write(f'  (replay pid {replay.proc.pid}, log {replay.log_path})\n')
        out.flush()
        t0 = time.monotonic()

        def replay_done():
            if not monitor.running():
                raise monitor.failure('the monitor node stopped during the replay')
            return not replay.running()
        _spin_until(executor, replay_done, 600.0, 'replay')
        if replay.proc.returncode != 0:
            raise replay.failure('replay failed')
        # The last state change can still be on its way.
        end = time.monotonic() + 0.5
        _spin_until(executor, lambda: time.monotonic() > end, 1.0, 'last warnings')
        out.write(f'Replay finished in {time.monotonic() - t0:.1f} s wall time; '
                  f'{len(printer.changes)} state changes\n')
        if not any(level in ('WARN', 'ERROR') for _, level, _, _ in printer.changes):
            # What the shipped criteria say of the run-up (README, "Alerts"): the offline
            # analysis below prints the smallest safety factors.
            out.write('No WARN or ERROR: no alert criterion (tooth stress, separation, force '
                      'amplitude) is breached on this bag\n')

        code = monitor.stop()
        if code != 0:
            raise monitor.failure('the monitor node did not stop cleanly')
        out.write('Monitor node stopped with SIGINT\n\n')
    finally:
        for child in reversed(children):
            child.stop()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    logs = sorted(glob.glob(os.path.join(mcap_dir, '*', '*.mcap')))
    if len(logs) != 1:
        raise DemoError(f'expected one MCAP log in {mcap_dir}, found {len(logs)}')
    return logs[0], printer.changes


def outcome(changes) -> str:
    """
    Say in one line what the node raised and where it cleared, from its state changes.

    Where: by the pinion speed each change carries (the sample's), not by when it arrived
    (on a busy machine a change can come before the receiver's first /clock tick).
    """
    raised = [(k, c) for k, c in enumerate(changes) if c[1] in ('WARN', 'ERROR')]
    if not raised:
        return 'no alert: OK throughout (no criterion breached)'
    k, (_, level, message, speed) = raised[0]
    last = raised[-1][0]
    cleared = next((c[3] for c in changes[last + 1:] if c[1] == 'OK'), None)
    until = ('not cleared by the end' if cleared is None else
             f'cleared at {cleared} rpm')
    # Inputs lost while the alert stood (a busy machine): the node says STALE, then judges
    # afresh; the alert is the same one, so it is cleared where it ends, and the loss said.
    lost = [c[3] for c in changes[k + 1:last] if c[1] == 'STALE']
    during = f', inputs lost at {", ".join(map(str, lost))} rpm meanwhile' if lost else ''
    return f'{level} raised at {speed} rpm, {until}{during}: {message}'


def run_scenario(bag, args, out_dir, out=sys.stdout) -> str:
    """Run steps 2-6 for one bag into ``out_dir``; return the outcome line."""
    log_path, changes = live_run(bag, args, out_dir, out)
    summarize_log(log_path, out)
    out.write('\n')
    offline_report(log_path, os.path.join(out_dir, 'report'), args.params, out)
    return outcome(changes)


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


def main(argv=None):
    """Run the demo; return the exit code (0 ok, 1 a step failed, 130 interrupted)."""
    args = _parse(argv)
    ros_environment()
    from hypoid_ros.common.paths import share_path
    out_dir = os.path.abspath(args.output_dir)
    os.makedirs(out_dir, exist_ok=True)
    args.params = write_params(os.path.join(out_dir, 'demo_params.yaml'))
    # SIGTERM takes the same way out as Ctrl-C: children stopped, MCAP log finished. SIGINT
    # too when started in the background of a script (it then begins ignored).
    signal.signal(signal.SIGTERM, _raise_interrupt)
    signal.signal(signal.SIGINT, _raise_interrupt)
    t0 = time.monotonic()
    if args.bag:
        scenarios = [Scenario(os.path.splitext(os.path.basename(args.bag))[0],
                              os.path.abspath(args.bag), 'the bag given')]
    else:
        scenarios = [s._replace(bag=share_path('bags', s.bag)) for s in SCENARIOS]
    outcomes = []
    try:
        model_summary()
        for k, scenario in enumerate(scenarios, 1):
            print(f'\n=== Scenario {k}: {scenario.name}: {scenario.what}')
            outcomes.append(run_scenario(scenario.bag, args,
                                         os.path.join(out_dir, scenario.name)))
    except KeyboardInterrupt:
        print('demo: interrupted', file=sys.stderr)
        return 130
    except DemoError as exc:
        print(f'demo: {exc}', file=sys.stderr)
        return 1
    print('\nWhat happened:')
    for scenario, line in zip(scenarios, outcomes):
        print(f'  {scenario.name}: {line}')
    print(f'\nDemo finished in {time.monotonic() - t0:.1f} s; outputs in {out_dir}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
