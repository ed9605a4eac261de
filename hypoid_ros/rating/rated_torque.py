"""
The rated torque of a gear pair per flank: where the governing safety factor meets its minimum.

Definition (docs/rating.md section 12): the pinion torque magnitude T_R at which

    min(S_H / S_Hmin, S_F1 / S_Fmin, S_F2 / S_Fmin) = 1

with the rating data's minimum safety factors, its design life (each member's N_L_cycles and
``life.optimum``: the life factors Z_NT, Y_NT at those cycles), its application factor K_A
and K_v by ISO 10300 Method B at the data's rating speed n_1 and the force of T_R itself
(:func:`hypoid_ros.rating.rate.stresses` with ``K_v=None``). ISO 10300 Method B1 rates the
loaded flank by its pressure angle; the coast flank is rated as the drive flank of the
mirrored data (alpha_nD and alpha_nC swapped, alpha_lim negated, so that the effective
pressure angles alpha_eD and alpha_eC trade places).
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
from typing import NamedTuple

from hypoid_ros.common.conventions import FLANK_COAST, FLANK_DRIVE
from hypoid_ros.rating.rate import stresses, tangential_force_n

# Relative tolerance of the root: far below the 1e-6 the hand check asks of S / S_min.
_RTOL = 1.0e-12


class RatedTorque(NamedTuple):
    """The rated torque of one flank and what governs it."""

    flank: str
    torque_n_m: float        # pinion torque magnitude T_R (N*m)
    governing: str           # 'S_H', 'S_F1' or 'S_F2': the factor at its minimum
    stresses: dict           # rate.stresses at T_R (safety factors, K_v, stresses in MPa)


def flank_data(data, flank):
    """Return the rating data that rate ``flank`` ('drive' as given, 'coast' mirrored)."""
    if flank == FLANK_DRIVE:
        return data
    if flank != FLANK_COAST:
        raise ValueError('flank = {!r}: expected {!r} or {!r}'.format(
            flank, FLANK_DRIVE, FLANK_COAST))
    return dataclasses.replace(data, alpha_nD_rad=data.alpha_nC_rad,
                               alpha_nC_rad=data.alpha_nD_rad,
                               alpha_lim_rad=-data.alpha_lim_rad)


def safety_ratios(data, torque_n_m):
    """Return ({'S_H': S_H / S_Hmin, 'S_F1': ..., 'S_F2': ...}, stresses) at a torque."""
    out = stresses(data, tangential_force_n(data, torque_n_m))
    ratios = {'S_H': out['S_H'] / data.S_Hmin, 'S_F1': out['S_F1'] / data.S_Fmin,
              'S_F2': out['S_F2'] / data.S_Fmin}
    return ratios, out


def _margin(data, torque_n_m):
    return min(safety_ratios(data, torque_n_m)[0].values()) - 1.0


def rated_torque(data, flank=FLANK_DRIVE):
    """
    Return the :class:`RatedTorque` of ``flank`` (definition in the module docstring).

    The root is bracketed from the data's load torque T_1 by factors of 2 and solved by
    Brent's method on the margin ``min(S / S_min) - 1``, which falls with the torque.
    """
    rated = flank_data(data, flank)
    low = high = rated.T_1_N_m if rated.T_1_N_m > 0.0 else 1.0
    for _ in range(60):
        if _margin(rated, high) < 0.0:
            break
        low, high = high, 2.0 * high
    else:
        raise ValueError('no torque up to {:.3g} N*m reaches the minimum safety factors'
                         .format(high))
    for _ in range(60):
        if _margin(rated, low) > 0.0:
            break
        low, high = low / 2.0, low
    else:
        raise ValueError('even {:.3g} N*m exceeds the permissible stresses'.format(low))
    from scipy.optimize import brentq    # here: its import costs start-ups that need none
    torque = brentq(lambda t: _margin(rated, t), low, high, xtol=1e-9 * high, rtol=_RTOL)
    ratios, out = safety_ratios(rated, torque)
    governing = min(ratios, key=ratios.get)
    return RatedTorque(flank, float(torque), governing, out)
