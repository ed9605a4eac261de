"""
One-line messages: user values quoted in bounded length, so an error stays one short line.

A huge value (a YAML alias bomb, a binary file) can never turn into a huge error line.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

# Longest quoted value in an error message (characters of its repr).
QUOTE_LIMIT = 80
# Longest error line; anything longer is cut (it stays one line).
LINE_LIMIT = 500


def quote(value, limit: int = QUOTE_LIMIT) -> str:
    """``repr(value)`` cut to ``limit`` characters, computed without building a huge string."""
    if isinstance(value, (list, tuple, dict, set)) and len(value) > limit:
        return '<{} of {} items>'.format(type(value).__name__, len(value))
    if isinstance(value, (str, bytes)) and len(value) > limit:
        value = value[:limit]
    try:
        text = repr(value)
    except Exception:  # noqa: B902 - a value whose repr fails is still described
        text = '<{}>'.format(type(value).__name__)
    return text if len(text) <= limit else text[:limit - 3] + '...'


def one_line(message, limit: int = LINE_LIMIT) -> str:
    """``message`` as one line of at most ``limit`` characters."""
    text = ' '.join(str(message).split())
    return text if len(text) <= limit else text[:limit - 3] + '...'
