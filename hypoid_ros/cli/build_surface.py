"""`build_surface`: build and store the response surface of a gear pair, with a summary."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import argparse
import sys
import time

from hypoid_ros.cli.exit_codes import fail, FAILURE, USAGE
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.dynamics.config import ConfigError, load_gear_pair
from hypoid_ros.surface import store
from hypoid_ros.surface.location import surface_files
from hypoid_ros.surface.nonlinear_nodes import VALIDITY_NAMES
from hypoid_ros.surface.options import load_surface_options, SurfaceOptionsError
from hypoid_ros.surface.table import FLANKS
import numpy as np


def _parser():
    parser = argparse.ArgumentParser(
        prog='build_surface',
        description='Build the K_v / mesh-force response surface of a gear pair over pinion '
                    'speed x torque and store it in one file.')
    parser.add_argument('gear_pair', nargs='?', default=None,
                        help='gear pair YAML file (default: the bundled example pair)')
    parser.add_argument('--options', default=None,
                        help='YAML file with a `surface:` block (default: config/surface.yaml)')
    parser.add_argument('-o', '--output', default=None,
                        help='surface file to write (default: where the monitor node '
                        'looks for the surface of this gear pair)')
    parser.add_argument('--force', action='store_true',
                        help='rebuild even when the file is current')
    parser.add_argument('--processes', type=int, choices=(1, 2), default=None,
                        help='2: build the two flanks side by side (default where two CPUs '
                        'are free to this process), 1: in this process')
    parser.add_argument('--plot', metavar='DIR', default=None,
                        help='write a K_v heatmap and K_v curves as PNG files into DIR')
    return parser


class ProgressBar:
    """A text progress bar on stderr; on a non-terminal it prints every 25 %."""

    def __init__(self, stream=sys.stderr, width=40):
        self.stream = stream
        self.width = width
        self.tty = stream.isatty()
        self._last = -1

    def __call__(self, done, total):
        """Show progress ``done`` of ``total``."""
        fraction = done / total
        if self.tty:
            filled = int(round(self.width * fraction))
            self.stream.write('\r[{}{}] {:3.0f} %'.format(
                '#' * filled, '.' * (self.width - filled), 100 * fraction))
            if done == total:
                self.stream.write('\n')
        else:
            step = int(fraction * 4)
            if step > self._last:
                self._last = step
                self.stream.write('building surface: {:3.0f} %\n'.format(100 * fraction))
        self.stream.flush()


def summary(surface):
    """Return the human-readable summary lines of a surface."""
    lines = []
    n_speed = len(surface.speeds_rad_s)
    sizes = ', '.join('{} {} x {}'.format(f, n_speed, len(surface.tables[f].torques_n_m))
                      for f in FLANKS)
    lines.append('grid: {} (speed x torque nodes)'.format(sizes))
    lines.append('speed range: 0 .. {:.0f} rpm; torque range: {:.0f} .. {:.0f} N*m'.format(
        surface.speed_range_rad_s[1] / RPM_TO_RAD_S, *surface.torque_range_n_m))
    lines.append('smallest modal damping ratio: {:.4f}'.format(surface.zeta))
    if 'build_seconds' in surface.metadata:
        lines.append('build time: {:.2f} s'.format(surface.metadata['build_seconds']))
    for flank in FLANKS:
        table = surface.tables[flank]
        valid, kv = table.loaded_kv()
        i, j = np.unravel_index(np.nanargmax(kv), kv.shape)
        lines.append('{}: max K_v {:.3f} at {:.0f} rpm, {:.1f} N*m (linear-valid nodes)'.format(
            flank, kv[i, j], surface.speeds_rad_s[i] / RPM_TO_RAD_S, table.torques_n_m[j]))
        k = int(np.argmax(table.separation_torque_n_m))
        lines.append('  separation torque up to {:.1f} N*m (at {:.0f} rpm)'.format(
            table.separation_torque_n_m[k], surface.speeds_rad_s[k] / RPM_TO_RAD_S))
        counts = [int((table.validity == code).sum()) for code in range(len(VALIDITY_NAMES))]
        lines.append('  nodes: ' + ', '.join('{} {}'.format(n, name)
                                             for n, name in zip(counts, VALIDITY_NAMES)))
        achieved = surface.metadata.get('separating_error', {}).get(flank)
        if achieved:
            found = '  separating regime: {} levels of T_sep, periodic solution found at ' \
                '{:.1%} of their nodes; '.format(achieved['levels'], achieved['solved_share'])
            if 'defined_share' in achieved:
                found += "the marched motion's statistics at {:.1%} ({:.1%} of the marched " \
                    'settled periodic); '.format(
                        achieved['defined_share'] - achieved['solved_share'],
                        achieved['marched_periodic_share'])
            if not achieved['midpoint_checks']:
                lines.append(found + 'no level cell solved at a checked speed node: its '
                             'interpolation error is not checked here')
            else:
                lines.append(found + 'worst midpoint error {:.2f} of the tolerance ({:.1f} N) '
                             'over {} checks, {} cells left over it'.format(
                                 achieved['worst_over_tolerance'], achieved['worst_n'],
                                 achieved['midpoint_checks'], achieved['unchecked_cells']))
            if 'two_motion_nodes' in achieved:
                lines.append('  two steady motions at {} level nodes (the larger held, the '
                             'samples on them flagged; {} points marched to find them)'.format(
                                 achieved['two_motion_nodes'], achieved['two_motion_marches']))
            if 'upper_orbit_nodes' in achieved:
                lines.append('  of them {} on the upper periodic branch of a jump region '
                             '({} harmonic-balance points solved to find them)'.format(
                                 achieved['upper_orbit_nodes'], achieved['upper_orbit_solves']))
    lines.append('critical speeds (both flanks; band +/- zeta of the mode):')
    for c in surface.critical_speeds:
        zeta = surface.zeta if c.damping_ratio is None else c.damping_ratio
        lines.append(
            '  {:7.0f} rpm  {:<5s} harmonic {:2d}  mode {:2d} {:<32s} {:8.1f} Hz  '
            'zeta {:.4f}  band K_v max {:.3f} (P95 {})'.format(
                c.speed_rad_s / RPM_TO_RAD_S, c.flank or 'any', c.harmonic, c.mode_index + 1,
                c.mode_label, c.frequency_hz, zeta, c.kv_peak,
                'n/a' if c.kv_peak_p95 is None else '{:.3f}'.format(c.kv_peak_p95)))
    return lines


def main(argv=None):
    """Build (or reuse) a surface file and print its summary; return the exit code."""
    args = _parser().parse_args(argv)
    files = surface_files(args.gear_pair or '', args.output or '', args.options or '')
    output = files.surface_path
    try:
        options = load_surface_options(files.options_path)
        started = time.perf_counter()
        gear_pair = load_gear_pair(files.gear_pair_path)
        if args.force:
            surface = store.build_for(gear_pair, options, progress=ProgressBar(),
                                      processes=args.processes)
            store.save_surface(surface, output)
        else:
            surface = store.load_or_build(gear_pair, output, True, options,
                                          log=lambda text: print(text, file=sys.stderr),
                                          progress=ProgressBar(), processes=args.processes)
        elapsed = time.perf_counter() - started
        print('surface: {} ({})'.format(output, surface.metadata.get('origin', 'built')))
        print('\n'.join(summary(surface)))
        print('wall time: {:.2f} s'.format(elapsed))
        if args.plot:
            from hypoid_ros.surface import plots
            for path in plots.write_surface_plots(surface, args.plot):
                print('wrote', path)
    except (ConfigError, SurfaceOptionsError) as error:
        return fail('build_surface', 'error: {}'.format(error), USAGE)
    except store.SurfaceError as error:
        return fail('build_surface', 'error: {}'.format(error), FAILURE)
    except OSError as error:
        print('build_surface: error: {}: {}'.format(error.filename or '', error.strerror),
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
