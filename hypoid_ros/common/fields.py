"""
Typed reading of one YAML mapping: each value checked, each refusal a ConfigError naming it.

The gear pair file (hypoid_ros.dynamics.config) and the rating data file
(hypoid_ros.rating.data) are read through this: a missing field, a value of the wrong type
or out of range, and a key nobody reads (a misspelling) are refused with the dotted path of
the field, the value and what is accepted.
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

from hypoid_ros.common.errors import ConfigError


class FieldReader:
    """Walks one mapping of the file, remembering the dotted path for error messages."""

    def __init__(self, data, path, source):
        self.source = source
        self.path = path
        if not isinstance(data, dict):
            raise ConfigError(path or '<root>', data, 'a mapping of keys to values', source)
        self.data = data
        self.used = set()

    def field_name(self, key):
        """Return the dotted path of ``key`` in the file (for an error message)."""
        return '{}.{}'.format(self.path, key) if self.path else key

    def _raw(self, key):
        if key not in self.data:
            raise ConfigError(self.field_name(key), None, 'a value (the field is missing)',
                              self.source)
        self.used.add(key)
        return self.data[key]

    def child(self, key):
        return FieldReader(self._raw(key), self.field_name(key), self.source)

    def number(self, key, lo=None, hi=None, lo_open=True, hi_open=True, unit=''):
        value = self._raw(key)
        accepted = _range_text(lo, hi, lo_open, hi_open, unit)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            hint = ''
            if isinstance(value, str):
                hint = ' (YAML 1.1 reads 5.0e8 as text: write 5.0e+8)'
            raise ConfigError(self.field_name(key), value, 'a number ' + accepted + hint,
                              self.source)
        value = float(value)
        if not math.isfinite(value) or not _in_range(value, lo, hi, lo_open, hi_open):
            raise ConfigError(self.field_name(key), value, accepted, self.source)
        return value

    def within(self, key, bounds, unit):
        """Return the number at ``key``, which must lie in the closed range ``bounds``."""
        return self.number(key, *bounds, lo_open=False, hi_open=False, unit=unit)

    def integer(self, key, lo, hi):
        value = self._raw(key)
        accepted = 'an integer in [{}, {}]'.format(lo, hi)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(self.field_name(key), value, accepted, self.source)
        if not lo <= value <= hi:
            raise ConfigError(self.field_name(key), value, accepted, self.source)
        return value

    def choice(self, key, choices):
        value = self._raw(key)
        if value not in choices:
            raise ConfigError(self.field_name(key), value, 'one of ' + ', '.join(choices),
                              self.source)
        return value

    def number_list(self, key, length, lo=None, hi=None, lo_open=False, hi_open=False,
                    unit=''):
        value = self._raw(key)
        accepted = 'a list of {} numbers, each {}'.format(
            length, _range_text(lo, hi, lo_open, hi_open, unit))
        if not isinstance(value, list) or len(value) != length:
            raise ConfigError(self.field_name(key), value, accepted, self.source)
        out = []
        for i, item in enumerate(value):
            name = '{}[{}]'.format(self.field_name(key), i)
            if isinstance(item, bool) or not isinstance(item, (int, float)):
                raise ConfigError(name, item, accepted, self.source)
            item = float(item)
            if not math.isfinite(item) or not _in_range(item, lo, hi, lo_open, hi_open):
                raise ConfigError(name, item, accepted, self.source)
            out.append(item)
        return tuple(out)

    def finish(self):
        """Reject keys nobody read: a misspelt key must not silently fall back."""
        for key in self.data:
            if key not in self.used:
                raise ConfigError(self.field_name(key), self.data[key], 'no such field',
                                  self.source)


def _in_range(value, lo, hi, lo_open, hi_open):
    if lo is not None and (value < lo or (lo_open and value == lo)):
        return False
    if hi is not None and (value > hi or (hi_open and value == hi)):
        return False
    return True


def _range_text(lo, hi, lo_open, hi_open, unit):
    suffix = ' ' + unit if unit else ''
    if lo is not None and hi is not None:
        return 'in {}{}, {}{}{}'.format('(' if lo_open else '[', lo, hi,
                                        ')' if hi_open else ']', suffix)
    if lo is not None:
        return '{} {}{}'.format('>' if lo_open else '>=', lo, suffix)
    if hi is not None:
        return '{} {}{}'.format('<' if hi_open else '<=', hi, suffix)
    return 'finite' + suffix
