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
    if len(ident.names) == 2 and ident.correlation.shape == (2, 2):
        lines.append('correlation {} / {}: {:+.3f}'.format(
            ident.names[0], ident.names[1], ident.correlation[0, 1]))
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
    """Write predicted vs measured critical speeds and dampings, before and after."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    figure, (speeds, widths) = pyplot.subplots(1, 2, figsize=(11, 4.5))
    items = calibration.comparisons
    measured = [c.resonance.speed_rpm for c in items]
    error = [[c.resonance.speed_rpm - c.resonance.speed_ci_rpm[0] for c in items],
             [c.resonance.speed_ci_rpm[1] - c.resonance.speed_rpm for c in items]]
    for label, pick, marker in (('before', lambda c: c.before, 'o'),
                                ('after', lambda c: c.after, 's')):
        speeds.errorbar(measured, [_rpm(pick(c)) for c in items], xerr=error, fmt=marker,
                        label=label, capsize=3)
        widths.errorbar([c.resonance.damping_ratio for c in items],
                        [_zeta(pick(c)) for c in items], fmt=marker, label=label, capsize=3,
                        xerr=[[c.resonance.damping_ratio - c.resonance.damping_ci[0]
                               for c in items],
                              [c.resonance.damping_ci[1] - c.resonance.damping_ratio
                               for c in items]])
    for axes, title, unit in ((speeds, 'critical speed', 'rpm'),
                              (widths, 'modal damping ratio', '-')):
        lo, hi = axes.get_xlim()
        axes.plot([lo, hi], [lo, hi], 'k:', lw=1, label='predicted = measured')
        axes.set_xlabel('measured {} [{}]'.format(title, unit))
        axes.set_ylabel('model {} [{}]'.format(title, unit))
        axes.set_title(title)
        axes.legend()
        axes.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(png_path, dpi=110)
    pyplot.close(figure)
    return png_path
