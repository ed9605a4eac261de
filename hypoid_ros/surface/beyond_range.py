"""
A conservative bound of the mesh forces beyond the surface's torque range (theory 12.5).

Above the separation torque the linear cycle force is ``F(t) = F_bar (1 + S(t)) + A(t)``
(eq. 7.8: S the stiffness part per newton, A the transmission-error part, both fixed at a
speed). ``F_max(F_bar) = max_t [F_bar (1 + S(t)) + A(t)]`` is a maximum of functions affine
in F_bar, hence convex, and its slope never exceeds ``max_t (1 + S)``, its slope for large
F_bar; so beyond the edge torque T_e

    F_max(F_bar) <= F_max(F_bar,e) + (F_bar - F_bar,e) max_t (1 + S)
    F_min(F_bar) >= F_min(F_bar,e) + (F_bar - F_bar,e) min_t (1 + S)

(the minimum is concave with slope at least ``min_t (1 + S)``). The surface stores the two
stiffness factors per speed node and flank; these functions evaluate them.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.dynamics.response import cycle_extrema


def stiffness_factors(harmonics, n_phase):
    """
    Return ``(max_t (1 + S), min_t (1 + S))`` per speed of one flank's harmonics.

    :param harmonics: :class:`hypoid_ros.dynamics.response.MeshForceHarmonics`.
    :param n_phase: phase samples per cycle before the Newton refinement (theory 8.1).
    """
    extrema = cycle_extrema(harmonics.stiffness, 1.0, n_phase=n_phase)
    return extrema.peak, extrema.minimum


def bound_forces(edge_max_n, edge_min_n, static_n, edge_static_n, factor_max, factor_min):
    """
    Return (upper bound of F_max, lower bound of F_min) in N at static force ``static_n``.

    ``edge_*_n``: the linear cycle extremes at the edge static force ``edge_static_n``;
    ``factor_*``: ``max_t (1 + S)`` and ``min_t (1 + S)`` at the same speed. Scalars or
    arrays (eq. 12.5).
    """
    extra = static_n - edge_static_n
    return edge_max_n + extra * factor_max, edge_min_n + extra * factor_min
