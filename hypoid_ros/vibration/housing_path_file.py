"""
The housing transfer path as a file: what the node's ``vibration_transfer_path`` names.

A YAML mapping ``housing_path: {gain: <m/s^2 per N>, mode_hz: <Hz>, damping_ratio: <->}``
(the fields of :class:`~hypoid_ros.vibration.records.HousingPath`); ``mode_hz: .inf`` is
a rigid housing (the gain alone). Read with the project's bounded YAML loader; a bad
file raises :class:`HousingPathFileError` naming the file and the field.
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
import os

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.vibration.records import HousingPath

KEY = 'housing_path'


class HousingPathFileError(ConfigError):
    """A housing path file that cannot be used: ``str()`` names the file and the field."""


def _number(section, name, path, accepted, valid):
    value = section.get(name)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not valid(value):
        raise HousingPathFileError(f'{KEY}.{name}', value, accepted, path)
    return float(value)


def load_housing_path(path) -> HousingPath:
    """Read a HousingPath from ``path``; raise HousingPathFileError (or OSError)."""
    path = os.fspath(path)
    try:
        data = safe_yaml.load_file(path)
    except safe_yaml.YamlError as exc:
        raise HousingPathFileError('<file>', exc.problem, 'valid YAML', path) from None
    section = data.get(KEY) if isinstance(data, dict) else None
    if not isinstance(section, dict):
        raise HousingPathFileError(KEY, section, 'a mapping of gain, mode_hz, damping_ratio',
                                   path)
    gain = _number(section, 'gain', path, 'a positive finite gain [m/s^2 per N]',
                   lambda v: math.isfinite(v) and v > 0.0)
    mode = _number(section, 'mode_hz', path, 'a positive frequency [Hz] (.inf: rigid)',
                   lambda v: v > 0.0)
    # A rigid housing (no mode) has no damping of its own: 0 is accepted there only.
    zeta = _number(section, 'damping_ratio', path, 'a damping ratio in (0, 1) (0 with a '
                   'rigid mode_hz: .inf)', lambda v: 0.0 < v < 1.0 or (
                       v == 0.0 and math.isinf(mode)))
    return HousingPath(gain=gain, mode_hz=mode, damping_ratio=zeta)


def housing_path_path(calibrated_path) -> str:
    """Return where ``calibrate`` writes the housing path beside a calibrated gear pair."""
    stem = os.path.splitext(os.fspath(calibrated_path))[0]
    return stem + '.housing_path.yaml'


def write_housing_path(path, housing_path: HousingPath) -> str:
    """Write ``housing_path`` to ``path`` (repr: full precision); return the path."""
    path = os.fspath(path)
    lines = [f'{KEY}:']
    for name in ('gain', 'mode_hz', 'damping_ratio'):
        value = float(getattr(housing_path, name))
        lines.append(f'  {name}: {".inf" if math.isinf(value) else repr(value)}')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write('\n'.join(lines) + '\n')
    return path
