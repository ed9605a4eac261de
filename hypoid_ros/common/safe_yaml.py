"""
YAML loading for every configuration file of the package, safe against alias bombs.

``yaml.safe_load`` shares the node of an anchor among all its aliases, so a few hundred
bytes can describe a document of billions of values; whatever walks the result (a
validator, ``repr`` in an error message, a hash) then hangs or fills the memory. Here the
composed node graph is measured first: its size with every alias expanded is counted
(in time linear in the file, each shared node counted once with its expanded size) and a
document above :data:`MAX_NODES` or with a recursive alias is refused before any value is
built.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import yaml

# Expanded nodes a configuration document may hold; the bundled files hold a few hundred.
MAX_NODES = 100_000


class YamlError(ValueError):
    """A YAML document that is invalid or refused; ``str()`` is ``source: problem``."""

    def __init__(self, source, problem):
        super().__init__('{}: {}'.format(source, problem))
        self.source = source
        self.problem = problem


class _Refused(Exception):
    """Raised inside the size count; becomes a YamlError naming the file."""


def _expanded_size(root, limit):
    """Nodes of ``root`` with aliases expanded; None above ``limit``; raise on a cycle."""
    sizes = {}
    open_nodes = set()
    stack = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        key = id(node)
        if children_done:
            open_nodes.discard(key)
            size = 1 + sum(sizes[id(child)] for child in _children(node))
            if size > limit:
                return None
            sizes[key] = size
            continue
        if key in sizes:
            continue
        if key in open_nodes:
            raise _Refused('recursive alias (a value that contains itself)')
        open_nodes.add(key)
        stack.append((node, True))
        for child in _children(node):
            if id(child) in open_nodes:
                raise _Refused('recursive alias (a value that contains itself)')
            if id(child) not in sizes:
                stack.append((child, False))
    return sizes[id(root)]


def _children(node):
    if isinstance(node, yaml.SequenceNode):
        return node.value
    if isinstance(node, yaml.MappingNode):
        return [item for pair in node.value for item in pair]
    return ()


def load(stream, source: str, max_nodes: int = MAX_NODES):
    """
    Parse one YAML document from ``stream`` (text, bytes or a file) with the safe loader.

    :raises YamlError: invalid YAML, not UTF-8, or more than ``max_nodes`` nodes once
        aliases are expanded; the message names ``source``.
    """
    loader = None
    try:
        # The reader starts decoding at once: a non-UTF-8 file fails here already.
        loader = yaml.SafeLoader(stream)
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node, max_nodes) is None:
            raise _Refused('more than {} values once aliases are expanded'.format(max_nodes))
        return loader.construct_document(node)
    except _Refused as exc:
        raise YamlError(source, 'refused: {}'.format(exc)) from None
    except UnicodeDecodeError:
        raise YamlError(source, 'not a UTF-8 text file') from None
    except yaml.reader.ReaderError as exc:
        if exc.encoding is not None:  # bytes that do not decode, not a control character
            raise YamlError(source, 'not a UTF-8 text file (byte {})'.format(
                exc.position)) from None
        raise YamlError(source, 'not valid YAML: character {!r} at byte {} is not allowed'
                        .format(exc.character, exc.position)) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = ' (line {})'.format(mark.line + 1) if mark is not None else ''
        problem = getattr(exc, 'problem', None) or type(exc).__name__
        raise YamlError(source, 'not valid YAML{}: {}'.format(where, problem)) from None
    finally:
        if loader is not None:
            loader.dispose()


def load_file(path, max_nodes: int = MAX_NODES):
    """Read and parse the YAML file ``path``; OSError when it cannot be read."""
    with open(path, 'rb') as stream:
        return load(stream, str(path), max_nodes)
