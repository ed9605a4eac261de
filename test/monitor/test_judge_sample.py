"""
The live core's judging of one sample on plain numbers equals the array judging.

``judging.judge_sample`` (the live core, one SurfaceSample in floats) and ``judging.judge``
(the offline pass, arrays) take the same rules; over a sequence of samples with the state
carried, each sample's judgement by the one equals that sample of the other's on the
whole block, every criterion's conditions and state exactly, every figure to rounding: at the main
resonance with stress runs that start and end, light load and zero torque, both speed
signs, time gaps beyond the input timeout and going back, a sample the surface returns
non-finite, K_v thresholds on, and without a rating.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
import math

from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.criteria import SAMPLE_CRITERIA
from hypoid_ros.monitor.judging import arrays_of, judge, judge_sample, judged_at, JudgeState
from hypoid_ros.rating.rated_torque import rated_torque
import numpy as np
import pytest

pytestmark = pytest.mark.unit


# Relative rounding allowed between the scalar and the array arithmetic of one formula.
ROUNDING = 1e-12


def _same(a, b) -> bool:
    """
    Equal, NaN equal to NaN, tuples element by element; the types as judge_sample's.

    Floats to rounding (1e-12 relative): the scalar arithmetic of a sample and numpy's of a
    block are the same formulas, but numpy's vector kernels (pow, log) round otherwise than
    the C library on some CPUs (2e-15 relative seen on an AMD EPYC); states and conditions
    are compared exactly.
    """
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(map(_same, a, b))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    if isinstance(a, float):
        return type(a) is type(b) and math.isclose(a, b, rel_tol=ROUNDING, abs_tol=0.0)
    return type(a) is type(b) and a == b


def _samples(surface, safety, n=600, seed=3):
    """Return (times, signed speeds, torques, SurfaceSamples) around the main resonance."""
    rng = np.random.default_rng(seed)
    rated = rated_torque(safety.data).torque_n_m
    drive = [c.speed_rad_s for c in surface.critical_speeds if c.flank in (None, 'drive')]
    resonance = max(drive)
    t = np.cumsum(rng.uniform(0.0, 0.4, n))
    t[rng.random(n) < 0.02] -= 1.0              # a sample from before the previous one
    t[rng.random(n) < 0.02] += 5.0              # a gap beyond the input timeout
    speed = resonance * rng.uniform(0.5, 1.1, n) * rng.choice([-1.0, 1.0], n)
    # Runs of a torque, so that stress runs last and end.
    torque = np.repeat(rated * rng.uniform(0.0, 1.5, n // 20), 20)
    torque[rng.random(n) < 0.05] = 0.0
    torque[rng.random(n) < 0.05] = 2.0          # light load
    samples = [surface.query(float(w), float(q)) for w, q in zip(speed, torque)]
    # A broken lookup (the surface promises none): judged invalid by both.
    samples[17] = dataclasses.replace(samples[17], peak_force_n=math.nan)
    return t, speed, torque, samples


@pytest.mark.parametrize('rated_pair, kv_on', [(True, False), (True, True), (False, True)])
def test_judge_sample_equals_the_block_judgement(surface, safety, rated_pair, kv_on):
    rating = safety if rated_pair else None
    # Stress levels above the default: runs raise the stress conditions within seconds.
    cfg = MonitorConfig().with_values(s_h_warn=2.0, s_h_error=1.6)
    if kv_on:
        cfg = cfg.with_values(kv_warn=1.05, kv_warn_clear=1.0, kv_error=1.2,
                              kv_error_clear=1.1)
    limits = cond.Limits.of(cfg, safety.rated_normal_force_n)
    t, speed, torque, samples = _samples(surface, safety)
    ones = [arrays_of(s) for s in samples]
    q = dataclasses.replace(ones[0], **{
        f.name: np.concatenate([getattr(o, f.name) for o in ones])
        for f in dataclasses.fields(ones[0]) if getattr(ones[0], f.name) is not None})
    pinion = np.array([s.pinion_force_n for s in samples]).T
    whole, after = judge(q, list(pinion), t, speed, torque, cfg, limits, rating, JudgeState())
    state = JudgeState()
    for k, sample in enumerate(samples):
        mine, state = judge_sample(sample, float(t[k]), float(speed[k]), float(torque[k]),
                                   cfg, limits, rating, state)
        theirs = judged_at(whole, k)
        for name, a, b in zip(mine._fields[:-1], mine[:-1], theirs[:-1]):
            assert _same(a, b), (k, name, a, b)
        assert mine.conditions.keys() == theirs.conditions.keys() == {
            c.name for c in SAMPLE_CRITERIA}
        for name, value in mine.conditions.items():
            assert _same(value, theirs.conditions[name]), (k, name)
    assert _same(tuple(state), tuple(after))
    # What the sequence went through: stress runs begun and ended, light load, a sample
    # judged invalid, and with the K_v thresholds on K_v raising.
    assert not whole.judged[17]
    assert whole.light.any() and whole.solved.any()
    if rating is not None:
        ran = whole.cycles[:, 0] > 0.0
        assert ran.any() and (~ran[np.flatnonzero(ran)[0]:]).any()
        assert whole.conditions['stress_warn'][0].any()
        assert whole.conditions['stress_error'][0].any()
    if kv_on:
        assert whole.conditions['kv_warn'][0].any()


@pytest.mark.parametrize('statistic', ['p95', 'nominal'])
def test_a_prediction_on_numbers_equals_the_array_judgement(surface, safety, statistic):
    """BreachPrediction.judge_one (the live core) answers as judge on the lookup's arrays."""
    from hypoid_ros.monitor.core import MonitorCore
    cfg = MonitorConfig().with_values(band_statistic=statistic)
    core = MonitorCore(surface, cfg, safety)
    prediction = core.prediction
    rated = rated_torque(safety.data).torque_n_m
    torques = [0.0, 1.0, 5.0, 20.0, 60.0] + list(np.linspace(-1.4, 1.4, 29) * rated)
    answers = []
    # The core's criticals: with their band figures and those below separation.
    for critical in core.index.criticals:
        for sign in (1.0, -1.0):
            for torque in torques:
                p = surface.query(math.copysign(critical.speed_rad_s, sign), float(torque))
                mine = prediction.judge_one(p, float(torque), critical)
                theirs = prediction.judge(arrays_of(p), np.array([torque]), [(critical, 0, 1)])
                assert mine is bool(theirs[0]), (critical.speed_rad_s, sign, torque)
                answers.append(mine)
    assert any(answers) and not all(answers)
