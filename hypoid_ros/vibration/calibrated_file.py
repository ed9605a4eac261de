"""
The calibrated gear pair file: the original with the fitted values, and a header saying so.

The original text is kept line for line (its comments too); only the values of the fitted
keys change. The result is parsed back and must equal the original data with exactly those
values replaced, and must load as a gear pair; where the original's layout does not allow
the line edit (a fitted key written over several lines) the data are written out whole.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
import os
import re

from hypoid_ros.common import safe_yaml
from hypoid_ros.dynamics.config import gear_pair_from_dict
from hypoid_ros.vibration.calibration import DAMPING, STIFFNESS, TE_SCALE
import yaml

SUFFIX = '.calibrated.yaml'
_KEY = re.compile(r'^(\s*)([A-Za-z_][A-Za-z0-9_]*):(\s*)([^#\n]*?)(\s*(#.*)?)$')


def calibrated_path(source_path):
    """Return the default output beside ``source_path``: ``<name>.calibrated.yaml``."""
    root, _ = os.path.splitext(os.fspath(source_path))
    return root + SUFFIX


def new_values(calibration, data):
    """Return the fitted keys (dotted paths) and their new values, from the original ``data``."""
    scale = calibration.parameters[STIFFNESS].value
    values = {
        'pair.mesh_stiffness_N_per_m': float(data['pair']['mesh_stiffness_N_per_m']) * scale,
        'pair.damping_ratio': calibration.parameters[DAMPING].value,
    }
    te = calibration.parameters[TE_SCALE]
    if te.identifiable:
        values['assumed.excitation.transmission_error_um'] = [
            float('{:.6g}'.format(te.value * v))
            for v in data['assumed']['excitation']['transmission_error_um']]
    if calibration.damping_update is not None:
        values['assumed.uncertainty.damping_ratio_range'] = [
            float(v) for v in calibration.damping_update.posterior_range]
    return values


def _text(value):
    if isinstance(value, list):
        return '[' + ', '.join(_text(v) for v in value) + ']'
    # An explicit exponent sign: YAML 1.1 reads 5.0e8 as text (config/gear_pair.yaml).
    return '{:.7e}'.format(value) if abs(value) >= 1.0e5 else '{:.6g}'.format(value)


def _edit_lines(text, values):
    """
    Replace the values of dotted keys; the other lines as they are.

    A value is one line, or a flow list continued over the following lines (the lines up
    to its closing bracket are replaced by the new one-line value).
    """
    stack, lines, done = [], [], set()
    source = iter(text.splitlines(keepends=True))
    for line in source:
        match = _KEY.match(line.rstrip('\n'))
        if match is None:
            lines.append(line)
            continue
        indent = len(match.group(1))
        while stack and stack[-1][0] >= indent:
            stack.pop()
        stack.append((indent, match.group(2)))
        name = '.'.join(key for _, key in stack)
        if name in values and match.group(4):
            depth = match.group(4).count('[') - match.group(4).count(']')
            while depth > 0:
                following = next(source, '').split('#')[0]
                if not following:
                    break
                depth += following.count('[') - following.count(']')
            line = '{}{}:{}{}{}\n'.format(match.group(1), match.group(2), match.group(3),
                                          _text(values[name]), match.group(5) or '')
            done.add(name)
        lines.append(line)
    return ''.join(lines), done


def _expected(data, values):
    """Return ``data`` with the new values as the file will read them (written digits)."""
    expected = copy.deepcopy(data)
    for name, value in values.items():
        value = yaml.safe_load(_text(value))
        *parents, key = name.split('.')
        node = expected
        for parent in parents:
            node = node[parent]
        node[key] = value
    return expected


def header(calibration, source_path):
    """Return the comment header: what was fitted, from which resonances, with intervals."""
    lines = ['Calibrated gear pair, written by `calibrate` from {}.'.format(
        os.path.basename(os.fspath(source_path))),
        'Fitted to the identified gear resonances (flank, order, speed [rpm] with 95 % '
        'interval, half-power damping):']
    for item in calibration.comparisons:
        r = item.resonance
        lines.append('  {} order {:g}: {:.1f} [{:.1f}, {:.1f}] rpm, damping {:.4f} '
                     '[{:.4f}, {:.4f}]'.format(r.flank, r.order, r.speed_rpm, *r.speed_ci_rpm,
                                               r.damping_ratio, *r.damping_ci))
    for name in (STIFFNESS, DAMPING, TE_SCALE):
        p = calibration.parameters[name]
        if p.identifiable:
            lines.append('{} = {:.6g} (95 %: {:.6g} .. {:.6g}), was {:.6g}'.format(
                p.field, p.value, p.ci_95[0], p.ci_95[1], p.initial))
        else:
            lines.append('{}: unchanged ({})'.format(p.field, p.note))
    update = calibration.damping_update
    if update is not None:
        lines.append('assumed.uncertainty.damping_ratio_range: {:.4g} .. {:.4g} -> {:.4g} .. '
                     '{:.4g} (Bayesian update of the uncertainty samples by the identified '
                     'dampings)'.format(*update.prior_range, *update.posterior_range))
        lines.extend('{}: {}'.format(field, reason) for field, reason in update.unchanged)
    if calibration.path.resonances:
        lines.append('Left to the housing transfer path (not in the gear parameters): mode '
                     '{:.1f} Hz, damping {:.4f}'.format(calibration.path.mode_hz,
                                                        calibration.path.damping_ratio))
    return ''.join('# {}\n'.format(line) for line in lines) + '\n'


def write_calibrated(calibration, source_path, output_path=None):
    """
    Write the calibrated gear pair file; return its path.

    :param source_path: the original gear pair file (the one calibrated).
    :param output_path: default :func:`calibrated_path` of the original.
    :raises ConfigError: the written data do not load as a gear pair (never expected).
    """
    source_path = os.fspath(source_path)
    output_path = calibrated_path(source_path) if output_path is None else output_path
    with open(source_path, encoding='utf-8') as stream:
        original = stream.read()
    data = safe_yaml.load(original, source_path)
    values = new_values(calibration, data)
    expected = _expected(data, values)
    edited, done = _edit_lines(original, values)
    if done != set(values) or safe_yaml.load(edited, output_path) != expected:
        edited = yaml.safe_dump(expected, sort_keys=False)
    gear_pair_from_dict(safe_yaml.load(edited, output_path), source=output_path)
    with open(output_path, 'w', encoding='utf-8') as stream:
        stream.write(header(calibration, source_path) + edited)
    return output_path
