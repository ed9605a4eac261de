"""
Surface files: save, load with integrity and input checks, load-or-build (theory 12.3).

A surface file is a numpy ``.npz`` archive (no pickles) holding the grid, the tabulated
values, the full gear pair and surface options it was built from, a SHA-256 of those inputs
(with the dynamics model version, ``hypoid_ros.dynamics.MODEL_VERSION``, and the code of
the surface build, so a change of either invalidates it), a SHA-256 of the arrays, a
SHA-256 of the header (which holds the array one), and a format version. A file whose input
hash differs from the current configuration is never used silently.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import ast
import dataclasses
import functools
import hashlib
import json
import os
from pathlib import Path
import tempfile
import zipfile

from hypoid_ros.common.messages import quote
from hypoid_ros.dynamics import MODEL_VERSION
from hypoid_ros.dynamics.critical_speed import STORED_FIELDS
from hypoid_ros.surface import file_checks
from hypoid_ros.surface.nonlinear_nodes import solvers_by_validity, VALID_NONLINEAR
from hypoid_ros.surface.options import SurfaceOptions
from hypoid_ros.surface.table import critical_speed_items, FLANKS, FlankTable, Surface
import numpy as np

FORMAT_NAME = 'hypoid_ros.surface'
# Version 7: the zero-torque nodes hold the force-free orbit (nonlinear, F = 0), and
# every node names its solver of record (``solver``, theory 13.7). Version 8: the
# separating nodes at fractions of each speed's separation torque (``separating_levels``
# and the ``level_*`` tables, theory 12.4). Version 9: separating nodes without a periodic
# solution hold the marched motion's statistics (``level_solver``, theory 13.9). Version 10:
# where two steady motions coexist a separating node holds the larger, flagged, and the
# smaller beside it (``level_two_motions``, ``level_lower_force_*``, theory 12.4). Version
# 11: the boundary s = 1 is the top level, a node like the others (the contact solution, or
# the upper periodic orbit of a jump region where one coexists with contact there); the
# per-speed contact F_max at T_sep that stood for it (``separation_force_max_n``) is gone.
# Version 12: levels above the boundary (s > 1), holding the contact solution or, flagged,
# the upper orbit of a jump region beside it (surface.above_boundary).
FORMAT_VERSION = 12
# Per flank: node arrays [speed, torque]; per speed the separation torque and the
# stiffness factors of the bound beyond the torque range (theory 12.5); the bounds
# [percentile, speed, torque] with their separating share [speed, torque] (theory 14).
_TABLE_ARRAYS = ('torques_n_m', 'force_max_n', 'force_min_n', 'nonlinear_force_max_n',
                 'nonlinear_force_min_n', 'validity', 'separation_fraction', 'impact',
                 'separation_torque_n_m', 'stiffness_factor_max', 'stiffness_factor_min',
                 'force_max_bounds_n', 'peak_abs_bounds_n', 'bound_separating', 'solver',
                 'separating_levels', 'level_force_max_n', 'level_force_min_n',
                 'level_separation_fraction', 'level_impact', 'level_validity',
                 'level_solver', 'level_two_motions',
                 'level_lower_force_max_n', 'level_lower_force_min_n')
_CODES = ('validity', 'impact', 'solver', 'level_impact', 'level_validity', 'level_solver',
          'level_two_motions')
# Stored as zeros where a table has none (one steady motion at every node).
_ONE_MOTION = ('level_two_motions', 'level_lower_force_max_n', 'level_lower_force_min_n')
# max |F| bounds equal the F_max bounds wherever contact holds: stored only where they
# differ (zeros compress to nothing), restored from them on load. max |F| > 0 at every node
# with any load or excitation, so a stored zero is never a value.
_SAME_AS = ('peak_abs_bounds_n', 'force_max_bounds_n')
_NONLINEAR = ('nonlinear_force_max_n', 'nonlinear_force_min_n')
_ARRAYS = ('speeds_rad_s',) + tuple(
    '{}_{}'.format(f, k) for f in FLANKS for k in _TABLE_ARRAYS)


class SurfaceError(ValueError):
    """A surface file that cannot be used: missing, truncated, corrupt, foreign or stale."""


class StaleSurfaceError(SurfaceError):
    """A sound surface file of another format version or built from other inputs."""


def _jsonable(value):
    if dataclasses.is_dataclass(value):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def code_digest(source: str) -> str:
    """
    Return the SHA-256 of Python source as code: comments, docstrings and layout aside.

    The abstract syntax tree without docstrings is hashed, so that an edit of the prose
    keeps a surface current and an edit of what is computed does not.
    """
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, 'body', None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and isinstance(
                getattr(body[0], 'value', None), ast.Constant) and isinstance(
                body[0].value.value, str):
            node.body = body[1:] or [ast.Pass()]
    return hashlib.sha256(ast.dump(tree, annotate_fields=False).encode()).hexdigest()


@functools.lru_cache(maxsize=1)
def _build_code_digest() -> str:
    """SHA-256 of the code that turns the dynamics results into a surface (and its bounds)."""
    here = Path(__file__).parent
    dynamics = here.parent / 'dynamics'
    # separating.py and nonlinear_nodes.py set the torque nodes below T_sep and at zero.
    sources = (here / 'build.py', here / 'levels.py', here / 'marched_levels.py',
               here / 'two_motions.py', here / 'upper_orbits.py', here / 'separating.py',
               here / 'nonlinear_nodes.py', here / 'above_boundary.py',
               dynamics / 'uncertainty.py', dynamics / 'marching.py',
               dynamics / 'march_steps.py',
               dynamics / 'fold_continuation.py')
    return code_digest('\n'.join(p.read_text(encoding='utf-8') for p in sources))


def input_hash(gear_pair_config, options):
    """Return the SHA-256 identifying what a surface is built from."""
    gear_pair = _jsonable(gear_pair_config)
    # Where the file was read from does not change the model; its contents do.
    gear_pair.pop('source', None)
    payload = {
        'format_version': FORMAT_VERSION,
        'gear_pair': gear_pair,
        'options': options.as_dict(),
        'model_version': MODEL_VERSION,
        'build_code': _build_code_digest(),
    }
    text = json.dumps(payload, sort_keys=True, separators=(',', ':'))
    return hashlib.sha256(text.encode()).hexdigest()


def _arrays_of(surface):
    arrays = {'speeds_rad_s': surface.speeds_rad_s}
    for flank in FLANKS:
        table = surface.tables[flank]
        for name in _TABLE_ARRAYS:
            value = getattr(table, name)
            if value is None and name in _ONE_MOTION:
                value = np.zeros_like(table.level_force_max_n)
            arrays[flank + '_' + name] = value
        if table.solver is None:
            arrays[flank + '_solver'] = solvers_by_validity(table.validity)
        if table.level_solver is None:
            arrays[flank + '_level_solver'] = solvers_by_validity(table.level_validity)
        # Nonlinear forces are stored only where they apply (zeros compress to nothing);
        # elsewhere they equal the linear ones and are restored from them on load.
        nonlinear = table.validity == VALID_NONLINEAR
        for name in _NONLINEAR:
            arrays[flank + '_' + name] = np.where(nonlinear, getattr(table, name), 0.0)
        value, same_as = (getattr(table, name) for name in _SAME_AS)
        arrays[flank + '_' + _SAME_AS[0]] = np.where(value == same_as, 0.0, value)
    return {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in arrays.items()}


def _restored(arrays):
    """Return the stored arrays with the bounds kept only where they differ filled in."""
    arrays = dict(arrays)
    for flank in FLANKS:
        value, same_as = (flank + '_' + name for name in _SAME_AS)
        if arrays[value].shape == arrays[same_as].shape:
            arrays[value] = np.where(arrays[value] == 0.0, arrays[same_as], arrays[value])
    return arrays


def _array_digest(arrays):
    digest = hashlib.sha256()
    for name in _ARRAYS:
        digest.update(name.encode())
        digest.update(np.ascontiguousarray(arrays[name], dtype=np.float64).tobytes())
    return digest.hexdigest()


def _header_digest(header):
    """SHA-256 of the header's fields but its own digest, as canonical JSON."""
    fields = {k: v for k, v in header.items() if k != 'header_sha256'}
    return hashlib.sha256(json.dumps(fields, sort_keys=True, separators=(',', ':'))
                          .encode()).hexdigest()


def save_surface(surface, path):
    """Write ``surface`` to ``path`` atomically (a crash never leaves half a file)."""
    path = Path(path)
    arrays = _arrays_of(surface)
    header = {
        'format': FORMAT_NAME,
        'format_version': FORMAT_VERSION,
        'array_sha256': _array_digest(arrays),
        'pinion_teeth': surface.pinion_teeth,
        'zeta': surface.zeta,
        'critical_speeds': [{name: _jsonable(getattr(c, name)) for name in STORED_FIELDS}
                            for c in surface.critical_speeds],
        'flanks': {f: {'static_force_per_torque': surface.tables[f].static_force_per_torque,
                       'floor_force_n': surface.tables[f].floor_force_n,
                       'pinion_direction': list(surface.tables[f].pinion_direction)}
                   for f in FLANKS},
        'metadata': _jsonable(surface.metadata),
    }
    header['header_sha256'] = _header_digest(header)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, temp = tempfile.mkstemp(prefix=path.name, suffix='.tmp', dir=path.parent)
    try:
        with os.fdopen(handle, 'wb') as stream:
            np.savez_compressed(stream, header=np.array(json.dumps(header, sort_keys=True)),
                                **arrays)
        os.chmod(temp, 0o644)
        os.replace(temp, path)
    except BaseException:
        if os.path.exists(temp):
            os.unlink(temp)
        raise


def load_surface(path, expected_hash=None):
    """
    Read a surface file; raise :class:`SurfaceError` with a clear reason when unusable.

    ``expected_hash``: when given, a file built from other inputs is an error.
    """
    path = Path(path)
    if not path.is_file():
        raise SurfaceError('surface file {} does not exist'.format(path))
    try:
        archive = np.load(path, allow_pickle=False)
        if not isinstance(archive, np.lib.npyio.NpzFile):
            raise SurfaceError('{} holds a single numpy array (.npy), not a surface archive'
                               .format(path))
        with archive:
            if 'header' not in archive.files:
                raise SurfaceError('{} is not a hypoid_ros surface file'.format(path))
            header = json.loads(str(archive['header']))
            # Reported after the format version: another version holds other arrays.
            missing = [n for n in _ARRAYS if n not in archive.files]
            arrays = {name: archive[name] for name in _ARRAYS if name not in missing}
    except SurfaceError:
        raise
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, KeyError) as error:
        raise SurfaceError('{} is not a readable surface file (truncated or corrupt: {})'
                           .format(path, error)) from None
    except RecursionError:
        raise SurfaceError('{}: header nests too deeply to be read: expected a surface '
                           'header'.format(path)) from None
    if not isinstance(header, dict):
        raise SurfaceError('{}: header is a JSON {}, not an object'.format(
            path, type(header).__name__))
    if header.get('format') != FORMAT_NAME:
        raise SurfaceError('{} is not a hypoid_ros surface file'.format(path))
    version = header.get('format_version')
    if isinstance(version, bool) or not isinstance(version, int) or version != FORMAT_VERSION:
        raise StaleSurfaceError('{} has surface format version {}; this version reads {}'
                                .format(path, quote(version), FORMAT_VERSION))
    if missing:
        raise SurfaceError('{} lacks arrays {}'.format(path, ', '.join(missing)))
    try:
        file_checks.check_depth(header)
        if _header_digest(header) != header.get('header_sha256'):
            raise SurfaceError('{} is corrupt: its header does not match its checksum'
                               .format(path))
        file_checks.check_header(header, FLANKS)
        file_checks.check_numeric(arrays)
        if _array_digest(arrays) != header['array_sha256']:
            raise SurfaceError('{} is corrupt: its data do not match their checksum'
                               .format(path))
        arrays = _restored(arrays)
        # Checked even when the checksum matches: a writer can save a broken surface.
        file_checks.check_arrays(arrays, FLANKS)
    except file_checks.ContentError as error:
        raise SurfaceError('{}: {}'.format(path, error)) from None
    metadata = header['metadata']
    if expected_hash is not None and metadata.get('input_hash') != expected_hash:
        raise StaleSurfaceError(
            '{} was built from other inputs (input hash {}..., current configuration {}...): '
            'rebuild it with `build_surface`'.format(
                path, str(metadata.get('input_hash'))[:12], expected_hash[:12]))
    tables = {}
    for flank in FLANKS:
        scalars = header['flanks'][flank]
        named = {name: arrays[flank + '_' + name] for name in _TABLE_ARRAYS}
        for name in _CODES:
            named[name] = named[name].astype(np.int8)
        nonlinear = named['validity'] == VALID_NONLINEAR
        for name, linear in zip(_NONLINEAR, ('force_max_n', 'force_min_n')):
            named[name] = np.where(nonlinear, named[name], named[linear])
        tables[flank] = FlankTable(
            **named,
            static_force_per_torque=float(scalars['static_force_per_torque']),
            floor_force_n=float(scalars['floor_force_n']),
            pinion_direction=tuple(float(v) for v in scalars['pinion_direction']))
    return Surface(arrays['speeds_rad_s'], tables, header['pinion_teeth'],
                   critical_speed_items(header['critical_speeds']), header['zeta'], metadata)


def build_for(gear_pair, options=None, progress=None, processes=None):
    """
    Build the surface of a parsed gear pair, with its input hash and source recorded.

    ``processes``: as :func:`~hypoid_ros.surface.build.build_surface`'s; by default the two
    flanks build side by side where this process may use two CPUs.
    """
    from hypoid_ros.surface.build import build_surface
    options = SurfaceOptions() if options is None else options
    if processes is None:
        processes = min(len(FLANKS), len(os.sched_getaffinity(0)))
    metadata = {'input_hash': input_hash(gear_pair, options),
                'gear_pair_file': str(gear_pair.source),
                'gear_pair': _jsonable(gear_pair)}
    return build_surface(gear_pair, options, metadata=metadata, progress=progress,
                         processes=processes)


def load_or_build(gear_pair, surface_path, allow_build, options=None, log=None,
                  progress=None, warn=None, processes=None):
    """
    Return the surface for a parsed gear pair, reusing ``surface_path`` when it is current.

    ``gear_pair``: a GearPairConfig (hypoid_ros.dynamics.config.load_gear_pair). A missing,
    unreadable or stale file is rebuilt (and saved) when ``allow_build``; otherwise
    :class:`SurfaceError` says what is wrong. ``log``: callable(str) told what happened.
    ``warn``: callable(str) told instead when an existing file was damaged (unreadable,
    corrupt, failing its checks: a disk or a writer at fault, unlike a missing file or one
    built from other inputs); the built surface then carries the reason in
    ``metadata['rebuilt_damaged']``. ``processes``: as :func:`build_for`'s.
    """
    options = SurfaceOptions() if options is None else options
    expected = input_hash(gear_pair, options)
    existed = Path(surface_path).is_file()
    try:
        surface = load_surface(surface_path, expected_hash=expected)
        surface.metadata['origin'] = 'loaded'
        return surface
    except SurfaceError as error:
        if not allow_build:
            raise
        damaged = existed and not isinstance(error, StaleSurfaceError)
        tell = warn if damaged and warn is not None else log
        if tell:
            tell('{}; building a new surface'.format(error))
        reason = str(error)
    surface = build_for(gear_pair, options, progress=progress, processes=processes)
    save_surface(surface, surface_path)
    surface.metadata['origin'] = 'built'
    if damaged:
        surface.metadata['rebuilt_damaged'] = reason
    return surface
