"""
The one record of a critical speed, shared by the dynamics, the surface and the monitor.

Kept free of numpy/scipy so that the monitor node can import it without the model.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, fields
from typing import Optional

from hypoid_ros.common.conventions import RPM_TO_RAD_S


@dataclass(frozen=True)
class CriticalSpeed:
    """
    A pinion speed at which mesh harmonic ``harmonic`` excites elastic mode ``mode_index``.

    ``mode_index`` counts the elastic modes from 0 in ascending frequency; reports and
    messages number them from 1 (``mode_index + 1``), as the mode tables do. ``flank`` is
    the loaded flank whose modes give this critical speed (None: valid for either), and
    ``damping_ratio`` that mode's own damping ratio -Re(s)/|s| at the critical speed, which
    sets its half-power band ``speed_rad_s * (1 +/- damping_ratio)`` (None: not known, the
    surface's smallest modal damping ratio applies).

    The model fills ``mesh_energy_fraction`` (the mode's share of strain energy in the mesh:
    how strongly the mesh excites it); the surface fills ``kv_peak``, the highest K_v it
    predicts inside the band over its torque range (what decides whether the band is
    dangerous by K_v), and ``kv_peak_p95``, the same from the P95 of K_v over the assumed
    ranges (docs/theory.md section 14). The monitor fills the band's figures by the criteria
    of what harms the gear (hypoid_ros.monitor.band_figures, docs/rating.md section 13), over
    the band and the surface's torque range: the smallest pitting safety ``s_h_min`` and root
    safety ``s_f_min`` (pinion or wheel) at the dynamic mesh force, the largest force
    amplitude ``amplitude_max_n`` [N], and ``separation_torque_n_m``, the highest torque
    [N*m] at which the teeth are predicted to separate (0: nowhere). Each is None where its
    producer did not set it.
    """

    speed_rad_s: float
    frequency_hz: float
    mode_index: int
    mode_label: str
    harmonic: int
    flank: Optional[str] = None
    damping_ratio: Optional[float] = None
    mesh_energy_fraction: Optional[float] = None
    kv_peak: Optional[float] = None
    kv_peak_p95: Optional[float] = None
    s_h_min: Optional[float] = None
    s_f_min: Optional[float] = None
    amplitude_max_n: Optional[float] = None
    separation_torque_n_m: Optional[float] = None

    @property
    def speed_rpm(self) -> float:
        """Return the critical pinion speed [rpm]."""
        return self.speed_rad_s / RPM_TO_RAD_S


# The fields the monitor fills from a surface and a rating (never stored in a surface file),
# and those a surface file stores.
MONITOR_FIELDS = ('s_h_min', 's_f_min', 'amplitude_max_n', 'separation_torque_n_m')
STORED_FIELDS = tuple(f.name for f in fields(CriticalSpeed) if f.name not in MONITOR_FIELDS)
