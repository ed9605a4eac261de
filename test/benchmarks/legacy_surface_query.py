# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.


"""The scalar surface query before the bounds (nominal only), baseline of bench_surface_bounds."""

from bisect import bisect_right
import math

from hypoid_ros.surface.sample import STATUS_INVALID, STATUS_OK, STATUS_OUT_OF_RANGE, SurfaceSample
from hypoid_ros.surface.table import (
    _bilinear_scalar, _empty, _kind, flank_code, FLANK_NONE, FLANK_OF_CODE, VALID_NONLINEAR,
    VALID_UNDEFINED, VALIDITY_NAMES)


def nominal_query(surface, speed_rad_s, torque_n_m):
    """Surface.query as it was with nominal tables only (same arithmetic, no P95)."""
    speed = float(speed_rad_s)
    torque = float(torque_n_m)
    if not (math.isfinite(speed) and math.isfinite(torque)):
        return _empty(STATUS_INVALID, FLANK_NONE, None)
    code = flank_code(speed, torque)
    (torques, fmax, fmin, per_torque, t_sep, direction, nl_max, nl_min, validity,
     apart, impact) = surface._flat[code][:11]
    a = abs(speed)
    t = abs(torque)
    speeds = surface._speeds
    nearest = surface.nearest_critical(a, FLANK_OF_CODE[code])
    if a > speeds[-1] or t > torques[-1]:
        return _empty(STATUS_OUT_OF_RANGE, FLANK_OF_CODE[code], nearest)
    i = min(bisect_right(speeds, a), len(speeds) - 1) - 1
    j = min(bisect_right(torques, t), len(torques) - 1) - 1
    ws = (a - speeds[i]) / (speeds[i + 1] - speeds[i])
    wt = (t - torques[j]) / (torques[j + 1] - torques[j])
    separation_torque = (1.0 - ws) * t_sep[i] + ws * t_sep[i + 1]
    corners = (validity[i][j], validity[i][j + 1], validity[i + 1][j],
               validity[i + 1][j + 1])
    kind = _kind(t < separation_torque, max(corners))
    if kind == VALID_NONLINEAR:
        fmax, fmin = nl_max, nl_min
    f_max = _bilinear_scalar(fmax, i, j, ws, wt)
    f_min = _bilinear_scalar(fmin, i, j, ws, wt)
    static = per_torque * t
    peak = f_max if f_max >= -f_min else -f_min
    floor = per_torque * separation_torque
    reference = static if static >= floor else floor
    if kind == VALID_UNDEFINED or reference <= 0.0:
        kind, kv = VALID_UNDEFINED, math.nan
    else:
        kv = peak / reference
    nonlinear = kind == VALID_NONLINEAR
    return SurfaceSample(
        status=STATUS_OK, kv=kv, peak_force_n=peak, min_force_n=f_min,
        static_force_n=static,
        mesh_frequency_hz=surface.pinion_teeth * a / (2.0 * math.pi),
        flank=FLANK_OF_CODE[code], light_load=t < separation_torque,
        contact_loss=t < separation_torque,
        pinion_force_n=(peak * direction[0], peak * direction[1], peak * direction[2]),
        nearest_critical=nearest, validity=VALIDITY_NAMES[kind],
        separation_fraction=(_bilinear_scalar(apart, i, j, ws, wt) if nonlinear else 0.0),
        impact=max(impact[i][j], impact[i][j + 1], impact[i + 1][j],
                   impact[i + 1][j + 1]) if nonlinear else 0)
