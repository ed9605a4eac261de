"""A calculation trace: every intermediate value with its symbol, unit and equation."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import math


@dataclass(frozen=True)
class Entry:
    """One traced value; ``equation`` cites the standard's part and formula number."""

    part: str
    symbol: str
    value: float
    unit: str
    equation: str
    description: str


class Trace:
    """Collects :class:`Entry` rows in calculation order, grouped by part of the standard."""

    def __init__(self):
        self.entries = []
        self.part = ''

    def section(self, part):
        """Start a new group (e.g. 'ISO 10300-1 Annex A')."""
        self.part = part

    def add(self, symbol, value, unit, equation, description):
        """
        Record ``value`` and return it, so a formula can be traced where it is computed.

        :raises ArithmeticError: the value is not a finite real number (data outside the
            standard's geometry, e.g. a negative root under a fractional power): no NaN or
            complex value ever leaves the rating.
        """
        if isinstance(value, complex) or not math.isfinite(value):
            raise ArithmeticError('{} ({}) = {}: not a finite real number'.format(
                symbol, equation, value))
        value = float(value)
        self.entries.append(Entry(self.part, symbol, value, unit, equation, description))
        return value

    def as_dicts(self):
        """Return the entries as JSON-ready dicts."""
        return [dict(part=e.part, symbol=e.symbol, value=e.value, unit=e.unit,
                     equation=e.equation, description=e.description) for e in self.entries]

    def lines(self):
        """Yield the trace as text lines, one per value, a header per part."""
        part = None
        for e in self.entries:
            if e.part != part:
                part = e.part
                yield ''
                yield '== {}'.format(part)
            # Angles are kept in rad; the standard states them in degrees.
            extra = ' ({:.4f} deg)'.format(math.degrees(e.value)) if e.unit == 'rad' else ''
            yield '  {:<14} {:<16} = {:>12.6g} {:<10} {}{}'.format(
                e.equation, e.symbol, e.value, e.unit, e.description, extra)
