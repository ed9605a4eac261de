"""
The tooth stresses of a gear pair over its pinion tangential force, tabulated once.

The stresses come from :func:`hypoid_ros.rating.rate.stresses` with K_v = 1 and the force
itself, tabulated over the pinion tangential force F_mt1. The transverse load factor
K_H-alpha is the only load-dependent factor: constant at its upper limit for small forces,
1 for large ones, smooth in between (or 1 throughout, for a hypoid offset of
a_rel >= 0.1). The kinks where it leaves the limit and where it reaches 1 are found by
bisection; outside them the stresses are exact power laws of the force (sigma_H ~ F^0.5,
sigma_F ~ F), which linear interpolation in log-log reproduces exactly; between them a cubic
spline in log-log over 400 nodes (tested against direct evaluation to 1e-9). K_H-alpha has
one more kink where the line load reaches 100 N/mm and the mesh stiffness correction C_F
reaches 1 (ISO 10300-1 (1:12)); when it lies inside the transition the spline is split
there, since a cubic spline cannot follow a jump in slope. The monitor's tooth safety and
the durability's damage model both evaluate this one table.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from bisect import bisect_right
from dataclasses import dataclass
import functools
import math

from hypoid_ros.rating.dynamic_factor import mesh_stiffness_correction
from hypoid_ros.rating.rate import prepare, stresses, virtual_tangential_force
from hypoid_ros.rating.trace import Trace
import numpy as np

LN10 = math.log(10.0)
# The distinct stresses (pinion and wheel share the contact stress): the table's columns.
STRESS_KEYS = ('sigma_H_MPa', 'sigma_F1_MPa', 'sigma_F2_MPa')
# Force range of the table (N of pinion tangential force); beyond it the power laws of the
# first and last segments continue (the stresses are exact power laws there).
TABLE_MIN_N, TABLE_MAX_N = 1.0, 1.0e+6
_TRANSITION_NODES = 400
_OUTER_NODES = 25


def _kh_alpha(data, force_n):
    return stresses(data, float(force_n), K_v=1.0)['K_H_alpha']


def _bisect(lo, hi, inside):
    """Return the bracket in [lo, hi] (N) where ``inside(F_mt1)`` turns False."""
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        if inside(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


def _kinks(data):
    """
    Return the force brackets (N) of K_H-alpha's kinks.

    :returns: ``(transition, stiffness)``: the four forces bracketing where K_H-alpha leaves
        its upper limit and where it reaches 1, ascending, and the pair bracketing where
        C_F reaches 1.
    """
    k_top = _kh_alpha(data, TABLE_MIN_N)
    top = _bisect(TABLE_MIN_N, TABLE_MAX_N, lambda f: _kh_alpha(data, f) >= k_top)
    one = _bisect(TABLE_MIN_N, TABLE_MAX_N, lambda f: _kh_alpha(data, f) > 1.0)
    b_v_eff = prepare(data, Trace()).vg.b_v_eff

    def light(force_n):
        f_vmt = virtual_tangential_force(data, force_n, Trace())
        return mesh_stiffness_correction(f_vmt, data.K_A, b_v_eff) < 1.0
    return sorted(top + one), _bisect(TABLE_MIN_N, TABLE_MAX_N, light)


def _transition_pieces(transition, stiffness):
    """Return the (start, end) force intervals (N) a spline each covers."""
    lo, hi = transition[1], transition[2]
    if lo < stiffness[0] and stiffness[1] < hi:
        return ((lo, stiffness[0]), (stiffness[1], hi))
    return ((lo, hi),)


@dataclass(frozen=True)
class StressTable:
    """
    Stresses (MPa) over the pinion tangential force F_mt1 (N), log-log interpolated.

    One piecewise cubic in log10 F holds both forms: the linear segments between the outer
    nodes (their quadratic and cubic coefficients 0) and the transition splines' intervals.
    An evaluation is then one bisection and one Horner sum for all three stresses, in the
    array and the scalar form alike.
    """

    data: object
    breaks: np.ndarray             # log10 F_mt1 at the interval starts (and the last end)
    # coef[k, stress, interval]: coefficient of dx^(3-k), dx = log10 F - breaks[interval],
    # of log10 sigma (stresses STRESS_KEYS). Intervals last: a gather of them is contiguous.
    coef: np.ndarray

    @classmethod
    def build(cls, data):
        """Tabulate the rating module's stresses for ``data`` (a RatingData)."""
        kinks, stiffness = _kinks(data)
        # K_H-alpha may not vary at all (a hypoid offset of a_rel >= 0.1 holds it at 1,
        # ISO 10300-1 (1:40)): then the stresses are power laws throughout, and no spline.
        varies = _kh_alpha(data, TABLE_MIN_N) != _kh_alpha(data, TABLE_MAX_N)
        pieces = _transition_pieces(kinks, stiffness) if varies else ()
        # The stiffness kink's bracket is a node too: a force between its two ends (within
        # rounding of each other) is interpolated linearly.
        nodes = np.unique(np.concatenate([
            np.geomspace(TABLE_MIN_N, kinks[0], _OUTER_NODES), np.array(kinks),
            np.array(stiffness), np.geomspace(kinks[3], TABLE_MAX_N, _OUTER_NODES)]))

        def log_stresses(forces):
            return np.log10([[stresses(data, float(f), K_v=1.0)[key] for key in STRESS_KEYS]
                             for f in forces])

        x, y = np.log10(nodes), log_stresses(nodes)
        # Distinct forces may round to one log10 (the stiffness bracket): such an interval
        # is never found by the bisection, and is left out.
        width = np.diff(x)
        outside = width > 0.0
        linear = np.zeros((x.size - 1, 4, len(STRESS_KEYS)))
        linear[outside, 2] = np.diff(y, axis=0)[outside] / width[outside, None]
        linear[:, 3] = y[:-1]
        # Imported here: only a K_H-alpha that varies needs splines, and scipy.interpolate
        # costs about a second of a start-up.
        from scipy.interpolate import CubicSpline
        splines = [CubicSpline(np.log10(inner), log_stresses(inner), axis=0) for inner in (
            np.geomspace(lo, hi, _TRANSITION_NODES) for lo, hi in pieces)]
        # The splines replace the linear segments between their ends (nodes themselves).
        for s in splines:
            outside &= (x[1:] <= s.x[0]) | (x[:-1] >= s.x[-1])
        starts = np.concatenate([x[:-1][outside]] + [s.x[:-1] for s in splines])
        coef = np.concatenate([linear[outside]] + [np.moveaxis(s.c, 0, 1) for s in splines])
        order = np.argsort(starts, kind='stable')
        return cls(data=data, breaks=np.append(starts[order], x[-1]),
                   coef=np.ascontiguousarray(coef[order].transpose(1, 2, 0)))

    def log_stress(self, force_n):
        """Return log10 sigma [sample, stress] (MPa), columns STRESS_KEYS; -inf at F <= 0."""
        force = np.atleast_1d(np.asarray(force_n, dtype=float))
        loaded = force > 0.0
        log_f = np.log10(np.where(loaded, force, 1.0))
        # The first and last intervals extended: power laws beyond the table.
        i = np.clip(np.searchsorted(self.breaks, log_f, side='right') - 1, 0,
                    self.coef.shape[2] - 1)
        c = self.coef.take(i, axis=2)
        dx = log_f - self.breaks.take(i)
        # Horner in place, on [stress, sample] rows.
        out = c[0] * dx
        for k in (1, 2):
            out += c[k]
            out *= dx
        out += c[3]
        if not loaded.all():
            out[:, ~loaded] = -np.inf
        return out.T

    def stress(self, force_n):
        """Return sigma [sample, stress] (MPa), columns STRESS_KEYS, for F_mt1 (N); 0 at F <= 0."""
        return np.exp(self.log_stress(force_n) * LN10)

    def stress_scalar(self, force_n: float):
        """
        Scalar form of :meth:`stress` for one F_mt1 (N): the same arithmetic in plain Python.

        For a per-sample caller (the live monitor), where a numpy call costs more than the
        interpolation. Returns (sigma_H, sigma_F1, sigma_F2) in MPa, zeros at F <= 0.
        """
        if not force_n > 0.0:
            return (0.0, 0.0, 0.0)
        breaks, coef = self._scalar_lists()
        log_f = math.log10(force_n)
        i = min(max(bisect_right(breaks, log_f) - 1, 0), len(coef) - 1)
        dx = log_f - breaks[i]
        # A list made into the tuple: a generator costs more than the three polynomials.
        return tuple([math.exp((((c3 * dx + c2) * dx + c1) * dx + c0) * LN10)
                      for c3, c2, c1, c0 in coef[i]])

    def _scalar_lists(self):
        """Return the breaks and coefficients as Python lists (built once, on first use)."""
        cached = self.__dict__.get('_lists')
        if cached is None:
            # coef[i][j]: the four coefficients of stress j on interval i.
            cached = (self.breaks.tolist(), self.coef.transpose(2, 1, 0).tolist())
            object.__setattr__(self, '_lists', cached)
        return cached


@functools.lru_cache(maxsize=8)
def stress_table(data) -> StressTable:
    """
    Return the StressTable of a RatingData, built once per process for equal data.

    Its build takes about two seconds; the monitor's tooth safety and the damage model of
    one rating file share it (RatingData is frozen: equal files give equal keys).
    """
    return StressTable.build(data)
