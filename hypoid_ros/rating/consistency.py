"""
Geometric consistency of rating data: the ISO 23509 relations between given values.

Each value of a rating data set passes its own range check in :mod:`hypoid_ros.rating.data`;
this module checks that the values also describe one gear pair (docs/rating.md section 2).
At the mean point of a bevel or hypoid pair both members share the normal module, and
ISO 23509 ties module, tooth depths and profile shift together:

    m_mn = d_m1 cos(beta_m1) / z_1 = d_m2 cos(beta_m2) / z_2
    z_2 / z_1 = d_m2 cos(beta_m2) / (d_m1 cos(beta_m1))     (hypoid ratio identity)
    h_am1 - h_am2 = (x_hm1 - x_hm2) m_mn                    (h_am = (k_hap + x_hm) m_mn)
    h_fm = (k_hfp - x_hm) m_mn                              (each member)

Tolerance: 0.5 % (relative; for the depths 0.5 % of m_mn). A module written to two decimals
from 1 mm up (0.005 mm) and depths to a hundredth of a millimetre pass; a module taken from
another pinion diameter or depths left at another module's proportions (the error this
guards against: 26 % for the article's pinion diameter) are refused. The data are judged as
the rating uses them, i.e. after a linked gear pair file's ``ratio_identity`` choice.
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
from typing import NamedTuple

from hypoid_ros.common.errors import ConfigError

# Relative tolerance of every relation (module docstring).
TOLERANCE = 0.005


class Relation(NamedTuple):
    """One relation: the key and value checked, the value the other data require."""

    key: str
    value: float
    required: float
    # The relation, with the values it is formed from.
    formula: str
    # Scale of the difference: |value - required| <= TOLERANCE * scale.
    scale: float

    @property
    def holds(self):
        """Tell whether the value is within the tolerance of the required one."""
        return abs(self.value - self.required) <= TOLERANCE * self.scale


def _deg(radians):
    return math.degrees(radians)


def relations(data):
    """
    Return the :class:`Relation` list of a :class:`~hypoid_ros.rating.data.RatingData`.

    Order: the ratio identity first (it does not involve the module), then the module of
    each member, then the tooth depths that scale with the module.
    """
    p, w = data.pinion, data.wheel
    m = data.m_mn_mm
    normal_pitch1 = p.d_m_mm * math.cos(p.beta_m_rad)
    normal_pitch2 = w.d_m_mm * math.cos(w.beta_m_rad)
    teeth_ratio = data.z_2 / data.z_1
    required = normal_pitch2 * data.z_1 / (data.z_2 * math.cos(p.beta_m_rad))
    out = [Relation(
        'pinion.d_m_mm', p.d_m_mm, required,
        'the hypoid ratio identity z_2 / z_1 = d_m2 cos(beta_m2) / (d_m1 cos(beta_m1)): '
        '{} / {} = {:.4f} against {:.5g} mm cos {:.4g} deg / ({:.5g} mm cos {:.4g} deg) = '
        '{:.4f}; it requires d_m1 = {:.4f} mm'.format(
            data.z_2, data.z_1, teeth_ratio, w.d_m_mm, _deg(w.beta_m_rad), p.d_m_mm,
            _deg(p.beta_m_rad), normal_pitch2 / normal_pitch1, required), p.d_m_mm)]
    for name, member, teeth, pitch in (('pinion', p, data.z_1, normal_pitch1),
                                       ('wheel', w, data.z_2, normal_pitch2)):
        out.append(Relation(
            'pair.m_mn_mm', m, pitch / teeth,
            'the {} normal module d_m cos(beta_m) / z = {:.5g} mm cos {:.4g} deg / {} = '
            '{:.4f} mm'.format(name, member.d_m_mm, _deg(member.beta_m_rad), teeth,
                               pitch / teeth), m))
    required = w.h_am_mm + (p.x_hm - w.x_hm) * m
    out.append(Relation(
        'pinion.h_am_mm', p.h_am_mm, required,
        'h_am1 = h_am2 + (x_hm1 - x_hm2) m_mn with h_am2 = {:.5g} mm, x_hm1 = {:.4g}, '
        'x_hm2 = {:.4g}, m_mn = {:.5g} mm: {:.4f} mm'.format(
            w.h_am_mm, p.x_hm, w.x_hm, m, required), m))
    for name, member in (('pinion', p), ('wheel', w)):
        required = (data.k_hfp - member.x_hm) * m
        out.append(Relation(
            '{}.h_fm_mm'.format(name), member.h_fm_mm, required,
            'h_fm = (k_hfp - x_hm) m_mn with k_hfp = {:.4g}, x_hm = {:.4g}, m_mn = {:.5g} mm: '
            '{:.4f} mm'.format(data.k_hfp, member.x_hm, m, required), m))
    return out


def check_consistency(data):
    """
    Refuse rating data whose module, diameters, teeth, spiral angles or depths disagree.

    :param data: :class:`~hypoid_ros.rating.data.RatingData` as the rating uses it.
    :raises ConfigError: (``RatingDataError``) on the first relation that does not hold
        within :data:`TOLERANCE`; the one-line message names the key, its value and the
        relation with the values it is formed from.
    """
    for relation in relations(data):
        if not relation.holds:
            raise ConfigError(relation.key, round(relation.value, 6),
                              'within {:g} % of {}'.format(100.0 * TOLERANCE,
                                                           relation.formula), data.source)
