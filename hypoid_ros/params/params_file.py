"""
A ROS 2 params file read the way a node started with ``--params-file`` reads it, without rclpy.

Offline tools (``analyze --params``) must take a stack-wide params file and arrive at the
monitor node's verdict on it, without importing rclpy. The rules are those of rcl's params
file parser (rcl_yaml_param_parser) and rclpy's node, checked against both in
test/params/test_params_file.py:

- Top-level keys are fully qualified node names (a missing leading ``/`` is added); a key
  whose mapping has no ``ros__parameters`` is a namespace, and the keys under it continue
  the name (``/ns: {monitor: ...}`` is ``/ns/monitor``).
- A name matches the node's when equal, token for token, where ``*`` stands for one token
  and ``**`` for any number (``/**`` matches every node). Every matching entry applies, in
  the order of the file: a later entry overrides an earlier one.
- Nested mappings under ``ros__parameters`` are parameter namespaces (``a: {b: 1}`` is
  ``a.b``).
- Values are typed as rcl types them, not as YAML 1.1 does: a quoted or ``!!str`` scalar is
  a string; otherwise a boolean (``true``/``yes``/``on``, ``false``/``no``/``off`` in
  lower, title or upper case), an integer (C ``strtol`` with base prefixes), a double
  (``1.0e4``, ``.5``, ``inf``, ``nan``), else a string. A sequence takes the type of its
  items, which must agree; an empty one sets nothing.
- The node takes a value only of its parameter's declared type: an integer is no double
  (``2`` for ``kv_warn`` is refused; write ``2.0``).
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
import math
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple

from hypoid_ros.common import safe_yaml
from hypoid_ros.monitor.config import ConfigError, MonitorConfig
from hypoid_ros.params.node_config import NodeConfig
from hypoid_ros.params.vibration_config import (
    tracking_settings, vibration_parameter_names, VibrationConfig)
import yaml

PARAMETERS_KEY = 'ros__parameters'
# The monitor node's default name (hypoid_ros.ros.monitor_node).
MONITOR_NODE_NAME = 'hypoid_monitor'
# Parameters every rclpy node has, or takes, besides its own.
NODE_BUILTIN_PARAMETERS = ('use_sim_time', 'start_type_description_service')
BUILTIN_PREFIXES = ('qos_overrides.',)

_TRUE = ('true', 'yes', 'on')
_FALSE = ('false', 'no', 'off')
# C strtol with base 0 (hexadecimal 0x.., octal 0..), and strtod's decimal and named forms.
_INT = re.compile(r'[+-]?(0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)')
_DECIMAL = re.compile(r'[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?')
_NAMED = re.compile(r'([+-]?)\.?(inf|infinity|nan)', re.IGNORECASE)
_INT64 = 2 ** 63


class ParamsFileError(ValueError):
    """The file is not a params file: ``str()`` says where and why."""


def _variants(words):
    return {v for w in words for v in (w, w.title(), w.upper())}


_BOOLS = {**{w: True for w in _variants(_TRUE)}, **{w: False for w in _variants(_FALSE)}}


def scalar_value(text: str, plain: bool = True) -> Any:
    """
    Type one scalar as rcl does: bool, int, float or str.

    ``plain``: written without quotes or a string tag (otherwise it is always a string).
    """
    if not plain:
        return text
    text = text.strip()
    if text in _BOOLS:
        return _BOOLS[text]
    if _INT.fullmatch(text):
        digits = text.lstrip('+-')
        octal = len(digits) > 1 and digits[0] == '0' and digits[1] not in 'xX'
        value = int(text, 8 if octal else 0)
        if -_INT64 <= value < _INT64:
            return value
        # Beyond int64 strtol fails and strtod takes the number.
    named = _NAMED.fullmatch(text)
    if named:
        value = math.inf if named.group(2).lower() != 'nan' else math.nan
        return -value if named.group(1) == '-' else value
    if _DECIMAL.fullmatch(text):
        value = float(text)
        mantissa = text.lower().split('e')[0]
        # strtod reports overflow and underflow (ERANGE); rcl then keeps the text.
        if math.isinf(value) or (value == 0.0 and any(c in '123456789' for c in mantissa)):
            return text
        return value
    return text


_PLAIN = 'tag:hypoid_ros,2026:plain'


class _Loader(yaml.SafeLoader):
    """Marks plain untagged scalars, which rcl types itself (YAML 1.1 would differently)."""

    def resolve(self, kind, value, implicit):
        if kind is yaml.ScalarNode and implicit[0]:
            return _PLAIN
        return super().resolve(kind, value, implicit)


def _scalar(node: yaml.ScalarNode) -> Any:
    return scalar_value(node.value, node.tag == _PLAIN)


def _sequence(node: yaml.SequenceNode, name: str) -> Optional[list]:
    values = []
    for item in node.value:
        if not isinstance(item, yaml.ScalarNode):
            raise ParamsFileError(f'{name}: a list holds plain values only')
        values.append(_scalar(item))
    if not values:
        return None
    kinds = {type(v) for v in values}
    if len(kinds) > 1:
        raise ParamsFileError(f'{name}: list items of different types '
                              f'({", ".join(sorted(k.__name__ for k in kinds))})')
    return values


def _flatten(node: yaml.MappingNode, prefix: str, out: Dict[str, Any]) -> None:
    for key, value in node.value:
        name = prefix + str(key.value)
        if isinstance(value, yaml.MappingNode):
            _flatten(value, name + '.', out)
        elif isinstance(value, yaml.SequenceNode):
            items = _sequence(value, name)
            if items is not None:
                out[name] = items
        else:
            out[name] = _scalar(value)


def _has_parameters(node) -> bool:
    return isinstance(node, yaml.MappingNode) and any(
        isinstance(k, yaml.ScalarNode) and k.value == PARAMETERS_KEY for k, _ in node.value)


def _entries(node: yaml.MappingNode, prefix: str, out: List[Tuple[str, Dict[str, Any]]],
             path: str) -> None:
    """Collect (fully qualified node name, parameters) in file order."""
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode):
            raise ParamsFileError(f'{path}: node names must be plain text')
        name = prefix.rstrip('/') + '/' + key.value.strip('/')
        if _has_parameters(value):
            params: Dict[str, Any] = {}
            for k, v in value.value:
                if k.value != PARAMETERS_KEY:
                    raise ParamsFileError(f'{path}: {name}: unexpected key {k.value!r} '
                                          f'next to {PARAMETERS_KEY}')
                if not isinstance(v, yaml.MappingNode):
                    raise ParamsFileError(f'{path}: {name}: no {PARAMETERS_KEY} mapping')
                _flatten(v, '', params)
            out.append((name, params))
        elif isinstance(value, yaml.MappingNode):
            _entries(value, name, out, path)
        else:
            raise ParamsFileError(f'{path}: {name}: no {PARAMETERS_KEY} mapping')


def node_entries(path: str) -> List[Tuple[str, Dict[str, Any]]]:
    """Return each (node name pattern, parameters) entry of a params file, in file order."""
    try:
        # The bounded loader first: alias bombs, non-UTF-8 and invalid YAML are refused
        # with its messages before the document is composed again for rcl's typing.
        safe_yaml.load_file(path)
        with open(path, encoding='utf-8') as stream:
            root = yaml.compose(stream, Loader=_Loader)
    except OSError as exc:
        raise ParamsFileError(f'{path}: {exc.strerror or exc}') from None
    except safe_yaml.YamlError as exc:
        raise ParamsFileError(str(exc)) from None
    except yaml.YAMLError as exc:
        where = getattr(exc, 'problem_mark', None)
        line = f' (line {where.line + 1})' if where is not None else ''
        raise ParamsFileError(f'{path}: not valid YAML{line}') from None
    if not isinstance(root, yaml.MappingNode):
        raise ParamsFileError(f'{path}: expected a mapping of node names to '
                              f'{PARAMETERS_KEY}')
    out: List[Tuple[str, Dict[str, Any]]] = []
    _entries(root, '', out, path)
    return out


def _tokens(name: str) -> List[str]:
    return [t for t in name.split('/') if t]


def _match(pattern: Sequence[str], name: Sequence[str]) -> bool:
    if not pattern:
        return not name
    head = pattern[0]
    if head == '**':
        return any(_match(pattern[1:], name[i:]) for i in range(len(name) + 1))
    return bool(name) and (head == '*' or head == name[0]) and _match(pattern[1:], name[1:])


def name_matches(pattern: str, node_fqn: str) -> bool:
    """Whether a params-file node name (``*``, ``**`` wildcards) selects ``node_fqn``."""
    return _match(_tokens(pattern), _tokens(node_fqn))


def fully_qualified_name(node_name: str, namespace: str = '/') -> str:
    """Return ``/namespace/node_name`` with single slashes."""
    return '/' + '/'.join(_tokens(namespace) + [node_name])


def node_parameters(path: str, node_name: str, namespace: str = '/') -> Dict[str, Any]:
    """Return the parameters a node of this name and namespace takes from the file."""
    fqn = fully_qualified_name(node_name, namespace)
    values: Dict[str, Any] = {}
    for pattern, params in node_entries(path):
        if name_matches(pattern, fqn):
            values.update(params)
    return values


def is_builtin(name: str) -> bool:
    """Whether every node takes parameter ``name`` (not one of the monitor's own)."""
    return name in NODE_BUILTIN_PARAMETERS or name.startswith(BUILTIN_PREFIXES)


# ROS parameter type names (rcl_interfaces/ParameterType) of the config field types.
TYPE_NAMES = {bool: 'bool', int: 'integer', float: 'double', str: 'string',
              tuple: 'string_array'}


def parameter_type_name(value: Any) -> str:
    """Return the ROS parameter type name of a value as read from a params file."""
    if isinstance(value, list):
        return TYPE_NAMES[type(value[0])] + '_array'
    return TYPE_NAMES[type(value)]


def _checked(cls, values: Dict[str, Any]):
    """Build ``cls`` from values of the declared parameter types (as the node declares)."""
    typed = {}
    for f in fields(cls):
        if f.name not in values:
            continue
        value = values[f.name]
        expected = TYPE_NAMES[type(f.default)]
        got = parameter_type_name(value)
        if got != expected:
            raise ConfigError(f.name, value, f'a value of type {expected}'
                              f'{" (a float)" if expected == "double" else ""} (got {got})')
        typed[f.name] = value
    return cls.from_mapping(typed)


def load_node_configs(path: str, node_name: str,
                      namespace: str = '/') -> Tuple[MonitorConfig, NodeConfig, List[str]]:
    """
    Return the monitor node's configuration from a params file, and the names it ignores.

    Raises ParamsFileError when the file is no params file and ConfigError (naming the
    field) when a value is refused, as the node refuses it at start-up.
    """
    values = node_parameters(path, node_name, namespace)
    monitor_names = {f.name for f in fields(MonitorConfig)}
    node_names = {f.name for f in fields(NodeConfig)}
    # The housing vibration's parameters are read by load_vibration_config.
    known = monitor_names | node_names | set(vibration_parameter_names())
    unknown = sorted(k for k in values if k not in known and not is_builtin(k))
    monitor = _checked(MonitorConfig, {k: v for k, v in values.items() if k in monitor_names})
    node = _checked(NodeConfig, {k: v for k, v in values.items() if k in node_names})
    return monitor, node, unknown


def load_vibration_config(path: str, node_name: str, pinion_teeth: int,
                          namespace: str = '/'):
    """
    Return the node's (VibrationConfig, TrackingSettings) from a params file.

    As the node reads them (hypoid_ros/ros/vibration_setup.py), so that offline analysis
    tracks with the node's settings; ConfigError names the parameter.
    """
    values = node_parameters(path, node_name, namespace)
    names = {f.name for f in fields(VibrationConfig)}
    config = _checked(VibrationConfig, {k: v for k, v in values.items() if k in names})
    return config, tracking_settings(values, pinion_teeth)
