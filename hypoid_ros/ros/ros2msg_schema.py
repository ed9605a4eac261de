"""
ROS 2 message type names and ``ros2msg`` schema text, as rosbag2 stores them in MCAP.

rosbag2 (``LocalMessageDefinitionSource``) stores for each topic type the type's own .msg
text, then for every nested type, depth first and each one once, a line of 80 ``=``, a line
``MSG: pkg/Type`` and that type's .msg text. Readers such as ``mcap_ros2`` and ``rosbags``
rebuild the message layout from this text, so it has to follow the same rules.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import importlib
import json
import os
import re
import sys

SEPARATOR = '=' * 80

# The first token of each line is a field or constant type (rosbag2 uses the same pattern).
_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'))
_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_SCHEMA_NAME = re.compile(rf'^({_NAME})/(?:({_NAME})/)?({_NAME})$')
# rosbag2 stops at this depth; deeper nesting means a cycle.
_MAX_DEPTH = 50


class DefinitionNotFoundError(LookupError):
    """No installed .msg file for a message type."""


def type_name(msg_type) -> str:
    """Return the ROS 2 type name ``pkg/msg/Type`` of a generated message class."""
    module = getattr(msg_type, '__module__', '')
    parts = module.split('.')
    if len(parts) < 3 or parts[1] not in ('msg', 'srv', 'action'):
        raise TypeError(f'{msg_type!r} is not a generated ROS 2 interface class')
    return f'{parts[0]}/{parts[1]}/{msg_type.__name__}'


def split_type_name(name: str) -> tuple:
    """Split ``pkg/msg/Type`` or ``pkg/Type`` into (package, interface kind, type)."""
    match = _SCHEMA_NAME.match(name)
    if not match:
        raise ValueError(f'not a ROS 2 message type name: {name!r}')
    package, kind, base = match.groups()
    return package, kind or 'msg', base


def _share_directory(package: str) -> str:
    try:
        from ament_index_python.packages import get_package_share_directory
        from ament_index_python.packages import PackageNotFoundError
        try:
            return get_package_share_directory(package)
        except (PackageNotFoundError, ValueError, LookupError):
            pass
    except ImportError:
        pass
    # Wheels of ROS 2 install their share/ tree into the interpreter prefix; this keeps the
    # recorder working when AMENT_PREFIX_PATH has not been set.
    candidate = os.path.join(sys.prefix, 'share', package)
    if os.path.isdir(candidate):
        return candidate
    raise DefinitionNotFoundError(f'package {package} not found in the ament index')


def _read_msg(package: str, kind: str, base: str) -> str:
    path = os.path.join(_share_directory(package), kind, base + '.msg')
    try:
        with open(path, encoding='utf-8') as stream:
            return stream.read()
    except OSError:
        raise DefinitionNotFoundError(f'no definition {path}') from None


def dependencies(text: str, package: str) -> list:
    """Return the sorted nested type names (``pkg/Type``) a .msg text refers to."""
    found = set()
    for match in _FIELD_TYPE.finditer(text):
        name = match.group(1)
        if name in _PRIMITIVES:
            continue
        found.add(name if '/' in name else f'{package}/{name}')
    return sorted(found)


def definition_text(name: str) -> str:
    """Return the full ``ros2msg`` definition of ``pkg/msg/Type`` as rosbag2 writes it."""
    package, kind, base = split_type_name(name)
    seen = set()

    def resolve(package, kind, base, depth):
        if depth > _MAX_DEPTH:
            raise ValueError(f'nesting too deep resolving {name}')
        text = _read_msg(package, kind, base)
        for dep in dependencies(text, package):
            if dep in seen:
                continue
            seen.add(dep)
            dep_package, dep_kind, dep_base = split_type_name(dep)
            text += f'\n{SEPARATOR}\nMSG: {dep}\n'
            text += resolve(dep_package, dep_kind, dep_base, depth + 1)
        return text

    return resolve(package, kind, base, 0)


def type_hash(name: str) -> str:
    """
    Return the RIHS01 type description hash of ``pkg/msg/Type`` ('' when not installed).

    rosidl installs ``share/<pkg>/msg/<Type>.json`` (the type description and its hashes)
    next to the .msg file; rosbag2 stores the same string as ``topic_type_hash``.
    """
    package, kind, base = split_type_name(name)
    try:
        path = os.path.join(_share_directory(package), kind, base + '.json')
        with open(path, encoding='utf-8') as stream:
            hashes = json.load(stream).get('type_hashes', [])
    except (DefinitionNotFoundError, OSError, ValueError, AttributeError):
        return ''
    wanted = f'{package}/{kind}/{base}'
    for entry in hashes:
        if entry.get('type_name') == wanted:
            return str(entry.get('hash_string', ''))
    return ''


# CDR length ---------------------------------------------------------------------------------
#
# rclpy's serialize_message returns a buffer sized by the rmw's serialized-size estimate,
# which for some types (e.g. empty float64 sequences) is longer than the CDR stream: the
# extra bytes are not part of the message. A subscription (and so ros2 bag record) gets the
# exact payload, and strict readers (rosbags) reject more than 3 bytes of trailing padding.
# cdr_length computes the exact XCDR1 length so the recorder stores what the wire carries.

_PRIMITIVE_SIZES = {
    'boolean': 1, 'octet': 1, 'char': 1, 'uint8': 1, 'int8': 1, 'wchar': 2,
    'int16': 2, 'uint16': 2, 'int32': 4, 'uint32': 4, 'float': 4,
    'int64': 8, 'uint64': 8, 'double': 8,
}
_ENCAPSULATION = 4
_plans = {}


class _Unsupported(Exception):
    pass


def _element_plan(element):
    # rosidl_parser comes with rclpy; imported here so type-name helpers work without it.
    from rosidl_parser import definition
    if isinstance(element, definition.BasicType):
        size = _PRIMITIVE_SIZES.get(element.typename)
        if size is None:
            raise _Unsupported(element.typename)
        return ('p', size)
    if isinstance(element, (definition.UnboundedString, definition.BoundedString)):
        return ('s', None)
    if isinstance(element, definition.NamespacedType):
        module = importlib.import_module('.'.join(element.namespaces))
        return ('n', getattr(module, element.name))
    raise _Unsupported(type(element).__name__)


def _plan(msg_type):
    plan = _plans.get(msg_type)
    if plan is None:
        from rosidl_parser import definition
        plan = []
        try:
            for slot, slot_type in zip(msg_type.__slots__, msg_type.SLOT_TYPES):
                if isinstance(slot_type, definition.Array):
                    kind, arg = _element_plan(slot_type.value_type)
                    plan.append((slot, 'a' + kind, arg, slot_type.size))
                elif isinstance(slot_type, definition.AbstractSequence):
                    kind, arg = _element_plan(slot_type.value_type)
                    plan.append((slot, 'q' + kind, arg, None))
                else:
                    kind, arg = _element_plan(slot_type)
                    plan.append((slot, kind, arg, None))
        except _Unsupported:
            plan = None
        _plans[msg_type] = plan
    return plan


def _string_end(value: str, offset: int) -> int:
    offset = (offset + 3) & ~3
    size = len(value) if value.isascii() else len(value.encode('utf-8'))
    return offset + 4 + size + 1


def _end(msg, offset: int) -> int:
    for slot, kind, arg, count in _plan(type(msg)):
        value = getattr(msg, slot)
        if kind == 'p':
            offset = ((offset + arg - 1) & -arg) + arg
        elif kind == 's':
            offset = _string_end(value, offset)
        elif kind == 'n':
            offset = _end(value, offset)
        else:
            if kind[0] == 'q':
                offset = ((offset + 3) & ~3) + 4
                count = len(value)
            if count == 0:
                continue
            element = kind[1]
            if element == 'p':
                offset = ((offset + arg - 1) & -arg) + arg * count
            elif element == 's':
                for item in value:
                    offset = _string_end(item, offset)
            else:
                for item in value:
                    offset = _end(item, offset)
    return offset


def cdr_length(msg) -> int | None:
    """
    Return the length of ``msg``'s CDR serialization (encapsulation header included).

    The length is rounded up to a multiple of 4, as DDS pads payloads; None for types with
    fields this walker does not size (wide strings, long double).
    """
    if _plan(type(msg)) is None:
        return None
    try:
        body = _end(msg, 0)
    except _Unsupported:
        return None
    return _ENCAPSULATION + ((body + 3) & ~3)


def is_fixed_size(msg_type) -> bool:
    """Whether every message of the type has the same CDR length (no strings, sequences)."""
    plan = _plan(msg_type)
    if plan is None:
        return False
    for _, kind, arg, _ in plan:
        if kind in ('s', 'qp', 'qs', 'qn', 'as'):
            return False
        if kind in ('n', 'an') and not is_fixed_size(arg):
            return False
    return True
