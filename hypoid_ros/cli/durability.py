"""
Durability of the gear pair over a bag: load spectrum, rainflow matrix and fatigue damage.

    durability bags/wltc_class3b.mcap --output-dir out

Reads the bag and runs the monitor's offline analysis as ``analyze`` does (same options),
then writes the tables and plots of :func:`hypoid_ros.durability.report.durability_report`
and prints the damage sums, dynamic and with K_v = 1, and per km of the vehicle's travel
(pinion revolutions / axle ratio x rolling circumference), the life at the observed duty by
three readings of the S-N curve with its sensitivity to a 5 % stress error, the duty's
equivalent constant torques, and what lay beyond the surface's ranges (``--json``: the same
as one JSON document). Errors are one line on stderr; exit status 2 for a bad command line,
params, durability options or rating data (another gear pair's included), 1 for a bag that
cannot be read (hypoid_ros.cli.exit_codes).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import json
import math
import os
import sys

from hypoid_ros.analysis.drive_cycle import VehicleModel
from hypoid_ros.analysis.durability_run import (
    check_same_pair, damage_model_for, durability_config, file_durability)
from hypoid_ros.analysis.inputs import load_params, read_inputs
from hypoid_ros.analysis.job import load_surface_for
from hypoid_ros.cli.exit_codes import OneLineParser, run_tool
from hypoid_ros.common.paths import default_output_dir
from hypoid_ros.durability.damage import MODE_NAMES
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.rating.data import rating_file


def _parser():
    vehicle = VehicleModel()
    parser = OneLineParser(
        prog='durability', description='Load spectrum and fatigue damage over an MCAP bag.')
    parser.add_argument('bag', help='.mcap file (ros2msg schemas, cdr messages) or a rosbag2 '
                        'bag folder (one run over its files)')
    parser.add_argument('--output-dir', help='where the tables and plots go (default: '
                        'analysis/<bag stem>, as analyze)')
    parser.add_argument('--params', metavar='FILE', help='monitor params YAML')
    parser.add_argument('--durability', metavar='FILE', help='YAML mapping of durability '
                        'options (bins, max_gap_s, below_endurance)')
    parser.add_argument('--rating', metavar='FILE', help='rating data YAML (default: '
                        'config/rating/gear_pair_rating.yaml)')
    parser.add_argument('--speed-topic', default='/pinion_speed')
    parser.add_argument('--torque-topic', default='/pinion_torque')
    parser.add_argument('--joint-states', metavar='TOPIC')
    parser.add_argument('--joint-name', metavar='NAME')
    parser.add_argument('--axle-ratio', type=float, default=vehicle.axle_ratio,
                        help='pinion per wheel revolutions (default %(default).3f)')
    parser.add_argument('--rolling-radius', type=float, default=vehicle.rolling_radius_m,
                        help='tyre rolling radius, m (default %(default).2f)')
    parser.add_argument('--no-plot', action='store_true', help='do not write the PNGs')
    parser.add_argument('--json', action='store_true', help='print the summary as JSON')
    return parser


def _check(parser, args):
    for name in ('axle_ratio', 'rolling_radius'):
        value = getattr(args, name)
        if not (value > 0.0 and math.isfinite(value)):
            parser.error(f'--{name.replace("_", "-")}: {value!r}: expected a number > 0')


def _run(args):
    from hypoid_ros.analysis.offline import analyze_samples
    from hypoid_ros.common.allocator import retain_freed_memory
    retain_freed_memory()
    monitor_config, node_config = MonitorConfig(), NodeConfig()
    if args.params:
        monitor_config, node_config = load_params(args.params)
    config = durability_config(args.durability)
    rating_path = rating_file(args.rating)
    model = damage_model_for(rating_path, config.below_endurance)
    inputs, _ = read_inputs(args.bag, args, node_config)
    surface = load_surface_for(node_config)
    check_same_pair(rating_path, surface)
    result = analyze_samples(surface, monitor_config, **inputs)
    vehicle = VehicleModel(axle_ratio=args.axle_ratio, rolling_radius_m=args.rolling_radius)
    bag = os.path.normpath(args.bag)      # a bag folder given with its trailing '/'
    stem = os.path.splitext(os.path.basename(bag))[0]
    output_dir = args.output_dir or default_output_dir(bag)
    out = file_durability(output_dir, stem, result, surface, model, config, vehicle,
                          plots=not args.no_plot)
    print(json.dumps(summary_document(out, args.bag), indent=1) if args.json
          else format_summary(out, args.bag))
    return 0


def summary_document(out, title):
    """
    Return the summary of a :func:`durability_report` result as plain values (``--json``).

    Keys: ``bag``, ``totals`` (the accumulator's), ``distance_km``, ``damage``,
    ``damage_kv1``, ``damage_per_km``, ``damage_kv1_per_km`` (per mode), ``lives`` (per
    reading and mode, :func:`hypoid_ros.durability.duty_life.duty_lives`; null lives are
    infinite), ``above_speed_range``, ``torque_overflow``, ``files``.
    """
    keys = ('distance_km', 'damage', 'damage_kv1', 'damage_per_km', 'damage_kv1_per_km',
            'lives', 'above_speed_range', 'torque_overflow', 'files')
    return dict(bag=title, totals=dict(out['accumulator'].totals),
                **{k: out[k] for k in keys})


def _life_text(value):
    return f'{"no damage":>11}' if value is None else f'{value:11.4g}'


def format_lives(out):
    """Return the lines of the lives at the duty (three readings, sensitivity, T_eq)."""
    from hypoid_ros.durability.duty_life import READINGS
    lives = out['lives']
    if lives is None:
        return []
    unit, key = ('km', 'km_at') if out['distance_km'] else ('h', 'hours_at')
    lines = ['life at this duty to D = 1, dynamic force (at stresses x0.95 and x1.05: a 5 % '
             'stress error); T_eq: the constant pinion torque of the same damage (K_v = 1)',
             f'  reading           mode                       {unit:>2}            h  '
             f'{unit:>2} (x0.95)  {unit:>2} (x1.05)  T_eq (N*m)']
    for name, _ in READINGS:
        for mode in MODE_NAMES:
            life = lives[name][mode]
            torque = life['equivalent_torque_n_m']
            lines.append(
                f'  {name:<16}  {mode:<16}  {_life_text(life[key]["1"])}  '
                f'{_life_text(life["hours"])}  {_life_text(life[key]["0.95"])}  '
                f'{_life_text(life[key]["1.05"])}  '
                + (f'{"-":>10}' if torque is None else f'{torque:10.1f}'))
    first = lives[READINGS[0][0]]
    lines.append('  highest stress / lowest permissible stress of the S-N curve: ' + ', '.join(
        f'{mode} {first[mode]["highest_stress_ratio"]:.3f}' for mode in MODE_NAMES))
    return lines


def format_flags(out):
    """Return the lines flagging samples beyond the surface's ranges and the LDD's bins."""
    lines = []
    above = out['above_speed_range']
    if above['samples']:
        # The mode the bound matters most for: its largest share of a total.
        shares = {m: above['damage'][m] / out['damage'][m] for m in MODE_NAMES
                  if out['damage'][m] > 0.0}
        mode = max(shares, key=shares.get) if shares else MODE_NAMES[0]
        lines.append(f'  above the surface speed range: {above["samples"]} samples, '
                     f'{above["time_s"]:.1f} s running, charged with the envelope bound: '
                     f'{mode} {above["damage"][mode]:.4e} there '
                     f'({100.0 * shares.get(mode, 0.0):.1f} % of its damage)')
    over = out['torque_overflow']
    if over['time_s'] > 0.0:
        lines.append(f'  LDD overflow above the last torque edge: {over["time_s"]:.1f} s, '
                     f'{over["revolutions"]:.0f} revolutions, up to '
                     f'{over["largest_n_m"]:.1f} N*m')
    return lines


def format_summary(out, title):
    """Return the printed summary of a :func:`durability_report` result."""
    acc = out['accumulator']
    t = acc.totals
    lines = [f'durability of {title}',
             f'  running time {t["time_s"]:.1f} s, {t["revolutions"]:.0f} pinion revolutions, '
             f'{out["distance_km"]:.3f} km; gaps {t["gap_s"]:.1f} s, invalid '
             f'{t["invalid_s"]:.1f} s, without dynamic force {t["uncovered_s"]:.1f} s',
             '  mode              damage (dynamic)  damage (K_v = 1)  per km (dynamic)  '
             'per km (K_v = 1)']
    for mode in MODE_NAMES:
        lines.append(f'  {mode:<16}  {out["damage"][mode]:16.4e}  '
                     f'{out["damage_kv1"][mode]:16.4e}  {out["damage_per_km"][mode]:16.4e}  '
                     f'{out["damage_kv1_per_km"][mode]:16.4e}')
    lines += format_flags(out) + format_lives(out)
    lines.append('wrote ' + ', '.join(out['files']))
    return '\n'.join(lines)


def main(argv=None):
    """Command line entry point; returns the exit status."""
    args, code = _parser().parse_or_code(argv, _check)
    return code if args is None else run_tool('durability', _run, args)


if __name__ == '__main__':
    sys.exit(main())
