"""
What the monitor core says: the text of a state and the key/value pairs of /diagnostics.

Both are composed from the core's latest judged sample (:class:`Latest`) when a warning or
a report needs them, not at every sample. A criterion's message is its own
(monitor.criteria); the states of the inputs and of the surface are named here.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import math
from typing import NamedTuple, Optional, Tuple

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.conditions import (
    Approach, BLOCK_INVALID, BLOCK_NO_INPUT, BLOCK_NONE, BLOCK_STALE, blocking, CriticalIndex,
    governing, Limits, PAIR_UNPAIRED, separating, separation, statistic_label, surface_judged,
    time_to_reach)
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.criteria import CRITERIA
from hypoid_ros.surface.sample import (
    STATUS_BEYOND_RANGE, STATUS_OUT_OF_RANGE, SurfaceSample, VALIDITY_NONLINEAR)

KeyValues = Tuple[Tuple[str, str], ...]

# State codes besides the criteria's (monitor.criteria): the inputs and the surface.
STATE_OK = 'ok'
STATE_NO_INPUT = 'no_input'
STATE_STALE = 'stale'
STATE_INVALID_INPUT = 'invalid_input'
# Joint states arrive, but without the monitored joint (input_mode joint_state).
STATE_JOINT_MISSING = 'joint_missing'
STATE_SURFACE_INVALID = 'surface_invalid'
STATE_OUT_OF_RANGE = 'out_of_range'
# Torque beyond the surface's range: K_v and the peak force published are upper bounds.
STATE_BEYOND_RANGE = 'beyond_range_bound'


class Latest(NamedTuple):
    """The latest paired sample as judged (None where not defined)."""

    sample: SurfaceSample
    speed: float                    # signed [rad/s]
    torque: float                   # [N*m]
    rate: Optional[float]           # speed trend [rad/s^2]
    judged: bool                    # the surface's numbers are judged
    light: bool                     # lightly loaded
    kv: Optional[float]             # K_v where defined
    safety: Optional[Tuple[float, float, float]]
    cycles: Tuple[float, float]     # load cycles of the contact and root runs
    amplitude: Optional[float]      # dynamic force amplitude [N]


class MessageView:
    """What a criterion's message reads: the latest sample and the raised latches."""

    def __init__(self, core):
        latest = core.latest
        self.config = core.config
        self.limits = core.limits
        self.rating = core.safety
        self.surface = core.surface
        # The band's margin for a sample (prediction.BreachPrediction.margin, memoised).
        self.margin = core.prediction.margin
        self.speed = latest.speed
        self.kv = latest.kv
        self.safety = latest.safety
        self.cycles = latest.cycles
        self.amplitude = latest.amplitude
        self.torque = latest.torque
        self.min_force_n = latest.sample.min_force_n
        self.band_critical = core.bands.critical
        self.approach = core.bands.approach
        self.raised = core.alerts.raised_value


# input_state: an invalid sample whose alert is still in its raise dwell keeps the state.
HOLD = object()


def input_state(core, t_s: float, pair):
    """
    Level, code and message when the inputs keep the core from judging, else None.

    Invalid input is an alert with the raise and clear dwells of the others: HOLD
    while it is not raised yet (the state stays what it was), ERROR from its raise
    until valid samples have lasted the clear dwell.
    """
    block = blocking(pair.status, t_s, core.last_paired_t_s, core.config.input_timeout_s)
    if block == BLOCK_NONE:
        if not core.alerts.active('invalid_input'):
            return None
        since = core.alerts.clearing_since('invalid_input')
        return (Level.ERROR, STATE_INVALID_INPUT,
                f'invalid input: none since {since:.3f} s, clearing after '
                f'clear_dwell_s {core.config.clear_dwell_s:g} s')
    if block == BLOCK_INVALID and not core.alerts.active('invalid_input'):
        return HOLD
    missing = core.joint_missing
    if block in (BLOCK_NO_INPUT, BLOCK_STALE) and missing is not None and (
            t_s - missing[0] <= core.config.input_timeout_s):
        last = core.pairing.speed.t_s
        if last is None or missing[0] >= last:
            return Level.STALE, STATE_JOINT_MISSING, missing[1]
    if block == BLOCK_NO_INPUT:
        return Level.STALE, STATE_NO_INPUT, f'waiting for input: {pair.reason}'
    if block == BLOCK_INVALID:
        return Level.ERROR, STATE_INVALID_INPUT, f'invalid input: {pair.reason}'
    if pair.status == PAIR_UNPAIRED:
        return Level.STALE, STATE_STALE, f'no paired sample: {pair.reason}'
    return Level.STALE, STATE_STALE, f'input stale: {pair.reason}'


def sample_state(alerts, status: str, judged: bool) -> Tuple[Level, Tuple[str, ...]]:
    """Level and state codes of a judged sample: the raised criteria, the surface status."""
    raised = alerts.raised()
    state = [c.state for c in raised]
    level = max([c.level for c in raised], default=Level.OK)
    if status in (STATUS_OUT_OF_RANGE, STATUS_BEYOND_RANGE):
        state.append(STATE_OUT_OF_RANGE if status == STATUS_OUT_OF_RANGE else
                     STATE_BEYOND_RANGE)
        level = max(level, Level.WARN)
    elif not judged:
        state.append(STATE_SURFACE_INVALID)
        level = max(level, Level.ERROR)
    return level, tuple(state)


def bool_text(flag: bool) -> str:
    """Spell a boolean diagnostics value the one way every value uses: 'true' / 'false'."""
    return 'true' if flag else 'false'


def fmt(x: Optional[float]) -> str:
    """Format a diagnostics number ('n/a' for None)."""
    if x is None:
        return 'n/a'
    if math.isinf(x):
        return 'inf' if x > 0 else '-inf'
    return f'{x:.6g}'


_MESSAGE_OF = {c.state: c.message for c in CRITERIA}


def alert_message(core, state: Tuple[str, ...]) -> str:
    """Return the text of a state judged at the core's latest sample."""
    latest = core.latest
    parts = []
    for code in state:
        message = _MESSAGE_OF.get(code)
        if message is not None:
            parts.append(message(MessageView(core)))
        elif code == STATE_OK:
            parts.append('no resonance risk')
        elif code == STATE_OUT_OF_RANGE:
            lo, hi = core.speed_range
            tlo, thi = core.torque_range
            parts.append(f'out of range: speed {latest.speed:.4g} rad/s, torque '
                         f'{latest.torque:.4g} N*m outside the surface ({lo:.4g}..{hi:.4g} '
                         f'rad/s, {tlo:.4g}..{thi:.4g} N*m)')
        elif code == STATE_BEYOND_RANGE:
            tlo, thi = core.torque_range
            parts.append(f'beyond the torque range: torque {latest.torque:.4g} N*m outside '
                         f'the surface ({tlo:.4g}..{thi:.4g} N*m); K_v and peak mesh force '
                         'are upper bounds')
        elif code == STATE_SURFACE_INVALID:
            parts.append('surface query invalid')
    return '; '.join(parts)


def _criteria_values(numbers: 'ReportNumbers', ok: bool) -> list:
    """S_H, S_F1, S_F2 now, the force amplitude and the governing criterion."""
    cfg = numbers.config
    latest = numbers.latest
    s = latest.sample if ok else None
    safety = latest.safety if ok else None
    amplitude = latest.amplitude if ok else None
    limit = numbers.limits.amplitude_warn_n
    # Whether separation is a criterion of this sample at all (the alert's rule, with the
    # teeth taken as separating): not at light load where the surface has no nonlinear
    # result, not below the speed or with the alert off. Its margin is reported only then:
    # at a subnormal torque F_bar / (F_bar - F_min) is 1e-310 and means nothing.
    contact = ok and separation(
        True, separating(True, latest.light, s.validity == VALIDITY_NONLINEAR),
        abs(latest.speed), cfg.separation_alert, cfg.separation_min_speed_rad_s)
    gov = governing(safety, cfg.s_h_warn, cfg.s_f_warn, amplitude, limit,
                    s.min_force_n if contact else None, s.static_force_n if contact else None)
    values = [('stress statistic', statistic_label(cfg.band_statistic))]
    for name, k in (('S_H', 0), ('S_F1', 1), ('S_F2', 2)):
        values.append((f'{name} [-]', fmt(safety[k] if safety else None)))
    # The fatigue strength (design life) at the operating speed, by either statistic.
    for label, force in (('nominal', s.peak_force_n if safety else None),
                         ('P95', s.peak_force_p95_n if safety else None)):
        fatigue = numbers.safety.safety(force, latest.speed) if force is not None else None
        for name, k in (('S_H', 0), ('S_F1', 1), ('S_F2', 2)):
            values.append((f'{name} {label} at design life [-]',
                           fmt(fatigue[k] if fatigue else None)))
    pitting, root = latest.cycles if safety else (None, None)
    return values + [
        ('contact load cycles run [-]', fmt(pitting)),
        ('root load cycles run [-]', fmt(root)),
        ('force amplitude [N]', fmt(amplitude)),
        ('force amplitude limit [N]', fmt(limit if limit > 0.0 else None)),
        ('governing criterion', gov[0] if gov else 'n/a'),
        ('governing margin [-]', fmt(gov[1] if gov else None)),
    ]


def _sample_values(numbers: 'ReportNumbers') -> list:
    """Return the values of the latest sample: inputs, surface figures and the criteria."""
    latest = numbers.latest
    s = latest.sample if latest is not None else None
    speed = latest.speed if latest is not None else None
    ok = s is not None and surface_judged(s.status)
    light = ok and latest.light
    kv = s.kv if ok and not light and math.isfinite(s.kv) else None
    return [
        ('pinion speed [rad/s]', fmt(speed)),
        ('pinion speed [rpm]', fmt(None if speed is None else speed / RPM_TO_RAD_S)),
        ('pinion torque [N*m]', fmt(latest.torque if latest is not None else None)),
        ('speed rate [rad/s^2]', fmt(latest.rate if latest is not None else None)),
        ('surface status', s.status if s is not None else 'n/a'),
        ('values are bounds', bool_text(s.status == STATUS_BEYOND_RANGE)
         if s is not None else 'n/a'),
        ('flank', s.flank if ok else 'n/a'),
        ('light load', bool_text(light) if ok else 'n/a'),
        # The teeth separate where two steady motions coexist: the numbers are the larger.
        ('two steady motions', bool_text(s.two_motions) if ok else 'n/a'),
        ('K_v [-]', fmt(kv)),
        ('K_v P95 [-]', fmt(s.kv_p95 if kv is not None and s.kv_p95 is not None and
                            math.isfinite(s.kv_p95) else None)),
        ('peak mesh force [N]', fmt(s.peak_force_n if ok else None)),
        ('peak mesh force P95 [N]', fmt(s.peak_force_p95_n if ok else None)),
        ('static mesh force [N]', fmt(s.static_force_n if ok else None)),
        ('min mesh force [N]', fmt(s.min_force_n if ok else None)),
        ('contact margin [N]', fmt(s.min_force_n if ok else None)),
        ('contact margin [%]', fmt(
            100.0 * s.min_force_n / s.static_force_n
            if ok and not light and s.static_force_n > 0.0 else None)),
        ('mesh frequency [Hz]', fmt(s.mesh_frequency_hz if ok else None)),
    ] + _criteria_values(numbers, ok)


def _nearest_values(numbers: 'ReportNumbers') -> list:
    latest = numbers.latest
    speed_abs = abs(latest.speed) if latest is not None else None
    nearest = numbers.index.nearest(speed_abs) if speed_abs is not None else None
    if nearest is None:
        return [('nearest critical speed [rad/s]', 'n/a'), ('time to critical [s]', 'n/a')]
    margin = speed_abs - nearest.speed_rad_s
    return [
        ('nearest critical speed [rad/s]', fmt(nearest.speed_rad_s)),
        ('nearest critical speed [rpm]', fmt(nearest.speed_rad_s / RPM_TO_RAD_S)),
        ('nearest critical frequency [Hz]', fmt(nearest.frequency_hz)),
        ('nearest critical mode', f'{nearest.mode_index + 1} {nearest.mode_label}'),
        ('nearest critical harmonic', str(nearest.harmonic)),
        ('nearest critical K_v peak [-]', fmt(nearest.kv_peak)),
        ('nearest critical K_v peak P95 [-]', fmt(nearest.kv_peak_p95)),
        ('margin to critical [rad/s]', fmt(margin)),
        ('margin to critical [%]', fmt(100.0 * margin / nearest.speed_rad_s)),
        ('time to critical [s]', fmt(time_to_reach(speed_abs, latest.rate,
                                                   nearest.speed_rad_s))),
    ]


class ReportNumbers(NamedTuple):
    """
    What the key/value pairs of a report are made of, taken from the core at one time.

    Every field is a number, a string or an object the core replaces rather than changes
    (the latest sample, the config, the limits, the band judgement's approach) or never
    changes (the rating, the critical index): :func:`format_values` may format them on
    another thread while the core goes on taking samples.
    """

    state: Tuple[str, ...]
    latest: Optional[Latest]
    config: MonitorConfig
    limits: Limits
    safety: object                  # the core's ToothSafety (None: no rating)
    index: CriticalIndex
    approach: Optional[Approach]
    speed_age: Optional[float]      # [s]
    torque_age: Optional[float]     # [s]
    samples: int
    paired: int
    unpaired: int
    invalid_speed: int
    invalid_torque: int


def numbers(core, t_s: float, state: Tuple[str, ...]) -> ReportNumbers:
    """Return what the key/value pairs of the core's report at ``t_s`` are formatted from."""
    pairing = core.pairing
    return ReportNumbers(
        state, core.latest, core.config, core.limits, core.safety, core.index,
        core.bands.approach, pairing.speed.age(t_s), pairing.torque.age(t_s), core.samples,
        core.paired, core.unpaired, pairing.speed.invalid_count, pairing.torque.invalid_count)


def format_values(numbers: ReportNumbers) -> KeyValues:
    """Key/value pairs with units in the keys, of the core's numbers taken at one time."""
    approach = numbers.approach
    return tuple(
        [('state', ','.join(numbers.state))] + _sample_values(numbers) +
        _nearest_values(numbers) + [
            ('time to dangerous band [s]', fmt(approach.time_s if approach else math.inf)),
            ('speed age [s]', fmt(numbers.speed_age)),
            ('torque age [s]', fmt(numbers.torque_age)),
            ('samples', str(numbers.samples)),
            ('paired samples', str(numbers.paired)),
            ('unpaired samples', str(numbers.unpaired)),
            ('invalid speed samples', str(numbers.invalid_speed)),
            ('invalid torque samples', str(numbers.invalid_torque)),
        ])


def values(core, t_s: float, state: Tuple[str, ...]) -> KeyValues:
    """Key/value pairs with units in the keys, from the core's latest sample, at ``t_s``."""
    return format_values(numbers(core, t_s, state))
