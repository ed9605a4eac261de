"""
Per-band figures of the criteria of what harms the gear (docs/rating.md section 13).

For each critical speed, over its half-power band ``omega_c (1 +/- zeta_c)`` on its own
flank's table and the table's whole torque range, at the nodes with a known solution
(linear-valid or nonlinear, loaded; never undefined ones, docs/theory.md section 12.4):

- ``s_h_min``, ``s_f_min``: the smallest pitting and root safety factors at the node's
  peak mesh force and speed, at the fatigue strength (hypoid_ros.monitor.tooth_safety;
  what a dwell in the band meets),
- ``amplitude_max_n``: the largest force amplitude (F_max - F_min) / 2 [N],
- ``separation_torque_n_m``: the highest torque [N*m] of a node where the teeth separate
  (nonlinear, part of the cycle apart; 0 where none does).

``conditions.is_dangerous`` turns these into the one rule of a dangerous band, live and
offline. The force table is an argument (any mapping of flank to an object with the
FlankTable arrays), so that another table of the same shape (e.g. a percentile of the
force) can be judged the same way.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
from typing import Dict, Mapping, Optional, Sequence, Tuple

from hypoid_ros.monitor.conditions import force_amplitude
from hypoid_ros.surface.memo import memo_of, surface_memo
from hypoid_ros.surface.nonlinear_nodes import VALID_LINEAR, VALID_NONLINEAR
from hypoid_ros.surface.sample import CriticalSpeed, FLANK_DRIVE
import numpy as np


def band_figures(criticals: Sequence[CriticalSpeed], speeds_rad_s, tables: Mapping,
                 safety, zeta: float) -> Tuple[CriticalSpeed, ...]:
    """
    Return the critical speeds with their band figures filled in.

    ``speeds_rad_s``: the tables' speed nodes; ``tables``: {flank: table} with
    ``torques_n_m``, ``nonlinear_force_max_n``, ``nonlinear_force_min_n`` (the forces that
    apply at each node, linear or nonlinear), ``validity`` and ``separation_fraction``;
    ``safety``: a ToothSafety, or None (no stress figures); ``zeta``: the damping ratio of a
    critical without its own.
    """
    return _with_figures(criticals, speeds_rad_s, tables, safety, zeta)[0]


def _with_figures(criticals, speeds_rad_s, tables, safety, zeta):
    """Return the criticals with their band figures, and with those below separation."""
    speeds = np.asarray(speeds_rad_s, dtype=float)
    bands = []
    for c in criticals:
        table = tables[c.flank or FLANK_DRIVE]
        z = zeta if c.damping_ratio is None else c.damping_ratio
        band = (speeds >= c.speed_rad_s * (1.0 - z)) & (speeds <= c.speed_rad_s * (1.0 + z))
        validity = np.asarray(table.validity)[band]
        knots = np.asarray(table.torques_n_m, dtype=float)
        torques = np.broadcast_to(knots, validity.shape)
        known = ((validity == VALID_LINEAR) | (validity == VALID_NONLINEAR)) & (torques > 0.0)
        apart = (validity == VALID_NONLINEAR) & (
            np.asarray(table.separation_fraction)[band] > 0.0) & known
        # Below separation: the torques up to the first node at or above the band's highest
        # separation torque, where a prediction can be undefined.
        t_sep = float(np.max(np.asarray(table.separation_torque_n_m)[band], initial=0.0))
        top = knots[min(int(np.searchsorted(knots, t_sep)), knots.size - 1)]
        below = known & (torques <= top)
        peak = np.asarray(table.nonlinear_force_max_n)[band]
        low = np.asarray(table.nonlinear_force_min_n)[band]
        at_speed = np.broadcast_to(speeds[band][:, None], validity.shape)
        bands.append((peak[known], low[known], torques[apart], at_speed[known]))
        bands.append((peak[below], low[below], torques[apart & below], at_speed[below]))
    # The safety factors of all bands' nodes in one call: per band, a call costs more
    # than its arithmetic.
    s = None
    if safety is not None and bands:
        s = safety.safety_array(np.concatenate([b[0] for b in bands]),
                                np.concatenate([b[3] for b in bands]))
    out = []
    at = 0
    for k, (peak, low, separating, _) in enumerate(bands):
        part = None if s is None else s[at:at + peak.size]
        at += peak.size
        c = criticals[k // 2]
        if k % 2 == 0 or peak.size:
            out.append(dataclasses.replace(c, **_figures(peak, low, separating, part)))
        else:       # nothing known below separation: the whole band's figures
            out.append(out[-1])
    return tuple(out[0::2]), tuple(out[1::2])


def _figures(peak, low, separating_torques, safety_factors) -> dict:
    if not peak.size:
        return {}
    figures = {'amplitude_max_n': float(np.max(force_amplitude(peak, low))),
               'separation_torque_n_m': float(separating_torques.max(initial=0.0))}
    if safety_factors is not None:
        figures['s_h_min'] = float(safety_factors[:, 0].min())
        figures['s_f_min'] = float(np.minimum(safety_factors[:, 1], safety_factors[:, 2]).min())
    return figures


def surface_criticals(surface, safety: Optional[object]) -> Tuple[CriticalSpeed, ...]:
    """
    Return the surface's critical speeds with band figures, where it has force tables.

    A surface without tables (a test double) keeps its records as they are. The figures
    of one surface and one ToothSafety are computed once per process (a fleet worker
    builds a monitor core per file; the figures cost more than a short bag's analysis).
    """
    return _memo(surface, safety)[0]


def figures_below_separation(surface, safety: Optional[object]) -> Dict[int, CriticalSpeed]:
    """
    Return {id of a critical of surface_criticals: its figures below separation}.

    The figures over the band's known nodes at torques up to the first node at or above
    the band's highest separation torque (all of the band where nothing is known there).
    They judge a prediction that has no solution (conditions.breach): such a prediction
    lies below the separation torque, where the stresses at the top of the torque range
    say nothing. Empty for a surface without tables.
    """
    return _memo(surface, safety)[1]


def _memo(surface, safety):
    tables = getattr(surface, 'tables', None)
    speeds = getattr(surface, 'speeds_rad_s', None)
    if tables is None or speeds is None:
        return tuple(surface.critical_speeds), {}
    memo = memo_of(_MEMO, surface)
    key = id(safety)
    hit = memo.get(key)
    if hit is not None and hit[0] is safety and hit[1] is surface.critical_speeds:
        return hit[2]
    figured, below = _with_figures(surface.critical_speeds, speeds, tables, safety,
                                   float(surface.zeta))
    result = (figured, {id(c): b for c, b in zip(figured, below)})
    # The safety object is held so that its id cannot be reused by another one.
    memo[key] = (safety, surface.critical_speeds, result)
    return result


# {surface: {id(safety): (safety, the surface's critical speeds, (figured, below))}}
_MEMO = surface_memo()
