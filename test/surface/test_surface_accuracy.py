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
The surface against the direct frequency-domain computation at random points.

The tolerance, 0.5 % of K_v, is the accuracy the monitor's thresholds need (warning bands
are set in steps of 0.05 in K_v around 1.5 to 2.5). Half of the points lie within
+/- 2 zeta n_crit of a critical speed, where the response changes fastest.
"""

from pathlib import Path

from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.surface.table import CODE_OK
import numpy as np

GEAR_PAIR = Path(__file__).resolve().parents[2] / 'config' / 'gear_pair.yaml'

POINTS = 10000
TOLERANCE = 0.005


def direct(analysis, speeds, torques):
    """K_v and cycle extremes computed from the dynamics core at each point."""
    kv = np.empty(len(speeds))
    f_min = np.empty(len(speeds))
    f_max = np.empty(len(speeds))
    coast = (torques * speeds < 0.0) | ((speeds == 0.0) & (torques < 0.0))
    for flank, mask in (('drive', ~coast), ('coast', coast)):
        harmonics = analysis.harmonics(speeds[mask], flank)
        static = analysis.static_force(np.abs(torques[mask]))
        extrema = rsp.cycle_extrema(harmonics.te + static[:, None] * harmonics.stiffness,
                                    static)
        kv[mask] = rsp.load_factor(extrema, static, analysis.floor_force)
        f_min[mask] = extrema.minimum
        f_max[mask] = extrema.peak
    return kv, f_max, f_min


def random_points(surface, zeta, rng):
    speed_max = surface.speed_range_rad_s[1]
    lo, hi = surface.torque_range_n_m
    speeds = rng.uniform(0.0, speed_max, POINTS)
    crit = np.array([c.speed_rad_s for c in surface.critical_speeds])
    near = POINTS // 2
    speeds[:near] = crit[rng.integers(0, crit.size, near)] * (
        1.0 + rng.uniform(-2.0 * zeta, 2.0 * zeta, near))
    speeds = np.clip(speeds, 0.0, speed_max)
    direction = np.where(rng.uniform(size=POINTS) < 0.1, -1.0, 1.0)   # reverse running too
    speeds *= direction
    coast = rng.uniform(size=POINTS) < 0.3
    magnitude = np.where(coast, rng.uniform(0.0, -lo, POINTS), rng.uniform(0.0, hi, POINTS))
    torques = np.where(coast, -direction, direction) * magnitude
    return speeds, torques


def test_surface_within_half_percent_of_direct_computation(example_surface):
    analysis = GearPairAnalysis(GEAR_PAIR, warn=False)
    rng = np.random.default_rng(20261213)
    speeds, torques = random_points(example_surface, analysis.config.damping_ratio, rng)
    result = example_surface.query_arrays(speeds, torques)
    assert (result.status == CODE_OK).all()
    kv, f_max, f_min = direct(analysis, speeds, torques)
    kv_error = np.abs(result.kv - kv) / kv
    worst = int(np.argmax(kv_error))
    print('worst K_v error {:.3e} at {:.1f} rpm, {:.2f} N*m'.format(
        kv_error[worst], abs(speeds[worst]) * 30.0 / np.pi, torques[worst]))
    assert kv_error.max() <= TOLERANCE
    # The contact margin, relative to the force that sets K_v.
    reference = np.maximum(analysis.static_force(np.abs(torques)), analysis.floor_force)
    assert (np.abs(result.min_force_n - f_min) / reference).max() <= TOLERANCE
    # Points where the surface and the direct computation disagree on contact loss may only
    # lie within the tolerance of the contact-loss boundary.
    disagree = (result.min_force_n < 0.0) != (f_min < 0.0)
    assert (np.abs(f_min[disagree]) / reference[disagree] <= TOLERANCE).all()


def test_surface_peaks_sit_on_critical_speeds(example_surface):
    """The largest K_v over speed at the load torque lies in a critical-speed band."""
    speeds = np.linspace(1.0, example_surface.speed_range_rad_s[1], 20000)
    result = example_surface.query_arrays(speeds, 100.0)
    peak_speed = speeds[np.argmax(result.kv)]
    zeta = 0.05
    assert any(abs(peak_speed - c.speed_rad_s) <= 2.0 * zeta * c.speed_rad_s
               for c in example_surface.critical_speeds)
