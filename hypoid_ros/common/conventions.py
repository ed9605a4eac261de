"""
Conventions every layer shares (dynamics, surface, monitor, ROS adapters): defined once.

- ``RPM_TO_RAD_S``, ``RAD_S_TO_RPM``: rad/s per rpm and back (REP-103 speaks rad/s; gear
  data and reports use rpm).
- Flank names: ``drive`` when power flows from pinion to gear (torque and speed of one
  sign), ``coast`` in overrun, ``none`` at zero torque (docs/theory.md, section 3);
  :func:`flank_code` / :func:`flank_of` decide it from the signs, the one rule every layer
  uses.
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

import numpy as np

RPM_TO_RAD_S = math.pi / 30.0
RAD_S_TO_RPM = 30.0 / math.pi

FLANK_DRIVE = 'drive'
FLANK_COAST = 'coast'
FLANK_NONE = 'none'
FLANKS = (FLANK_DRIVE, FLANK_COAST)
# Flank codes, as the surface's arrays and tables number them (index FLANK_OF_CODE).
CODE_DRIVE, CODE_COAST, CODE_NONE = 0, 1, 2
FLANK_OF_CODE = (FLANK_DRIVE, FLANK_COAST, FLANK_NONE)
# The loaded flanks with their codes, for loops over both.
LOADED_FLANKS = ((FLANK_DRIVE, CODE_DRIVE), (FLANK_COAST, CODE_COAST))
_FLANK_NAMES = np.array(FLANK_OF_CODE)


def flank_code(speed, torque):
    """
    Return the loaded flank's code (CODE_*) from the signs of pinion speed and torque.

    Drive when power flows from pinion to gear (torque and speed of one sign), coast when
    they have opposite signs, none at zero torque. At zero speed (either zero, +0.0 or
    -0.0) the torque's sign alone decides: positive torque drives. Plain comparisons, so
    the one expression serves floats (an int comes back) and arrays (an int array).
    """
    coast = (torque != 0.0) & ((torque > 0.0) != (speed >= 0.0))
    return CODE_COAST * coast + CODE_NONE * (torque == 0.0)


def flank_of(speed, torque):
    """Return the loaded flank's name (FLANK_*), of floats or element-wise of arrays."""
    code = flank_code(speed, torque)
    return FLANK_OF_CODE[code] if isinstance(code, int) else _FLANK_NAMES[code]
