"""
The periodic solution at one speed, continued in torque through its folds.

docs/theory.md sections 12.4 and 13.4. Newton continued from level to level of torque
stops where the branch folds (turns back in torque). A pseudo-arclength continuation in the
static force follows the branch through its folds: unknowns the orbit's coefficients and
F_bar, scaled; the arclength along the last tangent the extra equation; a bordered Newton
corrector; the step grown after easy corrections and halved after failed ones or a turn
of the tangent by more than ACCEPT_ANGLE. It runs on the mesh law with each contact switch
smoothed over ``smoothing_m`` of deflection (the exact law's sampled residual jumps by the
dashpot force where a sample crosses the contact, which stalls the continuation), and the
solutions it is asked for are solved again with the exact law, from the branch's point
(:func:`solutions_at`): the whole branch connected to contact at one speed, every orbit
of it at a torque, without seeds.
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

from hypoid_ros.dynamics import nonlinear as nl
import numpy as np

# The turn of the tangent a step may take (its cosine), the step's bounds in the scaled
# unknowns, and the corrector's iterations and tolerance.
ACCEPT_ANGLE_COS = 0.9
FIRST_STEP, LARGEST_STEP, SMALLEST_STEP = 2e-3, 0.1, 1e-8
CORRECTOR_ITERATIONS, CORRECTOR_TOLERANCE = 10, 1e-10
# The smoothing where orbits are sought (the surface's seeds, the accuracy check's
# references): the folds within 0.007 of T_sep of those over 3 nm (drive, 6212 rpm), in a
# tenth of the steps; its orbits are solved again with the exact law.
COARSE_SMOOTHING_M = 1e-7
# A fold: s swings back by more than this (the smoothed law and the balance's phase grid
# leave turns of a few thousandths in s along the upper part).
FOLD_SWING = 0.02


def _smooth_step(z):
    """Return the C1 step 0 -> 1 over z in [-1, 1] and its slope."""
    z = np.clip(z, -1.0, 1.0)
    return 0.5 + 0.75 * z - 0.25 * z ** 3, np.where(np.abs(z) < 1.0, 0.75 * (1.0 - z * z), 0.0)


class SmoothedBalance(nl.HarmonicBalance):
    """The harmonic balance with the mesh law's contact switches smoothed over a width."""

    smoothing_m = 1e-8

    def _remainder(self, x, rate, static_forces):
        """R and its slopes (theory 13.3) with the drive and back contact switched smoothly."""
        law = self.law
        delta = x @ self._basis.T
        velocity = rate[:, None] * (x @ self._slope.T)
        stiffness = law.stiffness * (1.0 + self._relative_stiffness)
        width = self.smoothing_m
        drive, drive_slope = _smooth_step(delta / width)
        back, back_slope = _smooth_step((-law.backlash - delta) / width)
        on_drive = stiffness * delta + law.damping * velocity
        on_back = stiffness * (delta + law.backlash) + law.damping * velocity
        force = drive * on_drive + back * on_back
        tangent = (drive + back) * stiffness + drive_slope / width * on_drive - \
            back_slope / width * on_back
        remainder = law.stiffness * delta + self.model.mesh_force_damping * velocity - force
        return (remainder, law.stiffness - tangent,
                self.model.mesh_force_damping - (drive + back) * law.damping)


@dataclass(frozen=True)
class FoldPath:
    """
    A branch continued at one speed: per point s = T / T_sep and the orbit's extremes.

    ``x`` the coefficients (exact law's unknowns) along the path; ``folds`` the indices
    where s turns back by more than FOLD_SWING; ``stop`` why the continuation ended.
    """

    speed_rad_s: float
    separation_force_n: float
    s: np.ndarray
    x: np.ndarray
    force_max_n: np.ndarray
    force_min_n: np.ndarray
    separation_fraction: np.ndarray
    folds: tuple
    steps: int
    stop: str


class _Path:
    """The scaled system (x / x_scale, F / F_sep) of one speed and its corrector."""

    def __init__(self, balance, speed, separation_force):
        self.balance = balance
        self.speeds = np.array([float(speed)])
        self.separation_force = float(separation_force)
        rate, linear, g = balance._operators(self.speeds, np.array([separation_force]))
        self.rate, self.linear, self.g = rate, linear, g
        self.scale = float(np.abs(linear).max())

    def _point(self, force):
        linear = self.linear.copy()
        linear[0, 0] = force / self.balance.model.mesh_stiffness
        return (self.rate, linear, self.g, np.array([force]), np.array([self.scale]))

    def _split(self, y):
        return y[:-1] * self.scale, y[-1] * self.separation_force

    def residual(self, y):
        x, force = self._split(y)
        return self.balance._residual(x[None], self._point(force))[0] / self.scale

    def residual_and_jacobian(self, y):
        x, force = self._split(y)
        residual, jacobian = self.balance._residual_and_jacobian(x[None], self._point(force))
        # The residual is affine in F_bar: a central difference is its derivative.
        step = 1e-3 * self.separation_force
        by_force = (self.balance._residual(x[None], self._point(force + step))[0] -
                    self.balance._residual(x[None], self._point(force - step))[0]) / (2 * step)
        column = by_force * self.separation_force / self.scale
        return residual[0] / self.scale, np.hstack([jacobian[0], column[:, None]])

    def tangent(self, y, previous):
        _, jacobian = self.residual_and_jacobian(y)
        rhs = np.zeros(len(y))
        rhs[-1] = 1.0
        t = np.linalg.solve(np.vstack([jacobian, previous[None]]), rhs)
        return t / np.linalg.norm(t)

    def corrected(self, predicted, t, iterations=CORRECTOR_ITERATIONS):
        """Bordered Newton on the arclength plane; (y, iterations, settled)."""
        y = predicted.copy()
        for iteration in range(iterations + 1):
            residual, jacobian = self.residual_and_jacobian(y)
            off = t @ (y - predicted)
            size = max(np.abs(residual).max(), abs(off))
            if size < CORRECTOR_TOLERANCE:
                return y, iteration, True
            if iteration == iterations:
                break
            try:
                d = np.linalg.solve(np.vstack([jacobian, t[None]]), -np.append(residual, off))
            except np.linalg.LinAlgError:
                return y, iteration, False
            for fraction in (1.0, 0.5, 0.25, 0.125):
                trial = y + fraction * d
                if max(np.abs(self.residual(trial)).max(), abs(t @ (trial - predicted))) < size:
                    break
            y = trial
        return y, iterations, False


def smoothed(balance, smoothing_m):
    """Return ``balance`` (a HarmonicBalance) with its contact switches smoothed."""
    out = SmoothedBalance(balance.model, balance.excitation, balance.law,
                          harmonics=balance.harmonics, samples=balance.samples,
                          response=balance.response, alternate=False)
    out.smoothing_m = float(smoothing_m)
    return out


def continued(exact, speed_rad_s, separation_force_n, s_low=0.05, s_high=2.0,
              smoothing_m=1e-8, max_steps=40000):
    """
    Continue the periodic solution at ``speed_rad_s`` from contact at F_sep down in force.

    ``exact``: the flank's :class:`~hypoid_ros.dynamics.nonlinear.HarmonicBalance`;
    ``separation_force_n``: F_bar at T_sep there. Through every fold, until s = F / F_sep
    falls below ``s_low`` or rises above ``s_high`` (or the step falls below SMALLEST_STEP,
    or ``max_steps``). Returns a :class:`FoldPath`, its extremes evaluated as the harmonic
    balance's (exact law).
    """
    balance = smoothed(exact, smoothing_m)
    separation_force = float(separation_force_n)
    path = _Path(balance, speed_rad_s, separation_force)
    contact = exact.solve(speed_rad_s, separation_force)
    y = np.append(contact.coefficients / path.scale, 1.0)
    t = np.zeros_like(y)
    t[-1] = -1.0
    y, _, settled = path.corrected(y, t, iterations=30)
    if not settled:
        raise RuntimeError('the contact solution does not settle on the smoothed law')
    t = path.tangent(y, t)
    t = t if t[-1] < 0.0 else -t
    points, step, steps, stop = [y], FIRST_STEP, 0, 'steps'
    while steps < max_steps:
        steps += 1
        trial, iterations, settled = path.corrected(y + step * t, t)
        if settled and np.linalg.norm(trial - y) < 2.0 * step:
            turned = path.tangent(trial, t)
            if turned @ t >= ACCEPT_ANGLE_COS or step <= 4.0 * SMALLEST_STEP:
                grow = iterations <= 2 and turned @ t > 0.995
                y, t = trial, turned
                points.append(y)
                step = min(1.4 * step, LARGEST_STEP) if grow else \
                    0.7 * step if iterations >= 5 else step
                if not s_low <= y[-1] <= s_high:
                    stop = 's {:.3f}'.format(y[-1])
                    break
                continue
        step *= 0.5
        if step < SMALLEST_STEP:
            stop = 'step'
            break
    y = np.array(points)
    x = y[:, :-1] * path.scale
    forces = y[:, -1] * separation_force
    _, f_max, f_min, apart, _ = exact._evaluate(np.full(len(y), float(speed_rad_s)), forces, x)
    s = y[:, -1]
    return FoldPath(float(speed_rad_s), separation_force, s, x, np.asarray(f_max),
                    np.asarray(f_min), np.asarray(apart), tuple(turns(s, FOLD_SWING)),
                    len(y) - 1, stop)


def turns(s, swing):
    """Return the indices where ``s`` turns back and then moves by more than ``swing``."""
    found, direction, extreme = [], 0.0, 0
    for i in range(1, len(s)):
        if direction == 0.0:
            if abs(s[i] - s[0]) > swing:
                direction, extreme = float(np.sign(s[i] - s[0])), i
            continue
        if (s[i] - s[extreme]) * direction > 0.0:
            extreme = i
        elif abs(s[i] - s[extreme]) > swing:
            found.append(extreme)
            direction, extreme = -direction, i
    return found


def crossings(path, level):
    """Return the path's coefficients where it crosses s = ``level`` (interpolated)."""
    s = path.s
    out = []
    for i in np.flatnonzero((s[:-1] - level) * (s[1:] - level) <= 0.0):
        if s[i] != s[i + 1]:
            w = (level - s[i]) / (s[i + 1] - s[i])
            out.append((1.0 - w) * path.x[i] + w * path.x[i + 1])
    return out


def solutions_at(exact, path, level):
    """
    Return the distinct orbits where ``path`` crosses s = ``level``, solved with the exact law.

    ``exact`` the harmonic balance ``path`` was continued for. Each from the path's point
    there (interpolated between the two around it), by the harmonic balance at ``level`` x
    F_sep; converged ones only, those within 1e-6 of the scale of another dropped. Sorted by
    F_max.
    """
    found = []
    for start in crossings(path, level):
        solution = exact.solve(path.speed_rad_s, level * path.separation_force_n, start=start)
        scale = np.abs(solution.coefficients).max()
        if solution.converged and not any(
                np.abs(solution.coefficients - other.coefficients).max() < 1e-6 * scale
                for other in found):
            found.append(solution)
    return sorted(found, key=lambda solution: solution.force_max_n)
