"""
The ``make_sample_bags`` executable: write the sample bags in bags/.

The traces are :mod:`hypoid_ros.analysis.sample_traces`, the files
:mod:`hypoid_ros.ros.sample_bags`; this module parses the command line and prints what
it wrote.

    make_sample_bags [--output-dir bags] [--only runup ...] [--dwell-speed-rpm RPM]
                     [--drive-cycle FILE.csv]

The drive-cycle bag is named after its CSV: ``wltc_class3b.mcap`` from the bundled WLTC
class 3b trace (installed with the package, its SHA-256 checked), or ``NAME.mcap`` from
any ``--drive-cycle NAME.csv`` in the same format (header ``time_s,speed_kmh``, times in s
increasing, speeds in km/h >= 0). The dwell speed defaults to the example pair's main
resonance (see main_resonance). ``rig_runup`` and ``rig_coastdown`` are the virtual rig's
runs (hypoid_ros.vibration.rig): housing vibration, tacho speed and torque.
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
import os
import sys

from hypoid_ros.analysis import drive_cycle as dc
from hypoid_ros.analysis.sample_traces import (
    bundled_drive_cycle, drive_cycle_trace, dwell_trace, full_load_pass_trace, main_resonance,
    runup_trace)
from hypoid_ros.cli.exit_codes import fail, FAILURE, OK, OneLineParser
from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.ros.sample_bags import EPOCH_NS, write_bag, write_rig_bag
from hypoid_ros.vibration.rig import rig_run
from hypoid_ros.vibration.rig_setup import COAST_DOWN, RigSetup, RUN_UP

# --only name of the drive-cycle bag; its older name, from the bundled cycle, also selects it.
DRIVE_CYCLE_BAG = 'drive_cycle'
# The virtual rig's runs (docs/virtual_rig.md): housing vibration, tacho speed and torque.
RIG_BAGS = {'rig_runup': RUN_UP, 'rig_coastdown': COAST_DOWN}
BAG_CHOICES = (DRIVE_CYCLE_BAG, 'wltc_class3b', 'runup', 'resonance_dwell', 'full_load_pass',
               *RIG_BAGS)
# The first line of --help.
WHAT = ('Write the sample bags in bags/: pinion speed and torque traces and the virtual '
        "rig's runs for replay and tests.")


def main(argv=None) -> int:
    """Command line entry point; returns the exit status (README, "Exit codes")."""
    parser = OneLineParser(prog='make_sample_bags', description=WHAT,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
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
    args, code = parser.parse_or_code(argv)
    if args is None:
        return code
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
        if 'full_load_pass' in names:
            traces['full_load_pass'] = full_load_pass_trace()
        os.makedirs(args.output_dir, exist_ok=True)
        for name, trace in traces.items():
            path = os.path.join(args.output_dir, name + '.mcap')
            count = write_bag(path, trace)
            print(f'{path}: {count} messages, {os.path.getsize(path)} bytes')
        setup = RigSetup()
        for name in (n for n in RIG_BAGS if n in names):
            path = os.path.join(args.output_dir, name + '.mcap')
            run = rig_run(setup, RIG_BAGS[name], start_ns=EPOCH_NS)
            count = write_rig_bag(path, run, setup, NodeConfig().joint_name)
            print(f'{path}: {count} messages, {os.path.getsize(path)} bytes')
    except OSError as exc:
        return fail('make_sample_bags', f'{exc.filename or args.output_dir}: '
                    f'{exc.strerror or exc}', FAILURE)
    except ValueError as exc:
        return fail('make_sample_bags', exc, FAILURE)
    return OK


if __name__ == '__main__':
    sys.exit(main())
