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

"""Locate files shipped with the package (installed share directory or source tree)."""

import os

_PACKAGE = 'hypoid_ros'
_SOURCE_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def share_path(*parts):
    """
    Return the path of a package data file given its parts below the package root.

    Example: ``share_path('config', 'gear_pair.yaml')``.

    The installed share directory (ament index) is preferred; when the package is not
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
    return os.path.join(_SOURCE_ROOT, *parts)
