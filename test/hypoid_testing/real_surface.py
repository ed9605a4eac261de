"""
The bundled gear pair's real response surface, once per session.

The session starts from a copy of the bundled surface file and builds only when that file
is stale (the build code or the gear pair changed since it was written): what the tests use
is always the surface the current code computes. Whether the bundled file itself is current
is a golden test of its own (test/surface/test_surface_store.py).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

from hypoid_ros.common.paths import share_path


def gear_pair_path():
    return share_path('config', 'gear_pair.yaml')


def options_path():
    return share_path('config', 'surface.yaml')


def build_once(directory):
    """Return (path, Surface) of the current surface in ``directory`` (copied or built)."""
    import shutil
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import load_or_build
    path = os.path.join(str(directory), 'gear_pair_surface.npz')
    if not os.path.exists(path):
        shutil.copy(share_path('config', 'gear_pair_surface.npz'), path)
    surface = load_or_build(load_gear_pair(gear_pair_path()), path, True,
                            load_surface_options(options_path()))
    return path, surface


def build_fresh():
    """
    Build the bundled gear pair's surface now (``store.build_for``, as validation_report does).

    What the bundled file is compared with (test/surface/test_surface_store.py) and what the
    validation report is generated from (test/validation/test_report.py): one build serves
    both.
    """
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import build_for
    return build_for(load_gear_pair(gear_pair_path()), load_surface_options(options_path()))


# A small surface of the bundled gear pair (up to 1000 rpm, coarse grids, uniform below
# 100 rpm, few uncertainty samples, no second march of the nodes whose window saw no steady
# motion - at these low speeds most of them - and no check for two motions, which finds none
# below 1000 rpm here and costs 4 to 6 s, a march's steps being the same for few points as
# for many; 376 speed nodes, 3 s to build in one process, 856 and 5 s with the geometric
# grid down to 1 rpm): for the tests of the file format, the store and the build command,
# which need a real surface but not the bundled one's size (a save and a checked load of
# that take most of a second each).
COARSE_OPTIONS = dict(speed_max_rpm=1000.0, points_per_damping_width=2.0,
                      low_speed_fraction=0.1, torque_nodes=9,
                      coast_torque_nodes=0, uncertainty_samples=8, damping_levels=2,
                      bound_phase_samples=16, phase_samples=64, separating_level_cells=2,
                      separating_max_depth=0, separating_march_retry=1,
                      separating_two_motion_every=0)


def coarse_options(**changes):
    """Return the SurfaceOptions of COARSE_OPTIONS with ``changes``."""
    from hypoid_ros.surface.options import surface_options_from_dict
    return surface_options_from_dict(dict(COARSE_OPTIONS, **changes))


def build_coarse():
    """Build and return the coarse Surface of the bundled gear pair."""
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.build import build_surface
    return build_surface(load_gear_pair(gear_pair_path()), coarse_options())


def bundled_copy(directory):
    """Copy the bundled surface file into ``directory``; return its path (current, built)."""
    return build_once(directory)[0]


def dangerous_critical(surface, kv_warn, low, high, flank=None, statistic='nominal'):
    """
    Return the dangerous critical speeds between ``low`` and ``high`` rad/s (of ``flank``).

    Dangerous by the band peak of ``statistic`` ('nominal' or 'p95', as the monitor's
    band_statistic).
    """
    from hypoid_ros.monitor.conditions import band_kv_peak
    return [c for c in surface.critical_speeds
            if band_kv_peak(c, statistic) >= kv_warn and low <= c.speed_rad_s <= high
            and flank in (None, c.flank)]


def loading(critical, torque_magnitude):
    """Pinion torque (N*m) at positive speed that loads the flank of ``critical``."""
    return -torque_magnitude if critical.flank == 'coast' else torque_magnitude
