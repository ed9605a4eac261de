"""
The surface against direct solves at random points, the separating regime included.

docs/theory.md section 12.4. Points: both flanks over the whole speed range, a share of
them inside the separating regime (below the separation torque of their own speed) and a
share within 1 N*m of the separation boundary, on either side. The references:

- status (contact or separating): the separation torque of the contact solution at the
  point's own speed (theory 13.8, exact per speed: the harmonic balance's own boundary);
- forces where contact holds: the contact solution at the point (equal to the harmonic
  balance in contact to round-off, validation case ``contact_hb``), and up to
  BESIDE_CONTACT times T_sep also a stable separating orbit beside it where the paths of
  :func:`branch_ends` reach one (:func:`beside_contact`: the upper branch of a jump region
  reaches above T_sep); the surface must give the larger;
- forces where the teeth separate: the upper steady motion at the point (theory 12.4,
  13.9), the largest F_max of the motions found: the motion started on the harmonic
  balance's upper (larger force) branch - the largest F_max of the solutions from the
  contact start, at the ends of sweeps in speed (theory 13.4) and of a continuation up in
  torque (:func:`branch_ends`) - which is that orbit where the march started 2 % off it
  stays on it within the tolerance (a stable orbit) and the marched statistics where it
  leaves it (an unstable one); the motion marched from the contact start (rattle where no
  orbit attracts it); the motion marched from rest (the start-up); and the motions marched
  from the last settled states of the paths whose end did not settle (the motion a ramp
  of speed or load brings to the point). All
  marches with the surface's own march settings; where two steady motions differ by more
  than the tolerance the point is on a two-motion region (counted). Where the surface lies
  above all of them by more than the tolerance, the motion a load ramp brings the gear to
  (the independent integrator from rest up to the point's torque, :func:`_with_load_ramps`)
  joins them: a larger motion the paths miss, or none, and the surface is over. The literal check
  against the harmonic balance's orbit alone is counted beside it (``against_orbit``):
  where the orbit is unstable, or a rattle of larger force coexists with it, the orbit is
  not the motion the surface must give.

The tolerance of F_max and F_min is max(fraction x F_max, force) of the direct F_max. A
sample the surface reports undefined counts as a failure: it gives no forces to judge.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.dynamics import fold_continuation, impact_timedomain as itd, nonlinear as nl
from hypoid_ros.surface import levels, nonlinear_nodes as nln
from hypoid_ros.validation.surface_accuracy import direct
import numpy as np

FLANK_SIGN = {'drive': 1.0, 'coast': -1.0}
# The tolerance of the check: 0.5 % of the direct F_max, or 22 N, whichever is larger.
TOLERANCE_FRACTION = 0.005
TOLERANCE_N = 22.0
# Half-width of the band around the separation boundary (N*m).
BOUNDARY_BAND_N_M = 1.0
# The surface interpolates T_sep linearly between speed nodes: at seven points inside every
# speed cell of the bundled surface the error is at most 0.015 N*m (drive). A status
# differing within it from the exact one is that interpolation, not a wrong boundary.
T_SEP_INTERPOLATION_N_M = 0.015
# The step of the reference's sweeps in speed (fraction of the point's speed).
SWEEP_STEP = 0.005
# The load ramp of _with_load_ramps: fractions of the point's torque, mesh periods at
# each, and the last periods the statistics take.
LOAD_RAMP = np.linspace(0.5, 1.0, 6)
RAMP_PERIODS, RAMP_WINDOW = 40, 20
# Whether a statistic is defined to the tolerance: a reference that is a marched statistic
# (or a load ramp's) is marched again at this fraction of its speed either side (4 rpm at
# 8000 rpm, well inside any speed sensor's error) and over a window this many times as long.
RESOLVE_SPEED = 5e-4
RESOLVE_WINDOWS = 4
# Contact points up to this multiple of their T_sep are searched for a separating orbit
# beside contact: the upper branch of a jump region reaches above T_sep (drive, 6212 rpm:
# its fold at 1.157 T_sep, found by a continuation through the folds; 6917 rpm, 1.08 T_sep:
# a stable orbit of 1405 N against the contact solution's 840 N). From 1.3 to 2.5 T_sep no
# point of the 2,000 has one.
BESIDE_CONTACT = 1.3
# The continuation through the folds at a point's speed (fold_orbits): at most this many
# steps.
FOLD_STEPS = 6000


@dataclass(frozen=True)
class PointSet:
    """Random points: flank names, speeds (rad/s, > 0), torque magnitudes (N*m), class."""

    flanks: np.ndarray
    speeds_rad_s: np.ndarray
    torques_n_m: np.ndarray
    # 'any' (uniform over the range), 'separating' (below T_sep), 'boundary' (|T - T_sep|
    # within the band).
    kinds: np.ndarray


# What is told of each point over the tolerance (SeparatingAccuracy.misses): where, the
# surface's and the reference's forces, the error in tolerances, what the reference is
# (orbit, marched, load ramp; beside contact where contact holds with a stable orbit
# beside it), whether the surface flags two motions, and for a statistic whether it is
# defined to the tolerance ('' defined, 'moved' or 'apart' as _unresolved says).
MISS_FIELDS = ('flank', 'speed_rpm', 'torque_n_m', 's', 'kind', 'surface_force_max_n',
               'surface_force_min_n', 'reference_force_max_n', 'reference_force_min_n',
               'ratio', 'reference', 'flagged', 'undefined_statistic')


@dataclass(frozen=True)
class SeparatingAccuracy:
    """Outcome per class of point and the worst case (errors in units of the tolerance)."""

    points: dict
    status_disagreements: int
    # The largest |T - T_sep| (N*m, T_sep exact at the point's speed) among them: the
    # surface interpolates T_sep linearly between its speed nodes.
    status_margin_n_m: float
    undefined: dict
    failures: dict
    unconverged_references: int
    # Separating points whose upper steady motion is marched statistics (no stable orbit,
    # or a larger motion than it), how many of them exceed the tolerance, and their median
    # error / tolerance.
    marched: int
    marched_failures: int
    marched_median_ratio: float
    # Separating points with a converged orbit: how many of those orbits are unstable (the
    # march started on it leaves it), at how many points two steady motions differ, and per
    # class how many exceed the tolerance against the orbit alone.
    orbits: int
    unstable_orbits: int
    two_motions: int
    against_orbit: dict
    # Separating points the surface flags as on two steady motions, how many of the
    # reference's two-motion points are among them, and how many flagged points exceed the
    # tolerance.
    flagged: int
    two_flagged: int
    flagged_failures: int
    # Points over the tolerance whose error is within the scatter of their marched reference
    # (its F_max from one window to the next: a 100-period peak of rattle is a statistic).
    within_scatter: int
    worst_ratio: float
    worst: str
    # Points where contact holds and the surface gives its contact values, and how many of
    # them exceed the tolerance against the contact solution (none: exact by construction).
    contact_points: int
    contact_failures: int
    # Separating points whose forces were judged (False: status and undefined only).
    separating_judged: bool
    # Separating points whose reference is the motion of a load ramp (_with_load_ramps).
    ramped: int = 0
    # Points over the tolerance where the surface's peak force lies above the reference's:
    # a motion the surface holds and no reference path reached (or none), against a larger
    # motion it misses where below.
    above_reference: int = 0
    # Points over the tolerance whose reference is a statistic (marched, or a load ramp's),
    # and how many of those statistics are not defined to the tolerance: F_max moves by
    # more at RESOLVE_SPEED of the speed either side or over RESOLVE_WINDOWS windows.
    statistic_failures: int = 0
    unresolved: int = 0
    # Points where contact holds with a stable separating orbit beside contact
    # (beside_contact), and how many of them exceed the tolerance against that orbit.
    beside_contact: int = 0
    beside_failures: int = 0
    # Points whose upper orbit only the continuation through the folds reached (the paths of
    # branch_ends end below it by more than the tolerance), beside contact included.
    from_folds: int = 0
    # Points where contact holds and the surface gives the upper orbit of a jump region
    # beside it (flagged, theory 12.4), and how many of them exceed the tolerance against
    # the larger motion found there (that orbit, or the contact solution where none).
    upper_given: int = 0
    upper_given_failures: int = 0
    # Of those, the points where no force lies within the tolerance of every take of the
    # statistic: no value, from a surface or any other function, meets them.
    no_value: int = 0
    # Every point over the tolerance: a dict of MISS_FIELDS each.
    misses: tuple = ()

    def summary(self):
        """Return a few lines for a benchmark or a report."""
        lines = ['{:10} points {:5d}  undefined {:5d}  over tolerance {:5d}'.format(
            kind, self.points[kind], self.undefined[kind], self.failures[kind])
            for kind in self.points]
        lines.append('contact holds at {} points where the surface gives contact, {} over '
                     'tolerance; separating forces {}'.format(
                         self.contact_points, self.contact_failures,
                         'judged' if self.separating_judged else 'not judged'))
        lines.append('contact holds where the surface gives the upper orbit beside it at {} '
                     'points, {} of them over the tolerance against the larger motion found'
                     .format(self.upper_given, self.upper_given_failures))
        lines.append('status disagreements {} (within {:.2g} N*m of the boundary); '
                     'references unconverged {}'.format(
                         self.status_disagreements, self.status_margin_n_m,
                         self.unconverged_references))
        lines.append('upper steady motion marched (no stable orbit, or one below it) at {} '
                     'points: {} over tolerance, median |error| / tolerance {:.3g}'.format(
                         self.marched, self.marched_failures, self.marched_median_ratio))
        lines.append('orbits of the harmonic balance {}, unstable {}; two steady motions at {} '
                     'points; over tolerance against the orbit alone: {}'.format(
                         self.orbits, self.unstable_orbits, self.two_motions, ', '.join(
                             '{} {}'.format(kind, count)
                             for kind, count in self.against_orbit.items())))
        lines.append('flagged two motions by the surface at {} points ({} of the {} with two '
                     'steady motions), {} of them over tolerance'.format(
                         self.flagged, self.two_flagged, self.two_motions,
                         self.flagged_failures))
        lines.append('over tolerance but within the scatter of the marched statistic (window '
                     'to window): {}'.format(self.within_scatter))
        lines.append('the motion of a load ramp above every other one found (the surface '
                     'above them): {} points'.format(self.ramped))
        lines.append('over tolerance against a statistic (marched or load ramp): {}, of which '
                     'not defined to the tolerance: {} (F_max moves by more at +-{:g} of the '
                     'speed or over {} windows), {} of them with no force within the tolerance '
                     'of every take'.format(
                         self.statistic_failures, self.unresolved, RESOLVE_SPEED,
                         RESOLVE_WINDOWS, self.no_value))
        lines.append('contact holds with a stable separating orbit beside it (up to {:g} T_sep) '
                     'at {} points, {} of them over the tolerance against that orbit'.format(
                         BESIDE_CONTACT, self.beside_contact, self.beside_failures))
        lines.append('upper orbit reached only by the continuation through the folds (the '
                     'paths in speed and torque end below it): {} points'.format(
                         self.from_folds))
        lines.append('over tolerance with the surface above its reference: {} (below it: {})'
                     .format(self.above_reference,
                             sum(self.failures.values()) - self.above_reference))
        lines.append('worst |error| / tolerance {:.3g}: {}'.format(self.worst_ratio, self.worst))
        return lines


def tolerance_n(f_max, fraction=TOLERANCE_FRACTION, force_n=TOLERANCE_N):
    """Return the check's tolerance (N): the surface's rule (levels.tolerance_n), its values."""
    return levels.tolerance_n(f_max, fraction, force_n)


def exact_separation_torque(analysis, flank, speeds_rad_s):
    """Return T_sep (N*m) of the contact solution at each speed (theory 12.4, 13.8)."""
    per_torque = float(analysis.static_force(1.0))
    return nln.separation_torque(analysis.contact_harmonics(speeds_rad_s, flank), per_torque)


def random_points(surface, analysis, rng, count=2000, separating=500, boundary=200):
    """
    Draw ``count`` points: ``separating`` below T_sep, ``boundary`` within 1 N*m of it.

    Flanks alternate; speeds uniform over the surface's range (the separating ones where
    T_sep exceeds 0.1 N*m, so that the regime has room); the rest uniform in torque up to
    the flank's maximum.
    """
    speed_max = surface.speed_range_rad_s[1]
    flanks = np.where(np.arange(count) % 2 == 0, 'drive', 'coast')
    speeds = rng.uniform(0.0, speed_max, count)
    kinds = np.full(count, 'any', dtype=object)
    kinds[:separating] = 'separating'
    kinds[separating:separating + boundary] = 'boundary'
    torques = np.empty(count)
    for flank in ('drive', 'coast'):
        rows = flanks == flank
        t_max = surface.tables[flank].torques_n_m[-1]
        t_sep = exact_separation_torque(analysis, flank, speeds[rows])
        for _ in range(20):
            # Redraw the separating speeds where the regime is too thin to sample.
            thin = (kinds[rows] == 'separating') & (t_sep < 0.1)
            if not thin.any():
                break
            redraw = np.flatnonzero(rows)[thin]
            speeds[redraw] = rng.uniform(0.0, speed_max, redraw.size)
            t_sep = exact_separation_torque(analysis, flank, speeds[rows])
        kind = kinds[rows]
        value = rng.uniform(0.0, t_max, rows.sum())
        value = np.where(kind == 'separating', rng.uniform(0.0, 1.0, rows.sum()) * t_sep, value)
        below = np.minimum(BOUNDARY_BAND_N_M, t_sep)
        near = t_sep + rng.uniform(-1.0, 1.0, rows.sum()) * np.where(
            rng.uniform(size=rows.sum()) < 0.5, below, BOUNDARY_BAND_N_M)
        # Where T_sep is below the band a draw under zero torque is reflected: a torque of
        # the other sign is the other flank's (still within the band of T_sep).
        torques[rows] = np.where(kind == 'boundary', np.abs(near), value)
    return PointSet(flanks=flanks, speeds_rad_s=speeds, torques_n_m=torques, kinds=kinds)


def branch_ends(balance, speed, static):
    """
    Return the ends of the paths to a point: [(solution, last settled coefficients)].

    The paths: the solve from the contact start; sweeps in speed, up from 0.97 and down from
    1.03 and 1.06 times the speed (the sweep down stays on the separating branch where two
    solutions coexist, theory 13.4); and a continuation in torque up from 0.7 times the
    torque (below the jump region's fold only the separating branch is left). Each step
    starts from the last solution that settled (near the jump Newton now and then stops
    short of the residual at one step and settles at the next); a path whose end does not
    settle gives the last state that did (None if none did): the motion a ramp of speed or
    load along it would bring to the point.
    """
    paths = [[(speed, static)]]
    for span in (0.97, 1.03, 1.06):
        paths.append([(w, static) for w in speed * np.linspace(span, 1.0, 1 + int(round(
            abs(span - 1.0) / SWEEP_STEP)))])
    paths.append([(speed, f) for f in static * np.linspace(0.7, 1.0, 13)])
    return [_continued(balance, path) for path in paths]


def upper_branch(balance, speed, static):
    """Return the converged end of :func:`branch_ends` with the largest F_max (else the first)."""
    return _largest_settled(branch_ends(balance, speed, static))


def _largest_settled(ends):
    """Return the settled solution of ``ends`` (:func:`branch_ends`) of largest F_max."""
    good = [end for end, _ in ends if end.converged]
    return max(good, key=lambda s: s.force_max_n) if good else ends[0][0]


def _continued(balance, path):
    """Return the harmonic balance at the last of ``path`` [(speed, F_bar)] and its start."""
    start = None
    for speed, static in path:
        solution = balance.solve(speed, static, start=start)
        if solution.converged:
            start = solution.coefficients
    return solution, start


def separating_accuracy(surface, analysis, points, fraction=TOLERANCE_FRACTION,
                        force_n=TOLERANCE_N, separating_forces=True):
    """
    Compare ``surface`` with the direct solves at ``points`` (a :class:`PointSet`).

    ``separating_forces`` False leaves out the harmonic balance of separating points (the
    costly part): their status and definedness are still judged.
    """
    kinds = ('any', 'separating', 'boundary')
    counts = {k: int((points.kinds == k).sum()) for k in kinds}
    undefined = dict.fromkeys(kinds, 0)
    failures = dict.fromkeys(kinds, 0)
    against_orbit = dict.fromkeys(kinds, 0)
    orbits, unstable, two_motions = 0, 0, 0
    flagged, two_flagged, flagged_failures = 0, 0, 0
    disagreements, unconverged, contact_points, contact_failures = 0, 0, 0, 0
    margin = 0.0
    worst_ratio, worst = 0.0, 'none'
    marched_ratios, marched_failures, within_scatter, ramped = [], 0, 0, 0
    above_reference, statistic_failures, unresolved, no_value = 0, 0, 0, 0
    beside_count, beside_failures, from_folds, upper_given, upper_given_failures = 0, 0, 0, 0, 0
    misses = []
    per_torque = float(analysis.static_force(1.0))
    options = surface.metadata.get('options', {})
    for flank in ('drive', 'coast'):
        rows = np.flatnonzero(points.flanks == flank)
        speeds = points.speeds_rad_s[rows]
        torques = points.torques_n_m[rows]
        sample = surface.query_arrays(speeds, FLANK_SIGN[flank] * torques, nearest=False,
                                      bounds=False)
        # The contact solution's extremes and separation force at each point.
        _, contact_max, contact_min, f_sep = direct(analysis, speeds,
                                                    FLANK_SIGN[flank] * torques)
        t_sep = f_sep / per_torque
        apart = torques < t_sep
        # light_load: below the separation torque (zero torque included, theory 13.7).
        differ = sample.light_load != apart
        disagreements += int(differ.sum())
        if differ.any():
            margin = max(margin, float(np.abs(torques - t_sep)[differ].max()))
        static = per_torque * torques
        balance = nln.balance_of(analysis, flank)
        references, uppers, ramps, near = {}, {}, {}, []
        for k, row in enumerate(rows):
            kind = points.kinds[row]
            if sample.validity[k] == nln.VALID_UNDEFINED:
                undefined[kind] += 1
                failures[kind] += 1
                continue
            if apart[k] and not separating_forces:
                continue
            if apart[k]:
                ends = branch_ends(balance, speeds[k], static[k])
                folded = fold_orbits(analysis, flank, speeds[k], static[k])
                uppers[k] = _largest_settled(ends + [(orbit, None) for orbit in folded])
                from_folds += int(bool(folded) and _largest_settled(ends).force_max_n < (
                    uppers[k].force_max_n - tolerance_n(uppers[k].force_max_n, fraction,
                                                        force_n)))
                ramps[k] = [x for end, x in ends if not end.converged and x is not None]
            else:
                references[k] = (float(contact_max[k]), float(contact_min[k]), None)
                if separating_forces and torques[k] < BESIDE_CONTACT * t_sep[k]:
                    near.append(k)
        beside = beside_contact(analysis, balance, options, speeds, static, contact_max,
                                near, fraction, force_n)
        from_folds += sum(int(how == 'folds') for _, how in beside.values())
        beside = {k: orbit for k, (orbit, _) in beside.items()}
        beside_count += len(beside)
        motions = upper_motion(analysis, balance, options, speeds, static, uppers, fraction,
                               force_n, ramps)
        for k, (reference, orbit, is_stable, two) in motions.items():
            references[k] = reference
            two_motions += int(two)
            two_flagged += int(two and sample.two_motions[k])
            if orbit is None:
                continue
            orbits += 1
            unstable += int(not is_stable)
            against_orbit[points.kinds[rows[k]]] += int(
                _error(sample, k, *orbit) > tolerance_n(orbit[0], fraction, force_n))
        ramped += _with_load_ramps(analysis, flank, sample, speeds, static, apart,
                                   references, fraction, force_n)
        over, statistics, missed = {}, {}, {}
        for k, reference in references.items():
            kind = points.kinds[rows[k]]
            if reference is None:
                unconverged += 1
                continue
            f_max, f_min, start = reference
            marched = start is not None
            ramp = _is_ramp(reference)
            given = not apart[k] and sample.two_motions[k]
            if given and not separating_forces:
                continue  # an upper orbit, judged with the separating forces
            error = _error(sample, k, f_max, f_min)
            ratio = error / tolerance_n(f_max, fraction, force_n)
            flagged += int(sample.two_motions[k] and apart[k])
            if not apart[k] and not given:
                contact_points += 1
                contact_failures += int(ratio > 1.0)
            if k in beside:
                # The larger motion is the one to give (contact values exact by construction).
                f_max, f_min = beside[k]
                error = _error(sample, k, f_max, f_min)
                ratio = error / tolerance_n(f_max, fraction, force_n)
                beside_failures += int(ratio > 1.0)
            if given and separating_forces:
                upper_given += 1
                upper_given_failures += int(ratio > 1.0)
            if ratio > 1.0:
                missed[k] = {
                    'flank': flank, 'speed_rpm': speeds[k] / RPM, 'torque_n_m': torques[k],
                    's': torques[k] / t_sep[k], 'kind': kind,
                    'surface_force_max_n': sample.peak_force_n[k],
                    'surface_force_min_n': sample.min_force_n[k],
                    'reference_force_max_n': f_max, 'reference_force_min_n': f_min,
                    'ratio': ratio, 'flagged': bool(sample.two_motions[k]),
                    'reference': 'beside contact' if k in beside else 'load ramp' if ramp
                    else 'marched' if marched else 'orbit' if apart[k] else 'contact',
                    'undefined_statistic': ''}
                failures[kind] += 1
                flagged_failures += int(sample.two_motions[k] and apart[k])
                above_reference += int(sample.peak_force_n[k] > max(f_max, -f_min))
                if marched and not ramp:
                    over[k] = error
                if marched:
                    statistics[k] = reference
            if marched:
                marched_ratios.append(ratio)
                marched_failures += int(ratio > 1.0)
            if ratio > worst_ratio:
                worst_ratio = ratio
                worst = ('{} {:.1f} rpm {:.3f} N*m ({}): surface F_max {:.1f} F_min {:.1f}, '
                         'direct {:.1f} / {:.1f} N{}'.format(
                             flank, speeds[k] / RPM, torques[k], kind,
                             sample.peak_force_n[k], sample.min_force_n[k], f_max, f_min,
                             ' (load ramp)' if ramp else ' (marched)' if marched else ''))
        later = _remarched(analysis, flank, options, speeds, static,
                           {k: references[k] for k in over}, later=True)
        within_scatter += sum(int(error <= abs(later[k] - references[k][0]))
                              for k, error in over.items() if k in later)
        statistic_failures += len(statistics)
        undefined_statistics = _unresolved(analysis, flank, options, speeds, static,
                                           statistics, fraction, force_n)
        unresolved += len(undefined_statistics)
        no_value += sum(how == 'apart' for how in undefined_statistics.values())
        for k, miss in missed.items():
            miss['undefined_statistic'] = undefined_statistics.get(k, '')
            misses.append(miss)
    return SeparatingAccuracy(points=counts, status_disagreements=disagreements,
                              status_margin_n_m=margin,
                              undefined=undefined, failures=failures,
                              unconverged_references=unconverged, worst_ratio=worst_ratio,
                              marched=len(marched_ratios), marched_failures=marched_failures,
                              marched_median_ratio=float(np.median(marched_ratios))
                              if marched_ratios else 0.0,
                              orbits=orbits, unstable_orbits=unstable,
                              within_scatter=within_scatter,
                              two_motions=two_motions, against_orbit=against_orbit,
                              flagged=flagged, two_flagged=two_flagged,
                              flagged_failures=flagged_failures,
                              worst=worst, contact_points=contact_points,
                              contact_failures=contact_failures,
                              separating_judged=bool(separating_forces), ramped=ramped,
                              above_reference=above_reference,
                              statistic_failures=statistic_failures, unresolved=unresolved,
                              no_value=no_value, beside_contact=beside_count,
                              beside_failures=beside_failures, from_folds=from_folds,
                              upper_given=upper_given,
                              upper_given_failures=upper_given_failures,
                              misses=tuple(misses))


def fold_orbits(analysis, flank, speed, static):
    """
    Return the orbits at (``speed``, F_bar ``static``) on the branch connected to contact.

    The continuation through the folds at the point's speed from contact at its T_sep
    (:mod:`dynamics.fold_continuation`), solved with the exact law where it crosses the
    point's s = T / T_sep; none where it does not reach there (below s = 0.05, or the
    contact solution not settling on the smoothed law).
    """
    t_sep = exact_separation_torque(analysis, flank, np.array([speed]))[0]
    if t_sep <= 0.0:
        return []
    balance = nln.balance_of(analysis, flank)
    try:
        path = fold_continuation.continued(balance, speed, float(analysis.static_force(t_sep)),
                                           smoothing_m=fold_continuation.COARSE_SMOOTHING_M,
                                           max_steps=FOLD_STEPS)
    except RuntimeError:
        return []
    return fold_continuation.solutions_at(balance, path, static / path.separation_force_n)


def beside_contact(analysis, balance, options, speeds, static, contact_max, which, fraction,
                   force_n):
    """
    Return {k: ((F_max, F_min), how)} of the stable separating orbits beside contact.

    At the points ``which`` where contact holds (``contact_max`` the contact solution's F_max
    there): the largest settled orbit that separates, of the ends of :func:`branch_ends`
    and of :func:`fold_orbits`, where it lies above the contact F_max by more than the
    tolerance and a march started 2 % off it stays within the tolerance of it (without
    march settings: every such orbit); a steady motion beside the contact solution, the
    larger of the two. ``how``: 'folds' where only the continuation reached it, else 'paths'.
    """
    found = {}
    for k in which:
        ends = [end for end, _ in branch_ends(balance, speeds[k], static[k])
                if end.converged and end.separation_fraction > 0.0]
        folded = [orbit for orbit in fold_orbits(analysis, balance.model.flank, speeds[k],
                                                 static[k]) if orbit.separation_fraction > 0.0]
        if ends or folded:
            upper = max(ends + folded, key=lambda end: end.force_max_n)
            margin = tolerance_n(upper.force_max_n, fraction, force_n)
            if upper.force_max_n - contact_max[k] > margin:
                how = 'paths' if ends and max(e.force_max_n for e in ends) > \
                    upper.force_max_n - margin else 'folds'
                found[k] = (float(upper.force_max_n), float(upper.force_min_n),
                            upper.coefficients, how)
    if not found or not options.get('separating_march_periods', 0):
        return {k: (orbit[:2], orbit[3]) for k, orbit in found.items()}
    which = sorted(found)
    harmonics = nln.perturbed(balance.remainder_harmonics(
        speeds[which], static[which], np.array([found[k][2] for k in which])))
    left = _marched(analysis, balance.model.flank, options, speeds, static, which, harmonics)
    return {k: (found[k][:2], found[k][3]) for k in which if k in left and _within(
        left[k], found[k], tolerance_n(found[k][0], fraction, force_n))}


def _with_load_ramps(analysis, flank, sample, speeds, static, apart, references, fraction,
                     force_n):
    """
    Add the motion of a load ramp where the surface lies above every motion found.

    At a separating point whose sample exceeds its reference by more than the tolerance,
    the independent integrator of theory 13.5 is run from rest through LOAD_RAMP of the
    point's torque (half of it up in tenths, RAMP_PERIODS mesh periods at each): where that
    motion lies above the reference by more than the tolerance it is a larger steady motion
    the paths of :func:`branch_ends` miss (coast, 9731 rpm, 0.9 T_sep: 2189 N, the teeth
    apart 2/3 of the cycle, the other motions 909 N; from 0.7 of the torque the ramp ends
    on those) and becomes the reference, (F_max, F_min, 'ramp').
    Where the integrator's contact changes run away in a period (chatter) there is none.
    Returns the points whose reference it became.
    """
    oscillator = _oscillator(analysis, flank)
    count = 0
    for k, reference in references.items():
        if reference is None or not apart[k] or sample.peak_force_n[k] - reference[0] <= \
                tolerance_n(reference[0], fraction, force_n):
            continue
        ramp = _load_ramp(oscillator, speeds[k], static[k])
        if ramp is not None and ramp.force_max_n - reference[0] > tolerance_n(
                reference[0], fraction, force_n):
            references[k] = (ramp.force_max_n, ramp.force_min_n, 'ramp')
            count += 1
    return count


def _error(sample, k, f_max, f_min):
    """Return the larger error (N) of the peak force max |F| and of F_min of sample ``k``."""
    return max(abs(sample.peak_force_n[k] - max(f_max, -f_min)),
               abs(sample.min_force_n[k] - f_min))


def upper_motion(analysis, balance, options, speeds, static, uppers,
                 fraction=TOLERANCE_FRACTION, force_n=TOLERANCE_N, ramps=None):
    """
    Return the upper steady motion at separating points (see the module's docstring).

    :param balance: the flank's harmonic balance (:func:`nonlinear_nodes.balance_of`).
    :param uppers: {k: the harmonic balance's upper-branch solution at point k}.
    :param ramps: {k: [coefficients]}: states the march starts on besides the orbit, the
        contact start and rest (the last settled states of paths whose end did not settle,
        :func:`branch_ends`).
    :returns: {k: (reference, orbit, stable, two)}: reference (F_max, F_min, start) or
        None where no orbit converged and the march gives no statistic, start None for the
        orbit itself, 'contact' for the march from the contact start, the R harmonics the
        march started on otherwise; orbit (F_max, F_min) of the converged harmonic balance
        or None; stable whether the march started on it stays within the tolerance of it
        (True without march settings); two whether two steady motions differ by more than
        the tolerance there.
    """
    orbits = {k: (u.force_max_n, u.force_min_n) for k, u in uppers.items() if u.converged}
    on_orbit = sorted(orbits)
    flank = balance.model.flank
    # The march that tests an orbit starts a little off it (a weakly unstable orbit holds a
    # march started exactly on it for hundreds of periods).
    harmonics = nln.perturbed(balance.remainder_harmonics(
        speeds[on_orbit], static[on_orbit],
        np.array([uppers[k].coefficients for k in on_orbit]))) if on_orbit else None
    from_contact = _marched(analysis, flank, options, speeds, static, sorted(uppers))
    from_orbit = _marched(analysis, flank, options, speeds, static, on_orbit, harmonics)
    from_ramps = _ramped(analysis, balance, options, speeds, static, ramps or {})
    # From rest: every state zero (the start-up; R's harmonics all zero).
    rest = np.zeros((len(uppers), balance.harmonics + 1), dtype=complex)
    from_rest = _marched(analysis, flank, options, speeds, static, sorted(uppers), rest)
    start_of = dict(zip(on_orbit, harmonics if on_orbit else []))
    marching = bool(options.get('separating_march_periods', 0))
    out = {}
    for k in sorted(uppers):
        orbit, left = orbits.get(k), from_orbit.get(k)
        stable = orbit is not None and (not marching or (left is not None and _within(
            left, orbit, tolerance_n(orbit[0], fraction, force_n))))
        motions = [orbit + (None,)] if stable else [left + (start_of[k],)] if left else []
        if k in from_contact:
            motions.append(from_contact[k] + ('contact',))
        if k in from_rest:
            motions.append(from_rest[k] + (rest[0],))
        motions += from_ramps.get(k, [])
        # Motions within the tolerance of each other are one: the first (the orbit, exact,
        # or the motion near it) stands for it; else the largest.
        reference = max(motions, key=lambda m: m[0]) if motions else None
        two = bool(motions) and any(not _within(m, reference, tolerance_n(
            reference[0], fraction, force_n)) for m in motions)
        if motions and _within(motions[0], reference, tolerance_n(
                reference[0], fraction, force_n)):
            reference = motions[0]
        out[k] = (reference, orbit, stable, two)
    return out


def _ramped(analysis, balance, options, speeds, static, ramps):
    """March on the states ``ramps`` {k: [coefficients]}: {k: [(F_max, F_min, start)]}."""
    periods = options.get('separating_march_periods', 0)
    which = [(k, x) for k in sorted(ramps) for x in ramps[k]]
    if not which or not periods:
        return {}
    points = np.array([k for k, _ in which])
    starts = balance.remainder_harmonics(speeds[points], static[points],
                                         np.array([x for _, x in which]))
    run = nln.march_of(analysis, balance.model.flank).run(
        speeds[points], static[points], periods, options['separating_march_window'],
        orbits=starts)
    found = {}
    for i, k in enumerate(points):
        if run.finite[i]:
            found.setdefault(int(k), []).append(
                (float(run.force_max_n[i]), float(run.force_min_n[i]), starts[i]))
    return found


def _remarched(analysis, flank, options, speeds, static, references, later=False, longer=1):
    """
    Return {k: F_max} of marched references marched again from the same start.

    ``references``: {k: (F_max, F_min, start)} of marched references (start 'contact' or the
    R harmonics marched on). ``later``: the window after the reference's own (the change
    of F_max from one window to the next is the scatter of the statistic, a peak of
    rattle); ``longer``: a window that many times as long, ending as late.
    """
    contact = sorted(k for k, ref in references.items() if isinstance(ref[2], str))
    orbit = sorted(k for k in references if k not in contact)
    found = _marched(analysis, flank, options, speeds, static, contact, later=later,
                     longer=longer)
    if orbit:
        found.update(_marched(analysis, flank, options, speeds, static, orbit,
                              np.array([references[k][2] for k in orbit]), later=later,
                              longer=longer))
    return {k: value[0] for k, value in found.items()}


def _unresolved(analysis, flank, options, speeds, static, references, fraction, force_n):
    """
    Return {k: how} for the points of ``references`` whose statistic is not defined.

    ``references``: {k: (F_max, F_min, start)} of statistics (marched, or 'ramp'). Each is
    taken again the same way at RESOLVE_SPEED of its speed either side and, marched, over
    RESOLVE_WINDOWS windows; where its F_max moves by more than the tolerance, a surface
    (or any function of speed and torque) cannot hold it to the tolerance: drive, 9444 to
    9467 rpm, 0.146 T_sep, the march from contact peaks at 1078, 952 and 867 N over its
    window, and at 952 N then 1037 N over a window of 100 and of 1,600 periods. ``how`` is
    ``'apart'`` where no force lies within the tolerance of every take (the reference's
    own included), so that no value at all meets the point, else ``'moved'``.
    """
    takes = _takes(analysis, flank, options, speeds, static, references)
    found = {}
    for k, values in takes.items():
        values = np.array([references[k][0]] + values)
        margins = tolerance_n(values, fraction, force_n)
        if (np.abs(values - values[0]) > margins[0]).any():
            apart = (values - margins).max() > (values + margins).min()
            found[k] = 'apart' if apart else 'moved'
    return found


def _takes(analysis, flank, options, speeds, static, references):
    """
    Return {k: [F_max]} of the statistics ``references`` taken again (see _unresolved).

    Marched ones at RESOLVE_SPEED either side and over RESOLVE_WINDOWS windows, load ramps
    at RESOLVE_SPEED either side; a take that gives no statistic (a march that never saw
    the steady motion, a ramp that chatters) is left out.
    """
    ramps = sorted(k for k, ref in references.items() if _is_ramp(ref))
    marched = {k: ref for k, ref in references.items() if not _is_ramp(ref)}
    takes = {k: [] for k in references}
    for scale, longer in ((1.0 - RESOLVE_SPEED, 1), (1.0 + RESOLVE_SPEED, 1),
                          (1.0, RESOLVE_WINDOWS)):
        found = _remarched(analysis, flank, options, speeds * scale, static, marched,
                           longer=longer)
        for k, f_max in found.items():
            takes[k].append(f_max)
    if ramps:
        oscillator = _oscillator(analysis, flank)
        for k in ramps:
            for scale in (1.0 - RESOLVE_SPEED, 1.0 + RESOLVE_SPEED):
                ramp = _load_ramp(oscillator, speeds[k] * scale, static[k])
                if ramp is not None:
                    takes[k].append(float(ramp.force_max_n))
    return takes


def _oscillator(analysis, flank):
    """Return the independent event-driven integrator of ``flank`` (theory 13.5)."""
    model = analysis.model(flank)
    return itd.ImpactOscillator(model, analysis.excitation,
                                nl.mesh_law(model, analysis.config.backlash_m))


def _load_ramp(oscillator, speed, static):
    """
    Return the motion of the load ramp LOAD_RAMP x ``static`` at ``speed`` (TimeSolution).

    None where the integrator's contact changes run away in a period (chatter): no ramp to
    judge by.
    """
    try:
        return oscillator.ramp(speed, static * LOAD_RAMP, RAMP_PERIODS, RAMP_WINDOW)
    except RuntimeError:
        return None


def _is_ramp(reference):
    """Return whether ``reference`` (F_max, F_min, start) is a load ramp's motion."""
    return isinstance(reference[2], str) and reference[2] == 'ramp'


def _within(one, other, tolerance):
    """Return whether F_max and F_min of ``one`` and ``other`` agree within ``tolerance``."""
    return bool(levels.agree(one[0], one[1], other[0], other[1], tolerance))


def _marched(analysis, flank, options, speeds, static, which, orbits=None, later=False,
             longer=1):
    """
    March the points ``which`` with the surface's settings: {k: (F_max, F_min)}.

    From the contact start, or on the periodic orbits whose R harmonics ``orbits`` gives
    (one row per point of ``which``); only the points the march gives a statistic for.
    ``later``: the statistics of the window after the settings' one (a window longer run);
    ``longer``: over a window that many times as long, the run longer by as much.
    """
    periods = options.get('separating_march_periods', 0)
    if not which or not periods:
        return {}
    window = options['separating_march_window']
    run = nln.march_of(analysis, flank).run(
        speeds[which], static[which], periods + (window if later else 0) +
        (longer - 1) * window, longer * window, orbits=orbits)
    return {k: (float(run.force_max_n[i]), float(run.force_min_n[i]))
            for i, k in enumerate(which) if run.finite[i]}


# Points between separating nodes checked against the time integration (docs/validation.md):
# near the drive flank's main resonance, between speed nodes and between levels of T_sep.
BETWEEN_NODES = ((8003.0, 0.42), (8011.0, 0.55), (8029.0, 0.66))


def time_integration_between_nodes(surface, analysis, points=BETWEEN_NODES):
    """
    Compare the surface between separating nodes with the time integration (theory 13.5).

    At each (rpm, s) of ``points`` (drive): the query at s times the interpolated T_sep
    against the periodic orbit shot from rest at rtol 1e-8. Returns rows (rpm, torque N*m,
    surface F_max, time F_max, surface part apart, time part apart, error / tolerance,
    periodicity residual, the surface's validity); the tolerance is max(0.5 % of the time
    F_max, 22 N).
    """
    oscillator = _oscillator(analysis, 'drive')
    table = surface.tables['drive']
    rows = []
    for rpm, level in points:
        speed = rpm * RPM
        torque = level * float(np.interp(speed, surface.speeds_rad_s,
                                         table.separation_torque_n_m))
        sample = surface.query(speed, torque)
        found = oscillator.periodic(speed, float(analysis.static_force(torque)), rtol=1e-8,
                                    tol=1e-8)
        tolerance = tolerance_n(found.force_max_n)
        rows.append((rpm, torque, sample.peak_force_n, found.force_max_n,
                     sample.separation_fraction, found.separation_fraction,
                     abs(sample.peak_force_n - found.force_max_n) / tolerance, found.residual,
                     sample.validity))
    return rows
