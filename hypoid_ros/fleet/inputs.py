"""
The bags a command line names: files, bag folders, directories (searched) and globs.

A rosbag2 bag folder (a directory with ``metadata.yaml``, hypoid_ros.bagio.bag_folder) is
one bag however many files its recording was split into; any other directory is searched
recursively for bags: its .mcap files outside bag folders, and its bag folders.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import glob
import os
from typing import Iterable, List

from hypoid_ros.bagio.bag_folder import is_bag_folder

_GLOB_CHARS = set('*?[')


class InputError(ValueError):
    """An input that names no bag; ``str()`` says which."""


def _directory_bags(directory: str) -> List[str]:
    if is_bag_folder(directory):
        return [directory]
    bags = []
    for folder, subfolders, names in os.walk(directory):
        if folder != directory and is_bag_folder(folder):
            bags.append(folder)
            subfolders[:] = []       # a bag folder's files are its own
            continue
        bags.extend(os.path.join(folder, n) for n in names if n.endswith('.mcap'))
        subfolders.sort()
    return sorted(bags)


def expand_inputs(items: Iterable[str]) -> List[str]:
    """
    Return the .mcap files of ``items`` in a stable order, each once.

    A bag folder is one input; another directory gives its bags (recursively, sorted); a
    glob its sorted matches (a matching directory its bags); a plain path is kept as it
    is, existing or not (its analysis then reports the error). Raises InputError for a
    directory or glob without any bag.
    """
    out: List[str] = []
    for item in items:
        if os.path.isdir(item):
            found = _directory_bags(item)
            if not found:
                raise InputError(f'{item}: directory without .mcap files')
        elif _GLOB_CHARS & set(item):
            found = []
            for match in sorted(glob.glob(item, recursive=True)):
                found.extend(_directory_bags(match) if os.path.isdir(match) else [match])
            if not found:
                raise InputError(f'{item}: no file matches')
        else:
            found = [item]
        out.extend(found)
    return list(dict.fromkeys(os.path.normpath(p) for p in out))
