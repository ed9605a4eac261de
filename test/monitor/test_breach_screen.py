"""
The breach screen never changes a prediction, and the figures below separation.

Reference: the predictions of every band of the bundled surface with the rating, over
dense torques of both flanks, computed with a screen that passes nothing (every point
queried) against the screened ones; and the live core's per-sample predictions against the
offline pass's for all samples at once.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.analysis.offline import analyze_samples
from hypoid_ros.common.paths import share_path
from hypoid_ros.monitor import conditions as cond, prediction
from hypoid_ros.monitor.band_figures import figures_below_separation, surface_criticals
from hypoid_ros.monitor.breach_screen import Screen
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.core import MonitorCore
from hypoid_ros.monitor.prediction import BreachPrediction, SamplePredictions
import numpy as np
import pytest

pytestmark = pytest.mark.unit


def _dense_samples(surface, rng):
    """Signed speeds and torques over both flanks' torque ranges, cell edges included."""
    top = max(t.torques_n_m[-1] for t in surface.tables.values())
    knots = np.concatenate([t.torques_n_m for t in surface.tables.values()])
    magnitude = np.concatenate([rng.uniform(0.0, 1.1 * top, 3000), knots,
                                np.nextafter(knots, np.inf), np.nextafter(knots, -np.inf)])
    magnitude = np.abs(magnitude)
    sign_t = rng.choice([-1.0, 1.0], magnitude.size)
    sign_s = rng.choice([-1.0, 1.0], magnitude.size)
    return sign_s * 300.0, sign_t * magnitude


class _NoScreen(Screen):
    def passing(self, speed_rad_s):
        return np.zeros_like(super().passing(speed_rad_s))


@pytest.mark.parametrize('statistic', ['p95', 'nominal'])
@pytest.mark.parametrize('kv_warn', [0.0, 1.05])
def test_screened_predictions_equal_the_queried_ones(example_surface, safety, statistic,
                                                     kv_warn):
    on = dict(kv_warn=kv_warn, kv_warn_clear=1.0, kv_error=1.2, kv_error_clear=1.1)
    config = MonitorConfig(band_statistic=statistic, **(on if kv_warn else {}))
    core = MonitorCore(example_surface, config, safety)
    limits = core.limits
    speeds, torques = _dense_samples(example_surface, np.random.default_rng(3))
    screened = SamplePredictions(core.prediction, speeds, torques)
    unscreened = BreachPrediction(example_surface, limits, safety, core.below_separation)
    unscreened.screen = _NoScreen(example_surface, limits, safety)
    queried = SamplePredictions(unscreened, speeds, torques)
    everywhere = np.arange(speeds.size)
    criticals = core.index.criticals
    samples = np.tile(everywhere, len(criticals))
    bounds = np.arange(len(criticals) + 1) * speeds.size
    fast = screened.breaches(criticals, samples, bounds).reshape(len(criticals), -1)
    slow = queried.breaches(criticals, samples, bounds).reshape(len(criticals), -1)
    for c, a, b in zip(criticals, fast, slow):
        assert np.array_equal(a, b), c
    assert any(b.any() for b in slow)
    if not kv_warn:
        # At the shipped limits the screen does its job: most predictions need no query
        # (with K_v on, its bound over a whole cell is loose at low torque).
        queried = sum(int((~core.prediction.screen.passing(c.speed_rad_s).ravel()[
            screened.screen_at]).sum()) for c in criticals)
        assert queried < 0.5 * len(criticals) * speeds.size


def test_live_predictions_equal_the_offline_ones(example_surface, safety):
    # One prediction for both: the core asks it sample by sample (screen, query, memo of a
    # steady torque), the offline pass for every sample at once.
    core = MonitorCore(example_surface, MonitorConfig(), safety)
    speeds, torques = _dense_samples(example_surface, np.random.default_rng(5))
    speeds, torques = speeds[::7], torques[::7]
    block = SamplePredictions(core.prediction, speeds, torques)
    criticals = core.index.criticals[::3]
    samples = np.tile(np.arange(speeds.size), len(criticals))
    bounds = np.arange(len(criticals) + 1) * speeds.size
    offline = block.breaches(criticals, samples, bounds).reshape(len(criticals), -1)
    for c, row in zip(criticals, offline):
        live = [core.prediction.predicted(c, float(s), float(t))
                for s, t in zip(speeds, torques)]
        assert row.tolist() == live, c
    assert offline.any() and not offline.all()


def test_the_memo_forgets_its_oldest_answers_alone(example_surface, safety, monkeypatch):
    """Beyond its size the live memo drops the oldest answer per new one; none changes."""
    monkeypatch.setattr(prediction, 'MEMO_SIZE', 50)
    core = MonitorCore(example_surface, MonitorConfig(), safety)
    speeds, torques = _dense_samples(example_surface, np.random.default_rng(6))
    asked = [(c, float(s), float(t)) for c in core.index.criticals[::4]
             for s, t in zip(speeds[::40], torques[::40])]
    first = [core.prediction.predicted(*item) for item in asked]
    memo = core.prediction._memo
    assert len(memo) == 50
    assert list(memo) == [(id(c), np.copysign(1.0, s), t) for c, s, t in asked[-50:]]
    # Asked again, the forgotten ones judged anew: the same answers.
    assert [core.prediction.predicted(*item) for item in asked] == first
    assert any(first) and not all(first)


def test_scalar_screen_equals_the_array_form(example_surface, safety):
    config = MonitorConfig()
    core = MonitorCore(example_surface, config, safety)
    screen = Screen(example_surface, core.limits, safety)
    speeds, torques = _dense_samples(example_surface, np.random.default_rng(4))
    flank, cell = screen.cells_of(speeds, torques)
    for c in core.index.criticals[::5]:
        array = ~screen.passing(c.speed_rad_s)[flank, cell]
        scalar = [screen.may_breach(c.speed_rad_s, s, t) for s, t in zip(speeds, torques)]
        assert array.tolist() == scalar


def test_figures_below_separation(example_surface, safety):
    figured = surface_criticals(example_surface, safety)
    below = figures_below_separation(example_surface, safety)
    assert set(below) == {id(c) for c in figured}
    limits = cond.Limits.of(MonitorConfig(), safety.rated_normal_force_n)
    # Over the whole torque range every band breaches the stress minima (its top lies above
    # the rated torque); below separation the forces are a small part of the rated one.
    assert all(cond.is_dangerous(c, limits) for c in figured)
    for c in figured:
        b = below[id(c)]
        assert b.s_h_min >= c.s_h_min and b.s_f_min >= c.s_f_min
        assert b.amplitude_max_n <= c.amplitude_max_n
        assert b.separation_torque_n_m == c.separation_torque_n_m
    assert min(below[id(c)].s_h_min for c in figured) > 1.5
    # Below separation a band stays dangerous only where its teeth separate (near 8000 rpm,
    # docs/theory.md section 12): by the stresses and the amplitude, none is.
    apart = [c for c in figured if cond.is_dangerous(below[id(c)], limits)]
    assert 0 < len(apart) < 10 and all(below[id(c)].separation_torque_n_m > 0 for c in apart)
    assert not any(cond.is_dangerous(below[id(c)], limits._replace(separation=False))
                   for c in figured)


def test_wltc_at_light_load_warns_of_bands_only_where_the_teeth_separate(
        example_surface, safety):
    """
    WLTC: below the separation torque a band warning is the teeth separating, never a stress.

    An undefined prediction is judged by the band's figures below separation (no stress
    breach there); a defined one where the teeth separate raises separation (the rattle the
    separating nodes describe, docs/rating.md section 12). Every band warning of a sample
    at light load (below T_sep) is governed by separation, or judges no stress at all.
    """
    from hypoid_testing.readers import bag_inputs
    result = analyze_samples(example_surface, MonitorConfig(), safety=safety,
                             **bag_inputs(share_path('bags', 'wltc_class3b.mcap')))
    light = [dict(w.values) for w in result.warnings
             if {'critical_band', 'approaching_critical'} & set(w.state)
             and dict(w.values)['light load'] == 'true']
    assert light
    assert {v['governing criterion'] for v in light} <= {'separation', 'n/a'}
    # A band message names the criterion its prediction breaches: the separation.
    entering = [w.message for w in result.warnings if 'in the band of' in w.message
                and dict(w.values)['light load'] == 'true']
    assert entering and all('the teeth separate' in m for m in entering)
