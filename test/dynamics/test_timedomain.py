# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Validation 4: time integration reproduces the frequency-domain K_v (theory 9.4)."""

import math
import warnings

from hypoid_ros.dynamics import analysis as ana
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import timedomain as td
import numpy as np
import pytest

TORQUE = 100.0


def _analysis(**kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        return ana.GearPairAnalysis(**kwargs)


def _mesh_mode_speed(pair, harmonic):
    modes = pair.modes()
    mode = int(np.argmax(modes.energy['mesh']))
    return 2.0 * math.pi * modes.frequencies_hz[mode] / (pair.pinion_teeth * harmonic)


@pytest.mark.parametrize('damping_model', ['element', 'modal'])
@pytest.mark.parametrize('where', ['on_resonance', 'off_resonance'])
def test_shooting_matches_frequency_domain(damping_model, where):
    pair = _analysis(damping_model=damping_model)
    on = _mesh_mode_speed(pair, harmonic=2)
    speed = on if where == 'on_resonance' else 0.37 * on
    force = float(pair.static_force(TORQUE))
    _, dynamic, residual = td.periodic_steady_state(pair.model(), pair.excitation, speed,
                                                    force)
    assert residual < 1e-8
    kv_time = np.abs(force + dynamic).max() / force
    kv_freq = pair.steady_state([speed], [TORQUE]).kv[0, 0]
    assert kv_time == pytest.approx(kv_freq, rel=0.01)
    # Not a trivial agreement: the resonance is visible.
    if where == 'on_resonance':
        assert kv_freq - 1.0 > 2.0 * (pair.steady_state([0.37 * on], [TORQUE]).kv[0, 0] - 1.0)


def test_marching_from_rest_reaches_the_same_steady_state():
    pair = _analysis(dof_model='2dof')
    speed = _mesh_mode_speed(pair, harmonic=1)
    force = float(pair.static_force(TORQUE))
    # The 2-DOF transient decays as exp(-zeta w_n t): 60 mesh periods leave e^-19.
    _, dynamic = td.march(pair.model(), pair.excitation, speed, force, cycles=60)
    kv_time = np.abs(force + dynamic).max() / force
    kv_freq = pair.steady_state([speed], [TORQUE]).kv[0, 0]
    assert kv_freq > 1.3
    assert kv_time == pytest.approx(kv_freq, rel=0.01)
