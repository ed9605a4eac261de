"""
How long each callback of the monitor node holds its executor at 1 kHz input, damage off and on.

The monitor node runs as its own process, fed by bench_monitor_latency.py's driver
(pinion_torque and pinion_speed, std_msgs/Float64, sensor-data QoS, at ``--rate`` Hz),
with the fatigue damage off (``damage_enabled: false``) and on (the default), alternating
in ``--rounds`` rounds. In the node's process the callbacks are wrapped: each input
sample the node takes (by topic: its time, loss count, decoding, recording and hand-over
to the judging thread), the timer (the tick's time, the inputs' counts for /diagnostics,
the hand-over), the guard condition's callback (publishing the /diagnostics its thread
prepared), the services, and the subscription callbacks themselves, which take every
sample queued at a wake-up (``wake-up drain``: as long as samples keep coming, a node
that fell behind catches up there). The wall time from a callback's start to its return
is the time the single-threaded executor was held by it (nothing else of the executor
runs meanwhile), the CPU time of its thread in that span the part spent computing rather
than waiting for the interpreter lock or the CPU. The node's judging thread
(hypoid_ros/ros/judging_thread.py) is timed too, per piece of work (``judging thread:
...``: a sample's core step, damage and publishes, a tick's core tick, report and damage
flush): printed beside the holds, as what a sample costs off the executor, never counted
as one. Per kind
the benchmark prints the count, the 99.9th percentile, the longest hold and how many held
it above 0.5 ms, for each node, after each round's warm-up; the target is no hold above
0.5 ms by a sample, the timer or the guard condition. The node's garbage collections are
timed too (``gc generation <n>``, on whichever thread they ran: each holds the interpreter
lock), and per kind the benchmark says how many of the holds above 0.5 ms had one start
in them (``gc in``) and how long the holds without one were at most: what the tail is made
of. Every publish is timed as well, by the thread it runs on (DDS writes synchronously:
the executor's /diagnostics, the judging thread's outputs), and for the samples above
0.5 ms of CPU, on the executor and on the judging thread, the benchmark gives their
median CPU and the median of it spent publishing on that thread. The node's resident set
size is read at the start and the end of each round's drive.

Every answer on dynamic_load_factor must be the surface's K_v (bench_monitor_latency's
matching), and each node must answer and report its holds: exit 1 otherwise. Holds are
printed against the target, never asserted. ``--quick``: one round of 0.5 s each.

Run from the repository root, with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and a private
ROS_DOMAIN_ID: ``bash run.sh exec python test/benchmarks/bench_executor_holds.py
[--rate 1000] [--seconds 20] [--rounds 4] [--quick]``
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
import bisect
import gc
import inspect
import json
import os
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_monitor_latency as latency  # noqa: E402, I100

TARGET_MS = 0.5
GC_KIND = 'gc generation '
PUBLISH_KIND = 'publish on the '
PUBLISH_EXECUTOR = PUBLISH_KIND + 'executor'
PUBLISH_JUDGING = PUBLISH_KIND + 'judging thread'
JUDGING_KIND = 'judging thread: '
VARIANTS = (('damage off', 'false'), ('damage on', 'true'))


def _timed(callback, kind, holds):
    """Return ``callback`` wrapped to append (start, wall, thread CPU) ns to ``holds[kind]``."""
    clock, cpu = time.perf_counter_ns, time.thread_time_ns
    spans = holds.setdefault(kind, [])

    def timed(*args):
        t0, c0 = clock(), cpu()
        try:
            return callback(*args)
        finally:
            spans.append((t0, clock() - t0, cpu() - c0))
    # rclpy passes the message info only to a callback that takes two arguments: the
    # wrapper keeps the callback's signature.
    timed.__signature__ = inspect.signature(callback)
    return timed


def _timed_publish(publish, holds):
    """Return ``publish`` wrapped to time each call as the executor's or the judging's."""
    from hypoid_ros.ros.judging_thread import THREAD_NAME
    clock, cpu = time.perf_counter_ns, time.thread_time_ns
    spans = {False: holds.setdefault(PUBLISH_EXECUTOR, []),
             True: holds.setdefault(PUBLISH_JUDGING, [])}

    def timed(*args):
        t0, c0 = clock(), cpu()
        try:
            return publish(*args)
        finally:
            spans[threading.current_thread().name == THREAD_NAME].append(
                (t0, clock() - t0, cpu() - c0))
    return timed


def _time_collections(holds):
    """
    Append each garbage collection's (start, wall, CPU) ns to ``holds['gc generation <n>']``.

    On whichever thread it runs, a collection holds the interpreter lock: a callback it
    falls into waits for it (or computes it, on the executor's thread).
    """
    clock, cpu = time.perf_counter_ns, time.thread_time_ns
    started = [0, 0]

    def on_collection(phase, info):
        if phase == 'start':
            started[:] = clock(), cpu()
        else:
            holds.setdefault(f'{GC_KIND}{info["generation"]}', []).append(
                (started[0], clock() - started[0], cpu() - started[1]))
    gc.callbacks.append(on_collection)


def run_timed_node(out_path, ros_args):
    """
    Run the monitor node with its callbacks timed; write the holds to ``out_path``.

    Timed: each input sample the node takes (the handler the subscription's callback and
    its drain of the queue call per sample), the subscription callbacks themselves (a
    wake-up's drain: as many samples as were queued), the timer, the guard conditions and
    the services; on the judging thread each sample's and each tick's work.
    """
    from hypoid_ros.cli.monitor import run
    from hypoid_ros.ros.monitor_inputs import MonitorInputs
    from hypoid_ros.ros.monitor_node import MonitorNode
    from rclpy.node import Node
    from rclpy.publisher import Publisher
    holds = {}
    create_subscription, create_timer, create_service, create_guard_condition = (
        Node.create_subscription, Node.create_timer, Node.create_service,
        Node.create_guard_condition)
    sample_handler = MonitorInputs._sample_handler

    def subscription(self, msg_type, topic, callback, *args, **kwargs):
        return create_subscription(self, msg_type, topic,
                                   _timed(callback, f'wake-up drain {topic}', holds),
                                   *args, **kwargs)

    def timer(self, period, callback, *args, **kwargs):
        return create_timer(self, period, _timed(callback, f'timer {period:g} s', holds),
                            *args, **kwargs)

    def service(self, srv_type, name, callback, *args, **kwargs):
        return create_service(self, srv_type, name, _timed(callback, 'service', holds),
                              *args, **kwargs)

    def guard_condition(self, callback, *args, **kwargs):
        return create_guard_condition(self, _timed(callback, 'guard condition', holds),
                                      *args, **kwargs)

    def handler(self, name, msg_type, use):
        return _timed(sample_handler(self, name, msg_type, use), f'sample {name}', holds)
    _time_collections(holds)
    Node.create_subscription, Node.create_timer, Node.create_service = (
        subscription, timer, service)
    Node.create_guard_condition = guard_condition
    MonitorInputs._sample_handler = handler
    # The judging thread's work per sample and per tick (not a hold of the executor).
    for cls, name, kind in ((MonitorInputs, '_judge_speed', 'sample pinion_speed'),
                            (MonitorInputs, '_judge_torque', 'sample pinion_torque'),
                            (MonitorInputs, '_judge_joint_state', 'sample joint_states'),
                            (MonitorNode, '_judge_tick', 'tick')):
        setattr(cls, name, _timed(getattr(cls, name), JUDGING_KIND + kind, holds))
    # Every publish of the node (DDS's synchronous write), by the thread it runs on.
    Publisher.publish = _timed_publish(Publisher.publish, holds)
    code = run(ros_args)
    with open(out_path, 'w', encoding='utf-8') as stream:
        json.dump({kind: spans for kind, spans in holds.items() if spans}, stream)
    return code


def _p999(values):
    return values[min(len(values) - 1, int(round(0.999 * (len(values) - 1))))]


def _summary(spans, collections=()):
    """
    Return the figures of one kind's holds (ms).

    (count, p99.9 wall, max wall, p99.9 CPU, max CPU, count above the target by wall, and
    by CPU, how many of those above by wall had a garbage collection start in them, and the
    longest wall and CPU of the holds without one). ``collections``: the sorted start times
    [ns] of the collections in the node.
    """
    wall = sorted(w for _, w, _ in spans)
    cpu = sorted(c for _, _, c in spans)
    limit = TARGET_MS * 1e6

    def collected(t0, w):
        i = bisect.bisect_left(collections, t0)
        return i < len(collections) and collections[i] < t0 + w
    with_gc = [collected(t0, w) for t0, w, _ in spans]
    clean = [(w, c) for (_, w, c), g in zip(spans, with_gc) if not g] or [(0, 0)]
    return (len(wall), _p999(wall) / 1e6, wall[-1] / 1e6, _p999(cpu) / 1e6, cpu[-1] / 1e6,
            sum(1 for w in wall if w > limit), sum(1 for c in cpu if c > limit),
            sum(1 for (_, w, _), g in zip(spans, with_gc) if g and w > limit),
            max(w for w, _ in clean) / 1e6, max(c for _, c in clean) / 1e6)


def _inside(spans, inner):
    """
    Return (CPU, inner CPU) [ms] of each span of ``spans`` above the target by CPU.

    ``inner``: sorted (start, wall, CPU) spans of the same thread nested in them (the
    publishes), whose CPU is summed per span.
    """
    starts = [t0 for t0, _, _ in inner]
    out = []
    for t0, w, c in spans:
        if c > TARGET_MS * 1e6:
            i, j = bisect.bisect_left(starts, t0), bisect.bisect_left(starts, t0 + w)
            out.append((c / 1e6, sum(span[2] for span in inner[i:j]) / 1e6))
    return out


def _rss_kib(pid):
    """Return the resident set size of process ``pid`` [KiB] (0 once it has gone)."""
    try:
        with open(f'/proc/{pid}/status', encoding='ascii') as stream:
            for line in stream:
                if line.startswith('VmRSS:'):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    latency.drive_options(parser, seconds=20.0, rounds=4)
    parser.add_argument('--quick', action='store_true', help='one round of 0.5 s each')
    parser.add_argument('--timed-node', metavar='JSON', help=argparse.SUPPRESS)
    args, _ = parser.parse_known_args(argv)
    if args.timed_node:
        return run_timed_node(args.timed_node, sys.argv[sys.argv.index('--ros-args'):])
    if args.quick:
        args.rounds, args.seconds, args.warmup = 1, 0.5, 0.2
    if os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE') != 'LOCALHOST':
        sys.exit('set ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (and a private ROS_DOMAIN_ID)')
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    surface_path, surface = latency.bench_surface()
    speeds, answers = latency.speeds_and_answers(surface)
    node_cpus = latency.pin_driver() if args.pin else None
    directory = os.path.dirname(surface_path)
    rclpy.init()
    namespace = f'/bench_holds_{os.getpid()}'
    driver = latency.Driver(namespace)
    executor = SingleThreadedExecutor()
    executor.add_node(driver)
    spinner = threading.Thread(target=latency._spin, args=(executor,), daemon=True)
    spinner.start()
    holds = {label: {} for label, _ in VARIANTS}
    answered = {label: 0 for label, _ in VARIANTS}
    unexpected = {label: 0 for label, _ in VARIANTS}
    # The node's resident set size [KiB] at the start and the end of each round's drive.
    rss = {label: [] for label, _ in VARIANTS}
    try:
        for k in range(args.rounds):
            for label, damage in (VARIANTS if k % 2 == 0 else VARIANTS[::-1]):
                out = tempfile.mktemp(suffix='.json', dir=directory)
                cmd = [sys.executable, os.path.abspath(__file__), '--timed-node', out,
                       '--ros-args', '-p', f'surface_path:={surface_path}',
                       '-p', 'allow_build:=true', '-p', 'input_timeout_s:=2.0',
                       '-p', 'log_throttle_s:=5.0',
                       '-p', f'mcap_directory:={os.path.join(directory, "mcap")}',
                       '-p', f'damage_state_directory:={os.path.join(directory, "state")}',
                       '-p', f'damage_enabled:={damage}']
                proc = latency.start_node(cmd, namespace, node_cpus)
                try:
                    if not driver.wait_matched():
                        raise RuntimeError(f'{label} did not come up: {proc.stderr.read()}')
                    time.sleep(0.5)
                    gc.collect()
                    gc.disable()
                    # perf_counter is CLOCK_MONOTONIC, the node process's clock too.
                    measured_from = time.perf_counter_ns() + int(args.warmup * 1e9)
                    rss_start = _rss_kib(proc.pid)
                    _, _, n, _, wrong = latency.measure(
                        driver, proc.pid, speeds, answers, args.rate,
                        args.seconds / args.rounds, args.warmup)
                    rss[label].append((rss_start, _rss_kib(proc.pid)))
                finally:
                    gc.enable()
                    proc.terminate()
                    proc.wait(timeout=30)
                answered[label] += n
                unexpected[label] += wrong
                if os.path.exists(out):
                    with open(out, encoding='utf-8') as stream:
                        for kind, spans in json.load(stream).items():
                            holds[label].setdefault(kind, []).extend(
                                span for span in spans if span[0] >= measured_from)
                time.sleep(0.2 if args.quick else 1.0)
    finally:
        executor.shutdown()
        spinner.join(timeout=5.0)
        driver.destroy_node()
        rclpy.try_shutdown()
    print(f'input {args.rate:g} Hz speed + torque, {args.seconds:g} s per node in '
          f'{args.rounds} rounds, node under test '
          f'{"on CPU " + str(min(node_cpus)) + " of its own" if node_cpus else "not pinned"}; '
          f'holds of the executor per callback kind (wall; CPU of its thread); '
          f'"{JUDGING_KIND}...": work off the executor, not a hold')
    above = '> ' + format(TARGET_MS, 'g')
    print(f'{"node":10} {"callback":34} {"count":>7} {"wall p99.9":>10} {"max":>8} '
          f'{"CPU p99.9":>9} {"max":>8} {above + " wall":>10} {"CPU":>5} {"gc in":>5} '
          f'{"w/o gc: wall":>12} {"CPU":>6}  (ms)')
    worst = {}
    for label, _ in VARIANTS:
        collections = sorted(t0 for kind, spans in holds[label].items()
                             if kind.startswith(GC_KIND) for t0, _, _ in spans)
        for kind in sorted(holds[label]):
            if not holds[label][kind]:
                continue
            (n, p999, longest, cpu999, cpu_max, above_wall, above_cpu, above_gc, clean_wall,
             clean_cpu) = _summary(holds[label][kind], collections)
            if not kind.startswith(('wake-up', GC_KIND, PUBLISH_KIND, JUDGING_KIND)):
                wall_worst, cpu_worst = worst.get(label, (0.0, 0.0))
                worst[label] = (max(wall_worst, longest), max(cpu_worst, cpu_max))
            print(f'{label:10} {kind:34} {n:7d} {p999:10.3f} {longest:8.3f} {cpu999:9.3f} '
                  f'{cpu_max:8.3f} {above_wall:10d} {above_cpu:5d} {above_gc:5d} '
                  f'{clean_wall:12.3f} {clean_cpu:6.3f}')
    for label, _ in VARIANTS:
        publishes = {thread: sorted(holds[label].get(thread, ()))
                     for thread in (PUBLISH_EXECUTOR, PUBLISH_JUDGING)}
        for kind in sorted(holds[label]):
            thread = PUBLISH_EXECUTOR if kind.startswith('sample') else \
                PUBLISH_JUDGING if kind.startswith(JUDGING_KIND + 'sample') else None
            if thread is not None:
                above = sorted(_inside(holds[label][kind], publishes[thread]))
                if above:
                    published = sorted(p for _, p in above)
                    print(f'{label}: {kind} above {TARGET_MS:g} ms of CPU: {len(above)}, '
                          f'median {above[len(above) // 2][0]:.3f} ms, of it publishing '
                          f'(median) {published[len(published) // 2]:.3f} ms')
    for label, _ in VARIANTS:
        grown = [end - start for start, end in rss[label]]
        if grown:
            print(f'{label}: resident set size {rss[label][0][0] / 1024:.1f} MiB at the start '
                  'of the first round; growth over the drive of each round '
                  f'{", ".join(f"{g / 1024:+.1f}" for g in grown)} MiB')
    for label, _ in VARIANTS:
        if label in worst:
            wall_worst, cpu_worst = worst[label]
            print(f'{label}: longest hold by a sample, the timer or a guard condition '
                  f'{wall_worst:.3f} ms wall, '
                  f'{cpu_worst:.3f} ms CPU (target <= {TARGET_MS:g} ms: wall '
                  f'{"met" if wall_worst <= TARGET_MS else "NOT met"}, CPU '
                  f'{"met" if cpu_worst <= TARGET_MS else "NOT met"})')
    ok = all(answered[label] > 0 and unexpected[label] == 0 and holds[label]
             for label, _ in VARIANTS)
    print('answers as expected' if ok else
          'FAIL: a node did not answer, answered wrong or reported no holds')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
