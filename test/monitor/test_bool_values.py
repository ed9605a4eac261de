"""Boolean diagnostics values are spelt one way: 'true' / 'false', never 'True' / 'False'."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import bool_text, MonitorCore
from hypoid_testing.surface_double import SdofSurface
import pytest

pytestmark = pytest.mark.unit

PYTHON_SPELLINGS = {'True', 'False', 'TRUE', 'FALSE'}


def test_bool_text_spelling():
    assert bool_text(True) == 'true'
    assert bool_text(False) == 'false'


@pytest.mark.parametrize('torque', [200.0, 0.5])
def test_core_values_never_use_python_bool_spelling(torque):
    core = MonitorCore(SdofSurface(), MonitorConfig())
    seen = []
    for k in range(200):
        t = k / 200.0
        core.on_torque(t, torque)
        core.on_speed(t, 50.0 + k * 0.5)
        out = core.step(t)
        seen += list(core.values(t))
        if out.warning is not None:
            seen += list(out.warning.values)
    seen += list(core.diagnostics(1.0).values)
    light = dict(core.values(1.0))['light load']
    assert light in ('true', 'false')
    assert light == bool_text(torque < MonitorConfig().light_load_torque_n_m)
    bad = [(k, v) for k, v in seen if v in PYTHON_SPELLINGS]
    assert bad == []
