"""
Configuration of the load spectrum and damage sums, validated field by field.

A bad value raises :class:`DurabilityConfigError` naming the field, the value and the
accepted range, as the monitor configuration does.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import asdict, dataclass, fields
import math
from typing import Tuple

# Readings of the S-N curve below its lowest life factor (docs/durability.md section 3):
# Haibach's modified Miner rule, the elementary Miner rule, ISO 10300's curve alone.
BELOW_ENDURANCE_CHOICES = ('haibach', 'elementary', 'none')


class DurabilityConfigError(ValueError):
    """A configuration value is invalid; the message names the field."""

    def __init__(self, field_name: str, message: str):
        super().__init__(f'{field_name}: {message}')
        self.field_name = field_name


def _default_speed_edges():
    return tuple(float(x) for x in range(0, 10001, 500))


def _default_torque_edges():
    # Up to the bundled surface's torque range (812.5 N*m on both flanks, docs/theory.md
    # section 12.5); what lies above the last edge is the report's overflow row.
    return tuple(float(x) for x in range(0, 821, 20))


def _default_range_edges():
    return tuple(float(x) for x in range(0, 801, 20))


def _default_mean_edges():
    return tuple(float(x) for x in range(-400, 401, 20))


@dataclass(frozen=True)
class DurabilityConfig:
    """
    Bins and damage options.

    Bin edges are ascending; a value below the first edge or above the last is counted in
    the first or last bin (the outer bins are open), so no time is lost to the binning.
    Torque bins are of the magnitude |T|; drive (T > 0) and coast (T < 0) have their own
    distributions.
    """

    # Pinion speed bin edges (rpm; the LDD is tabulated in rpm, as drivetrain engineers
    # read it; inputs are rad/s).
    speed_edges_rpm: Tuple[float, ...] = _default_speed_edges()
    # Pinion torque magnitude bin edges (N*m).
    torque_edges_n_m: Tuple[float, ...] = _default_torque_edges()
    # Rainflow matrix: torque range and mean bin edges (N*m).
    rainflow_range_edges_n_m: Tuple[float, ...] = _default_range_edges()
    rainflow_mean_edges_n_m: Tuple[float, ...] = _default_mean_edges()
    # An interval between samples longer than this (s) is a gap: it counts as gap time,
    # not as running at the previous sample's load.
    max_gap_s: float = 1.0
    # Cycles below the S-N curve's lowest permissible stress: 'haibach' (slope 2k - 1,
    # Haibach's modified Miner rule), 'elementary' (slope k continued, the elementary Miner
    # rule) or 'none' (ISO 10300's curve: no damage below its lowest factor).
    below_endurance: str = 'haibach'

    def __post_init__(self):
        for name in ('speed_edges_rpm', 'torque_edges_n_m', 'rainflow_range_edges_n_m',
                     'rainflow_mean_edges_n_m'):
            object.__setattr__(self, name, _edges(name, getattr(self, name)))
        if self.torque_edges_n_m[0] < 0.0:
            raise DurabilityConfigError(
                'torque_edges_n_m', f'{self.torque_edges_n_m[0]!r}: magnitudes, expected '
                'edges >= 0 N*m')
        if self.rainflow_range_edges_n_m[0] < 0.0:
            raise DurabilityConfigError(
                'rainflow_range_edges_n_m', f'{self.rainflow_range_edges_n_m[0]!r}: ranges, '
                'expected edges >= 0 N*m')
        gap = self.max_gap_s
        if isinstance(gap, bool) or not isinstance(gap, (int, float)) or not (
                0.0 < gap < math.inf):
            raise DurabilityConfigError('max_gap_s', f'{gap!r}: expected a number in (0, inf) s')
        object.__setattr__(self, 'max_gap_s', float(gap))
        if self.below_endurance not in BELOW_ENDURANCE_CHOICES:
            raise DurabilityConfigError(
                'below_endurance', f'{self.below_endurance!r}: expected one of '
                + ', '.join(BELOW_ENDURANCE_CHOICES))

    @classmethod
    def from_mapping(cls, values):
        """Build from a mapping of field names (unknown names are an error)."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(str(k) for k in values if k not in names)
        if unknown:
            raise DurabilityConfigError(unknown[0], 'not a durability parameter; expected one '
                                        'of ' + ', '.join(sorted(names)))
        return cls(**dict(values))

    def to_mapping(self):
        """Return the fields as plain Python values (lists for edges)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


def load_durability_config(path):
    """
    Return the :class:`DurabilityConfig` of a YAML mapping file (None: the defaults).

    :raises DurabilityConfigError: the file cannot be read, is not a mapping, or a value is
        invalid; the message names the file and the field.
    """
    if not path:
        return DurabilityConfig()
    from hypoid_ros.common import safe_yaml
    try:
        values = safe_yaml.load_file(path) or {}
    except OSError as exc:
        raise DurabilityConfigError(path, exc.strerror or str(exc)) from None
    except safe_yaml.YamlError as exc:
        raise DurabilityConfigError(exc.source, exc.problem) from None
    if not isinstance(values, dict):
        raise DurabilityConfigError(path, 'expected a mapping of durability options')
    try:
        return DurabilityConfig.from_mapping(values)
    except DurabilityConfigError as exc:
        raise DurabilityConfigError(path, str(exc)) from None


def _edges(name, value):
    try:
        edges = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise DurabilityConfigError(name, f'{value!r}: expected a list of numbers') from None
    if len(edges) < 2:
        raise DurabilityConfigError(name, f'{list(edges)!r}: expected at least 2 edges')
    if not all(math.isfinite(x) for x in edges):
        raise DurabilityConfigError(name, f'{list(edges)!r}: expected finite edges')
    if any(b <= a for a, b in zip(edges, edges[1:])):
        raise DurabilityConfigError(name, f'{list(edges)!r}: expected strictly ascending '
                                    'edges')
    return edges
