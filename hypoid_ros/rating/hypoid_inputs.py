"""
The hypoid inputs ISO 10300-1 starts from, taken or derived by ISO 23509 (docs/rating.md 2).

Each quantity may be given in the ``pair`` block or left out; a left-out one is derived from
the geometry, a given one is checked against the derivation and refused, naming its key,
when the two differ by more than :data:`ANGLE_TOL_DEG` (angles) or :data:`LENGTH_TOL_REL`
(lengths): the published examples round their inputs to three decimals, far inside both.

- offset angles: zeta_mp = beta_m1 - beta_m2 (ISO 23509 formula 72, beta_m1 = beta_m2 +
  zeta_mp); tan zeta_m = tan zeta_mp cos(Sigma - delta_2) / sin Sigma (formula 71 solved for
  zeta_m); zeta_R (root plane) is taken as given and not used by the rating;
- outer wheel size: d_e2 = 2 R_e2 sin delta_2 (the wheel's pitch cone, apex on its axis),
  m_et2 = d_e2 / z_2;
- pressure angles: alpha_eD = alpha_nD - alpha_lim, alpha_eC = alpha_nC + alpha_lim (the
  generated angles are the design ones shifted by the limit pressure angle, ISO 23509; the
  effective ones are the design ones); alpha_lim = alpha_nD - alpha_eD when only alpha_eD
  is given.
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

from hypoid_ros.common.errors import ConfigError as RatingDataError

ANGLE_TOL_DEG = 0.05
LENGTH_TOL_REL = 0.005
_DEG = math.pi / 180.0


def _given(reader, key, lo, hi, unit, lo_open=True):
    if key not in reader.data:
        return None
    return reader.number(key, lo, hi, lo_open=lo_open, unit=unit)


def _check_angle(reader, key, given_deg, derived_rad, rule):
    if given_deg is not None and abs(given_deg - math.degrees(derived_rad)) > ANGLE_TOL_DEG:
        raise RatingDataError('{}.{}'.format(reader.path, key), given_deg,
                              '{:.3f} deg within {} deg ({})'.format(
                                  math.degrees(derived_rad), ANGLE_TOL_DEG, rule),
                              reader.source)


def offset_angles(pair, beta_m1_rad, beta_m2_rad, delta_2_rad, sigma_rad, a_mm):
    """Return (zeta_mp, zeta_m, zeta_R or None) in rad from the spiral angles, checked."""
    zeta_mp = beta_m1_rad - beta_m2_rad
    zeta_m = math.atan(math.tan(zeta_mp) * math.cos(sigma_rad - delta_2_rad)
                       / math.sin(sigma_rad))
    given_mp = _given(pair, 'zeta_mp_deg', -45.0, 45.0, 'deg', lo_open=False)
    given_m = _given(pair, 'zeta_m_deg', -45.0, 45.0, 'deg', lo_open=False)
    given_r = _given(pair, 'zeta_R_deg', -45.0, 45.0, 'deg', lo_open=False)
    if a_mm == 0.0 and abs(math.degrees(zeta_mp)) > ANGLE_TOL_DEG:
        raise RatingDataError('wheel.beta_m_deg', math.degrees(beta_m2_rad),
                              'equal to the pinion spiral angle {:.3f} deg without offset '
                              '(a_mm = 0: zeta_mp = beta_m1 - beta_m2 = 0)'.format(
                                  math.degrees(beta_m1_rad)), pair.source)
    _check_angle(pair, 'zeta_mp_deg', given_mp, zeta_mp, 'beta_m1 - beta_m2, ISO 23509')
    _check_angle(pair, 'zeta_m_deg', given_m, zeta_m,
                 'tan zeta_m = tan zeta_mp cos(Sigma - delta_2) / sin Sigma, ISO 23509')
    if a_mm == 0.0 and given_r not in (None, 0.0):
        raise RatingDataError('pair.zeta_R_deg', given_r, '0 without offset (a_mm = 0)',
                              pair.source)
    return zeta_mp, zeta_m, None if given_r is None else given_r * _DEG


def outer_wheel_size(pair, z_2, delta_2_rad):
    """Return (R_e2, d_e2, m_et2) in mm from whichever of the three the data give."""
    factor = {'d_e2_mm': 1.0, 'm_et2_mm': float(z_2), 'R_e2_mm': 2.0 * math.sin(delta_2_rad)}
    given = {key: _given(pair, key, 0.0, 5000.0 if key != 'm_et2_mm' else 100.0, 'mm')
             for key in factor}
    given = {key: value for key, value in given.items() if value is not None}
    if not given:
        raise RatingDataError('pair.d_e2_mm', None, 'a value (give d_e2_mm, m_et2_mm or '
                              'R_e2_mm)', pair.source)
    reference = next(iter(given))
    d_e2 = given[reference] * factor[reference]
    for key, value in given.items():
        derived = d_e2 / factor[key]
        if abs(value - derived) > LENGTH_TOL_REL * derived:
            raise RatingDataError('pair.' + key, value, '{:.4g} mm within {:g} % ({} from '
                                  'd_e2 = 2 R_e2 sin delta_2 = z_2 m_et2)'.format(
                                      derived, 100.0 * LENGTH_TOL_REL,
                                      'derived from pair.' + reference), pair.source)
    return d_e2 / factor['R_e2_mm'], d_e2, d_e2 / z_2


def limit_pressure_angle(pair, alpha_nD_rad, alpha_nC_rad):
    """Return alpha_lim (rad), given or from alpha_eD; check given effective angles."""
    alpha_lim = _given(pair, 'alpha_lim_deg', -15.0, 15.0, 'deg', lo_open=False)
    alpha_eD = _given(pair, 'alpha_eD_deg', 0.0, 45.0, 'deg')
    alpha_eC = _given(pair, 'alpha_eC_deg', 0.0, 45.0, 'deg')
    if alpha_lim is None:
        if alpha_eD is None:
            raise RatingDataError('pair.alpha_lim_deg', None, 'a value (or alpha_eD_deg, '
                                  'from which alpha_lim = alpha_nD - alpha_eD)', pair.source)
        alpha_lim = math.degrees(alpha_nD_rad) - alpha_eD
        if not -15.0 <= alpha_lim <= 15.0:
            raise RatingDataError('pair.alpha_eD_deg', alpha_eD, 'within 15 deg of alpha_nD '
                                  '(alpha_lim = alpha_nD - alpha_eD in [-15, 15] deg)',
                                  pair.source)
    alpha_lim *= _DEG
    _check_angle(pair, 'alpha_eD_deg', alpha_eD, effective_pressure_angles(
        alpha_nD_rad, alpha_nC_rad, alpha_lim)[0], 'alpha_nD - alpha_lim')
    _check_angle(pair, 'alpha_eC_deg', alpha_eC, effective_pressure_angles(
        alpha_nD_rad, alpha_nC_rad, alpha_lim)[1], 'alpha_nC + alpha_lim')
    return alpha_lim


def effective_pressure_angles(alpha_nD_rad, alpha_nC_rad, alpha_lim_rad):
    """Return (alpha_eD, alpha_eC) in rad: the one sign rule of alpha_lim (ISO 23509)."""
    return alpha_nD_rad - alpha_lim_rad, alpha_nC_rad + alpha_lim_rad
