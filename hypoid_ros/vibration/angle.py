"""
Shaft angle from the pinion speed reference, integrated exactly (docs/vibration.md section 1).

:class:`RevolutionProfile`: the speed samples linearly interpolated, the angle quadratic
between them, the time at an angle in closed form. :class:`FittedProfile`: a polynomial
fitted to the samples of one revolution block, integrated, inverted by Newton's method.
Times are float seconds from one origin, speeds rpm; angles are counted in revolutions
from a start time.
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

import numpy as np


@dataclass(frozen=True)
class RevolutionProfile:
    """
    Revolutions turned since ``start_s`` along speed samples ``t_s`` / ``rev_per_s`` (>= 0).

    ``t_s[0] <= start_s``: the first sample is the one at or before the start.
    ``cumulative[k]`` is the revolutions from ``start_s`` to ``t_s[k]`` (negative for k = 0
    when that sample lies before the start).
    """

    start_s: float
    t_s: np.ndarray
    rev_per_s: np.ndarray
    cumulative: np.ndarray

    @classmethod
    def build(cls, start_s, t_s, speed_rpm):
        """Integrate |speed| from ``start_s`` over samples whose first is at or before it."""
        t = np.asarray(t_s, dtype=float)
        v = np.abs(np.asarray(speed_rpm, dtype=float)) / 60.0
        steps = 0.5 * (v[1:] + v[:-1]) * np.diff(t)
        cumulative = np.concatenate(([0.0], np.cumsum(steps)))
        before = _revolutions_in(v, t, 0, start_s - t[0]) if len(t) > 1 else 0.0
        return cls(float(start_s), t, v, cumulative - before)

    def time_at(self, revolutions):
        """
        Return the times [s] at which the revolutions since the start reach ``revolutions``.

        Each value must lie within the samples' span (``cumulative[-1]`` at most).
        """
        r = np.asarray(revolutions, dtype=float)
        k = np.clip(np.searchsorted(self.cumulative, r, side='right') - 1, 0,
                    len(self.t_s) - 2)
        dt = self.t_s[k + 1] - self.t_s[k]
        v0 = self.rev_per_s[k]
        accel = (self.rev_per_s[k + 1] - v0) / dt
        remaining = r - self.cumulative[k]
        # a tau^2 / 2 + v0 tau = remaining, in the form that stays exact as a -> 0
        # (v0 + a tau is the speed at the root: never negative).
        tau = 2.0 * remaining / (v0 + np.sqrt(np.maximum(v0 * v0 + 2.0 * accel * remaining,
                                                         0.0)))
        return self.t_s[k] + tau

    def speed_at(self, t_s):
        """Return |speed| [rpm] at times [s] (linear between samples)."""
        return 60.0 * np.interp(t_s, self.t_s, self.rev_per_s)

    def speed_range(self, end_s):
        """Return the lowest and highest |speed| [rpm] from the start to ``end_s``."""
        inside = self.rev_per_s[(self.t_s > self.start_s) & (self.t_s < end_s)] * 60.0
        speeds = np.concatenate((self.speed_at([self.start_s, end_s]), inside))
        return float(speeds.min()), float(speeds.max())


@dataclass(frozen=True)
class FittedProfile:
    """
    Revolutions since ``start_s`` along a low-degree polynomial fitted to the speed samples.

    The least-squares polynomial in tau = t - start_s (numpy.polynomial) stands for the
    speed across one revolution block: random errors of the speed samples (tacho jitter)
    no longer walk the integrated angle away within the block, and a constant acceleration
    (degree 1) or a constant jerk (degree 2) passes unchanged.
    """

    start_s: float
    rev_per_s: np.polynomial.Polynomial
    revolutions: np.polynomial.Polynomial
    guide: RevolutionProfile  # the samples' own profile: the first guess of time_at

    @classmethod
    def fit(cls, guide, t_s, speed_rpm, degree=1):
        """Fit |speed| over the samples ``t_s`` (spanning the block) from guide's start."""
        tau = np.asarray(t_s, dtype=float) - guide.start_s
        v = np.abs(np.asarray(speed_rpm, dtype=float)) / 60.0
        poly = np.polynomial.Polynomial.fit(tau, v, degree).convert()
        return cls(guide.start_s, poly, poly.integ(), guide)

    def time_at(self, revolutions, iterations=20):
        """Return the times [s] at which the revolutions since the start reach the values."""
        r = np.asarray(revolutions, dtype=float)
        speed = self.rev_per_s.coef[::-1]  # highest power first, for numpy.polyval
        angle = self.revolutions.coef[::-1]
        tau = self.guide.time_at(r) - self.start_s
        for _ in range(iterations):
            step = (np.polyval(angle, tau) - r) / np.polyval(speed, tau)
            tau = tau - step
            if np.all(np.abs(step) <= 1e-15 + 1e-13 * np.abs(tau)):
                break
        return self.start_s + tau

    def speed_at(self, t_s):
        """Return |speed| [rpm] at times [s]."""
        return 60.0 * self.rev_per_s(np.asarray(t_s, dtype=float) - self.start_s)

    def speed_range(self, end_s):
        """Return the lowest and highest |speed| [rpm] from the start to ``end_s``."""
        span = end_s - self.start_s
        points = [0.0, span] + [float(x.real) for x in self.rev_per_s.deriv().roots()
                                if abs(x.imag) < 1e-12 and 0.0 < x.real < span]
        speeds = 60.0 * self.rev_per_s(np.array(points))
        return float(speeds.min()), float(speeds.max())


def _revolutions_in(v, t, k, tau):
    """Return the revolutions from t[k] to t[k] + tau (tau within interval k)."""
    accel = (v[k + 1] - v[k]) / (t[k + 1] - t[k])
    return v[k] * tau + 0.5 * accel * tau * tau
