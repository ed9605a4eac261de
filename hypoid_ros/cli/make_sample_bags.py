# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Write the sample bags in bags/: pinion speed and torque traces for replay and tests.

Each bag holds ``/pinion_speed`` and ``/pinion_torque`` (std_msgs/msg/Float64, rad/s and
N*m, REP-103) and ``/clock`` (rosgraph_msgs/msg/Clock) carrying the same time as the log
times, so a node with ``use_sim_time`` follows the replay. Times start at a fixed epoch and
the files are written in one pass with fixed chunking, so a rerun gives the same bytes.

    make_sample_bags [--output-dir bags] [--only runup ...] [--dwell-speed-rpm RPM]
                     [--drive-cycle FILE.csv]

The drive-cycle bag is named after its CSV: ``wltc_class3b.mcap`` from the bundled WLTC
class 3b trace (installed with the package, its SHA-256 checked), or ``NAME.mcap`` from
any ``--drive-cycle NAME.csv`` in the same format (header ``time_s,speed_kmh``, times in s
increasing, speeds in km/h >= 0). The dwell speed defaults to the example pair's main
resonance (see main_resonance).
"""

import argparse
import dataclasses
import os
import sys

from hypoid_ros.analysis import drive_cycle as dc
from hypoid_ros.cli.exit_codes import fail, FAILURE, OK
from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.common.paths import share_path
from hypoid_ros.ros.mcap_recorder import Ros2McapWriter, TopicInfo
import numpy as np
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

#: 2026-01-01T00:00:00Z: the bag time of the first sample (ns).
EPOCH_NS = 1_767_225_600 * 10**9
RATE_HZ = 50
# /clock at 10 Hz: at 50 Hz its message-index entries alone would push the 30 min WLTC bag
# past 5 MB. ``replay --clock HZ`` publishes a finer clock from the bag time when needed.
CLOCK_RATE_HZ = 10
# Values are stored on a 2**-10 grid (about 0.001 rad/s and 0.001 N*m, finer than any
# speed or torque sensor): the low mantissa bits become zeros that compress well.
QUANTUM = 2.0 ** -10
CHUNK_SIZE = 1024 * 1024
DRIVE_CYCLE = os.path.join('drive_cycles', 'wltc_class3b.csv')
# --only name of the drive-cycle bag; its older name, from the bundled cycle, also selects it.
DRIVE_CYCLE_BAG = 'drive_cycle'
BAG_CHOICES = (DRIVE_CYCLE_BAG, 'wltc_class3b', 'runup', 'resonance_dwell')

RUNUP_END_RPM = 10000.0
RUNUP_DURATION_S = 200.0
RUNUP_TORQUE_N_M = 100.0

DWELL_TORQUE_N_M = 100.0
DWELL_RAMP_S = 20.0
DWELL_HOLD_S = 60.0


@dataclasses.dataclass(frozen=True)
class Trace:
    """Pinion speed (rad/s) and torque (N*m) at ``RATE_HZ`` from t = 0."""

    speed_rad_s: np.ndarray
    torque_n_m: np.ndarray


def bundled_drive_cycle() -> str:
    """Path of the bundled WLTC class 3b CSV (installed share, or the source tree)."""
    return share_path('bags', DRIVE_CYCLE)


def drive_cycle_trace(cycle_path: str, sha256=None) -> Trace:
    """Run a drive cycle through the default VehicleModel (hypoid_ros.analysis.drive_cycle)."""
    cycle = dc.load_drive_cycle(cycle_path, sha256)
    times = dc.sample_times(cycle.time_s[-1] - cycle.time_s[0], RATE_HZ) + cycle.time_s[0]
    load = dc.pinion_load(cycle, times)
    return Trace(load.pinion_speed_rad_s, load.pinion_torque_n_m)


def runup_trace() -> Trace:
    """Linear run-up 0 -> 10,000 rpm in 200 s (50 rpm/s) at a constant 100 N*m."""
    times = dc.sample_times(RUNUP_DURATION_S, RATE_HZ)
    speed = RUNUP_END_RPM * RPM * times / RUNUP_DURATION_S
    return Trace(speed, np.full_like(times, RUNUP_TORQUE_N_M))


def dwell_trace(dwell_speed_rad_s: float) -> Trace:
    """Ramp 0 -> dwell speed in 20 s, hold 60 s, ramp back to 0 in 20 s; 100 N*m."""
    times = dc.sample_times(2 * DWELL_RAMP_S + DWELL_HOLD_S, RATE_HZ)
    up = times / DWELL_RAMP_S
    down = (2 * DWELL_RAMP_S + DWELL_HOLD_S - times) / DWELL_RAMP_S
    speed = dwell_speed_rad_s * np.clip(np.minimum(up, down), 0.0, 1.0)
    return Trace(speed, np.full_like(times, DWELL_TORQUE_N_M))


def quantize(values: np.ndarray) -> np.ndarray:
    """Round to the ``QUANTUM`` grid (exact in binary floating point)."""
    return np.round(np.asarray(values, dtype=float) / QUANTUM) * QUANTUM


def main_resonance(torque_n_m: float = DWELL_TORQUE_N_M):
    """
    Return the main resonance of the example pair (a dynamics CriticalSpeed).

    The gear-pair mesh mode (the mode with the largest share of strain energy in the mesh)
    at the mesh harmonic that puts it in 0-10,000 rpm with the highest K_v at
    ``torque_n_m``: where the pair's dynamic load peaks over the operating range.
    """
    from hypoid_ros.dynamics.analysis import GearPairAnalysis
    analysis = GearPairAnalysis(warn=False)
    criticals = analysis.critical_speeds(speed_range_rpm=(0.0, RUNUP_END_RPM))
    if not criticals:
        raise ValueError('no critical speed below 10,000 rpm')
    top = max(c.mesh_energy_fraction for c in criticals)
    mesh = [c for c in criticals if c.mesh_energy_fraction == top]
    kv = analysis.kv([c.speed_rpm for c in mesh], torque_n_m)
    return mesh[int(np.argmax(kv))]


def write_bag(path: str, trace: Trace) -> int:
    """Write ``trace`` (quantized) as a rosbag2-style MCAP file; return the message count."""
    period_ns = 10**9 // RATE_HZ
    clock_every = RATE_HZ // CLOCK_RATE_HZ
    speed_info = TopicInfo.for_type('/pinion_speed', Float64)
    torque_info = TopicInfo.for_type('/pinion_torque', Float64)
    clock_info = TopicInfo.for_type('/clock', Clock)
    tmp = path + '.part'
    with open(tmp, 'wb') as stream:
        writer = Ros2McapWriter(stream, chunk_size=CHUNK_SIZE)
        clock_id = writer.add_topic(clock_info)
        speed_id = writer.add_topic(speed_info)
        torque_id = writer.add_topic(torque_info)
        clock = Clock()
        value = Float64()
        speeds = quantize(trace.speed_rad_s).tolist()
        torques = quantize(trace.torque_n_m).tolist()
        for k, (speed, torque) in enumerate(zip(speeds, torques)):
            stamp = EPOCH_NS + k * period_ns
            if k % clock_every == 0:
                clock.clock.sec, clock.clock.nanosec = divmod(stamp, 10**9)
                writer.add_message(clock_id, serialize_message(clock), stamp, stamp)
            value.data = speed
            writer.add_message(speed_id, serialize_message(value), stamp, stamp)
            value.data = torque
            writer.add_message(torque_id, serialize_message(value), stamp, stamp)
        writer.finish()
    os.replace(tmp, path)
    return writer.message_count


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (README, "Exit codes")."""
    parser = argparse.ArgumentParser(prog='make_sample_bags', description=__doc__.split(
        '\n\n')[0].strip(), formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--output-dir', default='bags',
                        help='directory to write into (default: bags)')
    parser.add_argument('--drive-cycle', default=None, metavar='FILE.csv',
                        help='drive cycle CSV (time_s,speed_kmh) of the drive-cycle bag, '
                        'written as FILE.mcap (default: the bundled WLTC class 3b)')
    parser.add_argument('--only', nargs='+', choices=BAG_CHOICES,
                        help='write only these bags (drive_cycle: the one from the CSV)')
    parser.add_argument('--dwell-speed-rpm', type=float, default=None,
                        help='pinion speed of the resonance dwell (rpm; default: the main '
                        'resonance from hypoid_ros.dynamics)')
    args = parser.parse_args(argv)
    names = {DRIVE_CYCLE_BAG if n == 'wltc_class3b' else n
             for n in (args.only or BAG_CHOICES)}
    try:
        traces = {}
        if DRIVE_CYCLE_BAG in names:
            # The checksum guards the bundled file only; any other CSV is the user's data.
            if args.drive_cycle is None:
                cycle_path, sha256 = bundled_drive_cycle(), dc.WLTC_CLASS3B_SHA256
            else:
                cycle_path, sha256 = args.drive_cycle, None
            stem = os.path.splitext(os.path.basename(cycle_path))[0]
            if stem in names:
                raise ValueError(f'{cycle_path}: the drive-cycle bag would overwrite the '
                                 f'{stem} bag; rename the CSV')
            traces[stem] = drive_cycle_trace(cycle_path, sha256)
        if 'runup' in names:
            traces['runup'] = runup_trace()
        if 'resonance_dwell' in names:
            if args.dwell_speed_rpm is None:
                resonance = main_resonance()
                speed_rad_s = float(resonance.speed_rad_s)
                print(f'main resonance: {resonance.speed_rpm:.3f} rpm '
                      f'({resonance.mode_label}, {resonance.frequency_hz:.1f} Hz, '
                      f'mesh harmonic {resonance.harmonic})')
            else:
                speed_rad_s = args.dwell_speed_rpm * RPM
            traces['resonance_dwell'] = dwell_trace(speed_rad_s)
        os.makedirs(args.output_dir, exist_ok=True)
        for name, trace in traces.items():
            path = os.path.join(args.output_dir, name + '.mcap')
            count = write_bag(path, trace)
            print(f'{path}: {count} messages, {os.path.getsize(path)} bytes')
    except OSError as exc:
        return fail('make_sample_bags', f'{exc.filename or args.output_dir}: '
                    f'{exc.strerror or exc}', FAILURE)
    except ValueError as exc:
        return fail('make_sample_bags', exc, FAILURE)
    return OK


if __name__ == '__main__':
    sys.exit(main())
