"""
The surface's bounds over the assumed ranges between its nodes, against a direct solve.

docs/theory.md section 14. At random points of both flanks where contact holds (the bounds
are those of the linear model's spread, theory 14.3; below the separation torque the bound
is the nonlinear peak itself), the P5, P50 and P95 of max |F| from the surface's tables,
interpolated bilinearly in speed and torque (scipy's RegularGridInterpolator, not the
query's own arithmetic), against :meth:`~hypoid_ros.dynamics.uncertainty.BoundsSolver.bounds`
at the point itself with the same samples, damping levels and phases as the build. The
P95 is also read through ``Surface.query_arrays`` (what the monitor gets). The tolerance
is that of the separating check: max(0.5 % of the direct value, 22 N).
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

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.dynamics.response import cycle_extrema
from hypoid_ros.dynamics.uncertainty import BoundsSolver
from hypoid_ros.surface.table import P95
from hypoid_ros.validation.separating_accuracy import (
    exact_separation_torque, FLANK_SIGN, tolerance_n)
import numpy as np
from scipy.interpolate import RegularGridInterpolator


@dataclass(frozen=True)
class BoundsAccuracy:
    """Per point: flank, rpm, torque (N*m), [P5, P50, P95] surface and direct (N), ratio."""

    flanks: np.ndarray
    rpm: np.ndarray
    torques_n_m: np.ndarray
    surface_n: np.ndarray
    direct_n: np.ndarray
    query_p95_n: np.ndarray
    # max over the three percentiles and the query's P95 of |error| / tolerance.
    ratios: np.ndarray

    def summary(self):
        """Return a few lines for a benchmark or a report."""
        k = int(np.argmax(self.ratios))
        return ['{} points, over tolerance {}, worst |error| / tolerance {:.3g}: {} {:.1f} rpm '
                '{:.1f} N*m, surface P5/P50/P95 {} N, direct {} N'.format(
                    self.ratios.size, int((self.ratios > 1.0).sum()), self.ratios[k],
                    self.flanks[k], self.rpm[k], self.torques_n_m[k],
                    '/'.join('{:.1f}'.format(v) for v in self.surface_n[k]),
                    '/'.join('{:.1f}'.format(v) for v in self.direct_n[k]))]


def bounds_between_nodes(surface, analysis, rng, count=50):
    """Compare the surface's bounds with direct solves at ``count`` random contact points."""
    options = surface.metadata['options']
    solver = BoundsSolver(analysis, options['uncertainty_samples'], options['damping_levels'],
                          options['bound_phase_samples'])
    per_torque = float(analysis.static_force(1.0))
    flanks = np.where(np.arange(count) % 2 == 0, 'drive', 'coast')
    speeds = rng.uniform(0.0, surface.speed_range_rad_s[1], count)
    torques = np.empty(count)
    surface_n, direct_n = np.empty((count, 3)), np.empty((count, 3))
    for flank in ('drive', 'coast'):
        rows = np.flatnonzero(flanks == flank)
        table = surface.tables[flank]
        t_sep = exact_separation_torque(analysis, flank, speeds[rows])
        # Contact holds above T_sep, with a margin for its interpolation between speed nodes.
        low = np.maximum(1.05 * t_sep, table.torques_n_m[1])
        torques[rows] = rng.uniform(low, table.torques_n_m[-1])
        grid = (surface.speeds_rad_s, table.torques_n_m)
        points = np.column_stack([speeds[rows], torques[rows]])
        for q in range(3):
            surface_n[rows, q] = RegularGridInterpolator(
                grid, table.peak_abs_bounds_n[q])(points)
        static = per_torque * torques[rows]
        contact = analysis.contact_harmonics(speeds[rows], flank)
        extrema = cycle_extrema(contact.coefficients(static), static[None, :])
        linearised = analysis.harmonics(speeds[rows], flank)
        found = solver.bounds(flank, speeds[rows], static, linearised, extrema.peak,
                              extrema.minimum)
        # Every speed against every force; the point is its own speed and force.
        direct_n[rows] = found.peak_abs_n[:, np.arange(rows.size), np.arange(rows.size)].T
    sign = np.array([FLANK_SIGN[f] for f in flanks])
    query = surface.query_arrays(speeds, sign * torques, nearest=False).peak_force_p95_n
    tolerance = tolerance_n(direct_n)
    ratios = np.maximum((np.abs(surface_n - direct_n) / tolerance).max(axis=1),
                        np.abs(query - direct_n[:, P95]) / tolerance[:, P95])
    return BoundsAccuracy(flanks=flanks, rpm=speeds / RPM, torques_n_m=torques,
                          surface_n=surface_n, direct_n=direct_n, query_p95_n=query,
                          ratios=ratios)
