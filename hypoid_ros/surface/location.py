"""
Where the response surface of a gear pair lives, and how it is loaded: one rule for all.

The monitor node, ``build_surface`` and ``analyze`` find the gear pair, the surface options
and the surface file here and load the surface with :func:`load_configured_surface`, so
they agree on which file belongs to which gear pair. This module imports nothing heavy
(the surface store, numpy and the dynamics core are loaded when a surface is), so the
node module stays importable without them.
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
import time
from typing import Callable, NamedTuple, Optional

from hypoid_ros.common.paths import share_path

BUNDLED_GEAR_PAIR = ('config', 'gear_pair.yaml')
BUNDLED_SURFACE = ('config', 'gear_pair_surface.npz')
BUNDLED_OPTIONS = ('config', 'surface.yaml')


class SurfaceLoadError(ValueError):
    """The surface cannot be had (options, gear pair or file); the message says why."""


class SurfaceFiles(NamedTuple):
    """The files one surface is made from and kept in."""

    gear_pair_path: str
    surface_path: str
    options_path: str


def _usable(path: str) -> bool:
    """Whether ``path`` exists or could be written (a surface build saves it)."""
    return os.path.exists(path) or os.access(os.path.dirname(path) or '.', os.W_OK)


def default_surface_path(gear_pair_path: str, bundled: bool) -> str:
    """
    Return where the surface of ``gear_pair_path`` is kept when no file is named.

    The bundled gear pair uses the bundled surface file; another gear pair file gets
    ``<name>_surface.npz`` beside it. Where that cannot be written (an installed share
    directory usually is read-only) and does not exist yet, the user cache directory is
    used instead.
    """
    if bundled:
        candidate = share_path(*BUNDLED_SURFACE)
    else:
        stem = os.path.splitext(os.path.basename(gear_pair_path))[0]
        candidate = os.path.join(os.path.dirname(os.path.abspath(gear_pair_path)),
                                 stem + '_surface.npz')
    if _usable(candidate):
        return candidate
    cache = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return os.path.join(cache, 'hypoid_ros', os.path.basename(candidate))


def surface_files(gear_pair_path: str = '', surface_path: str = '',
                  options_path: str = '') -> SurfaceFiles:
    """Resolve the three paths; empty ones take the bundled files or the default place."""
    bundled = not gear_pair_path
    gear_pair_path = gear_pair_path or share_path(*BUNDLED_GEAR_PAIR)
    return SurfaceFiles(
        gear_pair_path, surface_path or default_surface_path(gear_pair_path, bundled),
        options_path or share_path(*BUNDLED_OPTIONS))


def load_configured_surface(files: SurfaceFiles, allow_build: bool,
                            log: Optional[Callable[[str], None]] = None, progress=None,
                            warn: Optional[Callable[[str], None]] = None):
    """
    Load the surface of ``files`` (building and saving it where allowed and needed).

    Raises SurfaceLoadError naming the file at fault. ``log``: told what happened,
    including the time taken; ``warn``: told instead that a damaged file is rebuilt
    (hypoid_ros.surface.store.load_or_build).
    """
    from hypoid_ros.dynamics.config import load_gear_pair
    from hypoid_ros.surface.options import load_surface_options
    from hypoid_ros.surface.store import load_or_build
    try:
        options = load_surface_options(files.options_path)
    except (ValueError, OSError) as exc:
        raise SurfaceLoadError(f'surface_options_path {files.options_path!r}: {exc}') from exc
    t0 = time.monotonic()
    try:
        gear_pair = load_gear_pair(files.gear_pair_path)
        if allow_build:
            os.makedirs(os.path.dirname(os.path.abspath(files.surface_path)), exist_ok=True)
        surface = load_or_build(gear_pair, files.surface_path, allow_build, options, log=log,
                                progress=progress, warn=warn)
    except (ValueError, OSError, KeyError) as exc:
        raise SurfaceLoadError(
            f'cannot load the response surface (gear_pair_path={files.gear_pair_path!r}, '
            f'surface_path={files.surface_path!r}, allow_build={allow_build}): {exc}'
        ) from exc
    if log is not None:
        origin = surface.metadata.get('origin', 'loaded')
        log(f'surface {files.surface_path} {origin} in {time.monotonic() - t0:.2f} s '
            f'({len(surface.critical_speeds)} critical speeds, zeta {surface.zeta:.4f})')
    return surface
