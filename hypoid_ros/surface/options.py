"""
What a response surface covers and how finely: loaded from YAML, validated once.

The options are part of the surface's input hash, so a surface built with other options is
never taken for the current one (docs/theory.md section 12).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import asdict, dataclass
import math

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.errors import ConfigError


class SurfaceOptionsError(ConfigError):
    """An invalid surface option; the message names the field, the value and the range."""


@dataclass(frozen=True)
class SurfaceOptions:
    """Coverage and resolution of a surface; speeds in rpm, torques in N*m (magnitudes)."""

    # Pinion speed range, 0 .. speed_max_rpm; |speed| above it is out of range.
    speed_max_rpm: float = 10000.0
    # Torque magnitude ranges per flank (drive: power flows pinion to gear; coast: reverse).
    # The defaults cover 1.25 times the bundled pair's rated torque on both flanks
    # (docs/theory.md section 12.5: 635.5 N*m, so 794.4 N*m at least); beyond them a query
    # returns a bound.
    drive_torque_max_n_m: float = 812.5
    coast_torque_max_n_m: float = 812.5
    # Speed nodes per damping width zeta * n: each resonance peak has a half-power width of
    # about 2 zeta n_crit, so a geometric grid with ratio 1 + zeta_min / points resolves
    # every peak equally well wherever it sits.
    points_per_damping_width: float = 8.0
    # Below this speed (fraction of speed_max) the grid is uniform: K_v is ~1 there.
    low_speed_fraction: float = 0.001
    # Torque nodes between 0 and the flank's maximum: drive (and coast unless
    # coast_torque_nodes is set, > 0). Defaults: 15.625 N*m apart on drive, 7.8125 on coast.
    torque_nodes: int = 53
    coast_torque_nodes: int = 105
    # Phase samples per mesh cycle when reconstructing the peak force from the harmonics
    # (the peak is then refined by Newton steps, so this only needs to find the right lobe).
    phase_samples: int = 256
    # Critical speeds of modes whose strain energy lies less than this in the mesh are not
    # listed: the mesh hardly excites them.
    min_mesh_energy_fraction: float = 0.01
    # K_v bounds (docs/theory.md section 14): samples of the assumed ranges (a Latin
    # hypercube), levels of the damping ratio they are solved at (the middles of equal
    # strata), and phase samples of each sample's cycle extremes.
    # Separating regime (docs/theory.md section 12.4): the separating nodes sit at fractions
    # of each speed's separation torque (surface.levels); a cell between two levels is split
    # at its midpoint while the interpolated F_max or F_min there differs from the harmonic
    # balance by more than max(fraction x F_max, force) at any checked speed node (every
    # ``separating_check_every``-th); no cell narrower than the smallest step (a fraction
    # of T_sep) is split, and a cell of the base levels at most ``separating_max_depth``
    # times (0: the base levels are kept, their midpoints still checked).
    # The base levels divide [0, 1] of T_sep into this many cells, the two at each end halved
    # (surface.levels.base_levels: 10 gives 0.05, 0.1, 0.15, 0.2, 0.3, ..., 0.9, 0.95).
    separating_level_cells: int = 10
    # Levels below the lowest of those, each half the one above (3: 0.025, 0.0125, 0.00625).
    separating_low_halvings: int = 3
    separating_tolerance_fraction: float = 0.005
    separating_tolerance_n: float = 22.0
    separating_min_level_step: float = 0.0125
    separating_max_depth: int = 1
    separating_check_every: int = 8
    # Level nodes where the harmonic balance settles on no periodic solution take the
    # statistics of the marched motion (theory 13.9, surface.marched_levels): each run of
    # them along a level is marched at its ends and every ``separating_march_every``-th
    # node, for ``separating_march_periods`` mesh periods, the statistics over the last
    # ``separating_march_window``; 0 periods: no march, such nodes stay undefined.
    separating_march_every: int = 16
    separating_march_periods: int = 150
    separating_march_window: int = 100
    # A marched node whose window never saw the steady motion (at low speed a point marches
    # few of its long mesh periods, theory 13.9) is marched again this many times longer
    # (1: not again).
    separating_march_retry: int = 4
    # Where the harmonic balance settled on an orbit, a larger steady motion may coexist (a
    # rattle from the contact start, or the motion an unstable orbit leaves for): every
    # ``separating_two_motion_every``-th speed node's orbits are marched from the contact
    # start, and around a node where the march is larger by more than the tolerance (or
    # next to a marched node) every orbit node is (surface.two_motions); 0: not checked.
    separating_two_motion_every: int = 8
    # The upper orbit of a jump region reaches above T_sep, beside contact: this many levels
    # above the boundary, 1 + k x step of T_sep (surface.above_boundary), where the upper
    # branch is followed (0: none, the torque grid's contact values above T_sep).
    separating_levels_above: int = 6
    separating_step_above: float = 0.05
    # The upper branch is also seeded from the continuation of the periodic solution
    # through its folds at every ``separating_fold_every``-th speed node above 2000 rpm
    # (surface.upper_orbits; 0: not).
    separating_fold_every: int = 64
    uncertainty_samples: int = 64
    damping_levels: int = 8
    bound_phase_samples: int = 32

    def speed_max_rad_s(self):
        """Return the upper speed limit in rad/s."""
        return self.speed_max_rpm * RPM_TO_RAD_S

    def torque_max_n_m(self, flank):
        """Return the torque magnitude limit of ``flank`` ('drive' or 'coast')."""
        return self.drive_torque_max_n_m if flank == 'drive' else self.coast_torque_max_n_m

    def torque_node_count(self, flank):
        """Return the number of torque nodes of ``flank`` ('drive' or 'coast')."""
        if flank == 'coast' and self.coast_torque_nodes > 0:
            return self.coast_torque_nodes
        return self.torque_nodes

    def as_dict(self):
        """Return the options as a plain dict (for hashing and storage)."""
        return asdict(self)


_LIMITS = {
    'speed_max_rpm': (100.0, 100000.0),
    'drive_torque_max_n_m': (1.0e-3, 1.0e6),
    'coast_torque_max_n_m': (1.0e-3, 1.0e6),
    'points_per_damping_width': (2.0, 100.0),
    'low_speed_fraction': (1.0e-5, 0.1),
    'torque_nodes': (3, 1001),
    'coast_torque_nodes': (0, 1001),
    'phase_samples': (32, 8192),
    'min_mesh_energy_fraction': (0.0, 1.0),
    'separating_level_cells': (2, 50),
    'separating_low_halvings': (0, 10),
    'separating_tolerance_fraction': (1.0e-4, 1.0),
    'separating_tolerance_n': (0.0, 1.0e5),
    'separating_min_level_step': (1.0e-3, 0.5),
    'separating_max_depth': (0, 8),
    'separating_check_every': (1, 1000),
    'separating_march_every': (1, 100000),
    'separating_march_periods': (0, 100000),
    'separating_march_window': (1, 100000),
    'separating_march_retry': (1, 64),
    'separating_two_motion_every': (0, 100000),
    'separating_levels_above': (0, 40),
    'separating_step_above': (0.005, 0.5),
    'separating_fold_every': (0, 100000),
    'uncertainty_samples': (8, 4096),
    'damping_levels': (1, 64),
    'bound_phase_samples': (16, 1024),
}


def surface_options_from_dict(data, source='<dict>'):
    """Validate a mapping of option names to values; unknown names are errors."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SurfaceOptionsError('surface', data, 'a mapping of option names', source)
    defaults = SurfaceOptions()
    values = {}
    for name, (lo, hi) in _LIMITS.items():
        value = data.get(name, getattr(defaults, name))
        integer = isinstance(getattr(defaults, name), int)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or (
                integer and not isinstance(value, int)):
            kind = 'an integer' if integer else 'a number'
            raise SurfaceOptionsError('surface.' + name, value, kind, source)
        if not (math.isfinite(value) and lo <= value <= hi):
            raise SurfaceOptionsError('surface.' + name, value, 'in [{}, {}]'.format(lo, hi),
                                      source)
        if name == 'coast_torque_nodes' and 0 < value < 3:
            raise SurfaceOptionsError('surface.' + name, value,
                                      '0 (as torque_nodes) or in [3, 1001]', source)
        values[name] = int(value) if integer else float(value)
    unknown = sorted(set(data) - set(_LIMITS))
    if unknown:
        raise SurfaceOptionsError('surface.' + unknown[0], data[unknown[0]],
                                  'one of ' + ', '.join(sorted(_LIMITS)), source)
    return SurfaceOptions(**values)


def load_surface_options(path):
    """Load options from the ``surface`` mapping of a YAML file (missing file: an error)."""
    try:
        data = safe_yaml.load_file(path)
    except OSError as error:
        raise SurfaceOptionsError('file', str(path), 'a readable YAML file ({})'.format(
            error.strerror), None) from None
    except safe_yaml.YamlError as error:
        raise SurfaceOptionsError('file', str(path), 'valid YAML ({})'.format(error.problem),
                                  None) from None
    if not isinstance(data, dict) or 'surface' not in data:
        raise SurfaceOptionsError('surface', None, 'a top-level `surface:` mapping', str(path))
    return surface_options_from_dict(data['surface'], source=str(path))
