"""
The project's two kinds of refusal, which decide an executable's exit status.

``ConfigurationError``: something the user configured is refused (a command line, a
parameter, a params, gear pair, rating or options file): exit status 2. ``InputDataError``:
an input the job reads cannot be used (a damaged or foreign bag, a bag without the topics):
exit status 1. Every module's own error class derives from one of them, so the one policy
(hypoid_ros.cli.exit_codes.run_tool) maps any of them without knowing it.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.messages import quote


class ConfigurationError(Exception):
    """A configuration the user must change (exit status 2); ``str()`` is one line."""


class InputDataError(Exception):
    """An input file or its data cannot be used (exit status 1); ``str()`` is one line."""


class ConfigError(ConfigurationError, ValueError):
    """
    An invalid configuration value: ``field``, ``value`` and ``accepted`` say what and why.

    ``source``: where the value came from (a file), when known. The message reads
    ``[source: ]field = value: expected accepted``. Gear pair data, surface options and the
    monitor and node configuration all raise this (or a subclass of it).
    """

    def __init__(self, field, value, accepted, source=None):
        self.field = field
        self.value = value
        self.accepted = accepted
        self.source = source
        where = '{}: '.format(source) if source else ''
        # quote: a long or multi-line value stays one bounded line.
        super().__init__('{}{} = {}: expected {}'.format(where, field, quote(value), accepted))

    @property
    def field_name(self):
        """Return the name of the field at fault (as ``field``)."""
        return self.field
