"""
A peak mesh force for the damage of samples above the surface's speed range (section 1.1).

The surface answers nothing above its speed range (``out_of_range``, docs/theory.md
section 12.2): no model was solved there. For the damage sums such a sample is charged with
the largest peak force the surface gives at its torque and flank at any speed it covers:

    F_env(T) = max over speed nodes i of max(F_max, -F_min, F_max,nl, -F_min,nl)(i, T)

tabulated at the torque nodes and interpolated linearly in torque; beyond the torque range
the edge value continued with the largest stiffness factor max_t (1 + S) of the flank (the
bound of theory 12.5 at every speed node at once). Where contact holds every in-range query
is a convex combination of torque-node values (bilinear interpolation). Below the
separation torque a query interpolates between the separating nodes of its speed rows, each
at its own torque s T_sep(speed) (theory 12.4), and those can peak above every torque node
(the larger of two steady motions, a rattle): F_env(T) is also at least the largest peak of
a separating node whose cell on its row can hold T (the torques between its levels below
and above, on a grid of _STEPS cells up to the largest T_sep, widened to whole cells). So
F_env(T) is at or above the surface's answer at T for every speed of the range; above the
range it is the worst the pair does inside it, an assumption (no critical speed lies above
the range to raise it), which the outputs flag by the samples and time it was used for.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import CODE_COAST, FLANK_COAST, flank_code, FLANK_DRIVE
from hypoid_ros.surface.memo import memo_of, surface_memo
from hypoid_ros.surface.nonlinear_nodes import VALID_NONLINEAR
import numpy as np

_ENVELOPES = surface_memo()
# Cells of the separating nodes' envelope from zero torque to the largest T_sep.
_STEPS = 2048


def _envelopes(surface):
    """Return {flank: (torque nodes, F_env at them, F_bar per N*m, max (1 + S))}."""
    memo = memo_of(_ENVELOPES, surface)
    found = memo.get('envelopes')
    if found is None:
        found = memo['envelopes'] = {}
        for flank in (FLANK_DRIVE, FLANK_COAST):
            table = surface.tables[flank]
            peak = np.max([table.force_max_n, -table.force_min_n,
                           table.nonlinear_force_max_n, -table.nonlinear_force_min_n],
                          axis=0).max(axis=0)
            found[flank] = (np.asarray(table.torques_n_m, dtype=float), peak,
                            float(table.static_force_per_torque),
                            float(np.max(table.stiffness_factor_max)),
                            _separating_steps(table))
    return found


def _separating_steps(table):
    """
    Return (cell width N*m, the largest separating-node peak whose cell can hold each cell).

    A node at level s_k of a speed row is used by the queries of that row between the
    levels around it, s_(k-1) T_sep and s_(k+1) T_sep (0 below the lowest; the highest is
    the boundary s = 1, theory 12.4); undefined nodes hold no value.
    """
    t_sep = np.asarray(table.separation_torque_n_m, dtype=float)
    width = max(float(t_sep.max()), 1e-300) / _STEPS
    steps = np.zeros(_STEPS + 1)
    levels = np.concatenate([[0.0], table.separating_levels, [1.0]])
    peak = np.maximum(table.level_force_max_n, -table.level_force_min_n)
    rows, nodes = np.nonzero(table.level_validity == VALID_NONLINEAR)
    first = np.floor(levels[nodes] * t_sep[rows] / width).astype(int)
    last = np.ceil(levels[np.minimum(nodes + 2, levels.size - 1)] * t_sep[rows] / width)
    values = peak[rows, nodes]
    # Painted in ascending order of peak: each cell keeps the largest covering it.
    for k in np.argsort(values, kind='stable'):
        steps[first[k]:int(last[k]) + 1] = values[k]
    return width, steps


def envelope_peak_force(surface, flank, torque_abs_n_m):
    """
    Return F_env (N) at torque magnitudes ``torque_abs_n_m`` (N*m) on ``flank``.

    ``flank``: 'drive' or 'coast'. At or above the surface's answer at that torque for
    every speed inside its range (module docstring).
    """
    torques, peak, per_torque, factor, (width, steps) = _envelopes(surface)[flank]
    t = np.asarray(torque_abs_n_m, dtype=float)
    cell = np.floor(t / width)
    separating = np.where(cell < steps.size, steps[np.clip(cell, 0, steps.size - 1).astype(
        int)], 0.0)
    inside = np.maximum(np.interp(t, torques, peak), separating)
    beyond = peak[-1] + (t - torques[-1]) * per_torque * factor
    return np.where(t > torques[-1], beyond, inside)


def above_speed_range(surface, speed_rad_s, torque_n_m):
    """Return the mask of valid samples whose |speed| lies above the surface's range."""
    speed = np.asarray(speed_rad_s, dtype=float)
    valid = np.isfinite(speed) & np.isfinite(np.asarray(torque_n_m, dtype=float))
    return valid & (np.abs(np.where(valid, speed, 0.0)) > surface.speed_range_rad_s[1])


def with_speed_bound(surface, speed_rad_s, torque_n_m, peak_force_n):
    """
    Return (peak force per sample, mask of samples above the speed range).

    The samples above the speed range get :func:`envelope_peak_force` of their torque and
    flank (coast when torque and speed have opposite signs, as the surface reads it; zero
    torque on the drive table, as the surface takes it); the others keep ``peak_force_n``.
    """
    above = above_speed_range(surface, speed_rad_s, torque_n_m)
    force = np.array(peak_force_n, dtype=float)
    if not above.any():
        return force, above
    speed = np.asarray(speed_rad_s, dtype=float)[above]
    torque = np.asarray(torque_n_m, dtype=float)[above]
    coast = flank_code(speed, torque) == CODE_COAST
    bound = np.empty(torque.size)
    for flank, rows in ((FLANK_DRIVE, ~coast), (FLANK_COAST, coast)):
        bound[rows] = envelope_peak_force(surface, flank, np.abs(torque[rows]))
    force[above] = bound
    return force, above
