"""
``validation_report``: regenerate docs/validation.md and its plots from the code.

The report lists every validation case of the dynamics core
(:mod:`hypoid_ros.validation.linear`, the same functions the tests assert), the error
statistics of the response surface
(:func:`hypoid_ros.validation.surface_accuracy.surface_accuracy`), the article's K_v table
beside the model's values, the natural frequencies and main critical speeds, and links to
the plots. The output depends only on the code and the configuration files: no timestamps
or absolute paths, numbers rounded, so regenerating an unchanged tree leaves the file
unchanged (a test compares the committed file with a fresh one). The cases are computed once
per process (:func:`hypoid_ros.validation.linear.computed_once`), and a surface already
built from the same configuration may be passed in, so a caller that has them (the test
suite) does not compute them again.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import hashlib
import math
import os

from hypoid_ros.common.paths import share_path
from hypoid_ros.dynamics import config as cfg
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.validation import cases, linear as val
from hypoid_ros.validation import model_report
from hypoid_ros.validation import nonlinear_report
from hypoid_ros.validation.model_report import ARTICLE_KV
import numpy as np

GEAR_PAIR = ('config', 'gear_pair.yaml')
SURFACE_OPTIONS = ('config', 'surface.yaml')
# Critical speeds listed as "main": the mesh harmonics that carry most of the assumed
# excitation (its amplitudes fall as 1/n^2).
MAIN_HARMONICS = 3
# Speeds of the K_v sweep (plot and maximum) over 0..speed_max.
SWEEP_POINTS = 2001
DPI = 100
# Fixed salt and no software/date metadata: the same code writes the same image bytes.
_RC = {'svg.hashsalt': 'hypoid_ros', 'savefig.dpi': DPI}
_PNG_METADATA = {'Software': None}

PLOT_FILES = ('kv_vs_speed.png', 'campbell.png', 'surface_kv_heatmap.png',
              'surface_kv_curves.png', 'time_vs_frequency.png')
# Linked from the nonlinear-mesh section rather than the plot list.
ALL_PLOT_FILES = PLOT_FILES + nonlinear_report.PLOT_FILES


def _error(value):
    """Error to 3 significant digits (more would only churn the report with round-off)."""
    return '{:.3g}'.format(value)


def _sha256(path):
    with open(path, 'rb') as stream:
        return hashlib.sha256(stream.read()).hexdigest()


def _variants(group):
    """
    Variant names of one case, compact.

    A full grid ('14dof element drive', '14dof element coast', ...) is written as the
    product of its values per position ('14dof/10dof x element/modal x drive/coast').
    """
    names = [r.variant for r in group if r.variant]
    if not names:
        return '-'
    parts = [name.split() for name in names]
    if len(names) > 1 and len({len(p) for p in parts}) == 1:
        values = [list(dict.fromkeys(p[i] for p in parts)) for i in range(len(parts[0]))]
        if math.prod(len(v) for v in values) == len(names) == len(set(names)):
            return ' x '.join('/'.join(v) for v in values)
    return ', '.join(names)


def _grouped(results):
    """Results by case key in first-seen order: one row per case, worst variant shown."""
    groups = {}
    for result in results:
        groups.setdefault(result.key, []).append(result)
    return list(groups.values())


def _table(header, rows):
    lines = ['| ' + ' | '.join(header) + ' |',
             '|' + '|'.join('---' for _ in header) + '|']
    lines += ['| ' + ' | '.join(str(cell).replace('|', '\\|') for cell in row) + ' |'
              for row in rows]
    return lines


def _configuration(analysis, gear_pair_path, options):
    config = analysis.source_config
    ratio = analysis.ratio
    data = config.excitation
    lines = ['## Configuration', '',
             '- gear pair file: `{}`, SHA-256 `{}`'.format(
                 '/'.join(GEAR_PAIR), _sha256(gear_pair_path)),
             '- DOF model: `{}`; damping model: `{}` (zeta = {:g})'.format(
                 analysis.dof_model, analysis.damping_model, config.damping_ratio),
             '- ratio identity: `{}` (z_g/z_p = {:.3f}, r_g cos b_g / (r_p cos b_p) = {:.3f}, '
             'mismatch {:+.1f} %)'.format(ratio.choice, ratio.teeth_ratio,
                                          ratio.geometry_ratio, ratio.mismatch_percent),
             '- load torque: {:g} N*m; light-load floor of the dynamics reports: {:g} of '
             'F_bar (the surface uses the separation torque per speed, section 12.4); '
             'backlash {:g} um (assumed)'.format(
                 config.load_torque_n_m, config.light_load_floor_fraction,
                 config.backlash_m * 1e6),
             '- surface options (`{}`): {}'.format('/'.join(SURFACE_OPTIONS), ', '.join(
                 '{} = {:g}'.format(k, v) for k, v in options.as_dict().items())),
             '',
             'Assumed excitation (`assumed.excitation`, not given by the article; '
             'docs/theory.md section 6.3):', '']
    rows = [(n + 1, '{:.4g}'.format(data.te_amplitude_m[n] * 1e6),
             '{:.4g}'.format(math.degrees(data.te_phase_rad[n])),
             '{:.4g}'.format(data.stiffness_cos_fraction[n]),
             '{:.4g}'.format(data.stiffness_sin_fraction[n])) for n in range(data.harmonics)]
    lines += _table(('harmonic n', 'TE c_n (um)', 'TE phase (deg)', 'a_n / k_m',
                     'b_n / k_m'), rows)
    return lines


def _cases(results):
    lines = ['## Validation cases of the dynamics core', '',
             'Each row is one function of `hypoid_ros/validation/linear.py`; the tests in '
             '`test/dynamics` assert the same results (docs/theory.md section 9). Cases run '
             'over several model variants show the worst one.', '']
    rows = []
    for group in _grouped(results):
        worst = max(group, key=lambda r: r.measured)
        rows.append((group[0].title, _variants(group), _error(worst.measured),
                     '{:g}'.format(worst.tolerance), worst.unit_or_note,
                     'pass' if all(r.passed for r in group) else 'FAIL'))
    lines += _table(('case', 'variants', 'measured (worst)', 'tolerance', 'measure',
                     'result'), rows)
    passed = sum(r.passed for r in results)
    lines += ['', '{} of {} case variants pass.'.format(passed, len(results))]
    return lines


def _surface(report, surface):
    nearest = surface.nearest_critical(report.worst_speed_rpm * val.RPM)
    near_text = ('' if nearest is None else
                 ' (nearest critical speed {:.0f} rpm: mode {} {}, harmonic {})'.format(
                     nearest.speed_rad_s / val.RPM, nearest.mode_index + 1, nearest.mode_label,
                     nearest.harmonic))
    lines = ['## Response surface accuracy', '',
             'The surface built from the configuration above against the direct '
             'frequency-domain computation at random points '
             '(`hypoid_ros.validation.surface_accuracy.surface_accuracy`, '
             'docs/theory.md section 12.2; '
             'K_v errors over the points the surface answers from the linear model; '
             'the same function backs `test/validation/test_surface_accuracy.py`).', '']
    rows = [
        ('points', '{} ({} within +/- 2 zeta n_crit of a critical speed)'.format(
            report.points, report.points_near_critical)),
        ('surface grid', '{} speeds x {} drive + {} coast torques'.format(
            len(surface.speeds_rad_s), len(surface.tables['drive'].torques_n_m),
            len(surface.tables['coast'].torques_n_m))),
        ('K_v relative error, max', _error(report.kv_error_max)),
        ('K_v relative error, 99th percentile', _error(report.kv_error_p99)),
        ('K_v relative error, mean', _error(report.kv_error_mean)),
        ('worst point', '{:.0f} rpm, {:.1f} N*m{}'.format(
            report.worst_speed_rpm, report.worst_torque_n_m, near_text)),
        ('points answered linear / nonlinear / undefined', '{} / {} / {}'.format(
            report.linear_points, report.nonlinear_points, report.undefined_points)),
        ('minimum force error, max (vs max(F_bar, F_sep), linear points)',
         _error(report.min_force_error_max)),
        ('contact-loss flag disagreements', '{}{}'.format(
            report.contact_flag_disagreements,
            ' (largest F_min / reference among them: {})'.format(
                _error(report.contact_disagreement_margin))
            if report.contact_flag_disagreements else '')),
        ('all points in range', 'yes' if report.all_in_range else 'no'),
    ]
    lines += _table(('statistic', 'value'), rows)
    return lines


def _bounds(analysis, surface):
    """K_v bounds over the assumed ranges and their checks (docs/theory.md section 14)."""
    from hypoid_ros.dynamics import uncertainty as unc
    from hypoid_ros.validation import uncertainty as checks
    torque = analysis.config.load_torque_n_m
    rpm = np.array([s for s, _ in ARTICLE_KV])
    nominal, bounds = unc.kv_bounds(analysis, rpm * val.RPM, torque)
    samples = surface.query_arrays(rpm * val.RPM, torque)
    ranges = analysis.config.uncertainty
    lines = ['## K_v bounds over the assumed ranges', '',
             'Percentiles over {} Latin-hypercube samples of the ranges of docs/theory.md '
             'section 14.1 (damping ratio {:g}..{:g}, readings {}, TE amplitude x {:g}..{:g}, '
             'TE phase 0..{:g} deg; damping at {} levels), {} damping cases, at the load '
             'torque {:g} N*m on the drive flank. Direct: `uncertainty.kv_bounds` (as '
             '`report` prints it); surface: `query(...).kv` and `.kv_p95`.'.format(
                 unc.DEFAULT_SAMPLES, *ranges.damping_ratio_range,
                 '/'.join(ranges.damping_models), *ranges.te_scale_range,
                 np.degrees(ranges.te_phase_span_rad), unc.DEFAULT_DAMPING_LEVELS,
                 surface.metadata.get('bound_damping_cases', 'n/a'), torque), '']
    rows = [('{:.0f}'.format(s), '{:.3f}'.format(nominal[i]), '{:.3f}'.format(bounds[0, i]),
             '{:.3f}'.format(bounds[1, i]), '{:.3f}'.format(bounds[2, i]),
             '{:.3f}'.format(samples.kv[i]), '{:.3f}'.format(samples.kv_p95[i]))
            for i, s in enumerate(rpm)]
    lines += _table(('pinion speed (rpm)', 'nominal K_v', 'P5', 'P50', 'P95',
                     'surface K_v', 'surface P95'), rows)
    lines += ['', 'Linear-valid loaded nodes of the surface by where the nominal K_v lies '
              '(reported, not asserted):', '']
    rows = []
    for flank in ('drive', 'coast'):
        share = checks.nominal_inside_share(surface.tables[flank])
        rows.append((flank, share['nodes'], '{:.1%}'.format(share['inside']),
                     '{:.1%}'.format(share['below']), '{:.1%}'.format(share['above']),
                     '{:.2%}'.format(share['separating'])))
    lines += _table(('flank', 'nodes', 'nominal in [P5, P95]', 'below P5', 'above P95',
                     'some sample separates'), rows)
    speeds = rpm * val.RPM
    static = float(analysis.static_force(1.0)) * np.linspace(0.0, 500.0, 9)
    superposition = [checks.superposition_error(analysis, speeds, static, row)
                     for row in (3, 29, 50)]
    ranks, (low, high) = checks.p95_rank(analysis, speeds, analysis.static_force(torque))
    rows = [
        ('ranges collapsed to the nominal: max |P_q / nominal - 1|',
         _error(checks.collapsed_deviation(analysis, speeds, static)), '1e-12'),
        ('superposition (eq. 14.1) against the sample solved alone, 3 samples',
         _error(max(e for e, _ in superposition)), '1e-09'),
        ('32-phase extremes within the phase-sampling bound (8.1)',
         'yes' if all(w for _, w in superposition) else 'NO', 'yes'),
        ('P5 <= P50 <= P95 at every node', 'yes', 'checked on load'),
        ('64-sample P95 as a quantile of 1024 samples', '{:.3f} .. {:.3f}'.format(
            ranks.min(), ranks.max()), '{:.3f} .. {:.3f}'.format(low, high)),
    ]
    lines += ['', 'Checks (`test/dynamics/test_uncertainty.py` asserts the same):', '']
    lines += _table(('check', 'measured', 'required'), rows)
    return lines


def _article(analysis, sweep_rpm, kv_sweep):
    torque = analysis.config.load_torque_n_m
    rpm = np.array([s for s, _ in ARTICLE_KV])
    state = analysis.steady_state(rpm * val.RPM, [torque])
    lines = ["## K_v against the article's table", '',
             'Model ({}, {} damping, assumed excitation) at the load torque {:g} N*m:'.format(
                 analysis.dof_model, analysis.damping_model, torque), '']
    rows = [('{:.0f}'.format(s), '{:.2f}'.format(k), '{:.3f}'.format(state.kv[i, 0]),
             '{:+.3f}'.format(state.kv[i, 0] - k),
             'lost' if state.contact_loss[i, 0] else 'kept')
            for i, (s, k) in enumerate(ARTICLE_KV)]
    lines += _table(('pinion speed (rpm)', 'article K_v', 'model K_v', 'model - article',
                     'tooth contact'), rows)
    j = int(np.argmax(kv_sweep))
    lines += ['', 'Sweep over 0..{:.0f} rpm ({} speeds): maximum K_v {:.3f} at {:.0f} '
              'rpm.'.format(sweep_rpm[-1], len(sweep_rpm), kv_sweep[j], sweep_rpm[j]), '',
              "The model is not fitted to the article. The article's excitation amplitudes "
              'are unknown (the assumed series is used), the modes that strain the mesh sit '
              "elsewhere than the article's resonances imply, and the article's geometry "
              'violates the ratio identity: docs/theory.md section 10 explains how each of '
              'these moves K_v.']
    return lines


def _modes(analysis, options):
    modes = analysis.modes()
    lines = ['## Natural frequencies and critical speeds', '',
             'Elastic modes of the {} model, drive flank (the 0 Hz rigid-body rotation is '
             'left out; docs/theory.md section 5):'.format(analysis.dof_model), '']
    rows = [(r + 1, '{:.1f}'.format(modes.frequencies_hz[r]), modes.labels[r],
             '{:.3f}'.format(modes.energy['mesh'][r])) for r in range(modes.count)]
    lines += _table(('mode', 'f (Hz)', 'label', 'mesh strain-energy share'), rows)
    main = [c for c in analysis.critical_speeds(
        (0.0, options.speed_max_rpm), flank=geo.FLANKS,
        min_mesh_energy_fraction=options.min_mesh_energy_fraction)
        if c.harmonic <= MAIN_HARMONICS]
    torque = analysis.config.load_torque_n_m
    kv = [float(analysis.steady_state([c.speed_rad_s], [
        torque if c.flank == geo.FLANK_DRIVE else -torque]).kv[0, 0]) for c in main]
    lines += ['', 'Main critical speeds at the Campbell intersections (speed-dependent modes '
              'with gyroscopic coupling, both flanks; docs/theory.md section 5.4) in '
              '0..{:.0f} rpm: harmonics h <= {} of modes with at least {:g} of their strain '
              'energy in the mesh, each with its own damping ratio (half-power band '
              'n (1 +/- zeta)) and K_v at the load torque on its flank:'.format(
                  options.speed_max_rpm, MAIN_HARMONICS, options.min_mesh_energy_fraction),
              '']
    rows = [('{:.0f}'.format(c.speed_rpm), c.flank, c.mode_index + 1, c.mode_label,
             c.harmonic, '{:.1f}'.format(c.frequency_hz), '{:.4f}'.format(c.damping_ratio),
             '{:.3f}'.format(k)) for c, k in zip(main, kv)]
    lines += _table(('pinion speed (rpm)', 'flank', 'mode', 'label', 'harmonic h', 'f (Hz)',
                     'zeta', 'K_v there'), rows)
    return lines


def _plot_force_cycle(path, cycle):
    from matplotlib import pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4.5))
    degrees = np.degrees(cycle.phase_rad)
    ax.plot(degrees, cycle.time_domain / 1e3, color='C0', lw=2.5, alpha=0.6,
            label='time integration (shooting), K_v {:.4f}'.format(cycle.kv_time))
    ax.plot(degrees, cycle.frequency_domain / 1e3, color='C3', lw=1.0, ls='--',
            label='frequency domain (harmonics), K_v {:.4f}'.format(cycle.kv_frequency))
    ax.axhline(cycle.static_force / 1e3, color='0.5', lw=0.8, ls=':', label='static F_bar')
    ax.set_xlim(0.0, 360.0)
    ax.set_xlabel('mesh phase (deg)')
    ax.set_ylabel('mesh force (kN)')
    ax.set_title('Mesh force over one mesh cycle at {:.0f} rpm (mesh mode, harmonic 2)'.format(
        cycle.speed_rad_s / val.RPM))
    ax.grid(alpha=0.3)
    # Head room above the curves keeps the legend off them.
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + 0.35 * (high - low))
    ax.legend(loc='upper right', fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI, metadata=_PNG_METADATA)
    plt.close(fig)


def _plots(directory, analysis, surface, options, sweep_rpm, kv_sweep, cycle):
    import matplotlib
    matplotlib.use('Agg')
    from hypoid_ros.dynamics import plots
    from hypoid_ros.surface.plots import write_surface_plots
    os.makedirs(directory, exist_ok=True)
    marked = [c for c in analysis.critical_speeds(
        (0.0, options.speed_max_rpm), min_mesh_energy_fraction=options.min_mesh_energy_fraction)
        if c.harmonic <= MAIN_HARMONICS]
    with matplotlib.rc_context(_RC):
        plots.plot_kv(os.path.join(directory, PLOT_FILES[0]), sweep_rpm, kv_sweep, marked,
                      article=([s for s, _ in ARTICLE_KV], [k for _, k in ARTICLE_KV]))
        model_report.write_campbell(os.path.join(directory, PLOT_FILES[1]), analysis,
                                    options.speed_max_rpm)
        write_surface_plots(surface, directory)
        _plot_force_cycle(os.path.join(directory, PLOT_FILES[4]), cycle)
        nonlinear_report.write_plots(
            directory, surface, lambda fig, path: fig.savefig(path, dpi=DPI,
                                                              metadata=_PNG_METADATA))
    return [os.path.join(directory, name) for name in ALL_PLOT_FILES]


def _plot_dir(output, directory):
    rel = os.path.relpath(directory, os.path.dirname(os.path.abspath(output)) or '.')
    return rel.replace(os.sep, '/')


def _plot_section(output, directory, cycle):
    rel = _plot_dir(output, directory)
    captions = (
        ('K_v against pinion speed at the load torque, with the article table, the main '
         'critical speeds of the drive flank (dashed) and their half-power bands from each '
         "mode's own damping (shaded)"),
        ('Campbell diagram: speed-dependent modes of both flanks (gyroscopic coupling) '
         'against the mesh orders 1..10, critical speeds marked'),
        'Response surface: K_v over speed x torque',
        'Response surface: K_v at constant torques',
        ('Mesh force over one cycle at {:.0f} rpm: time integration against the '
         'frequency-domain solution (max difference {} of F_bar)'.format(
             cycle.speed_rad_s / val.RPM,
             _error(float(np.abs(cycle.time_domain - cycle.frequency_domain).max()
                          / cycle.static_force)))),
    )
    lines = ['## Plots', '']
    for name, caption in zip(PLOT_FILES, captions):
        lines += ['{}:'.format(caption), '', '![{}]({}/{})'.format(name[:-4], rel, name), '']
    return lines[:-1]


def _surface_of(config, options, surface):
    """Return ``surface`` if it was built from ``config`` and ``options``, else build one."""
    from hypoid_ros.surface import store
    if surface is None:
        return store.build_for(config, options)
    expected = store.input_hash(config, options)
    if surface.metadata.get('input_hash') != expected:
        raise ValueError('the surface given to the validation report was built from other '
                         'inputs than {} and {} (input hash {}, expected {})'.format(
                             '/'.join(GEAR_PAIR), '/'.join(SURFACE_OPTIONS),
                             surface.metadata.get('input_hash'), expected))
    return surface


def generate(output, plot_directory, surface=None):
    """
    Write the report to ``output`` and the plots to ``plot_directory``; return the text.

    ``surface``: the fresh build of the configuration's surface
    (:func:`hypoid_ros.surface.store.build_for`) when the caller has one; built here if not.
    """
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.validation.surface_accuracy import surface_accuracy
    gear_pair_path = share_path(*GEAR_PAIR)
    options = load_surface_options(share_path(*SURFACE_OPTIONS))
    config = cfg.load_gear_pair(gear_pair_path)
    analysis = val.quiet_analysis(config)
    results = cases.all_cases(config)
    surface = _surface_of(config, options, surface)
    accuracy = surface_accuracy(surface, val.quiet_analysis(config))
    sweep_rpm = np.linspace(0.0, options.speed_max_rpm, SWEEP_POINTS)
    kv_sweep = analysis.kv(sweep_rpm)
    cycle = val.force_cycle(analysis, val.mesh_mode_speed(analysis, harmonic=2))

    lines = ['# Validation report', '',
             '<!-- Generated by `validation_report`; do not edit by hand. -->', '',
             'Generated from the code by `validation_report` (`ros2 run hypoid_ros '
             'validation_report`, or `python -m hypoid_ros.cli.validation_report` in the source '
             'tree); do not edit this file by hand: change the code or the configuration '
             'and regenerate. `test/validation/test_report.py` fails when this file differs '
             'from what the code produces.', '']
    for section in (_configuration(analysis, gear_pair_path, options), _cases(results),
                    _surface(accuracy, surface), _bounds(analysis, surface),
                    nonlinear_report.section(
                        analysis, surface,
                        lambda name: '{}/{}'.format(_plot_dir(output, plot_directory), name)),
                    _article(analysis, sweep_rpm, kv_sweep),
                    _modes(analysis, options), _plot_section(output, plot_directory, cycle)):
        lines += section + ['']
    text = '\n'.join(lines[:-1]) + '\n'
    _plots(plot_directory, analysis, surface, options, sweep_rpm, kv_sweep, cycle)
    directory = os.path.dirname(output)
    if directory:
        os.makedirs(directory, exist_ok=True)
    with open(output, 'w', encoding='utf-8', newline='\n') as stream:
        stream.write(text)
    return text, results
