"""
Identified resonances from a YAML or JSON file, matched to the model's critical speeds.

The file (docs/calibration.md section 6)::

    gear_pair: gear_pair.yaml        # optional, relative to this file
    torques_n_m: {drive: 200.0, coast: -150.0}   # optional: each run's pinion torque
    resonances:
      - order: 20                    # pinion order of the cut
        flank: drive
        speed_rpm: 8240.8
        speed_ci_rpm: [8224.3, 8257.3]
        damping_ratio: 0.048
        damping_ci: [0.0432, 0.0528]
        source: gear mesh mode       # or: transfer path
        peak_amplitude: 0.9          # optional [m/s^2]
        mode: 13                     # optional: the model's mode number (from 1)

A gear resonance without ``mode`` is matched to the model's nearest critical speed of its
flank and harmonic (order / pinion teeth). Every refusal names the field.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import os
from typing import Optional

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.conventions import FLANKS
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.common.fields import FieldReader
from hypoid_ros.vibration import model_fit as fit
from hypoid_ros.vibration.records import IdentifiedResonance, order_frequency_hz
from hypoid_ros.vibration.records import SOURCE_GEAR, SOURCE_PATH


@dataclass(frozen=True)
class ResonanceFile:
    """The file's validated entries (dicts), its gear pair path and run torques (or None)."""

    entries: list
    gear_pair_path: Optional[str]
    torques_n_m: Optional[dict]


def load_resonance_file(path):
    """
    Read and validate the file into a :class:`ResonanceFile`.

    :raises ConfigError: unreadable, not YAML/JSON, or a field missing or out of range.
    """
    path = os.fspath(path)
    try:
        data = safe_yaml.load_file(path)
    except safe_yaml.YamlError as exc:
        raise ConfigError('<file>', exc.problem, 'valid YAML or JSON', path) from None
    except OSError as exc:
        raise ConfigError('<file>', path, 'a readable file ({})'.format(
            exc.strerror or exc), path) from None
    root = FieldReader(data, '', path)
    gear_pair = None
    if 'gear_pair' in root.data:
        gear_pair = root._raw('gear_pair')
        if not isinstance(gear_pair, str) or not gear_pair:
            raise ConfigError('gear_pair', gear_pair, 'a file path', path)
        gear_pair = os.path.join(os.path.dirname(path), gear_pair)
    torques = None
    if 'torques_n_m' in root.data:
        reader = root.child('torques_n_m')
        torques = {flank: reader.number(flank, unit='N m') for flank in FLANKS
                   if flank in reader.data}
        reader.finish()
    items = root._raw('resonances')
    if not isinstance(items, list) or not items:
        raise ConfigError('resonances', items, 'a non-empty list of resonances', path)
    root.finish()
    entries = [_entry(FieldReader(item, 'resonances[{}]'.format(k), path))
               for k, item in enumerate(items)]
    return ResonanceFile(entries=entries, gear_pair_path=gear_pair, torques_n_m=torques)


def _entry(reader):
    entry = {
        'name': reader.path,
        'order': reader.number('order', 0.0, None),
        'flank': reader.choice('flank', FLANKS),
        'speed_rpm': reader.number('speed_rpm', 0.0, None, unit='rpm'),
        'speed_ci_rpm': reader.number_list('speed_ci_rpm', 2, 0.0, None, unit='rpm'),
        'damping_ratio': reader.number('damping_ratio', 0.0, 1.0),
        'damping_ci': reader.number_list('damping_ci', 2, 0.0, 1.0),
        'source': reader.choice('source', (SOURCE_GEAR, SOURCE_PATH)),
        'peak_amplitude': (reader.number('peak_amplitude', 0.0, None, lo_open=False)
                           if 'peak_amplitude' in reader.data else float('nan')),
        'mode': reader.integer('mode', 1, 1000) if 'mode' in reader.data else None,
    }
    reader.finish()
    for key in ('speed_ci_rpm', 'damping_ci'):
        fit.sigma_of(entry[key], reader.field_name(key))
    return entry


def _match(analysis, entry):
    harmonic = entry['order'] / analysis.pinion_teeth
    if abs(harmonic - round(harmonic)) > 1e-9 or round(harmonic) < 1:
        raise ConfigError(entry['name'] + '.order', entry['order'],
                          'a mesh order (a multiple of the pinion teeth, {}) for source '
                          "'{}'".format(analysis.pinion_teeth, SOURCE_GEAR))
    found = analysis.critical_speeds((0.0, fit.SEARCH_FACTOR * entry['speed_rpm']),
                                     harmonics=(int(round(harmonic)),), flank=entry['flank'])
    if entry['mode'] is not None:
        found = [c for c in found if c.mode_index == entry['mode'] - 1]
    if not found:
        raise ConfigError(entry['name'] + '.mode', entry['mode'],
                          'a mode of the model with a critical speed on this flank and '
                          'harmonic')
    return min(found, key=lambda c: abs(c.speed_rpm - entry['speed_rpm']))


def to_resonances(entries, analysis):
    """Return the entries as IdentifiedResonance records, gear ones matched in ``analysis``."""
    out = []
    for entry in entries:
        matched = _match(analysis, entry) if entry['source'] == SOURCE_GEAR else None
        shift = (None if matched is None
                 else 100.0 * (entry['speed_rpm'] - matched.speed_rpm) / matched.speed_rpm)
        out.append(IdentifiedResonance(
            order=entry['order'], flank=entry['flank'], speed_rpm=entry['speed_rpm'],
            speed_ci_rpm=entry['speed_ci_rpm'],
            frequency_hz=order_frequency_hz(entry['order'], entry['speed_rpm']),
            damping_ratio=entry['damping_ratio'], damping_ci=entry['damping_ci'],
            peak_amplitude=entry['peak_amplitude'], source=entry['source'],
            matched=matched, shift_percent=shift))
    return out
