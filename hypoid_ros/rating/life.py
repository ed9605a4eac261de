"""
Life factors Z_NT (pitting) and Y_NT (tooth root) as S-N curves, docs/rating.md section 6.

Case-hardened steel (Eh), ISO 10300-2 and -3 life-factor tables: the factor is flat at its
static value up to the static limit, falls log-linearly to 1.0 at the knee, and beyond the
knee either stays 1.0 (``optimum``: optimum material, lubrication, manufacturing and
experience) or falls to 0.85 at 1e10 cycles. Pitting is read on the curve for which no
pitting is permitted. The functions take numpy arrays, so a damage sum can use them as
S-N curves: the permissible stress at N_L cycles is the endurance value times the factor.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import numpy as np

# (N_L, factor) corner points, case-hardened steel.
Z_NT_POINTS = ((1.0e+5, 1.6), (5.0e+7, 1.0), (1.0e+10, 0.85))
Y_NT_POINTS = ((1.0e+3, 2.5), (3.0e+6, 1.0), (1.0e+10, 0.85))


def _life_factor(points, n_l_cycles, optimum):
    corners = np.array(points, dtype=float)
    if optimum:
        corners[-1, 1] = 1.0
    n = np.asarray(n_l_cycles, dtype=float)
    out = np.interp(np.log10(np.clip(n, corners[0, 0], corners[-1, 0])),
                    np.log10(corners[:, 0]), corners[:, 1])
    return float(out) if out.ndim == 0 else out


def z_nt(n_l_cycles, optimum=True):
    """Life factor Z_NT for contact stress at N_L load cycles (2: life factor table)."""
    return _life_factor(Z_NT_POINTS, n_l_cycles, optimum)


def y_nt(n_l_cycles, optimum=True):
    """Life factor Y_NT for root stress at N_L load cycles (3: life factor table)."""
    return _life_factor(Y_NT_POINTS, n_l_cycles, optimum)
