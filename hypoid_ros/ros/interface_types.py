"""
Message classes for type names read from a file, resolved through the ament index only.

A bag's schema name is data from a file: it must never choose a Python module to import.
Only a name of the form ``pkg/msg/Type`` is accepted, and only when ``pkg`` is an installed
interface package whose ament index entry (resource type ``rosidl_interfaces``) lists
``msg/Type``; then the generated module ``pkg.msg`` is imported and the class checked to be
a generated ROS 2 message (it carries its type support).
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
import os
import re
import sys

from hypoid_ros.common.messages import quote

_NAME = r'[A-Za-z][A-Za-z0-9_]*'
_MESSAGE_TYPE = re.compile(rf'({_NAME})/msg/({_NAME})')
_RESOURCE_TYPE = 'rosidl_interfaces'


def _interfaces_of(package: str):
    """Return the interface files (``msg/Type.idl`` ...) an installed package declares."""
    try:
        from ament_index_python.resources import get_resource
        content, _ = get_resource(_RESOURCE_TYPE, package)
        return content.split()
    except (LookupError, ImportError, OSError):  # not indexed, or no AMENT_PREFIX_PATH
        pass
    # ROS 2 wheels install their ament index into the interpreter prefix; this finds it
    # when AMENT_PREFIX_PATH is not set.
    path = os.path.join(sys.prefix, 'share', 'ament_index', 'resource_index', _RESOURCE_TYPE,
                        package)
    try:
        with open(path, encoding='utf-8') as stream:
            return stream.read().split()
    except OSError:
        return None


def resolve_message_type(name: str):
    """
    Return the generated message class of ``pkg/msg/Type``.

    :raises LookupError: ``name`` is not of that form, or no installed interface package
        declares it; the message says which.
    """
    match = _MESSAGE_TYPE.fullmatch(name)
    if not match:
        raise LookupError('schema name {} is not a ROS 2 message type (pkg/msg/Type)'.format(
            quote(name)))
    package, base = match.groups()
    interfaces = _interfaces_of(package)
    if interfaces is None:
        raise LookupError('message type {}: no interface package {} is installed'.format(
            name, package))
    if not {'msg/{}.idl'.format(base), 'msg/{}.msg'.format(base)} & set(interfaces):
        raise LookupError('message type {}: package {} has no message {}'.format(
            name, package, base))
    try:
        msg_type = getattr(importlib.import_module(package + '.msg'), base)
    except (ImportError, AttributeError) as exc:
        raise LookupError('message type {} is declared but its Python module does not load '
                          '({})'.format(name, exc)) from None
    if not hasattr(type(msg_type), '_TYPE_SUPPORT'):
        raise LookupError('{} is not a generated ROS 2 message class'.format(name))
    return msg_type
