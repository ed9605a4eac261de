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

"""
The monitor core: plain numbers and time values in, plain results out (no ROS, no clock).

The live node, offline bag analysis and the tests run this same code::

    core = MonitorCore(surface, MonitorConfig(), safety)   # safety: a ToothSafety or None
    core.on_torque(t, torque_n_m)
    core.on_speed(t, speed)          # in the configured unit (rad/s or rpm)
    out = core.step(t)               # MonitorOutput, or None when no new speed sample
    event = core.tick(t)             # periodic: staleness and warning repeats
    report = core.diagnostics(t)     # DiagnosticReport for /diagnostics

``step`` produces one output per new speed sample (or joint state), so the output rate
follows the input rate; ``MonitorOutput.publish`` applies the decimation. Everything is
deterministic in the time values given. The conditions samples are judged by are those of
hypoid_ros.monitor.conditions; the core holds the latches and the state built on them.

Offline analysis (hypoid_ros.analysis.offline) evaluates those conditions on whole arrays and
steps the core only at the samples where its state can change: ``carry`` accounts for the
samples in between, ``step_at_change`` steps with the speed trend computed on the arrays.
"""

from dataclasses import dataclass
import math
from typing import Callable, Dict, NamedTuple, Optional, Protocol, Sequence, Tuple

from hypoid_ros.common.conventions import RPM_TO_RAD_S
from hypoid_ros.common.levels import Level
from hypoid_ros.monitor.alert import AlertInputs, AlertStateMachine
from hypoid_ros.monitor.band_figures import figures_below_separation, surface_criticals
from hypoid_ros.monitor.breach_screen import screen_for
from hypoid_ros.monitor.conditions import (
    BLOCK_INVALID, BLOCK_NO_INPUT, BLOCK_NONE, BLOCK_STALE, blocking, breach, CriticalIndex,
    force_amplitude, governing, in_stress_run, kv_reached, light_load, PAIR_INVALID, PAIR_OK,
    PAIR_UNPAIRED, predicted_kv, predicted_peak_force, rattle, run_levels, run_revolutions,
    sample_finite, separating, separation, statistic_label, surface_judged, time_to_reach)
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.input_pairing import InputPairing, Pair
from hypoid_ros.monitor.trend import SpeedTrend
from hypoid_ros.surface.sample import (
    CriticalSpeed, STATUS_BEYOND_RANGE, STATUS_INVALID, STATUS_OUT_OF_RANGE, SurfaceSample,
    VALIDITY_NONLINEAR)


# State codes: which conditions are active. A change of the set (or of the level) is a
# state change, published on resonance_warning.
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
STATE_LIGHT_LOAD = 'light_load'
STATE_CRITICAL_BAND = 'critical_band'
STATE_APPROACHING = 'approaching_critical'
STATE_KV_WARN = 'kv_warn'
STATE_KV_ERROR = 'kv_error'
STATE_CONTACT_LOSS = 'contact_loss'
STATE_STRESS_ERROR = 'stress_error'
STATE_STRESS_WARN = 'stress_warn'
STATE_AMPLITUDE = 'force_amplitude'

_LATCH_STATE = (
    ('contact_loss', STATE_CONTACT_LOSS, Level.ERROR),
    ('stress_error', STATE_STRESS_ERROR, Level.ERROR),
    ('kv_error', STATE_KV_ERROR, Level.ERROR),
    ('stress_warn', STATE_STRESS_WARN, Level.WARN),
    ('amplitude', STATE_AMPLITUDE, Level.WARN),
    ('kv_warn', STATE_KV_WARN, Level.WARN),
    ('band', STATE_CRITICAL_BAND, Level.WARN),
    ('approach', STATE_APPROACHING, Level.WARN),
    ('light_load', STATE_LIGHT_LOAD, Level.WARN),
)

KeyValues = Tuple[Tuple[str, str], ...]

# _input_state: an invalid sample whose alert is still in its raise dwell keeps the state.
_HOLD = object()


class SurfaceLike(Protocol):
    """What the core needs of hypoid_ros.surface.Surface."""

    critical_speeds: Sequence[CriticalSpeed]
    zeta: float

    def query(self, speed_rad_s: float, torque_n_m: float) -> SurfaceSample:
        """Look up one (speed, torque) point."""


@dataclass(frozen=True)
class WarningEvent:
    """A resonance_warning to publish: on a state change or as a periodic repeat."""

    t_s: float
    level: Level
    message: str
    state: Tuple[str, ...]
    values: KeyValues
    periodic: bool


@dataclass(frozen=True)
class DiagnosticReport:
    """The monitor's status for /diagnostics."""

    level: Level
    message: str
    state: Tuple[str, ...]
    values: KeyValues


class Carried(NamedTuple):
    """Samples received but not stepped since the previous step (``MonitorCore.carry``)."""

    speed_samples: int = 0
    invalid_speed_samples: int = 0
    torque_samples: int = 0
    invalid_torque_samples: int = 0
    paired: int = 0
    unpaired: int = 0
    # Time [s] of the newest paired sample among them, None when none was paired.
    last_paired_t_s: Optional[float] = None
    # Times [s] of the newest speed samples among them whose pairing was invalid, and not
    # invalid (the invalid-input alert's runs), None when there was none.
    last_invalid_t_s: Optional[float] = None
    last_valid_t_s: Optional[float] = None
    # Pinion revolutions counted up to the newest paired sample among them (the stress
    # runs' count), None when none was paired.
    revolutions: Optional[float] = None


@dataclass(frozen=True)
class MonitorOutput:
    """Result of one sample. Published values are None when they are not defined."""

    t_s: float
    level: Level
    state: Tuple[str, ...]
    speed_rad_s: Optional[float]
    torque_n_m: Optional[float]
    kv: Optional[float]
    peak_force_n: Optional[float]
    # Pinion mesh-force components at the peak of the cycle (tangential, radial, axial) [N].
    pinion_force_n: Optional[Tuple[float, float, float]]
    sample: Optional[SurfaceSample]
    publish: bool
    warning: Optional[WarningEvent]
    # (S_H, S_F1, S_F2) as judged: at the peak mesh force of the configured statistic, the
    # speed and the load cycles of the stress runs; None where not judged (no rating, no
    # solution known).
    safety: Optional[Tuple[float, float, float]] = None


def bool_text(flag: bool) -> str:
    """Spell a boolean diagnostics value the one way every value uses: 'true' / 'false'."""
    return 'true' if flag else 'false'


def _fmt(x: Optional[float]) -> str:
    if x is None:
        return 'n/a'
    if math.isinf(x):
        return 'inf' if x > 0 else '-inf'
    return f'{x:.6g}'


def _describe(c: CriticalSpeed) -> str:
    return (f'critical speed {c.speed_rad_s:.4g} rad/s ({c.frequency_hz:.4g} Hz, mode '
            f'{c.mode_index + 1} "{c.mode_label}", harmonic {c.harmonic})')


class MonitorCore:
    """
    Pairs inputs, queries the surface, runs the alerts and reports; see the module doc.

    ``safety``: a :class:`hypoid_ros.monitor.tooth_safety.ToothSafety` of the gear pair the
    surface describes; None judges no tooth stress and no force amplitude.
    """

    def __init__(self, surface: SurfaceLike, config: Optional[MonitorConfig] = None,
                 safety=None):
        self.surface = surface
        self.config = config if config is not None else MonitorConfig()
        self.safety = safety
        self.index = CriticalIndex(surface_criticals(surface, safety), float(surface.zeta))
        # What judges a prediction without a solution (below the separation torque).
        self.below_separation = figures_below_separation(surface, safety)
        nan2 = (math.nan, math.nan)
        self._speed_range = tuple(getattr(surface, 'speed_range_rad_s', nan2))
        # hypoid_ros.surface.Surface spells it torque_range_n_m.
        self._torque_range = tuple(getattr(
            surface, 'torque_range_n_m', getattr(surface, 'torque_range_n_m', nan2)))
        self.pairing = InputPairing(self.config)
        self.alerts = AlertStateMachine(
            self.config, self.index,
            safety.rated_normal_force_n if safety is not None else None)
        self.trend = SpeedTrend(self.config.trend_window_s)
        self._new_speed = False
        self._last_t: Dict[str, float] = {}
        self._last_ok_t: Optional[float] = None
        self._sample: Optional[SurfaceSample] = None
        self._speed: Optional[float] = None
        self._torque: Optional[float] = None
        self._rate: Optional[float] = None
        self._light_load = False
        self._safety = None
        self._amplitude: Optional[float] = None
        # Pinion revolutions over the paired samples, the revolutions at the start of the
        # current contact and root stress runs (None: not in one), and their cycles.
        self._revolutions = 0.0
        self._run_start: list = [None, None]
        self._run_cycles = (0.0, 0.0)
        # Breach predictions per (id of the core's critical record, sign of the speed,
        # torque); see _evaluate_sample.
        self._breaches: Dict[Tuple[int, float, float], bool] = {}
        # Torques at which a band's prediction cannot breach (monitor.breach_screen).
        self._screen = None
        # The predictions already known for the sample being stepped, by critical: None,
        # or a function giving a prediction as a bool, None where it has none. For the
        # offline pass, which has evaluated the array form of the same predictions for
        # every sample; the node leaves it None.
        self.known_breach: Optional[Callable[[CriticalSpeed], Optional[bool]]] = None
        self._sample_state: Tuple[str, ...] = ()
        self._sample_level = Level.OK
        self._state: Optional[Tuple[Level, Tuple[str, ...]]] = None
        # None: the alert message of the current state, composed when it is read.
        self._message: Optional[str] = ''
        self._last_warning_t: Optional[float] = None
        # (time [s], text) of the latest joint state without the monitored joint.
        self._joint_missing: Optional[Tuple[float, str]] = None
        self.samples = 0
        self.paired = 0
        self.unpaired = 0
        self.resets = 0

    # -- configuration ---------------------------------------------------------------------

    def configure(self, config: MonitorConfig) -> None:
        """Apply a new validated configuration at run time, keeping the current state."""
        self._compose_message()
        if config.trend_window_s != self.config.trend_window_s:
            self.trend.reset(config.trend_window_s)
        self.config = config
        self.pairing.configure(config)
        self.alerts.configure(config)
        self._breaches.clear()

    def reset(self) -> None:
        """Forget inputs, trend and alerts (e.g. when a replay's clock jumps back)."""
        self._compose_message()
        self.pairing.reset()
        self.trend.reset()
        self.alerts.reset()
        self._new_speed = False
        self._last_t = {}
        self._last_ok_t = None
        self._sample = None
        self._speed = self._torque = self._rate = None
        self._safety = self._amplitude = None
        self._revolutions = 0.0
        self._run_start = [None, None]
        self._run_cycles = (0.0, 0.0)
        self._sample_state = ()
        self._sample_level = Level.OK
        self._joint_missing = None
        self.resets += 1

    def carry(self, carried: Carried) -> None:
        """
        Account for samples that were received but whose steps were left out.

        For stepping at change points only (offline analysis): the caller has established,
        with the array forms of hypoid_ros.monitor.conditions, that stepping those samples
        would have changed no latch, no state and sent no warning. Their counts are added
        and the time of the newest paired one is kept (it decides when unpaired samples
        turn stale); their values are not stored, the next ``on_speed``/``on_torque``
        brings the latest. Call ``step_at_change`` for the next stepped sample.
        """
        self.samples += carried.speed_samples
        self.paired += carried.paired
        self.unpaired += carried.unpaired
        self.pairing.speed.count += carried.speed_samples
        self.pairing.speed.invalid_count += carried.invalid_speed_samples
        self.pairing.torque.count += carried.torque_samples
        self.pairing.torque.invalid_count += carried.invalid_torque_samples
        if carried.last_paired_t_s is not None:
            self._last_ok_t = carried.last_paired_t_s
        if carried.revolutions is not None:
            self._revolutions = carried.revolutions
        self.alerts.carry_input(carried.last_invalid_t_s, carried.last_valid_t_s)

    @property
    def last_warning_t(self) -> Optional[float]:
        """Time of the latest resonance_warning (change or repeat), None before the first."""
        return self._last_warning_t

    def _advance(self, t_s: float, source: str = 'sample') -> None:
        # Callbacks of two topics can be a little out of order; a jump back by more than
        # the pairing age is a restarted clock (a replay that loops), not reordering. Sample
        # times and tick times are compared each with their own kind: a sample taken at its
        # header stamp may lag the clock the ticks read (a delayed burst) without any
        # restart.
        last = self._last_t.get(source)
        if last is not None and t_s < last - self.config.max_pairing_age_s:
            self.reset()
            last = None
        if last is None or t_s > last:
            self._last_t[source] = t_s

    # -- inputs ----------------------------------------------------------------------------

    def on_speed(self, t_s: float, value) -> bool:
        """Pinion speed sample in the configured unit; returns whether it is valid."""
        self._advance(t_s)
        self._new_speed = True
        return self.pairing.on_speed(t_s, value)

    def on_torque(self, t_s: float, value) -> bool:
        """Pinion torque sample [N*m]; returns whether it is valid."""
        self._advance(t_s)
        return self.pairing.on_torque(t_s, value)

    def on_joint_state(self, t_s: float, velocity, effort) -> bool:
        """Joint velocity (configured unit) and effort [N*m] of one message; None if absent."""
        self._advance(t_s)
        self._new_speed = True
        ok_speed = self.pairing.on_speed(t_s, velocity)
        ok_torque = self.pairing.on_torque(t_s, effort)
        return ok_speed and ok_torque

    def on_joint_missing(self, t_s: float, joint: str, names: Sequence[str]) -> None:
        """
        Note a joint state at ``t_s`` that does not name ``joint`` (its joints: ``names``).

        Nothing is evaluated: several publishers may share a joint_states topic, each with
        its own joints. Only when no sample of the joint has come for the input timeout (or
        none at all) does the state say why: ``joint_missing`` instead of stale or waiting.
        """
        joints = ', '.join(names) if names else 'none'
        self._joint_missing = (t_s, f'joint {joint!r} missing from joint_states (joints '
                                    f'received: {joints})')

    # -- evaluation ------------------------------------------------------------------------

    def step(self, t_s: float) -> Optional[MonitorOutput]:
        """Process the newest speed sample at time ``t_s``; None if there was none."""
        return self._step(t_s, None, own_trend=True)

    def step_at_change(self, t_s: float, rate: Optional[float]) -> Optional[MonitorOutput]:
        """
        ``step``, with the speed trend [rad/s^2] at this sample given (None: no trend).

        For stepping at change points after ``carry``: the trend over the samples that were
        carried over is computed by the caller (hypoid_ros.monitor.trend.speed_trend_array
        gives exactly what ``step`` would); the core's own trend is not fed.
        """
        return self._step(t_s, rate, own_trend=False)

    def _step(self, t_s: float, rate: Optional[float],
              own_trend: bool) -> Optional[MonitorOutput]:
        if not self._new_speed:
            return None
        self._new_speed = False
        self.samples += 1
        pair = self.pairing.pair(t_s)
        self.alerts.update_input(t_s, pair.status == PAIR_INVALID)
        kv = peak = forces = sample = None
        publish = False
        if pair.status == PAIR_OK:
            sample = self._evaluate_sample(t_s, pair.speed_rad_s, pair.torque_n_m, rate,
                                           own_trend)
            if sample is not None:
                if surface_judged(sample.status):
                    peak = sample.peak_force_n
                    forces = tuple(sample.pinion_force_n)
                    if not self._light_load and math.isfinite(sample.kv):
                        kv = sample.kv
                publish = (self.paired - 1) % self.config.decimation == 0
        elif pair.status == PAIR_UNPAIRED:
            self.unpaired += 1
        warning = self._update_state(t_s, pair)
        level, state = self._state
        return MonitorOutput(
            t_s=t_s, level=level, state=state, speed_rad_s=pair.speed_rad_s,
            torque_n_m=pair.torque_n_m, kv=kv, peak_force_n=peak, pinion_force_n=forces,
            sample=sample, publish=publish and (kv is not None or peak is not None),
            warning=warning, safety=self._safety if sample is not None else None)

    def _evaluate_sample(self, t_s: float, speed: float, torque: float,
                         rate: Optional[float], own_trend: bool) -> Optional[SurfaceSample]:
        cfg = self.config
        self.paired += 1
        speed_abs = abs(speed)
        if self._last_ok_t is not None:
            self._revolutions += run_revolutions(speed_abs, t_s - self._last_ok_t,
                                                 cfg.input_timeout_s)
        self._last_ok_t = t_s
        if own_trend:
            self.trend.add(t_s, speed_abs)
            rate = self.trend.rate()
        self._rate = rate
        self._speed = speed
        self._torque = torque
        sample = self.surface.query(speed, torque)
        status = sample.status
        if surface_judged(status) and not sample_finite(sample):
            # The surface contract says never NaN; a broken cache must still not leak one.
            status = STATUS_INVALID
        self._sample = sample
        judged = surface_judged(status)
        self._light_load = light_load(judged, sample.light_load, torque,
                                      cfg.light_load_torque_n_m)
        kv_defined = judged and not self._light_load and math.isfinite(sample.kv)
        # The forces are judged where the surface knows a solution (docs/theory.md 12.4).
        solved = judged and math.isfinite(sample.kv)
        self._safety = self._judge_stress(sample, speed) if solved else None
        if not solved:
            self._end_runs()
        self._amplitude = (force_amplitude(sample.peak_force_n, sample.min_force_n)
                           if solved else None)
        contact_loss = separation(
            judged, separating(sample.contact_loss, self._light_load,
                               sample.validity == VALIDITY_NONLINEAR),
            speed_abs, cfg.separation_alert, cfg.separation_min_speed_rad_s)
        query = self.surface.query
        rating = self.safety
        limits = self.alerts.limits
        statistic = limits.band_statistic
        cache = self._breaches
        if len(cache) > 4096:
            cache.clear()

        def predicted(critical):
            # A band is judged at the torque now applied, on the flank now loaded. The
            # answer depends on nothing else (the limits clear the cache when they change):
            # a steady torque asks the surface once per band.
            key = (id(critical), math.copysign(1.0, speed), torque)
            hit = cache.get(key)
            if hit is None:
                hit = cache[key] = _predicted_breach(critical, speed, torque)
            return hit

        screen = self._screen
        if screen is None or screen.limits is not limits:
            screen = self._screen = screen_for(self.surface, limits, rating)

        below = self.below_separation
        known = self.known_breach

        def _predicted_breach(critical, speed, torque):
            if known is not None:
                hit = known(critical)
                if hit is not None:
                    return hit
            if not screen.may_breach(critical.speed_rad_s, speed, torque):
                return False
            p = query(math.copysign(critical.speed_rad_s, speed), torque)
            defined = math.isfinite(p.kv)
            light = light_load(True, p.light_load, torque, cfg.light_load_torque_n_m)
            # K_v and the tooth stresses by the band statistic (nominal or P95); the
            # stresses at the fatigue strength and the critical speed (a dwell there).
            return breach(
                critical, limits, defined, predicted_kv(p, statistic),
                rating.safety(predicted_peak_force(p, statistic), critical.speed_rad_s)
                if defined and rating is not None else None,
                force_amplitude(p.peak_force_n, p.min_force_n),
                separating(p.contact_loss, light, p.validity == VALIDITY_NONLINEAR),
                below.get(id(critical)))
        self.alerts.update(t_s, AlertInputs(
            speed_abs=speed_abs, kv=sample.kv if kv_defined else None,
            contact_loss=contact_loss, rate=rate,
            predicted=predicted if judged else None,
            light_load=rattle(self._light_load, speed_abs, cfg.light_load_min_speed_rad_s),
            flank=sample.flank, safety=self._safety, amplitude_n=self._amplitude))
        state = []
        level = Level.OK
        for latch, code, lvl in _LATCH_STATE:
            if self.alerts.active(latch):
                state.append(code)
                level = max(level, lvl)
        if status == STATUS_OUT_OF_RANGE:
            state.append(STATE_OUT_OF_RANGE)
            level = max(level, Level.WARN)
        elif status == STATUS_BEYOND_RANGE:
            state.append(STATE_BEYOND_RANGE)
            level = max(level, Level.WARN)
        elif not judged:
            state.append(STATE_SURFACE_INVALID)
            level = max(level, Level.ERROR)
        self._sample_state = tuple(state)
        self._sample_level = level
        return sample if status != STATUS_INVALID else None

    def _judge_stress(self, sample: SurfaceSample, speed: float):
        """
        (S_H, S_F1, S_F2) of a solved sample as judged (docs/rating.md section 14).

        At the peak force of the configured statistic and the operating speed; each stress
        with the life factors at the cycles of its run (none: the static strength).
        """
        rating = self.safety
        if rating is None:
            return None
        statistic = self.alerts.limits.band_statistic
        ratios = rating.ratios(predicted_peak_force(sample, statistic), speed)
        runs = in_stress_run(rating.with_life(ratios) if ratios is not None else None,
                             *run_levels(self.config))
        start = self._run_start
        cycles = [0.0, 0.0]
        for k, running in enumerate(runs):
            if not running:
                start[k] = None
                continue
            if start[k] is None:
                start[k] = self._revolutions
            cycles[k] = self._revolutions - start[k]
        self._run_cycles = (cycles[0], cycles[1])
        return rating.with_life(ratios, cycles[0], cycles[1])

    def _end_runs(self) -> None:
        """End the stress runs: a sample without a judged stress."""
        self._run_start = [None, None]
        self._run_cycles = (0.0, 0.0)

    def _input_state(self, t_s: float, pair: Pair):
        """
        Level, code and message when the inputs prevent monitoring, else None.

        Invalid input is an alert with the raise and clear dwells of the others: _HOLD
        while it is not raised yet (the state stays what it was), ERROR from its raise
        until valid samples have lasted the clear dwell.
        """
        block = blocking(pair.status, t_s, self._last_ok_t, self.config.input_timeout_s)
        if block == BLOCK_NONE:
            if not self.alerts.active('invalid_input'):
                return None
            since = self.alerts.clearing_since('invalid_input')
            return (Level.ERROR, STATE_INVALID_INPUT,
                    f'invalid input: none since {since:.3f} s, clearing after '
                    f'clear_dwell_s {self.config.clear_dwell_s:g} s')
        if block == BLOCK_INVALID and not self.alerts.active('invalid_input'):
            return _HOLD
        missing = self._joint_missing
        if block in (BLOCK_NO_INPUT, BLOCK_STALE) and missing is not None and (
                t_s - missing[0] <= self.config.input_timeout_s):
            last = self.pairing.speed.t_s
            if last is None or missing[0] >= last:
                return Level.STALE, STATE_JOINT_MISSING, missing[1]
        if block == BLOCK_NO_INPUT:
            return Level.STALE, STATE_NO_INPUT, f'waiting for input: {pair.reason}'
        if block == BLOCK_INVALID:
            return Level.ERROR, STATE_INVALID_INPUT, f'invalid input: {pair.reason}'
        if pair.status == PAIR_UNPAIRED:
            return Level.STALE, STATE_STALE, f'no paired sample: {pair.reason}'
        return Level.STALE, STATE_STALE, f'input stale: {pair.reason}'

    def _update_state(self, t_s: float, pair: Pair) -> Optional[WarningEvent]:
        blocked = self._input_state(t_s, pair)
        if blocked is _HOLD:
            if self._state is None:
                # Nothing to hold yet: no valid input so far.
                self._message = f'waiting for a valid input: {pair.reason}'
                new = (Level.STALE, (STATE_NO_INPUT,))
            else:
                new = self._state
            return self._announce(t_s, new)
        if blocked is not None:
            level, code, message = blocked
            state = (code,)
            if level == Level.STALE:
                # Blind for longer than the timeout: alerts restart from clear on resume.
                self.alerts.reset()
                self.trend.reset()
        else:
            level, state = self._sample_level, self._sample_state or (STATE_OK,)
            # Composed only when a warning or a report needs it, not at every sample.
            message = None
        self._message = message
        return self._announce(t_s, (level, state))

    def _announce(self, t_s: float, new) -> Optional[WarningEvent]:
        """Take state ``new`` (level, codes): a warning on a change or when a repeat is due."""
        level = new[0]
        if new != self._state:
            self._state = new
            self._last_warning_t = t_s
            return self._warning(t_s, periodic=False)
        if level in (Level.WARN, Level.ERROR) and (
                self._last_warning_t is None or
                t_s - self._last_warning_t >= self.config.warning_period_s):
            self._last_warning_t = t_s
            return self._warning(t_s, periodic=True)
        return None

    def _compose_message(self) -> None:
        # Before what the message is composed of changes.
        if self._message is None:
            self._message = self._alert_message(self._state[1])

    @property
    def message(self) -> str:
        """Text of the current state (as in its resonance_warning and /diagnostics)."""
        self._compose_message()
        return self._message

    def _alert_message(self, state: Tuple[str, ...]) -> str:
        cfg = self.config
        s = self._sample
        parts = []
        for code in state:
            if code == STATE_OK:
                parts.append('no resonance risk')
            elif code == STATE_CONTACT_LOSS:
                parts.append(f'contact loss predicted (min mesh force {s.min_force_n:.4g} N)')
            elif code in (STATE_STRESS_ERROR, STATE_STRESS_WARN):
                parts.append(self._stress_message(code))
            elif code == STATE_AMPLITUDE:
                now = 'n/a' if self._amplitude is None else f'{self._amplitude:.4g} N'
                parts.append(f'dynamic force amplitude {now} (raised at '
                             f'{self.alerts.raised_value("amplitude"):.4g} N) above the limit '
                             f'{self.alerts.limits.amplitude_warn_n:.4g} N')
            elif code == STATE_KV_ERROR:
                parts.append(self._kv_message('kv_error', cfg.kv_error))
            elif code == STATE_KV_WARN:
                parts.append(self._kv_message('kv_warn', cfg.kv_warn))
            elif code == STATE_CRITICAL_BAND:
                c = self.alerts.band_critical
                parts.append('in the band of ' + _describe(c) if c else 'leaving a critical band')
            elif code == STATE_APPROACHING:
                a = self.alerts.approach
                parts.append(f'reaching the band of {_describe(a.critical)} in '
                             f'{a.time_s:.2f} s' if a else 'speed trend towards a critical band')
            elif code == STATE_OUT_OF_RANGE:
                lo, hi = self._speed_range
                tlo, thi = self._torque_range
                parts.append(f'out of range: speed {self._speed:.4g} rad/s, torque '
                             f'{self._torque:.4g} N*m outside the surface ({lo:.4g}..{hi:.4g} '
                             f'rad/s, {tlo:.4g}..{thi:.4g} N*m)')
            elif code == STATE_BEYOND_RANGE:
                tlo, thi = self._torque_range
                parts.append(f'beyond the torque range: torque {self._torque:.4g} N*m outside '
                             f'the surface ({tlo:.4g}..{thi:.4g} N*m); K_v and peak mesh force '
                             'are upper bounds')
            elif code == STATE_LIGHT_LOAD:
                parts.append(f'light load: torque {self._torque:.3g} N*m, rattle risk, K_v '
                             'not defined')
            elif code == STATE_SURFACE_INVALID:
                parts.append('surface query invalid')
        return '; '.join(parts)

    def _stress_message(self, code: str) -> str:
        """Name the safety factors now against the minima of the raised level."""
        cfg = self.config
        error = code == STATE_STRESS_ERROR
        s_h, s_f = (cfg.s_h_error, cfg.s_f_error) if error else (cfg.s_h_warn, cfg.s_f_warn)
        now = ('n/a' if self._safety is None else
               'S_H {:.3f}, S_F1 {:.3f}, S_F2 {:.3f}'.format(*self._safety))
        statistic = statistic_label(cfg.band_statistic)
        pitting, root = self._run_cycles
        return (f'tooth stress at the dynamic mesh force ({statistic}) for the load cycles '
                f'run ({pitting:.3g} contact, {root:.3g} root): {now}; '
                f'{"ERROR" if error else "WARN"} below S_H {s_h:g} or S_F {s_f:g}')

    def _kv_message(self, latch: str, threshold: float) -> str:
        """
        Describe a raised K_v latch: the K_v now while it reaches ``threshold``, else both.

        Held in its hysteresis or clear dwell, the latch is named with the K_v that raised
        it and the current one ('n/a' when K_v is not defined now, e.g. at light load).
        """
        s = self._sample
        now = (s.kv if s is not None and surface_judged(s.status) and not self._light_load
               else None)
        if now is not None and math.isfinite(now) and kv_reached(now, threshold):
            return f'K_v {now:.3f} reached {latch} {threshold:g}'
        raised = self.alerts.raised_value(latch)
        raised_text = f'{raised:.3f}' if raised is not None else 'n/a'
        now_text = f'{now:.3f}' if now is not None and math.isfinite(now) else 'n/a'
        return f'K_v {raised_text} raised {latch} {threshold:g}; now {now_text}'

    def tick(self, t_s: float) -> Optional[WarningEvent]:
        """Advance without a sample: staleness and periodic warning repeats."""
        self._advance(t_s, 'tick')
        return self._update_state(t_s, self.pairing.pair(t_s))

    # -- reporting -------------------------------------------------------------------------

    @property
    def level(self) -> Level:
        """Return the diagnostic level now (STALE before the first evaluation)."""
        return Level.STALE if self._state is None else self._state[0]

    def _warning(self, t_s: float, periodic: bool) -> WarningEvent:
        level, state = self._state
        return WarningEvent(t_s, level, self.message, state, self.values(t_s), periodic)

    def diagnostics(self, t_s: float) -> DiagnosticReport:
        """
        Status for /diagnostics at time ``t_s``; changes no state.

        Staleness is judged at ``t_s`` even when no ``tick`` has run since the inputs
        stopped; the state change itself (and its WarningEvent) is left to ``tick``.
        """
        blocked = self._input_state(t_s, self.pairing.pair(t_s))
        if blocked is not None and blocked is not _HOLD:
            level, code, message = blocked
            return DiagnosticReport(level, message, (code,), self.values(t_s, (code,)))
        if self._state is None:
            return DiagnosticReport(Level.STALE, 'not evaluated yet', (STATE_NO_INPUT,),
                                    self.values(t_s, (STATE_NO_INPUT,)))
        level, state = self._state
        return DiagnosticReport(level, self.message, state, self.values(t_s))

    def _criteria_values(self, ok: bool) -> list:
        """S_H, S_F1, S_F2 now, the force amplitude and the governing criterion."""
        cfg = self.config
        s = self._sample
        safety = self._safety if ok else None
        amplitude = self._amplitude if ok else None
        limit = self.alerts.limits.amplitude_warn_n
        # Whether separation is a criterion of this sample at all (the alert's rule, with the
        # teeth taken as separating): not at light load where the surface has no nonlinear
        # result, not below the speed or with the alert off. Its margin is reported only
        # then: at a subnormal torque F_bar / (F_bar - F_min) is 1e-310 and means nothing.
        contact = ok and separation(
            True, separating(True, self._light_load, s.validity == VALIDITY_NONLINEAR),
            abs(self._speed), cfg.separation_alert, cfg.separation_min_speed_rad_s)
        gov = governing(safety, cfg.s_h_warn, cfg.s_f_warn, amplitude, limit,
                        s.min_force_n if contact else None,
                        s.static_force_n if contact else None)
        judged = statistic_label(cfg.band_statistic)
        values = [('stress statistic', judged)]
        for name, k in (('S_H', 0), ('S_F1', 1), ('S_F2', 2)):
            values.append((f'{name} [-]', _fmt(safety[k] if safety else None)))
        # The fatigue strength (design life) at the operating speed, by either statistic.
        for label, force in (('nominal', s.peak_force_n if safety else None),
                             ('P95', s.peak_force_p95_n if safety else None)):
            fatigue = (self.safety.safety(force, self._speed)
                       if force is not None else None)
            for name, k in (('S_H', 0), ('S_F1', 1), ('S_F2', 2)):
                values.append((f'{name} {label} at design life [-]',
                               _fmt(fatigue[k] if fatigue else None)))
        pitting, root = self._run_cycles if safety else (None, None)
        return values + [
            ('contact load cycles run [-]', _fmt(pitting)),
            ('root load cycles run [-]', _fmt(root)),
            ('force amplitude [N]', _fmt(amplitude)),
            ('force amplitude limit [N]', _fmt(limit if limit > 0.0 else None)),
            ('governing criterion', gov[0] if gov else 'n/a'),
            ('governing margin [-]', _fmt(gov[1] if gov else None)),
        ]

    def values(self, t_s: float, state: Optional[Tuple[str, ...]] = None) -> KeyValues:
        """Key/value pairs with units in the keys, from the latest sample."""
        if state is None:
            state = self._state[1] if self._state else (STATE_NO_INPUT,)
        s = self._sample
        speed = self._speed
        speed_abs = abs(speed) if speed is not None else None
        ok = s is not None and surface_judged(s.status)
        kv = s.kv if ok and not self._light_load and math.isfinite(s.kv) else None
        kv_p95 = s.kv_p95 if kv is not None and s.kv_p95 is not None and math.isfinite(
            s.kv_p95) else None
        peak_p95 = s.peak_force_p95_n if ok else None
        nearest = self.index.nearest(speed_abs) if speed_abs is not None else None
        v = [
            ('state', ','.join(state)),
            ('pinion speed [rad/s]', _fmt(speed)),
            ('pinion speed [rpm]', _fmt(None if speed is None else speed / RPM_TO_RAD_S)),
            ('pinion torque [N*m]', _fmt(self._torque)),
            ('speed rate [rad/s^2]', _fmt(self._rate)),
            ('surface status', s.status if s is not None else 'n/a'),
            ('values are bounds', bool_text(s.status == STATUS_BEYOND_RANGE)
             if s is not None else 'n/a'),
            ('flank', s.flank if ok else 'n/a'),
            ('light load', bool_text(self._light_load) if ok else 'n/a'),
            ('K_v [-]', _fmt(kv)),
            ('K_v P95 [-]', _fmt(kv_p95)),
            ('peak mesh force [N]', _fmt(s.peak_force_n if ok else None)),
            ('peak mesh force P95 [N]', _fmt(peak_p95)),
            ('static mesh force [N]', _fmt(s.static_force_n if ok else None)),
            ('min mesh force [N]', _fmt(s.min_force_n if ok else None)),
            ('contact margin [N]', _fmt(s.min_force_n if ok else None)),
            ('contact margin [%]', _fmt(
                100.0 * s.min_force_n / s.static_force_n
                if ok and not self._light_load and s.static_force_n > 0.0 else None)),
            ('mesh frequency [Hz]', _fmt(s.mesh_frequency_hz if ok else None)),
        ]
        v += self._criteria_values(ok)
        if nearest is not None:
            margin = speed_abs - nearest.speed_rad_s
            v += [
                ('nearest critical speed [rad/s]', _fmt(nearest.speed_rad_s)),
                ('nearest critical speed [rpm]', _fmt(nearest.speed_rad_s / RPM_TO_RAD_S)),
                ('nearest critical frequency [Hz]', _fmt(nearest.frequency_hz)),
                ('nearest critical mode', f'{nearest.mode_index + 1} {nearest.mode_label}'),
                ('nearest critical harmonic', str(nearest.harmonic)),
                ('nearest critical K_v peak [-]', _fmt(nearest.kv_peak)),
                ('nearest critical K_v peak P95 [-]', _fmt(nearest.kv_peak_p95)),
                ('margin to critical [rad/s]', _fmt(margin)),
                ('margin to critical [%]', _fmt(100.0 * margin / nearest.speed_rad_s)),
                ('time to critical [s]', _fmt(
                    time_to_reach(speed_abs, self._rate, nearest.speed_rad_s))),
            ]
        else:
            v += [('nearest critical speed [rad/s]', 'n/a'), ('time to critical [s]', 'n/a')]
        a = self.alerts.approach
        v += [
            ('time to dangerous band [s]', _fmt(a.time_s if a else math.inf)),
            ('speed age [s]', _fmt(self.pairing.speed.age(t_s))),
            ('torque age [s]', _fmt(self.pairing.torque.age(t_s))),
            ('samples', str(self.samples)),
            ('paired samples', str(self.paired)),
            ('unpaired samples', str(self.unpaired)),
            ('invalid speed samples', str(self.pairing.speed.invalid_count)),
            ('invalid torque samples', str(self.pairing.torque.invalid_count)),
        ]
        return tuple(v)
