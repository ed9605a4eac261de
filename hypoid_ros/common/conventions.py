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

"""
Conventions every layer shares (dynamics, surface, monitor, ROS adapters): defined once.

- ``RPM_TO_RAD_S``, ``RAD_S_TO_RPM``: rad/s per rpm and back (REP-103 speaks rad/s; gear
  data and reports use rpm).
- Flank names: ``drive`` when power flows from pinion to gear (torque and speed of one
  sign), ``coast`` in overrun, ``none`` at zero torque (docs/theory.md, section 3).
"""

import math

RPM_TO_RAD_S = math.pi / 30.0
RAD_S_TO_RPM = 30.0 / math.pi

FLANK_DRIVE = 'drive'
FLANK_COAST = 'coast'
FLANK_NONE = 'none'
FLANKS = (FLANK_DRIVE, FLANK_COAST)
