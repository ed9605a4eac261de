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

"""Loading the response surface a monitor configuration names (node and offline tools)."""

import os
import time

from hypoid_ros.monitor.config import NodeConfig
from hypoid_ros.paths import share_path


class StartupError(RuntimeError):
    """Start-up cannot complete (configuration, gear pair or surface); the message says why."""


def _usable(path: str) -> bool:
    """Whether ``path`` exists or could be written (a surface build saves it)."""
    return os.path.exists(path) or os.access(os.path.dirname(path) or '.', os.W_OK)


def default_surface_path(gear_pair_path: str, bundled: bool) -> str:
    """
    Return where the surface of ``gear_pair_path`` is kept when surface_path is empty.

    The bundled gear pair uses the bundled surface file (the one ``build_surface`` writes);
    another gear pair file gets ``<name>_surface.npz`` beside it. Where that cannot be
    written (an installed share directory usually is read-only) and does not exist yet,
    the user cache directory is used instead.
    """
    if bundled:
        candidate = share_path('config', 'gear_pair_surface.npz')
    else:
        stem = os.path.splitext(os.path.basename(gear_pair_path))[0]
        candidate = os.path.join(os.path.dirname(os.path.abspath(gear_pair_path)),
                                 stem + '_surface.npz')
    if _usable(candidate):
        return candidate
    cache = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return os.path.join(cache, 'hypoid_ros', os.path.basename(candidate))


def load_surface(config: NodeConfig, logger=None):
    """Load the response surface named by ``config`` (building it where allowed)."""
    bundled = not config.gear_pair_path
    gear_pair_path = config.gear_pair_path or share_path('config', 'gear_pair.yaml')
    surface_path = config.surface_path or default_surface_path(gear_pair_path, bundled)
    options_path = config.surface_options_path or share_path('config', 'surface.yaml')
    try:
        # Imported here: the surface store pulls in numpy/scipy and the dynamics core, and
        # the node module must stay importable without them (parameter tooling, tests
        # with a surface double).
        from hypoid_ros.surface.options import load_surface_options
        from hypoid_ros.surface.store import load_or_build
    except ImportError as exc:
        raise StartupError(f'hypoid_ros.surface.store is not available: {exc}') from exc
    try:
        options = load_surface_options(options_path)
    except (ValueError, OSError) as exc:
        raise StartupError(f'surface_options_path {options_path!r}: {exc}') from exc
    if config.allow_build:
        directory = os.path.dirname(os.path.abspath(surface_path))
        os.makedirs(directory, exist_ok=True)
    t0 = time.monotonic()
    log = logger.info if logger is not None else None
    try:
        surface = load_or_build(gear_pair_path, surface_path, config.allow_build, options,
                                log=log)
    except (ValueError, OSError, KeyError) as exc:
        raise StartupError(
            f'cannot load the response surface (gear_pair_path={gear_pair_path!r}, '
            f'surface_path={surface_path!r}, allow_build={config.allow_build}): {exc}'
        ) from exc
    if logger is not None:
        origin = getattr(surface, 'metadata', {}).get('origin', 'loaded')
        logger.info(f'surface {surface_path} {origin} in {time.monotonic() - t0:.2f} s '
                    f'({len(surface.critical_speeds)} critical speeds, zeta '
                    f'{surface.zeta:.4f})')
    return surface
