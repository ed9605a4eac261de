"""
Validation cases of the nonlinear mesh with backlash (docs/theory.md section 13.6).

Each returns a :class:`~hypoid_ros.validation.linear.CaseResult`, like the linear cases.
The independent reference of the harmonic balance is the shooting time integrator of
:mod:`impact_timedomain`, which assembles its equations from the model's parts in physical
coordinates (not from the elastic state matrix the receptances use).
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

from hypoid_ros.dynamics import excitation as exc
from hypoid_ros.dynamics import impact_timedomain as itd
from hypoid_ros.dynamics import nonlinear as nl
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.validation import linear as val
import numpy as np

# Speeds of the contact-holds cases (rpm): low, mid, the mesh mode's 2nd harmonic, top.
CONTACT_SPEEDS_RPM = (1000.0, 5000.0, 7876.0, 10000.0)
# Pinion torque of the separating case (N m): the linear F_min is about -430 N there.
SEPARATING_TORQUE = 10.0
# The jump case: 2dof pair, one TE harmonic of 1 um, 20 N m, below the mesh mode's first
# harmonic (3136 rpm), where the separating branch bends down in speed (softening).
JUMP_TORQUE = 20.0
JUMP_SPEEDS_RPM = tuple(float(v) for v in np.arange(2200.0, 2701.0, 10.0))


def _balance(pair, flank='drive', parametric=True, excitation=None):
    model = pair.model(flank)
    law = nl.mesh_law(model, pair.config.backlash_m, parametric)
    return nl.HarmonicBalance(model, excitation or pair.excitation, law,
                              response=pair.response(flank))


def _linear_extrema(pair, flank, speed, force):
    coefficients = pair.harmonics([speed], flank).coefficients([force])
    return rsp.cycle_extrema(coefficients, force)


def _time_against(pair, parametric, speed, force, extrema):
    """Shoot the drive flank's periodic orbit; its error against ``extrema`` (of F_max)."""
    model = pair.model()
    law = nl.mesh_law(model, pair.config.backlash_m, parametric)
    solution = itd.ImpactOscillator(model, pair.excitation, law).periodic(speed, force)
    peak, low = float(extrema.peak[0, 0]), float(extrema.minimum[0, 0])
    return solution, max(abs(solution.force_max_n - peak),
                         abs(solution.force_min_n - low)) / peak


@val.computed_once
def linear_equivalence(flank, config=None):
    """Nonlinear = linear where contact holds (linearised mesh law), <= 1e-6 of F_max."""
    pair = val.quiet_analysis(val._config(config))
    balance = _balance(pair, flank, parametric=False)
    force = float(pair.static_force(val.TORQUE))
    errors, conditions = [], []
    for rpm in CONTACT_SPEEDS_RPM:
        speed = rpm * val.RPM
        linear = _linear_extrema(pair, flank, speed, force)
        solution = balance.solve(speed, force)
        scale = float(linear.peak[0, 0])
        errors.append(max(abs(solution.force_max_n - scale),
                          abs(solution.force_min_n - float(linear.minimum[0, 0]))) / scale)
        conditions += [solution.converged, solution.impact == nl.IMPACT_NONE,
                       float(linear.minimum[0, 0]) > 0.0]
    return val._case('nonlinear_linear', 'Nonlinear mesh = linear while contact holds '
                     '(4 speeds, 100 N m)', max(errors), 1e-6, 'relative to F_max',
                     variant=flank, conditions=conditions)


@val.computed_once
def parametric_term_size(config=None):
    """Size of the parametric term dk (h^T dq - e) the linear model drops (theory 7.1)."""
    pair = val.quiet_analysis(val._config(config))
    full = _balance(pair, parametric=True)
    linearised = _balance(pair, parametric=False)
    force = float(pair.static_force(val.TORQUE))
    sizes = []
    for rpm in CONTACT_SPEEDS_RPM:
        a = full.solve(rpm * val.RPM, force)
        b = linearised.solve(rpm * val.RPM, force)
        sizes.append(abs(a.force_max_n / b.force_max_n - 1.0))
    return val._case('parametric_size', 'Parametric term k_m s(t) (h^T dq - e): change of '
                     'F_max (4 speeds, 100 N m)', max(sizes), 0.01, 'relative',
                     conditions=(max(sizes) > 0.0,),
                     details=tuple(('at {:.0f} rpm'.format(r), s)
                                   for r, s in zip(CONTACT_SPEEDS_RPM, sizes)))


@val.computed_once
def time_vs_linear_in_contact(config=None):
    """Check the independent time integrator against the linear frequency-domain cycle."""
    pair = val.quiet_analysis(val._config(config))
    speed = val.mesh_mode_speed(pair, harmonic=2)
    force = float(pair.static_force(val.TORQUE))
    linear = _linear_extrema(pair, 'drive', speed, force)
    solution, error = _time_against(pair, False, speed, force, linear)
    peak, low = float(linear.peak[0, 0]), float(linear.minimum[0, 0])
    return val._case('time_linear', 'Time integration (own assembly) vs frequency domain, '
                     'contact holds', error, 1e-5, 'relative to F_max',
                     conditions=(solution.residual < 1e-8, low > 0.0),
                     details=(('F_max time', solution.force_max_n), ('F_max linear', peak),
                              ('periodicity residual', solution.residual)))


@val.computed_once
def contact_solution_equivalence(flank, config=None):
    """Compare the contact solution (Hill's method, 13.8) with the harmonic balance."""
    pair = val.quiet_analysis(val._config(config))
    balance = _balance(pair, flank)
    force = float(pair.static_force(val.TORQUE))
    speeds = np.asarray(CONTACT_SPEEDS_RPM) * val.RPM
    contact = rsp.cycle_extrema(pair.contact_harmonics(speeds, flank).coefficients([force]),
                                force)
    errors, conditions = [], []
    for k, speed in enumerate(speeds):
        solution = balance.solve(speed, force)
        scale = float(contact.peak[k, 0])
        errors.append(max(abs(solution.force_max_n - scale),
                          abs(solution.force_min_n - float(contact.minimum[k, 0]))) / scale)
        conditions += [solution.converged, solution.impact == nl.IMPACT_NONE]
    return val._case('contact_hb', 'Contact solution (one linear solve) = harmonic balance '
                     'of the physical law (4 speeds, 100 N m)', max(errors), 1e-9,
                     'relative to F_max', variant=flank, conditions=conditions)


@val.computed_once
def time_vs_contact_solution(config=None):
    """Check the contact solution (13.8) by the time integrator with the physical law."""
    pair = val.quiet_analysis(val._config(config))
    speed = val.mesh_mode_speed(pair, harmonic=2)
    force = float(pair.static_force(val.TORQUE))
    contact = rsp.cycle_extrema(
        pair.contact_harmonics([speed]).coefficients([force]), force)
    solution, error = _time_against(pair, True, speed, force, contact)
    linear = _linear_extrema(pair, 'drive', speed, force)
    peak, low = float(contact.peak[0, 0]), float(contact.minimum[0, 0])
    # The parametric term must show at this speed, or the check would not tell the laws apart.
    shows = abs(float(linear.peak[0, 0]) / peak - 1.0)
    return val._case('time_contact', 'Time integration (own assembly, physical law) vs '
                     'contact solution', error, 1e-5, 'relative to F_max',
                     conditions=(solution.residual < 1e-8, low > 0.0, shows > 100 * error),
                     details=(('F_max time', solution.force_max_n), ('F_max contact', peak),
                              ('F_max linearised', float(linear.peak[0, 0])),
                              ('periodicity residual', solution.residual)))


@val.computed_once
def separating_time_vs_harmonic_balance(config=None):
    """HB F_max against time integration where the teeth separate (<= 1 %)."""
    pair = val.quiet_analysis(val._config(config))
    model = pair.model()
    speed = val.mesh_mode_speed(pair, harmonic=2)
    force = float(pair.static_force(SEPARATING_TORQUE))
    balance = _balance(pair)
    hb = balance.solve(speed, force)
    oscillator = itd.ImpactOscillator(model, pair.excitation, balance.law)
    fine = oscillator.periodic(speed, force, rtol=1e-10)
    coarse = oscillator.periodic(speed, force, rtol=1e-8)
    linear = _linear_extrema(pair, 'drive', speed, force)
    error = abs(hb.force_max_n / fine.force_max_n - 1.0)
    converged = abs(coarse.force_max_n / fine.force_max_n - 1.0)
    conditions = (hb.converged, fine.residual < 1e-8, converged < 1e-4,
                  hb.separation_fraction > 0.1,
                  abs(hb.separation_fraction - fine.separation_fraction) < 0.01,
                  float(linear.minimum[0, 0]) < 0.0)
    return val._case(
        'nonlinear_time', 'Harmonic balance vs time integration, teeth separating',
        error, 0.01, 'relative (F_max)', variant='{:.0f} N m, {:.0f} rpm'.format(
            SEPARATING_TORQUE, speed / val.RPM), conditions=conditions,
        details=(('F_max HB', hb.force_max_n), ('F_max time', fine.force_max_n),
                 ('F_max linear', float(linear.peak[0, 0])),
                 ('F_min linear', float(linear.minimum[0, 0])),
                 ('separation HB', hb.separation_fraction),
                 ('separation time', fine.separation_fraction),
                 ('time rtol 1e-8 vs 1e-10', converged),
                 ('periodicity residual', fine.residual)))


@val.computed_once
def jump_sweeps(config=None):
    """Sweep up and down through the 2dof mesh mode: coexisting solutions, a jump."""
    pair = val.quiet_analysis(val._config(config), dof_model='2dof')
    excitation = exc.make_excitation(te=[1.0e-6])
    balance = _balance(pair, excitation=excitation)
    force = float(pair.static_force(JUMP_TORQUE))
    speeds = np.asarray(JUMP_SPEEDS_RPM) * val.RPM
    up = nl.sweep(balance, speeds, force, 'up')
    down = nl.sweep(balance, speeds, force, 'down')
    return JumpSweep(speeds_rpm=np.asarray(JUMP_SPEEDS_RPM), up=up, down=down,
                     static_force_n=force)


class JumpSweep:
    """Both sweeps of :func:`jump_sweeps` and the coexistence range they show."""

    def __init__(self, speeds_rpm, up, down, static_force_n):
        self.speeds_rpm = speeds_rpm
        self.up = up
        self.down = down
        self.static_force_n = static_force_n

    def coexisting(self):
        """Speeds (rpm) where both sweeps converged to solutions 20 % apart in F_max."""
        return [float(s) for s, u, d in zip(self.speeds_rpm, self.up, self.down)
                if u.converged and d.converged
                and abs(d.force_max_n - u.force_max_n) > 0.2 * u.force_max_n]

    def case(self):
        """Return the validation case."""
        both = self.coexisting()
        ratios = [d.force_max_n / u.force_max_n for u, d in zip(self.up, self.down)
                  if u.converged and d.converged]
        gap = max(ratios) - 1.0 if ratios else 0.0
        index = {float(s): k for k, s in enumerate(self.speeds_rpm)}
        # Coexistence proper: at the same speed one solution keeps contact all cycle and the
        # other separates for more than a fifth of it (near its fold the lower branch starts
        # to separate too; those speeds show two solutions but not this pair).
        pairs = [s for s in both if self.up[index[s]].separation_fraction == 0.0 and
                 self.down[index[s]].separation_fraction > 0.2]
        passed = len(pairs) >= 2
        return val.CaseResult(
            key='nonlinear_jump', title='Sweep up vs down through the 2dof mesh mode: '
            'coexisting solutions', measured=float(gap), tolerance=0.2,
            unit_or_note='F_max down / up - 1, must exceed', passed=bool(passed),
            variant='{:.0f} N m'.format(JUMP_TORQUE),
            details=(('coexisting from rpm', min(both) if both else math.nan),
                     ('coexisting to rpm', max(both) if both else math.nan),
                     ('coexisting speeds', len(both)),
                     ('contact / separated pairs', len(pairs))))


def all_nonlinear_cases(config=None):
    """Every nonlinear case, in the order of docs/theory.md section 13.6."""
    results = [linear_equivalence(flank, config) for flank in ('drive', 'coast')]
    results.append(parametric_term_size(config))
    results.append(time_vs_linear_in_contact(config))
    results += [contact_solution_equivalence(flank, config) for flank in ('drive', 'coast')]
    results.append(time_vs_contact_solution(config))
    results.append(separating_time_vs_harmonic_balance(config))
    results.append(jump_sweeps(config).case())
    return results
