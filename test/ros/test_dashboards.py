"""The shipped diagnostic_aggregator analyzers and Foxglove layout fit the node's topics."""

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

import pytest
import yaml

pytestmark = pytest.mark.dds

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _generic_analyzer_matches(analyzer, name):
    """Whether a diagnostic_aggregator GenericAnalyzer takes the status ``name``."""
    def listed(key):
        value = analyzer.get(key, [])
        return [value] if isinstance(value, str) else list(value)
    return (any(name.startswith(p) for p in listed('startswith') +
                listed('find_and_remove_prefix')) or
            any(c in name for c in listed('contains')) or name in listed('expected'))


def _published_status_names(h):
    """Statuses the node publishes on /diagnostics (the name the node runs under here)."""
    assert h.wait_for(lambda: h.probe.snapshot('diagnostics'))
    arrays = [a for _, a in h.probe.snapshot('diagnostics')]
    return {s.name for a in arrays for s in a.status}


def test_aggregator_analyzers_take_every_status_of_the_node(harness_factory):
    with open(os.path.join(ROOT, 'config', 'diagnostic_aggregator.yaml')) as f:
        params = yaml.safe_load(f)['analyzers']['ros__parameters']
    analyzers = {k: v for k, v in params.items() if isinstance(v, dict)}
    assert analyzers and all(a['type'] == 'diagnostic_aggregator/GenericAnalyzer'
                             for a in analyzers.values())
    h = harness_factory()
    names = _published_status_names(h)
    assert names == {'hypoid_monitor: mesh dynamics', 'hypoid_monitor: mcap recorder',
                     'hypoid_monitor: fatigue damage'}
    for name in names:
        assert any(_generic_analyzer_matches(a, name) for a in analyzers.values()), name
    # Every expected status is one the node publishes (else the aggregate is always STALE).
    expected = {e for a in analyzers.values() for e in a.get('expected', [])}
    assert expected and expected <= names


def _layout_paths(layout):
    """(panel id, topic, field path) of every message path the layout plots or shows."""
    out = []
    for panel, config in layout['configById'].items():
        values = [p['value'] for p in config.get('paths', [])]
        values += [config['xAxisPath']['value']] if config.get('xAxisPath') else []
        values += [config[k] for k in ('topicPath', 'topicToRender') if config.get(k)]
        for value in values:
            topic, _, fields = value.partition('.')
            out.append((panel, topic, fields))
    return out


def _panel_ids(tree):
    if isinstance(tree, str):
        return [tree]
    return _panel_ids(tree['first']) + _panel_ids(tree['second'])


def test_foxglove_layout_shows_existing_fields_of_the_node_topics(harness_factory):
    with open(os.path.join(ROOT, 'config', 'foxglove_layout.json')) as f:
        layout = json.load(f)
    assert sorted(_panel_ids(layout['layout'])) == sorted(layout['configById'])
    # Panel titles under Foxglove's current key; the bare "title" key is deprecated.
    for panel, config in layout['configById'].items():
        assert 'title' not in config and config.get('foxglovePanelTitle'), panel
    # With the housing vibration on: its panel plots vibration_orders.
    h = harness_factory(vibration_enabled=True)
    ns = h.node.get_namespace()
    endpoints = {e.topic_name: e.msg_type for e in list(h.node.publishers) +
                 list(h.node.subscriptions)}
    # The layout uses the default namespace.
    types = {(t[len(ns):] if t.startswith(ns + '/') else t): m for t, m in endpoints.items()}
    shown = _layout_paths(layout)
    assert {t for _, t, _ in shown} == {
        '/pinion_speed', '/pinion_torque', '/dynamic_load_factor', '/dynamic_mesh_force',
        '/pinion_mesh_force', '/resonance_warning', '/diagnostics', '/vibration_orders'}
    for panel, topic, fields in shown:
        msg_type = types[topic]
        for field in filter(None, fields.split('.')):
            # An element of a sequence: data[1] is a field data of a sequence type.
            field, _, index = field.partition('[')
            slots = msg_type.get_fields_and_field_types()
            assert field in slots, (panel, topic, fields)
            assert not index or slots[field].startswith('sequence<'), (panel, fields)
            module, _, name = slots[field].partition('/')
            if name:
                msg_type = getattr(importlib.import_module(f'{module}.msg'), name)
