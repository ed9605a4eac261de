"""
A peak mesh force for the damage of samples above the surface's speed range (section 1.1).

The surface answers nothing above its speed range (``out_of_range``, docs/theory.md
section 12.2): no model was solved there. For the damage sums such a sample is charged with
the largest peak force the surface gives at its torque and flank at any speed it covers:

    F_env(T) = max over speed nodes i of max(F_max, -F_min, F_max,nl, -F_min,nl)(i, T)

tabulated at the torque nodes and interpolated linearly in torque; beyond the torque range
the edge value continued with the largest stiffness factor max_t (1 + S) of the flank (the
bound of theory 12.5 at every speed node at once). Every in-range query is a convex
combination of node values (bilinear interpolation), so F_env(T) is at or above the
surface's answer at T for every speed of the range; above the range it is the worst the
pair does inside it, an assumption (no critical speed lies above the range to raise it),
which the outputs flag by the samples and time it was used for.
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
import numpy as np

_ENVELOPES = surface_memo()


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
                            float(np.max(table.stiffness_factor_max)))
    return found


def envelope_peak_force(surface, flank, torque_abs_n_m):
    """
    Return F_env (N) at torque magnitudes ``torque_abs_n_m`` (N*m) on ``flank``.

    ``flank``: 'drive' or 'coast'. At or above the surface's answer at that torque for
    every speed inside its range (module docstring).
    """
    torques, peak, per_torque, factor = _envelopes(surface)[flank]
    t = np.asarray(torque_abs_n_m, dtype=float)
    inside = np.interp(t, torques, peak)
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
