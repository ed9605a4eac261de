"""Locate files shipped with the package (installed share directory or source tree)."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

_PACKAGE = 'hypoid_ros'
# hypoid_ros/common/paths.py -> the folder that holds the hypoid_ros package.
_SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _installed_share():
    """
    Return ``<prefix>/share/hypoid_ros`` of the prefix the package is installed in, or None.

    pip and colcon put the package in ``<prefix>/lib/python3.X/site-packages`` and the data
    files in ``<prefix>/share/hypoid_ros``: the share directory is found from the package's
    own location, so an activated venv works without AMENT_PREFIX_PATH.
    """
    site = _SOURCE_ROOT
    prefix = os.path.dirname(os.path.dirname(os.path.dirname(site)))
    share = os.path.join(prefix, 'share', _PACKAGE)
    if os.path.basename(site) in ('site-packages', 'dist-packages') and os.path.isdir(share):
        return share
    return None


def share_path(*parts):
    """
    Return the path of a package data file given its parts below the package root.

    Example: ``share_path('config', 'gear_pair.yaml')``.

    The installed share directory is preferred: the ament index's, else the one beside the
    installed package (a venv activated without AMENT_PREFIX_PATH); when the package is not
    installed, or the file is not in the share directory, the source tree is used.
    """
    try:
        from ament_index_python.packages import get_package_share_directory
        candidate = os.path.join(get_package_share_directory(_PACKAGE), *parts)
        if os.path.exists(candidate):
            return candidate
    except (ImportError, LookupError, OSError, ValueError):
        # Not installed (PackageNotFoundError is a KeyError), no AMENT_PREFIX_PATH
        # (OSError), or no ament_index_python.
        pass
    share = _installed_share()
    if share is not None and os.path.exists(os.path.join(share, *parts)):
        return os.path.join(share, *parts)
    return os.path.join(_SOURCE_ROOT, *parts)


# Where the offline tools write by default, below the current directory.
ANALYSIS_DIR = 'analysis'


def default_output_dir(bag_path=None):
    """Return ``analysis/<bag stem>`` (``analysis`` without a bag): never loose files."""
    if bag_path is None:
        return ANALYSIS_DIR
    return os.path.join(ANALYSIS_DIR, os.path.splitext(os.path.basename(bag_path))[0])
