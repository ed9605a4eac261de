"""
The critical band of each sample, docs/durability.md section 5 (the live node and offline).

A sample is in the band of its nearest critical speed omega_c (the surface's critical
speeds, docs/theory.md section 5) when | |omega| - omega_c | <= zeta omega_c: the half-power
band, the monitor's band with multiple 1.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.conventions import RAD_S_TO_RPM
from hypoid_ros.durability.accumulator import NO_BAND
from hypoid_ros.surface.memo import memo_of, surface_memo
import numpy as np


def band_names(surface):
    """
    Return the names of the surface's critical speeds, in the order of their indices.

    Composed once per surface (a short bag's analysis would spend a percent on them).
    """
    memo = memo_of(_NAMES, surface)
    names = memo.get('names')
    if names is None:
        names = memo['names'] = tuple(
            f'mode {c.mode_index + 1} x{c.harmonic} at {c.speed_rad_s * RAD_S_TO_RPM:.0f} rpm'
            for c in surface.critical_speeds)
    return list(names)


_NAMES = surface_memo()


def band_per_sample(surface, speeds_rad_s):
    """
    Return (band index per sample, band names); -1 outside every band.

    :param speeds_rad_s: pinion speeds (rad/s, NaN where not known: no band).
    """
    return band_index(surface, speeds_rad_s), band_names(surface)


def band_index(surface, speeds_rad_s):
    """Return the band index per sample (-1 outside every band), without the names."""
    speeds_rad_s = np.asarray(speeds_rad_s, dtype=float)
    criticals = surface.critical_speeds
    if not criticals:
        return np.full(speeds_rad_s.size, NO_BAND)
    w = np.abs(np.where(np.isfinite(speeds_rad_s), speeds_rad_s, 0.0))
    speeds = np.array([c.speed_rad_s for c in criticals])      # sorted by the surface
    upper = np.clip(np.searchsorted(speeds, w), 1, speeds.size - 1) if speeds.size > 1 else (
        np.zeros(w.size, np.int64))
    lower = np.maximum(upper - 1, 0)
    nearest = np.where(np.abs(speeds[upper] - w) < np.abs(w - speeds[lower]), upper, lower)
    omega = speeds[nearest]
    inside = np.abs(w - omega) <= surface.zeta * omega
    return np.where(inside, nearest, NO_BAND)
