"""
The critical bands of a bag's summary: time in each, and whether the bag's torques breach it.

A band is starred dangerous for a bag when the monitor's own breach prediction
(monitor.prediction, the rule the live node raises ``critical_band`` by) predicts a WARN
breach at its critical speed for a torque the bag applies on its flank (a grid from the
smallest to the largest torque of the bag there) at which the load alone (K_v = 1)
breaches nothing: the dynamics at that band turn a safe load into a breach. A band whose
figures breach only at torques the bag never applies is not, nor one where the load itself
is too high (the stress criteria judge that at every speed). The margin ranks the bands:
the smallest ratio of a criterion's threshold to its predicted value (S_H / s_h_warn,
S_F / s_f_warn, kv_warn / K_v, amplitude threshold / amplitude, F_bar / (F_bar - F_min)
for the teeth's separation) over those torques; below 1 a WARN threshold is crossed.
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
from typing import Optional, Tuple

from hypoid_ros.common.conventions import flank_code, FLANK_DRIVE, LOADED_FLANKS
from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.margins import breached_by_dynamics, margins
import numpy as np

# Torques per band at which the breach is predicted (the bag's range on the flank).
TORQUE_STEPS = 24


def flank_torques(speeds, torques) -> dict:
    """Return {flank: (smallest, largest) |torque| the samples apply on it} (N*m)."""
    speeds = np.asarray(speeds, dtype=float)
    torques = np.asarray(torques, dtype=float)
    ok = np.isfinite(speeds) & np.isfinite(torques)
    code = flank_code(speeds[ok], torques[ok])
    out = {}
    for flank, wanted in LOADED_FLANKS:
        t = np.abs(torques[ok][code == wanted])
        if t.size:
            out[flank] = (float(t.min()), float(t.max()))
    return out


def _grid(critical, loads: dict):
    """(signed torques, speed) a band is judged at, for the flanks it belongs to."""
    out = []
    for flank, (low, high) in loads.items():
        if critical.flank not in (None, flank):
            continue
        sign = 1.0 if flank == FLANK_DRIVE else -1.0
        out.append(sign * np.linspace(low, high, TORQUE_STEPS))
    return np.concatenate(out) if out else np.zeros(0)


def band_risk(critical, loads: dict, core, safety) -> Tuple[bool, Optional[float],
                                                            Optional[float]]:
    """
    Return (dangerous for these loads, margin, torque of the margin [N*m]) of one band.

    ``loads``: flank_torques of the bag; ``core``: the MonitorCore the analysis ran
    (its limits and breach prediction); ``safety``: its ToothSafety or None.
    """
    torques = _grid(critical, loads)
    if torques.size == 0:
        return False, None, None
    limits = core.limits
    torques = np.unique(torques)
    breached = np.array([core.prediction.predicted(critical, critical.speed_rad_s, float(t))
                         for t in torques]) if cond.is_dangerous(critical, limits) else (
        np.zeros(torques.size, bool))
    if not hasattr(core.surface, 'query_arrays'):
        return bool(breached.any()), None, None     # a test double: the prediction alone
    speed = np.full(torques.size, critical.speed_rad_s)
    q = core.surface.query_arrays(speed, torques, nearest=False, bounds=True)
    dynamic, _ = margins(q, torques, speed, critical, limits, safety)
    static, _ = margins(q, torques, speed, critical, limits, safety, static=True)
    # Dangerous where a breach is predicted with the surface's solution there (not the
    # band's figures standing in where it has none) and the load alone (K_v = 1) breaches
    # nothing.
    dangerous = bool((breached & breached_by_dynamics(dynamic, static)).any())
    if not np.isfinite(dynamic).any():
        return dangerous, None, None
    k = int(np.nanargmin(dynamic))
    return dangerous, float(dynamic[k]), float(torques[k])


def margin_order(margin: Optional[float]) -> float:
    """Sort key: the smallest margin first, bands without one last."""
    return math.inf if margin is None else margin
