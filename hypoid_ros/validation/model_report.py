"""
A gear engineer's report of a hypoid pair, as the ``report`` executable prints it.

Prints the geometry checks, static loads, natural frequencies with labels, critical
speeds, K_v at the article's speeds side by side with its table, contact-loss flags, the
K_v bounds P5/P50/P95 over the assumed ranges, the assumptions in use, and the model's K_v
beside ISO 10300-1 Methods B and C and AGMA 2003 (docs/rating.md); ``--plot DIR`` writes
K_v against speed (with its P5..P95 band) and a Campbell diagram.
Every number traces to docs/theory.md or docs/rating.md (section numbers in the headings).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
import os

from hypoid_ros.common.conventions import flank_of
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import modes as mds
from hypoid_ros.dynamics.analysis import RPM
import numpy as np

# The article's table: pinion speed (rpm) -> K_v.
ARTICLE_KV = ((1000.0, 1.05), (2000.0, 1.50), (5000.0, 2.20), (8000.0, 1.80),
              (10000.0, 1.30))
# The standards' K_v are tabulated at the article's speeds.
STANDARD_SPEEDS_RPM = tuple(rpm for rpm, _ in ARTICLE_KV)
# The model counts as above the standards' envelope only by more than this (K_v units):
# at standstill both are 1 and round-off must not read as an exceedance.
_ENVELOPE_MARGIN = 1e-3
# Modes whose mesh strain-energy share is below this are listed but not marked on plots.
_MARK_MESH_SHARE = 0.01
# Only the strongest harmonics are marked on the K_v plot (the higher ones crowd it).
_MARK_HARMONICS = 3


def _line(out, text=''):
    out.write(text + '\n')


def _heading(out, text):
    _line(out)
    _line(out, text)
    _line(out, '-' * len(text))


def _geometry_section(out, analysis):
    src = analysis.source_config
    check = analysis.ratio
    _heading(out, 'Geometry checks (theory 3.1, 3.2)')
    _line(out, 'hypoid ratio identity  z_g/z_p = {:.3f}   r_g cos b_g / (r_p cos b_p) = {:.3f}'
          '   mismatch {:+.1f} %  [{}]'.format(
              check.teeth_ratio, check.geometry_ratio, check.mismatch_percent,
              'ok' if check.consistent else 'WARNING: beyond {:.1f} %'.format(
                  check.tolerance_percent)))
    if check.choice == 'derive':
        _line(out, '  choice: derive -> pinion mean radius {:.3f} mm (data: {:.3f} mm)'.format(
            check.pinion_radius_from_identity_m * 1e3, src.pinion.mean_radius_m * 1e3))
    else:
        _line(out, '  choice: keep -> data used as given (pinion mean radius {:.3f} mm; the '
              'identity needs {:.3f} mm)'.format(src.pinion.mean_radius_m * 1e3,
                                                 check.pinion_radius_from_identity_m * 1e3))
        _line(out, '  consequence: output torque x speed ratio / input torque = {:.3f} '
              '(power is not conserved by the data)'.format(
                  check.geometry_ratio / check.teeth_ratio))
    g = analysis.model('drive').geometry
    _line(out, 'pitch-plane offset angle b_p - b_g = {:.2f} deg'.format(
        math.degrees(g.offset_angle_rad)))
    _line(out, 'gear pitch cone for a 90 deg shaft angle: {:.2f} deg (data {:.2f} deg)'
          ' [derived, used for the gear bearing frame]'.format(
              math.degrees(g.gear_pitch_cone_used_rad),
              math.degrees(src.gear.pitch_cone_angle_rad)))
    _line(out, 'axis offset implied by the construction: {:.1f} mm (data {:.1f} mm)'.format(
        g.implied_offset_m * 1e3, src.offset_m * 1e3))
    for name, m in (('pinion', src.pinion), ('gear', src.gear)):
        ok = m.root_cone_angle_rad <= m.pitch_cone_angle_rad <= m.face_cone_angle_rad
        _line(out, '{} cones root/pitch/face = {:.1f}/{:.1f}/{:.1f} deg [{}]'.format(
            name, math.degrees(m.root_cone_angle_rad), math.degrees(m.pitch_cone_angle_rad),
            math.degrees(m.face_cone_angle_rad),
            'ok' if ok else 'WARNING: pitch cone outside [root, face]; not used by the model'))


def _static_section(out, analysis, torque):
    _heading(out, 'Static loads at {:.1f} N m pinion torque (theory 3.4, 3.5, 4.7)'.format(
        torque))
    force = float(analysis.static_force(torque))
    _line(out, 'normal mesh force F_bar = |T| / (r_p cos a cos b_p) = {:.1f} N'.format(force))
    _line(out, '{:<7} {:<6} {:>12} {:>12} {:>12} {:>14} {:>14}'.format(
        'flank', 'member', 'F_t (N)', 'F_r (N)', 'F_a (N)', 'radial_b (N)', 'axial_b (N)'))
    for flank in geo.FLANKS:
        g = analysis.model(flank).geometry
        for member in ('pinion', 'gear'):
            parts = geo.member_forces(g, member, force)
            _line(out, '{:<7} {:<6} {:>12.1f} {:>12.1f} {:>12.1f} {:>14.1f} {:>14.1f}'.format(
                flank, member, parts.tooth_tangential, parts.tooth_radial, parts.tooth_axial,
                parts.bearing_radial, parts.bearing_axial))
    _line(out, '  F_t, F_r, F_a: article tooth-frame split (F_a signed: + away from apex);')
    _line(out, '  radial_b (+ separating), axial_b (+ away from apex): bearing frame.')
    lam_g = analysis.model('drive').geometry.gear_spin_radius_m
    out_torque = force * lam_g
    ratio = analysis.config.gear.teeth / analysis.config.pinion.teeth
    _line(out, 'output torque {:.1f} N m; power out / power in = {:.4f}'.format(
        out_torque, out_torque / (ratio * abs(torque))))


def _modes_section(out, analysis):
    modes = analysis.modes('drive')
    _heading(out, 'Natural frequencies, {} model, drive flank (theory 5.1, 5.2)'.format(
        analysis.dof_model))
    _line(out, '(rigid-body driveline rotation at 0 Hz excluded)')
    groups = list(modes.energy)
    _line(out, '{:>4} {:>10}  {:<36} {}'.format(
        'mode', 'f (Hz)', 'label', '  '.join('{:>8}'.format(g) for g in groups)))
    for r in range(modes.count):
        _line(out, '{:>4} {:>10.1f}  {:<36} {}'.format(
            r + 1, modes.frequencies_hz[r], modes.labels[r],
            '  '.join('{:>8.3f}'.format(modes.energy[g][r]) for g in groups)))
    _line(out, '(columns: strain-energy fraction per element group)')
    return modes


# Speeds (rpm) at which the report lists the speed-dependent modes.
_CAMPBELL_RPM = (0.0, 2500.0, 5000.0, 7500.0, 10000.0)
# Speed samples of the Campbell diagram.
_CAMPBELL_SAMPLES = 201


def _campbell_section(out, analysis, speed_max):
    speeds = [s for s in _CAMPBELL_RPM if s <= speed_max] or [0.0, speed_max]
    _heading(out, 'Speed-dependent modes with gyroscopic coupling, {} model (theory 5.4)'.format(
        analysis.dof_model))
    _line(out, '|s|/2pi (Hz) and the modal damping ratio zeta at pinion speeds (rpm); modes '
          'sorted by frequency at each speed')
    for flank in geo.FLANKS:
        table = mds.speed_dependent_modes(analysis.model(flank), np.array(speeds) * RPM)
        _line(out, '{} flank:'.format(flank))
        _line(out, '{:>4} '.format('mode') + ' '.join(
            '{:>17}'.format('{:.0f} rpm'.format(s)) for s in speeds) + '   shift')
        for r in range(table.frequencies_hz.shape[1]):
            f = table.frequencies_hz[:, r]
            _line(out, '{:>4} '.format(r + 1) + ' '.join(
                '{:>9.1f} ({:.4f})'.format(f[i], table.damping_ratios[i, r])
                for i in range(len(speeds))) + '  {:+6.1f} %'.format(100.0 * (f[-1] / f[0] - 1)))


def _critical_section(out, analysis, speed_max):
    orders = [int(h) for h in analysis.excitation.orders]
    _heading(out, 'Critical pinion speeds at the Campbell intersections f_r(n) = h z_p n / 60, '
             'rpm, 0..{:.0f} rpm (theory 5.4)'.format(speed_max))
    for flank in geo.FLANKS:
        items = analysis.critical_speeds((0.0, speed_max), flank=flank)
        by_cell = {(c.mode_index, c.harmonic): c for c in items}
        modes = sorted({c.mode_index for c in items})
        _line(out, '{} flank (mesh E and zeta of the mode at its h=1 crossing or the '
              'lowest order crossed):'.format(flank))
        _line(out, '{:>4} {:>8} {:>7}  '.format('mode', 'mesh E', 'zeta') + ' '.join(
            '{:>7}'.format('h=' + str(h)) for h in orders))
        for r in modes:
            first = next(by_cell[(r, h)] for h in orders if (r, h) in by_cell)
            cells = ['{:>7.0f}'.format(by_cell[(r, h)].speed_rpm) if (r, h) in by_cell
                     else '{:>7}'.format('-') for h in orders]
            _line(out, '{:>4} {:>8.4f} {:>7.4f}  '.format(
                r + 1, first.mesh_energy_fraction, first.damping_ratio) + ' '.join(cells))
    _line(out, "(mesh E: share of the mode's strain energy in the mesh; the mesh excites "
          'a mode in proportion to it. Half-power band of each critical: n (1 +/- zeta).)')


def _nearest_critical(items, rpm):
    if not items:
        return None
    return min(items, key=lambda c: abs(c.speed_rpm - rpm) / c.speed_rpm)


def _kv_section(out, analysis, torque, speed_max):
    _heading(out, 'Dynamic load factor at {:.1f} N m (theory 8)'.format(torque))
    rpm = np.array([s for s, _ in ARTICLE_KV])
    state = analysis.steady_state(rpm * RPM, [torque])
    marked = analysis.critical_speeds((0.0, speed_max), flank=flank_of(1.0, torque),
                                      min_mesh_energy_fraction=_MARK_MESH_SHARE)
    _line(out, '{:>7} {:>9} {:>9} {:>11} {:>11}  {:<7} {:<6}  {}'.format(
        'rpm', 'article', 'model', 'F_max (N)', 'F_min (N)', 'contact', 'light',
        'nearest critical (mesh E >= {:.0%})'.format(_MARK_MESH_SHARE)))
    for i, (speed, kv_article) in enumerate(ARTICLE_KV):
        near = _nearest_critical(marked, speed)
        text = ('mode {} h={} at {:.0f} rpm ({})'.format(
            near.mode_index + 1, near.harmonic, near.speed_rpm, near.mode_label)
            if near else '-')
        _line(out, '{:>7.0f} {:>9.2f} {:>9.3f} {:>11.1f} {:>11.1f}  {:<7} {:<6}  {}'.format(
            speed, kv_article, state.kv[i, 0], state.peak_force[i, 0],
            state.min_force[i, 0], 'LOST' if state.contact_loss[i, 0] else 'ok',
            'yes' if state.light_load[i, 0] else 'no', text))
    sweep = np.linspace(0.0, speed_max, 2001)
    kv = analysis.kv(sweep, torque)
    loss = analysis.steady_state(sweep * RPM, [torque]).contact_loss[:, 0]
    peaks = [j for j in range(1, len(sweep) - 1)
             if kv[j] >= kv[j - 1] and kv[j] > kv[j + 1] and kv[j] > 1.01]
    _line(out, 'sweep 0..{:.0f} rpm: max K_v {:.3f} at {:.0f} rpm; contact loss at {} of {} '
          'speeds'.format(speed_max, kv.max(), sweep[kv.argmax()], int(loss.sum()),
                          len(sweep)))
    for j in peaks:
        near = _nearest_critical(marked, sweep[j])
        _line(out, '  peak K_v {:.3f} at {:.0f} rpm{}'.format(
            kv[j], sweep[j], '' if near is None else ' <- mode {} h={} ({})'.format(
                near.mode_index + 1, near.harmonic, near.mode_label)))
    _line(out, "The article's excitation amplitudes are unknown: the model uses the "
          'assumed TE and stiffness series')
    _line(out, '(not tuned to the article); docs/theory.md section 10 explains the '
          'differences.')
    return sweep, kv, marked


def _bounds_section(out, analysis, torque):
    """Print K_v P5/P50/P95 over the assumed ranges beside the nominal (theory 14)."""
    from hypoid_ros.dynamics import uncertainty as unc
    ranges = analysis.config.uncertainty
    _heading(out, 'K_v bounds over the assumed ranges at {:.1f} N m (theory 14)'.format(torque))
    _line(out, 'damping ratio {:g}..{:g} (uniform), damping readings {} (equal weight), TE '
          'amplitude x {:g}..{:g} (log-uniform),'.format(
              *ranges.damping_ratio_range, '/'.join(ranges.damping_models),
              *ranges.te_scale_range))
    _line(out, 'TE phase against the stiffness variation 0..{:g} deg (uniform); {} Latin-'
          'hypercube samples, damping at {} levels'.format(
              math.degrees(ranges.te_phase_span_rad), unc.DEFAULT_SAMPLES,
              unc.DEFAULT_DAMPING_LEVELS))
    rpm = np.array(STANDARD_SPEEDS_RPM)
    nominal, bounds = unc.kv_bounds(analysis, rpm * RPM, torque)
    _line(out, '{:>7} {:>9} {:>9} {:>9} {:>9}'.format('rpm', 'nominal', 'P5', 'P50', 'P95'))
    for i, speed in enumerate(rpm):
        _line(out, '{:>7.0f} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f}'.format(
            speed, nominal[i], *bounds[:, i]))
    _line(out, '(linear model: where a sample loses contact its bound is the linear one; the '
          'surface flags such nodes)')


def _envelope_bands(sweep, kv, envelope):
    """Yield (start, stop) index ranges where the model's K_v exceeds the envelope."""
    above = np.asarray(kv) > np.asarray(envelope) + _ENVELOPE_MARGIN
    j = 0
    while j < len(above):
        if above[j]:
            start = j
            while j < len(above) and above[j]:
                j += 1
            yield start, j
        j += 1


def _standards_section(out, analysis, rating_data, torque, sweep, kv, marked):
    """Print the model's K_v beside ISO 10300-1 B and C and AGMA 2003 (docs/rating.md 11)."""
    from hypoid_ros.rating import speed_curves
    _heading(out, 'K_v beside ISO 10300-1 and AGMA 2003 at {:.1f} N m (docs/rating.md '
             'section 11)'.format(torque))
    _line(out, 'rating data: {}'.format(rating_data.source))
    for name, rpm in speed_curves.resonance_speeds_rpm(rating_data, torque).items():
        _line(out, '  {} resonance speed n_E1 = {:.0f} rpm'.format(name, rpm))
    speeds = np.array(STANDARD_SPEEDS_RPM)
    at = speed_curves.kv_over_speed(rating_data, speeds, torque)
    model = analysis.kv(speeds, torque)
    names = list(at)
    _line(out, '{:>7} {:>9} '.format('rpm', 'model') + ' '.join(
        '{:>16}'.format(n) for n in names))
    for i, speed in enumerate(speeds):
        _line(out, '{:>7.0f} {:>9.3f} '.format(speed, model[i]) + ' '.join(
            '{:>16.3f}'.format(at[n][i]) for n in names))
    curves = speed_curves.kv_over_speed(rating_data, sweep, torque)
    envelope = np.max(np.vstack(list(curves.values())), axis=0)
    bands = list(_envelope_bands(sweep, kv, envelope))
    if not bands:
        _line(out, 'the model stays within the envelope of the standards over 0..{:.0f} '
              'rpm'.format(sweep[-1]))
    for start, stop in bands:
        peak = start + int(np.argmax(kv[start:stop]))
        near = _nearest_critical(marked, sweep[peak])
        _line(out, 'model above the envelope of the standards at {:.0f}..{:.0f} rpm: K_v {:.3f}'
              ' against {:.3f} at {:.0f} rpm{}'.format(
                  sweep[start], sweep[stop - 1], kv[peak], envelope[peak], sweep[peak],
                  '' if near is None else ' <- mode {} h={} at {:.0f} rpm ({})'.format(
                      near.mode_index + 1, near.harmonic, near.speed_rpm, near.mode_label)))
    return curves


def _assumption_section(out, analysis):
    _heading(out, 'Assumptions in use (not given by the article; theory 11)')
    for item in analysis.source_config.assumptions:
        _line(out, '  {} = {}{}'.format(item.field, item.value,
                                        ' ' + item.unit if item.unit not in ('', '1') else ''))
    _line(out, '  pitch diameters read as mean pitch diameters (ratio identity 5.51)')
    _line(out, '  gear pitch cone derived for a 90 deg shaft angle (see geometry checks)')
    _line(out, '  model: {}, damping: {}, ratio identity: {}'.format(
        analysis.dof_model, analysis.damping_model, analysis.ratio.choice))


def write_report(out, analysis, torque, speed_max, rating_data=None):
    """
    Write the whole report for ``analysis`` to the text stream ``out``.

    With ``rating_data`` (:class:`hypoid_ros.rating.data.RatingData`) the model's K_v is
    set beside the standards' (returned as the last item: {curve name: K_v over the sweep},
    else None).
    """
    _line(out, 'Hypoid gear pair dynamic load report')
    _line(out, 'source: {}'.format(analysis.source_config.source))
    _geometry_section(out, analysis)
    _static_section(out, analysis, torque)
    modes = _modes_section(out, analysis)
    _campbell_section(out, analysis, speed_max)
    _critical_section(out, analysis, speed_max)
    sweep, kv, marked = _kv_section(out, analysis, torque, speed_max)
    _bounds_section(out, analysis, torque)
    standards = None
    if rating_data is not None:
        standards = _standards_section(out, analysis, rating_data, torque, sweep, kv, marked)
    _assumption_section(out, analysis)
    return modes, sweep, kv, marked, standards


def write_plots(directory, analysis, modes, sweep, kv, marked, standards, speed_max, torque):
    from hypoid_ros.dynamics import plots
    from hypoid_ros.dynamics import uncertainty as unc
    os.makedirs(directory, exist_ok=True)
    marked = [c for c in marked if c.harmonic <= _MARK_HARMONICS]
    _, bounds = unc.kv_bounds(analysis, sweep * RPM, torque)
    kv_path = plots.plot_kv(
        os.path.join(directory, 'kv_vs_speed.png'), sweep, kv, marked,
        article=([s for s, _ in ARTICLE_KV], [k for _, k in ARTICLE_KV]),
        standards=standards, band=(bounds[0], bounds[2]))
    campbell = write_campbell(os.path.join(directory, 'campbell.png'), analysis, speed_max)
    return kv_path, campbell


def write_campbell(path, analysis, speed_max):
    """Campbell diagram of both flanks with every intersection marked (theory 5.4)."""
    from hypoid_ros.dynamics import plots
    speeds = np.linspace(0.0, speed_max, _CAMPBELL_SAMPLES) * RPM
    campbell = {flank: mds.speed_dependent_modes(analysis.model(flank), speeds)
                for flank in geo.FLANKS}
    critical = analysis.critical_speeds((0.0, speed_max), flank=geo.FLANKS)
    return plots.plot_campbell(path, campbell, analysis.pinion_teeth,
                               [int(h) for h in analysis.excitation.orders], critical,
                               _MARK_MESH_SHARE)
