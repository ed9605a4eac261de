"""A calibration shown: the before/after table and the predicted-vs-measured plot."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math

from hypoid_ros.vibration.calibration import DAMPING, STIFFNESS, TE_SCALE


def _rpm(critical):
    return float('nan') if critical is None else critical.speed_rpm


def _zeta(critical):
    return float('nan') if critical is None else critical.damping_ratio


def _known(value):
    return float('nan') if value is None else value


def table_lines(calibration):
    """Return the parameter lines and the per-resonance before/after table."""
    lines = ['parameter                          value      95 % interval          '
             'identifiable']
    for name in (STIFFNESS, DAMPING, TE_SCALE):
        p = calibration.parameters[name]
        interval = ('{:.5g} .. {:.5g}'.format(*p.ci_95) if all(map(math.isfinite, p.ci_95))
                    else 'n/a')
        lines.append('{:<34s} {:<10.5g} {:<22s} {}{}'.format(
            name, p.value, interval, 'yes' if p.identifiable else 'no',
            '' if not p.note else ' ({})'.format(p.note)))
    ident = calibration.identifiability
    lines.append('relative Jacobian: singular values {}, condition number {:.3g}'.format(
        ', '.join('{:.4g}'.format(s) for s in ident.singular_values), ident.condition_number))
    for i in range(len(ident.names)):
        for j in range(i + 1, len(ident.names)):
            lines.append('correlation {} / {}: {:+.3f}'.format(
                ident.names[i], ident.names[j], ident.correlation[i, j]))
    update = calibration.damping_update
    if update is not None:
        lines.append('damping range {:.4g} .. {:.4g} -> {:.4g} .. {:.4g} (posterior mean '
                     '{:.4f}, {:.0f} effective samples; reading shares {})'.format(
                         *update.prior_range, *update.posterior_range, update.posterior_mean,
                         update.effective_samples, ', '.join(
                             '{} {:.2f}'.format(k, v) for k, v in update.model_share.items())))
    lines.append('')
    lines.append('flank  order  mode  measured rpm  before rpm  shift %   after rpm  '
                 'shift %   damping meas / before / after')
    for item in calibration.comparisons:
        r = item.resonance
        lines.append('{:<6s} {:>5g} {:>5d} {:>13.1f} {:>11.1f} {:>+8.3f} {:>11.1f} {:>+8.3f}'
                     '   {:.4f} / {:.4f} / {:.4f}'.format(
                         r.flank, r.order, r.matched.mode_index + 1, r.speed_rpm,
                         _rpm(item.before), _known(item.shift_before_percent),
                         _rpm(item.after), _known(item.shift_after_percent),
                         r.damping_ratio, _zeta(item.before), _zeta(item.after)))
    path = calibration.path
    if path.resonances:
        lines.append('transfer path: housing mode {:.1f} Hz (95 %: {:.1f} .. {:.1f}), damping '
                     '{:.4f}, from {} peak(s); not used for the gear parameters'.format(
                         path.mode_hz, *path.mode_ci_hz, path.damping_ratio,
                         len(path.resonances)))
    return lines


def plot_calibration(calibration, png_path):
    """
    Write the before/after plot: the shift of each critical speed, and the dampings.

    Left: 100 (measured - predicted) / predicted per resonance against its measured speed,
    with the measurement's 95 % interval; right: model against measured modal damping.
    """
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    figure, (shifts, widths) = pyplot.subplots(1, 2, figsize=(11, 4.5))
    items = calibration.comparisons
    measured = [c.resonance.speed_rpm for c in items]
    half = [100.0 * (c.resonance.speed_ci_rpm[1] - c.resonance.speed_ci_rpm[0])
            / (2.0 * c.resonance.speed_rpm) for c in items]
    for label, shift, pick, marker in (
            ('before', lambda c: c.shift_before_percent, lambda c: c.before, 'o'),
            ('after', lambda c: c.shift_after_percent, lambda c: c.after, 's')):
        shifts.errorbar(measured, [_known(shift(c)) for c in items], yerr=half, fmt=marker,
                        label=label, capsize=3)
        widths.errorbar([c.resonance.damping_ratio for c in items],
                        [_zeta(pick(c)) for c in items], fmt=marker, label=label, capsize=3,
                        xerr=[[c.resonance.damping_ratio - c.resonance.damping_ci[0]
                               for c in items],
                              [c.resonance.damping_ci[1] - c.resonance.damping_ratio
                               for c in items]])
    for item in items:
        r = item.resonance
        shifts.annotate('{} {:g}'.format(r.flank, r.order), (r.speed_rpm,
                        _known(item.shift_before_percent)), textcoords='offset points',
                        xytext=(6, 4), fontsize=8)
    shifts.axhspan(-0.5, 0.5, color='0.85', label='+/- 0.5 %')
    shifts.axhline(0.0, color='k', lw=0.8)
    shifts.set_xlabel('measured critical speed [rpm]')
    shifts.set_ylabel('measured vs model critical speed [%]')
    shifts.set_title('critical speed shift, before and after calibration')
    lo = min(widths.get_xlim()[0], widths.get_ylim()[0])
    hi = max(widths.get_xlim()[1], widths.get_ylim()[1])
    widths.plot([lo, hi], [lo, hi], 'k:', lw=1, label='model = measured')
    widths.set_xlabel('measured half-power damping ratio [-]')
    widths.set_ylabel("model's modal damping ratio [-]")
    widths.set_title('damping of the matched modes')
    for axes in (shifts, widths):
        axes.legend(fontsize=8)
        axes.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(png_path, dpi=110)
    pyplot.close(figure)
    return png_path
