"""
ROS parameters from the monitor config dataclasses: descriptors, declaration, updates.

Each field of MonitorConfig / NodeConfig becomes one parameter of the same name, with its
description, range (FloatingPointRange / IntegerRange), choices and read_only flag taken
from the field metadata, so the node, the params file and offline analysis share one
definition.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import fields
from typing import Any, Dict, Iterable, Tuple

from hypoid_ros.monitor.config import ConfigError
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import (
    InvalidParameterTypeException, InvalidParameterValueException, ParameterException)
from rclpy.parameter import Parameter

_TYPES = {
    bool: Parameter.Type.BOOL,
    int: Parameter.Type.INTEGER,
    float: Parameter.Type.DOUBLE,
    str: Parameter.Type.STRING,
    tuple: Parameter.Type.STRING_ARRAY,
}


def descriptor_for(f) -> ParameterDescriptor:
    """Build the ParameterDescriptor of one config dataclass field."""
    meta = f.metadata
    kind = type(f.default)
    desc = ParameterDescriptor(
        name=f.name,
        type=_TYPES[kind].value,
        description=meta['description'],
        read_only=bool(meta['read_only']),
    )
    constraints = []
    low, high = meta.get('low'), meta.get('high')
    if kind is float and low is not None:
        desc.floating_point_range = [
            FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
    elif kind is int and low is not None:
        desc.integer_range = [IntegerRange(from_value=int(low), to_value=int(high), step=1)]
    if meta.get('choices'):
        constraints.append('one of: ' + ', '.join(meta['choices']))
    if meta.get('subset_of'):
        constraints.append('entries from: ' + ', '.join(meta['subset_of']))
    if constraints:
        desc.additional_constraints = '; '.join(constraints)
    return desc


def _default_value(f) -> Any:
    return list(f.default) if isinstance(f.default, tuple) else f.default


def parameter_overrides(node) -> Dict[str, Parameter]:
    """
    Return the values given to ``node`` (params files, ``-p``, ``parameter_overrides``).

    rclpy 7.1 keeps them only in the private ``Node._parameter_overrides`` (no public
    accessor); without it the result is empty, and only the checks that use it are lost.
    """
    return getattr(node, '_parameter_overrides', {}) or {}


def declare_config(node, cls, prefix: str = '', exclude: Tuple[str, ...] = ()):
    """
    Declare one parameter per field of ``cls`` and return the validated config.

    Raises ConfigError naming the field when an override (params file, ``-p``) has the
    wrong type, is outside its range or breaks a relation between fields. ``prefix``
    goes before each parameter's name (e.g. ``vibration_tracking.``), and the fields of
    ``exclude`` are no parameters (they keep their defaults).
    """
    values: Dict[str, Any] = {}
    # The refused value, for the message: rclpy's exceptions carry it only in their text.
    overrides = parameter_overrides(node)
    for f in fields(cls):
        if f.name in exclude:
            continue
        name = prefix + f.name
        descriptor = descriptor_for(f)
        descriptor.name = name
        try:
            param = node.declare_parameter(name, _default_value(f), descriptor)
        except InvalidParameterTypeException as exc:
            kind = _TYPES[type(f.default)].name.lower()
            given = overrides.get(name)
            raise ConfigError(name, given.value if given is not None else None,
                              f'a value of type {kind} ({exc})') from exc
        except (InvalidParameterValueException, ParameterException) as exc:
            given = overrides.get(name)
            raise ConfigError(name, given.value if given is not None else None,
                              f'an accepted value ({exc})') from exc
        values[f.name] = param.value
    if not prefix:
        return cls.from_mapping(values)
    try:
        return cls.from_mapping(values)
    except ConfigError as exc:
        raise ConfigError(prefix + exc.field, exc.value, exc.accepted) from None


def split_updates(parameters: Iterable[Parameter],
                  classes: Tuple[type, ...]) -> Tuple[Dict[str, Any], ...]:
    """Group parameter updates by the config class that owns each name (others dropped)."""
    names = [{f.name for f in fields(cls)} for cls in classes]
    groups: Tuple[Dict[str, Any], ...] = tuple({} for _ in classes)
    for p in parameters:
        for owned, group in zip(names, groups):
            if p.name in owned:
                group[p.name] = p.value
    return groups
