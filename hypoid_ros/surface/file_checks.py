"""
Content checks of a surface file, run on every load (theory 12.3).

The checksums only prove that the header and the arrays are the ones the writer saved;
these checks prove that they form a surface the query can use (docs/theory.md section 12):
a strictly increasing speed axis [rad/s] and torque axes [N*m] starting at or above 0; per
flank, node tables of shape (speeds, torques) with finite values: forces [N] with
F_min <= F_max, validity and impact codes of their code sets, separation fractions in
[0, 1]; a finite separation torque >= 0 and stiffness factors with
0 < min_t (1 + S) <= max_t (1 + S) (section 12.5) per speed; the bounds of section 14; and
a header holding every field the package reads, each of its type and in its range. Each
failure is one message naming the field (the store adds the file).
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

from hypoid_ros.common.messages import quote
from hypoid_ros.dynamics.critical_speed import STORED_FIELDS
from hypoid_ros.dynamics.nonlinear import IMPACT_DOUBLE, IMPACT_NONE, IMPACT_SINGLE
from hypoid_ros.surface.nonlinear_nodes import (
    SOLVER_HARMONIC_BALANCE, SOLVER_LINEAR, SOLVER_NAMES, SOLVER_TIME_INTEGRATION, VALID_LINEAR,
    VALID_NONLINEAR, VALID_UNDEFINED)
import numpy as np

_HEADER_FIELDS = ('format', 'format_version', 'array_sha256', 'header_sha256',
                  'pinion_teeth', 'zeta', 'critical_speeds', 'flanks', 'metadata')
_DIGEST_FIELDS = ('array_sha256', 'header_sha256')
_FLANK_FIELDS = ('static_force_per_torque', 'floor_force_n', 'pinion_direction')
# A file stores these; the monitor's band figures are not stored.
_CRITICAL_SPEED_FIELDS = STORED_FIELDS
# Deepest nesting of a sound header (metadata.gear_pair.<block>.<list>): far below this.
MAX_HEADER_DEPTH = 16
# A damping ratio of an underdamped mode: the half-power band omega (1 +/- zeta) (theory 5.4).
_DAMPING = dict(low=0.0, high=1.0, high_open=True)
_POSITIVE = dict(low=0.0, low_open=True)
# Per stored field of a critical speed (all set by the build, theory 12.2): its check;
# ``flank``, one of the file's flanks, is checked with them.
# A band's K_v peak is at least 1 (no dynamic load, surface.build._band_peak).
CRITICAL_SPEED_CHECKS = {
    'speed_rad_s': lambda v, w: _finite_number(v, w, **_POSITIVE),
    'frequency_hz': lambda v, w: _finite_number(v, w, **_POSITIVE),
    'mode_index': lambda v, w: _integer(v, w, 0),
    'mode_label': lambda v, w: _text(v, w),
    'harmonic': lambda v, w: _integer(v, w, 1),
    'damping_ratio': lambda v, w: _finite_number(v, w, **_DAMPING),
    'mesh_energy_fraction': lambda v, w: _finite_number(v, w, low=0.0, high=1.0),
    'kv_peak': lambda v, w: _finite_number(v, w, low=1.0),
    'kv_peak_p95': lambda v, w: _finite_number(v, w, low=1.0),
}
# Metadata the package reads back (the build's facts, theory 12.3); the input hash, the gear
# pair and its file are there when the surface was built for a gear pair file.
_METADATA_CHECKS = {
    'build_seconds': lambda v, w: _finite_number(v, w, low=0.0),
    'options': lambda v, w: _mapping(v, w),
    'dof_model': lambda v, w: _text(v, w),
    'damping_model': lambda v, w: _text(v, w),
    'bound_samples': lambda v, w: _integer(v, w, 1),
    'bound_damping_cases': lambda v, w: _integer(v, w, 1),
    'separating_error': lambda v, w: _mapping(v, w),
}
_OPTIONAL_METADATA_CHECKS = {
    'input_hash': lambda v, w: _digest(v, w),
    'gear_pair_file': lambda v, w: _text(v, w),
    'gear_pair': lambda v, w: _mapping(v, w),
}
_SEPARATING_ERROR_CHECKS = {
    'worst_over_tolerance': lambda v, w: _finite_number(v, w, low=0.0),
    'worst_n': lambda v, w: _finite_number(v, w, low=0.0),
    'midpoint_checks': lambda v, w: _integer(v, w, 0),
    'unchecked_cells': lambda v, w: _integer(v, w, 0),
    'levels': lambda v, w: _integer(v, w, 1),
    'solved_share': lambda v, w: _finite_number(v, w, low=0.0, high=1.0),
}
# Node codes: validity and solver of record (surface.nonlinear_nodes VALID_*, SOLVER_*)
# and impact (dynamics.nonlinear IMPACT_NONE, IMPACT_SINGLE, IMPACT_DOUBLE).
CODE_SETS = {'validity': (VALID_LINEAR, VALID_NONLINEAR, VALID_UNDEFINED),
             'impact': (IMPACT_NONE, IMPACT_SINGLE, IMPACT_DOUBLE),
             'solver': tuple(range(len(SOLVER_NAMES)))}
# A separating node: none (undefined), the harmonic balance or the marched motion (13.9).
_LEVEL_SOLVERS = (SOLVER_LINEAR, SOLVER_HARMONIC_BALANCE, SOLVER_TIME_INTEGRATION)
# The length of a unit force direction may differ from 1 by the rounding of its three parts.
_UNIT_TOLERANCE = 1e-9


class ContentError(ValueError):
    """A surface file whose contents are unusable; ``str()`` names the field."""


def check_depth(header):
    """Check the header nests no deeper than a sound one (its checks recurse over it)."""
    level = [header]
    for _ in range(MAX_HEADER_DEPTH + 1):
        level = [v for item in level if isinstance(item, (dict, list))
                 for v in (item.values() if isinstance(item, dict) else item)]
        if not level:
            return
    raise ContentError('header nests deeper than {} levels: expected a surface header'
                       .format(MAX_HEADER_DEPTH))


def check_header(header, flanks):
    """Check the header is a mapping with every field the loader reads, each in range."""
    if not isinstance(header, dict):
        raise ContentError('header is a JSON {}, not an object'.format(type(header).__name__))
    _require(header, _HEADER_FIELDS, 'header')
    for name in _DIGEST_FIELDS:
        _digest(header[name], 'header field ' + name)
    _check_metadata(header['metadata'], flanks)
    _mapping(header['flanks'], 'header field flanks')
    _require(header['flanks'], flanks, 'header field flanks')
    for flank in flanks:
        _check_flank(header['flanks'][flank], 'header field flanks.{}'.format(flank))
    _integer(header['pinion_teeth'], 'header field pinion_teeth', 1)
    _finite_number(header['zeta'], 'header field zeta', **_DAMPING)
    if not isinstance(header['critical_speeds'], list):
        raise ContentError('header field critical_speeds = {}: expected a list'.format(
            quote(header['critical_speeds'])))
    for index, item in enumerate(header['critical_speeds']):
        where = 'header field critical_speeds[{}]'.format(index)
        _mapping(item, where)
        _require(item, _CRITICAL_SPEED_FIELDS, where)
        unknown = sorted(set(item) - set(_CRITICAL_SPEED_FIELDS))
        if unknown:
            raise ContentError('{} has unknown field {}'.format(where, quote(unknown[0])))
        for name, check in CRITICAL_SPEED_CHECKS.items():
            check(item[name], '{}.{}'.format(where, name))
        if not isinstance(item['flank'], str) or item['flank'] not in flanks:
            raise ContentError('{}.flank = {}: expected one of {}'.format(
                where, quote(item['flank']), ', '.join(flanks)))


def _check_flank(scalars, where):
    """Check the flank constants: g = F_bar / |T| > 0, F_floor >= 0, a unit direction."""
    _mapping(scalars, where)
    _require(scalars, _FLANK_FIELDS, where)
    _finite_number(scalars['static_force_per_torque'], where + '.static_force_per_torque',
                   **_POSITIVE)
    _finite_number(scalars['floor_force_n'], where + '.floor_force_n', low=0.0)
    direction = scalars['pinion_direction']
    if not (isinstance(direction, list) and len(direction) == 3):
        raise ContentError('{}.pinion_direction = {}: expected 3 numbers'.format(
            where, quote(direction)))
    for value in direction:
        _finite_number(value, where + '.pinion_direction')
    if abs(math.hypot(*direction) - 1.0) > _UNIT_TOLERANCE:
        raise ContentError('{}.pinion_direction = {}: expected a unit vector (length {:.12g})'
                           .format(where, quote(direction), math.hypot(*direction)))


def _check_metadata(metadata, flanks):
    where = 'header field metadata'
    _mapping(metadata, where)
    _require(metadata, _METADATA_CHECKS, where)
    for checks in (_METADATA_CHECKS, _OPTIONAL_METADATA_CHECKS):
        for name, check in checks.items():
            if name in metadata:
                check(metadata[name], '{}.{}'.format(where, name))
    where += '.separating_error'
    for flank, item in metadata['separating_error'].items():
        if flank not in flanks:
            raise ContentError('{} has unknown flank {}'.format(where, quote(flank)))
        inner = '{}.{}'.format(where, flank)
        _mapping(item, inner)
        _require(item, _SEPARATING_ERROR_CHECKS, inner)
        for name, check in _SEPARATING_ERROR_CHECKS.items():
            check(item[name], '{}.{}'.format(inner, name))


def check_numeric(arrays):
    """Check that every array holds numbers (the checksum is computed on float64)."""
    for name, values in arrays.items():
        if values.dtype.kind not in 'fiu':
            raise ContentError('{} holds {} values: expected numbers'.format(
                name, values.dtype))


def check_arrays(arrays, flanks):
    """Check axes, table shapes, finiteness and ranges of the arrays of a surface file."""
    speeds = arrays['speeds_rad_s']
    _increasing_axis(speeds, 'speeds_rad_s', 'speed')
    _starts_at_zero_or_above(speeds, 'speeds_rad_s', 'rad/s', 'speed magnitudes')
    for flank in flanks:
        name = flank + '_torques_n_m'
        torques = arrays[name]
        _increasing_axis(torques, name, 'torque')
        _starts_at_zero_or_above(torques, name, 'N*m', 'torque magnitudes')
        shape = (speeds.size, torques.size)
        for low, high in (('force_min_n', 'force_max_n'),
                          ('nonlinear_force_min_n', 'nonlinear_force_max_n')):
            for kind in (high, low):
                _node_table(arrays, '{}_{}'.format(flank, kind), shape)
            _ordered(arrays, flank, low, high)
        for kind, codes in CODE_SETS.items():
            _codes(arrays, '{}_{}'.format(flank, kind), shape, codes)
        _fraction(arrays, flank + '_separation_fraction', shape)
        name = flank + '_separation_torque_n_m'
        _node_table(arrays, name, shape[:1])
        negative = np.flatnonzero(arrays[name] < 0.0)
        if negative.size:
            raise ContentError('{} = {} N*m at index {}: expected a torque >= 0'.format(
                name, quote(float(arrays[name][negative[0]])), int(negative[0])))
        _stiffness_factors(arrays, flank, speeds.size)
        _check_bounds(arrays, flank, shape)
        _check_levels(arrays, flank, speeds.size)


def _check_levels(arrays, flank, n_speed):
    """Separating nodes (theory 12.4): levels > 0 ascending, the boundary 1 among them."""
    name = flank + '_separating_levels'
    levels = arrays[name]
    if levels.ndim != 1 or levels.size < 2:
        raise ContentError('{} has shape {}: expected at least one level and the boundary'
                           .format(name, levels.shape))
    _finite_array(levels, name)
    if not (levels > 0.0).all() or (np.diff(levels) <= 0.0).any() or \
            not (levels == 1.0).any() or levels[0] >= 1.0:
        raise ContentError('{} = {}: expected fractions of the separation torque, ascending, '
                           'positive, the boundary 1 among them with a level below it'.format(
                               name, quote(levels.tolist())))
    shape = (n_speed, levels.size)
    axes = '(speeds, levels)'
    for kind in ('level_force_max_n', 'level_force_min_n'):
        _node_table(arrays, '{}_{}'.format(flank, kind), shape, axes)
    _ordered(arrays, flank, 'level_force_min_n', 'level_force_max_n')
    _fraction(arrays, flank + '_level_separation_fraction', shape, axes)
    for kind, codes in (('level_impact', CODE_SETS['impact']),
                        ('level_validity', (VALID_NONLINEAR, VALID_UNDEFINED)),
                        ('level_solver', _LEVEL_SOLVERS)):
        _codes(arrays, '{}_{}'.format(flank, kind), shape, codes, axes)
    # A separating node has a value exactly where a solver gave it one.
    name = flank + '_level_solver'
    mismatch = (arrays[name] == SOLVER_LINEAR) != (
        arrays[flank + '_level_validity'] == VALID_UNDEFINED)
    if mismatch.any():
        index = tuple(int(i) for i in np.argwhere(mismatch)[0])
        raise ContentError('{} = {} at index {} disagrees with {}_level_validity: expected '
                           'no solver ({}) exactly where undefined'.format(
                               name, quote(float(arrays[name][index])), index, flank,
                               SOLVER_LINEAR))
    # Where two steady motions coexist (theory 12.4): the smaller beside the node's larger.
    _codes(arrays, flank + '_level_two_motions', shape, (0, 1), axes)
    for kind in ('level_lower_force_max_n', 'level_lower_force_min_n'):
        _node_table(arrays, '{}_{}'.format(flank, kind), shape, axes)
    _ordered(arrays, flank, 'level_lower_force_min_n', 'level_lower_force_max_n')
    two = arrays[flank + '_level_two_motions'] == 1
    above = np.argwhere(two & (arrays[flank + '_level_lower_force_max_n'] >
                               arrays[flank + '_level_force_max_n']))
    if above.size:
        raise ContentError('{f}_level_lower_force_max_n above {f}_level_force_max_n at index '
                           '{k}: expected the smaller of two motions'.format(
                               f=flank, k=tuple(int(i) for i in above[0])))


def _codes(arrays, name, shape, codes, axes=None):
    """Check that array ``name`` has ``shape`` and holds only ``codes``."""
    _node_table(arrays, name, shape, axes)
    foreign = ~np.isin(arrays[name], codes)
    if foreign.any():
        index = tuple(int(i) for i in np.argwhere(foreign)[0])
        raise ContentError('{} holds code {} at index {}: expected one of {}'.format(
            name, quote(float(arrays[name][index])), index, ', '.join(str(c) for c in codes)))


def _node_table(arrays, name, shape, axes=None):
    """Check that array ``name`` has ``shape`` (``axes`` names its axes), all finite."""
    table = arrays[name]
    if table.shape != shape:
        axes = axes or ('(speeds, torques)' if len(shape) == 2 else '(speeds,)')
        raise ContentError('{} has shape {}: expected {} = {}'.format(
            name, table.shape, axes, shape))
    _finite_array(table, name)


def _ordered(arrays, flank, low, high):
    """Check that the smallest force of a cycle is not above its largest."""
    above = np.argwhere(arrays[flank + '_' + low] > arrays[flank + '_' + high])
    if above.size:
        raise ContentError('{f}_{lo} above {f}_{hi} at index {k}: expected min <= max'.format(
            f=flank, lo=low, hi=high, k=tuple(int(i) for i in above[0])))


def _fraction(arrays, name, shape, axes=None):
    """Check a share of the cycle or of the samples: finite, in [0, 1]."""
    _node_table(arrays, name, shape, axes)
    if ((arrays[name] < 0.0) | (arrays[name] > 1.0)).any():
        raise ContentError('{} holds a share outside [0, 1]'.format(name))


def _starts_at_zero_or_above(values, name, unit, what):
    if values[0] < 0.0:
        raise ContentError('{} starts at {} {}: expected {} >= 0'.format(
            name, quote(float(values[0])), unit, what))


def _stiffness_factors(arrays, flank, n_speed):
    """Check max_t (1 + S) >= min_t (1 + S) > 0 per speed: the bound of theory 12.5."""
    high = arrays[flank + '_stiffness_factor_max']
    low = arrays[flank + '_stiffness_factor_min']
    for kind in ('max', 'min'):
        _node_table(arrays, '{}_stiffness_factor_{}'.format(flank, kind), (n_speed,))
    bad = np.flatnonzero(~((low > 0.0) & (high >= low)))
    if bad.size:
        k = int(bad[0])
        raise ContentError(
            '{f}_stiffness_factor_min = {lo}, {f}_stiffness_factor_max = {hi} at index {k}: '
            'expected 0 < min <= max (a mesh stiffness that stays positive)'.format(
                f=flank, lo=float(low[k]), hi=float(high[k]), k=k))


def _check_bounds(arrays, flank, shape):
    """Bounds: finite, shaped (3 percentiles, speeds, torques), P5 <= P50 <= P95 (theory 14)."""
    for kind in ('force_max_bounds_n', 'peak_abs_bounds_n'):
        name = '{}_{}'.format(flank, kind)
        table = arrays[name]
        if table.shape != (3,) + shape:
            raise ContentError('{} has shape {}: expected (3 percentiles, speeds, torques) = '
                               '{}'.format(name, table.shape, (3,) + shape))
        _finite_array(table, name)
        disorder = np.diff(table, axis=0) < 0.0
        if disorder.any():
            index = tuple(int(i) for i in np.argwhere(disorder)[0])
            raise ContentError('{} has percentiles out of order (P{} above the next at '
                               'index {})'.format(name, (5, 50)[index[0]], index[1:]))
    _fraction(arrays, flank + '_bound_separating', shape)


def _require(mapping, names, where):
    for name in names:
        if name not in mapping:
            raise ContentError('{} lacks field {}'.format(where, name))


def _finite_number(value, where, low=None, high=None, low_open=False, high_open=False):
    """Check a JSON number: finite, within the bounds given (open or closed)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value) or \
            (low is not None and (value <= low if low_open else value < low)) or \
            (high is not None and (value >= high if high_open else value > high)):
        raise ContentError('{} = {}: expected a finite number{}'.format(
            where, quote(value), _range_text(low, high, low_open, high_open)))


def _range_text(low, high, low_open, high_open):
    if low is not None and high is not None:
        return ' in {}{:g}, {:g}{}'.format('(' if low_open else '[', low, high,
                                           ')' if high_open else ']')
    if low is not None:
        return ' {} {:g}'.format('>' if low_open else '>=', low)
    if high is not None:
        return ' {} {:g}'.format('<' if high_open else '<=', high)
    return ''


def _integer(value, where, low):
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ContentError('{} = {}: expected an integer >= {}'.format(where, quote(value), low))


def _text(value, where):
    if not isinstance(value, str) or not value:
        raise ContentError('{} = {}: expected a non-empty text'.format(where, quote(value)))


def _mapping(value, where):
    if not isinstance(value, dict):
        raise ContentError('{} = {}: expected an object'.format(where, quote(value)))


def _digest(value, where):
    """Check a SHA-256 as the store writes it: 64 lower-case hexadecimal digits."""
    if not (isinstance(value, str) and len(value) == 64 and
            all(c in '0123456789abcdef' for c in value)):
        raise ContentError('{} = {}: expected a SHA-256 (64 hexadecimal digits)'.format(
            where, quote(value)))


def _finite_array(values, name):
    bad = ~np.isfinite(values)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ContentError('{} holds a non-finite value ({} at index {})'.format(
            name, values[index], index))


def _increasing_axis(values, name, what):
    if values.ndim != 1 or values.size < 2:
        raise ContentError('{} has shape {}: expected a {} axis of at least 2 nodes'.format(
            name, values.shape, what))
    _finite_array(values, name)
    steps = np.diff(values)
    if not (steps > 0).all():
        index = int(np.argmax(~(steps > 0)))
        raise ContentError('{} is not strictly increasing ({} then {} at index {})'.format(
            name, values[index], values[index + 1], index + 1))
