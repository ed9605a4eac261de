"""
What a response-surface query returns: the contract between surface and monitor.

Units are SI (REP-103): rad/s, N*m, N, Hz. When the input is invalid or its speed outside
the surface, every number is 0.0 and ``status`` says why; a torque beyond the surface's
range gives conservative bounds with status ``beyond_range_bound``. The only NaN a query
returns is K_v where ``validity`` is 'undefined' (no model describes that point) or the
static force is zero (K_v is a ratio to it; the forces are defined there).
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
from typing import Optional, Tuple

# The flank a sample is on is part of the query contract; the names are the project's.
from hypoid_ros.common.conventions import FLANK_COAST, FLANK_DRIVE, FLANK_NONE  # noqa: F401
from hypoid_ros.dynamics.critical_speed import CriticalSpeed  # noqa: F401 (re-export)

STATUS_OK = 'ok'
STATUS_OUT_OF_RANGE = 'out_of_range'
STATUS_INVALID = 'invalid'
# Torque beyond the surface's range (speed inside it): K_v and the peak force are upper
# bounds, the minimum force a lower bound (docs/theory.md section 12.5).
STATUS_BEYOND_RANGE = 'beyond_range_bound'

# Which model a sample's numbers come from (docs/theory.md section 12.4).
VALIDITY_LINEAR = 'linear'
VALIDITY_NONLINEAR = 'nonlinear'
VALIDITY_UNDEFINED = 'undefined'


@dataclass(frozen=True)
class SurfaceSample:
    """Result of one (speed, torque) query of the response surface."""

    status: str
    kv: float
    peak_force_n: float
    min_force_n: float
    static_force_n: float
    mesh_frequency_hz: float
    flank: str
    light_load: bool
    contact_loss: bool
    # Pinion mesh-force components at the peak of the cycle: tangential, radial, axial (N).
    pinion_force_n: Tuple[float, float, float]
    nearest_critical: Optional[CriticalSpeed]
    # 'linear' (contact holds), 'nonlinear' (teeth separate; forces from the mesh with
    # backlash) or 'undefined' (no periodic solution known: K_v is NaN, the only NaN a
    # query returns besides K_v at zero torque; forces are the linear ones, for
    # information).
    validity: str = VALIDITY_LINEAR
    # Part of the mesh cycle with the teeth apart, and the impact code (0 none, 1 single
    # sided, 2 back-side contact), from the nonlinear solution.
    separation_fraction: float = 0.0
    impact: int = 0
    # P95 of K_v and of the peak mesh force over the assumed ranges (docs/theory.md
    # section 14): from the linear model where contact holds, the nominal where the teeth
    # separate (validity 'nonlinear'), NaN K_v where undefined. None: the surface has no
    # bounds (the nominal stands in).
    kv_p95: Optional[float] = None
    peak_force_p95_n: Optional[float] = None
    # Two steady motions coexist (a rattle beside a periodic orbit, or above T_sep the upper
    # orbit of a jump region beside contact, docs/theory.md section 12.4): the numbers are
    # those of the larger motion.
    two_motions: bool = False

    @property
    def ok(self) -> bool:
        """Return whether the numbers are a valid in-range lookup."""
        return self.status == STATUS_OK

    @property
    def usable(self) -> bool:
        """Return whether the numbers can be used: in range, or a bound beyond it."""
        return self.status in (STATUS_OK, STATUS_BEYOND_RANGE)
