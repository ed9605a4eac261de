"""
The alert criteria, each defined once: its latch, state code, level, rule and message.

A criterion is one :class:`Criterion`: the name of its latch (AlertStateMachine), the state
code it adds while raised (published on resonance_warning and /diagnostics), its level, the
config field of its raise dwell, its rule and its message. The rule of a sample criterion
(NaN is "not defined") takes the judged samples (monitor.judging.Judged: arrays, or one
sample's plain numbers, as the rules of monitor.conditions) and gives the raise and clear
conditions per sample, and the value that raises it (named in a held alert's message); the
live core and the offline pass evaluate the same rule, the latches are the one
AlertStateMachine. The band criteria (``band``, ``approach``) are judged by the critical
speeds' bands (conditions.CriticalIndex) and carry no rule here. ``CRITERIA`` is in the
order the state lists the codes (the most severe first).

A new criterion: its config fields (monitor/config.py) and one entry here.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from typing import Callable, NamedTuple, Optional

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor import conditions as cond
from hypoid_ros.monitor.config import KV_OFF


# State codes of the criteria (published while the criterion is raised).
STATE_CONTACT_LOSS = 'contact_loss'
STATE_STRESS_ERROR = 'stress_error'
STATE_KV_ERROR = 'kv_error'
STATE_STRESS_WARN = 'stress_warn'
STATE_AMPLITUDE = 'force_amplitude'
STATE_KV_WARN = 'kv_warn'
STATE_CRITICAL_BAND = 'critical_band'
STATE_APPROACHING = 'approaching_critical'
STATE_LIGHT_LOAD = 'light_load'


class Criterion(NamedTuple):
    """One alert criterion (see the module doc)."""

    name: str
    state: str
    level: Level
    # (judged, config, limits, rating) -> (raise, clear, value or None), arrays or one
    # sample's values as the Judged; None: a band criterion. ``rating``: the ToothSafety, or None.
    conditions: Optional[Callable]
    # (the core's MessageView) -> text of the raised alert.
    message: Callable
    raise_dwell: str = 'raise_dwell_s'


def _kv(threshold: str, clear: str):
    def conditions(j, cfg, limits, rating):
        level = getattr(cfg, threshold)
        on = level != KV_OFF
        return (cond.kv_reached(j.kv, level, on), cond.kv_below(j.kv, getattr(cfg, clear), on),
                j.kv)
    return conditions


def _stress(s_h: str, s_f: str):
    def conditions(j, cfg, limits, rating):
        s_h_min, s_f_min = getattr(cfg, s_h), getattr(cfg, s_f)
        return (cond.safety_below(j.safety, s_h_min, s_f_min),
                cond.safety_clear(j.safety, s_h_min, s_f_min, cfg.criteria_clear_fraction),
                None)
    return conditions


def _amplitude(j, cfg, limits, rating):
    limit = limits.amplitude_warn_n
    return (cond.amplitude_above(j.amplitude, limit),
            cond.amplitude_clear(j.amplitude, limit, cfg.criteria_clear_fraction), j.amplitude)


def _flag(field: str):
    def conditions(j, cfg, limits, rating):
        flag = getattr(j, field)
        return flag, cond.negation(flag), None
    return conditions


def _n_a(value, fmt: str) -> str:
    return 'n/a' if value is None else format(value, fmt)


def _stress_message(error: bool):
    def message(v) -> str:
        cfg = v.config
        s_h, s_f = (cfg.s_h_error, cfg.s_f_error) if error else (cfg.s_h_warn, cfg.s_f_warn)
        now = ('n/a' if v.safety is None else
               'S_H {:.3f}, S_F1 {:.3f}, S_F2 {:.3f}'.format(*v.safety))
        pitting, root = v.cycles
        return (f'tooth stress at the dynamic mesh force '
                f'({cond.statistic_label(cfg.band_statistic)}) for the load cycles run '
                f'({pitting:.3g} contact, {root:.3g} root): {now}; '
                f'{"ERROR" if error else "WARN"} below S_H {s_h:g} or S_F {s_f:g}')
    return message


def _kv_message(latch: str, threshold: str):
    def message(v) -> str:
        """
        Describe a raised K_v latch: the K_v now while it reaches the threshold, else both.

        Held in its hysteresis or clear dwell, the latch is named with the K_v that raised
        it and the current one ('n/a' when K_v is not defined now, e.g. at light load).
        """
        limit = getattr(v.config, threshold)
        now = v.kv
        if now is not None and now >= limit:
            return f'K_v {now:.3f} reached {latch} {limit:g}'
        return (f'K_v {_n_a(v.raised(latch), ".3f")} raised {latch} {limit:g}; now '
                f'{_n_a(now, ".3f")}')
    return message


def _amplitude_message(v) -> str:
    return (f'dynamic force amplitude {_n_a(v.amplitude, ".4g")}'
            f'{"" if v.amplitude is None else " N"} (raised at '
            f'{v.raised("amplitude"):.4g} N) above the limit {v.limits.amplitude_warn_n:.4g} N')


def describe(c) -> str:
    """Name a critical speed in a message."""
    return (f'critical speed {c.speed_rad_s:.4g} rad/s ({c.frequency_hz:.4g} Hz, mode '
            f'{c.mode_index + 1} "{c.mode_label}", harmonic {c.harmonic})')


def _band_message(v) -> str:
    """Name the band, and the criterion its prediction breaches, with the margin."""
    c = v.band_critical
    if not c:
        return 'leaving a critical band'
    text = 'in the band of ' + describe(c)
    found = v.margin(c, v.speed, v.torque)
    if found is None:
        return text
    margin, name, predicted = found
    statistic = cond.statistic_label(v.config.band_statistic)
    if name in ('S_H', 'S_F'):
        limit = v.limits.s_h_warn if name == 'S_H' else v.limits.s_f_warn
        why = (f'{name} {predicted:.3f} predicted at the {statistic} peak force for '
               f'{v.torque:.4g} N*m, WARN below {limit:g}')
    elif name == 'K_v':
        why = f'K_v {predicted:.3f} predicted ({statistic}), WARN at {v.limits.kv_warn:g}'
    elif name == 'amplitude':
        why = (f'force amplitude {predicted:.4g} N predicted, WARN above '
               f'{v.limits.amplitude_warn_n:.4g} N')
    else:
        why = f'the teeth separate (min mesh force {predicted:.4g} N predicted)'
    return f'{text}: {why} (margin {margin:.3f})'


def _approach_message(v) -> str:
    a = v.approach
    return (f'reaching the band of {describe(a.critical)} in {a.time_s:.2f} s' if a else
            'speed trend towards a critical band')


CRITERIA = (
    Criterion('contact_loss', STATE_CONTACT_LOSS, Level.ERROR, _flag('contact'),
              lambda v: f'contact loss predicted (min mesh force {v.min_force_n:.4g} N)'),
    Criterion('stress_error', STATE_STRESS_ERROR, Level.ERROR, _stress('s_h_error', 's_f_error'),
              _stress_message(True)),
    Criterion('kv_error', STATE_KV_ERROR, Level.ERROR, _kv('kv_error', 'kv_error_clear'),
              _kv_message('kv_error', 'kv_error')),
    Criterion('stress_warn', STATE_STRESS_WARN, Level.WARN, _stress('s_h_warn', 's_f_warn'),
              _stress_message(False)),
    Criterion('amplitude', STATE_AMPLITUDE, Level.WARN, _amplitude, _amplitude_message),
    Criterion('kv_warn', STATE_KV_WARN, Level.WARN, _kv('kv_warn', 'kv_warn_clear'),
              _kv_message('kv_warn', 'kv_warn')),
    Criterion('band', STATE_CRITICAL_BAND, Level.WARN, None, _band_message),
    Criterion('approach', STATE_APPROACHING, Level.WARN, None, _approach_message),
    # Torque passes through zero at every change between drive and overrun: only a light
    # load that lasts is a rattle risk.
    Criterion('light_load', STATE_LIGHT_LOAD, Level.WARN, _flag('rattle'),
              lambda v: f'light load: torque {v.torque:.3g} N*m, rattle risk, K_v not '
              'defined', 'light_load_dwell_s'),
)

# The criteria judged sample by sample (the others by the bands).
SAMPLE_CRITERIA = tuple(c for c in CRITERIA if c.conditions is not None)
BY_NAME = {c.name: c for c in CRITERIA}
