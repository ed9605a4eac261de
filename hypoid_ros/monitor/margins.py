"""
How far a band's prediction is from each WARN threshold: the margins of the criteria.

The breach itself is judged by monitor.prediction (the rule); the margins say by how much,
for a message ("S_H 1.07 predicted, WARN below 1.1: margin 0.97") and to rank bands.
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

from hypoid_ros.monitor import conditions as cond
from hypoid_ros.surface.nonlinear_nodes import VALID_NONLINEAR
from hypoid_ros.surface.sample import CriticalSpeed
import numpy as np


def margins(q, torques, speed, critical, limits: cond.Limits, safety, static: bool = False):
    """
    Return (the smallest margin, the criterion it belongs to) per lookup at a critical speed.

    A margin is a criterion's WARN threshold over its predicted value, below 1 a breach:
    S_H / s_h_warn and S_F / s_f_warn at the band statistic's peak force (``static``: at
    K_v = 1, the load alone), kv_warn / K_v, the amplitude threshold over the amplitude, and
    F_bar / (F_bar - F_min) for the teeth's separation (at most 1 where they separate, by
    conditions.separating; at light load judged only there). ``q``: SurfaceArrays of the lookups,
    ``torques`` and ``speed`` their torques and speeds. NaN where nothing is judged.
    """
    named = []
    statistic = limits.band_statistic
    with np.errstate(invalid='ignore', divide='ignore'):
        if safety is not None:
            force = q.static_force_n if static else cond.predicted_peak_force(q, statistic)
            s = safety.safety_array(force, speed)
            if limits.s_h_warn > 0.0:
                named.append(('S_H', s[:, 0] / limits.s_h_warn))
            if limits.s_f_warn > 0.0:
                named.append(('S_F', np.minimum(s[:, 1], s[:, 2]) / limits.s_f_warn))
        if not static:
            if limits.kv_warn > 0.0:
                named.append(('K_v', limits.kv_warn / cond.predicted_kv(q, statistic)))
            if limits.amplitude_warn_n > 0.0:
                named.append(('amplitude', limits.amplitude_warn_n /
                              cond.force_amplitude(q.peak_force_n, q.min_force_n)))
            if (limits.separation and
                    critical.speed_rad_s >= limits.separation_min_speed_rad_s):
                light = cond.light_load(True, q.light_load, torques,
                                        limits.light_load_torque_n_m)
                apart = cond.separating(q.contact_loss, light, q.validity == VALID_NONLINEAR)
                ratio = cond.separation_margin(q.min_force_n, q.static_force_n)
                # As conditions.separation judges it: at light load only where the
                # nonlinear mesh describes the separation (then a breach, at most 1).
                named.append(('separation', np.where(
                    apart, np.minimum(ratio, 1.0), np.where(light, np.inf, ratio))))
    n = np.size(torques)
    if not named:
        return np.full(n, np.nan), np.full(n, '', dtype=object)
    values = np.vstack([np.broadcast_to(v, n) for _, v in named])
    values = np.where(np.isnan(values), np.inf, values)
    k = np.argmin(values, axis=0)
    best = values[k, np.arange(n)]
    names = np.array([name for name, _ in named], dtype=object)[k]
    return np.where(np.isinf(best), np.nan, best), names


def breached_by_dynamics(dynamic, static):
    """
    Whether the dynamics, not the load, cross a threshold: margins (threshold / value).

    ``dynamic`` at the peak force below 1 while ``static``, at K_v = 1, stays at or above
    it; element-wise for arrays.
    """
    return (np.asarray(dynamic) < 1.0) & (np.asarray(static) >= 1.0)


def band_margin(surface, limits: cond.Limits, safety, critical: CriticalSpeed, speed: float,
                torque: float):
    """
    Return (margin, criterion, its predicted value) at ``critical`` for one sample, or None.

    The sample's speed sign and torque, as :meth:`BreachPrediction.predicted` asks; the
    predicted value is S_H, S_F, K_v, the amplitude [N] or F_min [N] by the criterion.
    """
    if not hasattr(surface, 'query_arrays'):
        return None
    w = np.array([math.copysign(critical.speed_rad_s, speed)])
    t = np.array([float(torque)])
    q = surface.query_arrays(w, t, nearest=False, bounds=True)
    value, name = margins(q, t, w, critical, limits, safety)
    if not np.isfinite(value[0]):
        return None
    threshold = {'S_H': limits.s_h_warn, 'S_F': limits.s_f_warn, 'K_v': limits.kv_warn,
                 'amplitude': limits.amplitude_warn_n}.get(name[0])
    if name[0] in ('S_H', 'S_F'):
        predicted = float(value[0]) * threshold
    elif name[0] == 'separation':
        predicted = float(q.min_force_n[0])
    else:
        predicted = threshold / float(value[0])
    return float(value[0]), str(name[0]), predicted
