"""
Values derived from a surface, kept for the surface's life (one memo per kind of value).

The band figures, the breach screens and the band names cost more than a short bag's
analysis; a process that analyses many bags with one surface derives them once.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import weakref


def surface_memo():
    """Return a new memo: {surface: {key: value}}, dropped with the surface."""
    return weakref.WeakKeyDictionary()


def memo_of(memo, surface) -> dict:
    """
    Return the values ``memo`` holds for ``surface``, a dict to read and fill.

    A surface that cannot be weakly referenced (a test double) gets an empty dict each
    time: its values are derived at each call.
    """
    try:
        return memo.setdefault(surface, {})
    except TypeError:
        return {}
