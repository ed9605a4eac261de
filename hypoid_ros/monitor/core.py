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
deterministic in the time values given. A paired sample is judged by
hypoid_ros.monitor.judging (its criteria: hypoid_ros.monitor.criteria) and the bands
(alert.judge_bands); the latches are the AlertStateMachine; the texts and key/value pairs
come from hypoid_ros.monitor.report.

Offline analysis (hypoid_ros.analysis.offline) judges a whole bag with the same functions
on arrays and steps the core only where its state can change: ``skip_to`` accounts for the
samples in between, ``step(t, given)`` takes the sample as the arrays judged it, and
``pending`` says when a dwell or a warning repeat falls due.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass
import math
from typing import Dict, NamedTuple, Optional, Protocol, Sequence, Tuple

from hypoid_ros.common.levels import Level
from hypoid_ros.monitor import report
from hypoid_ros.monitor.alert import AlertStateMachine, BandJudgement, judge_bands
from hypoid_ros.monitor.band_figures import figures_below_separation, surface_criticals
from hypoid_ros.monitor.conditions import (
    CriticalIndex, Limits, PAIR_INVALID, PAIR_OK, PAIR_UNPAIRED, Predicted)
from hypoid_ros.monitor.config import MonitorConfig
from hypoid_ros.monitor.criteria import (  # noqa: F401 (the state codes, for the callers)
    CRITERIA, STATE_AMPLITUDE, STATE_APPROACHING, STATE_CONTACT_LOSS, STATE_CRITICAL_BAND,
    STATE_KV_ERROR, STATE_KV_WARN, STATE_LIGHT_LOAD, STATE_STRESS_ERROR, STATE_STRESS_WARN)
from hypoid_ros.monitor.input_pairing import InputPairing, Pair
from hypoid_ros.monitor.judging import judge_sample, Judged, JudgeState
from hypoid_ros.monitor.prediction import BreachPrediction
from hypoid_ros.monitor.report import (  # noqa: F401 (the state codes, for the callers)
    bool_text, KeyValues, Latest, STATE_BEYOND_RANGE, STATE_INVALID_INPUT,
    STATE_JOINT_MISSING, STATE_NO_INPUT, STATE_OK, STATE_OUT_OF_RANGE, STATE_STALE,
    STATE_SURFACE_INVALID)
from hypoid_ros.monitor.trend import SpeedTrend
from hypoid_ros.surface.sample import CriticalSpeed, STATUS_INVALID, SurfaceSample
from hypoid_ros.surface.table import STATUS_OF_CODE

_NO_BANDS = BandJudgement(None, False, None)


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


@dataclass(frozen=True)
class DiagnosticNumbers:
    """
    The monitor's status for /diagnostics with its values not formatted yet.

    ``numbers`` are taken from the core at one time and may be formatted on another thread
    (:func:`hypoid_ros.monitor.report.format_values`): the node's timer gathers them, its
    diagnostics thread writes the text.
    """

    level: Level
    message: str
    state: Tuple[str, ...]
    numbers: report.ReportNumbers

    def formatted(self) -> DiagnosticReport:
        """Return the DiagnosticReport: the numbers written as key/value text."""
        return DiagnosticReport(self.level, self.message, self.state,
                                report.format_values(self.numbers))


class MonitorOutput(NamedTuple):
    """
    Result of one sample. Published values are None when they are not defined.

    A named tuple, as SurfaceSample: one per sample, cheaper to build than a dataclass.
    """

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


class Given(NamedTuple):
    """A sample as the offline pass judged it on its arrays, for ``MonitorCore.step``."""

    rate: Optional[float]       # the speed trend [rad/s^2] at the sample (None: none)
    judged: Judged              # the sample's judgement, its numbers (judging.judged_at)
    predicted: Predicted        # whether a breach is predicted at a critical, for it


class Totals(NamedTuple):
    """Counts of the samples received before a step, and the times the states keep."""

    samples: int
    paired: int
    unpaired: int
    speed_samples: int
    invalid_speed_samples: int
    torque_samples: int
    invalid_torque_samples: int
    # Time [s] of the newest paired sample (None: keep the core's); of the newest speed
    # samples whose pairing was invalid and not invalid (the invalid-input alert's runs).
    last_paired_t_s: Optional[float] = None
    last_invalid_t_s: Optional[float] = None
    last_valid_t_s: Optional[float] = None


def _output(t_s: float, state, pair: Pair, latest: Optional[Latest], decimated: bool,
            warning: Optional[WarningEvent]) -> MonitorOutput:
    """Return the MonitorOutput of a step; ``latest``: the sample judged at it (None: none)."""
    judged = latest is not None and latest.judged
    kv = latest.kv if judged else None
    peak = latest.sample.peak_force_n if judged else None
    return MonitorOutput(
        t_s=t_s, level=state[0], state=state[1], speed_rad_s=pair.speed_rad_s,
        torque_n_m=pair.torque_n_m, kv=kv, peak_force_n=peak,
        pinion_force_n=tuple(latest.sample.pinion_force_n) if judged else None,
        sample=latest.sample if latest is not None else None,
        publish=latest is not None and decimated and (kv is not None or peak is not None),
        warning=warning, safety=latest.safety if latest is not None else None)


def _none_if_nan(x) -> Optional[float]:
    return None if math.isnan(x) else float(x)


class MonitorCore:
    """
    Pairs inputs, judges samples, runs the alerts and reports; see the module doc.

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
        self.speed_range = tuple(getattr(surface, 'speed_range_rad_s', nan2))
        self.torque_range = tuple(getattr(surface, 'torque_range_n_m', nan2))
        self.pairing = InputPairing(self.config)
        self.alerts = AlertStateMachine(self.config)
        self.trend = SpeedTrend(self.config.trend_window_s)
        self._set_limits()
        self._state: Optional[Tuple[Level, Tuple[str, ...]]] = None
        # None: the alert message of the current state, composed when it is read.
        self._message: Optional[str] = ''
        self._last_warning_t: Optional[float] = None
        self.samples = self.paired = self.unpaired = self.resets = 0
        self._clear()

    def _set_limits(self) -> None:
        self.limits = Limits.of(self.config, None if self.safety is None else
                                self.safety.rated_normal_force_n)
        self.prediction = BreachPrediction(self.surface, self.limits, self.safety,
                                           self.below_separation)

    def _clear(self) -> None:
        self._new_speed = False
        self._last_t: Dict[str, float] = {}
        self.last_paired_t_s: Optional[float] = None
        # The latest paired sample as judged, its bands, and the judging carried on.
        self.latest: Optional[Latest] = None
        self.bands = _NO_BANDS
        self._judging = JudgeState()
        self._sample_state: Tuple[str, ...] = ()
        self._sample_level = Level.OK
        # (time [s], text) of the latest joint state without the monitored joint.
        self.joint_missing: Optional[Tuple[float, str]] = None

    # -- configuration ---------------------------------------------------------------------

    def configure(self, config: MonitorConfig) -> None:
        """Apply a new validated configuration at run time, keeping the current state."""
        self._compose_message()
        if config.trend_window_s != self.config.trend_window_s:
            self.trend.reset(config.trend_window_s)
        self.config = config
        self.pairing.configure(config)
        self.alerts.configure(config)
        self._set_limits()

    def reset(self) -> None:
        """Forget inputs, trend and alerts (e.g. when a replay's clock jumps back)."""
        self._compose_message()
        self.pairing.reset()
        self.trend.reset()
        self.alerts.reset()
        self._clear()
        self.resets += 1

    def skip_to(self, totals: Totals) -> None:
        """
        Account for samples that were received but whose steps were left out.

        For stepping at change points only (offline analysis): the caller has established,
        with the array forms of the judging, that stepping those samples would have changed
        no latch, no state and sent no warning. The counts become ``totals``; their values
        are not stored, the next ``on_speed``/``on_torque`` brings the latest.
        """
        self.samples, self.paired, self.unpaired = totals[:3]
        speed, torque = self.pairing.speed, self.pairing.torque
        speed.count, speed.invalid_count, torque.count, torque.invalid_count = totals[3:7]
        if totals.last_paired_t_s is not None:
            self.last_paired_t_s = totals.last_paired_t_s
        self.alerts.carry_input(totals.last_invalid_t_s, totals.last_valid_t_s)

    def pending(self) -> Tuple[Tuple[float, float], ...]:
        """
        (since, span) of each change due while the conditions stay as they are.

        A latch's dwell (AlertStateMachine.pending) and, at WARN or ERROR, the warning
        repeat: something changes at the first sample with ``t - since >= span``.
        """
        due = self.alerts.pending()
        if self.level in (Level.WARN, Level.ERROR) and self._last_warning_t is not None:
            due += ((self._last_warning_t, self.config.warning_period_s),)
        return due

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
        self.joint_missing = (t_s, f'joint {joint!r} missing from joint_states (joints '
                                   f'received: {joints})')

    # -- evaluation ------------------------------------------------------------------------

    def step(self, t_s: float, given: Optional[Given] = None) -> Optional[MonitorOutput]:
        """
        Process the newest speed sample at time ``t_s``; None if there was none.

        ``given``: the sample as the offline pass judged it (the core's own trend is then
        not fed); None judges it here.
        """
        if not self._new_speed:
            return None
        self._new_speed = False
        self.samples += 1
        pair = self.pairing.pair(t_s)
        self.alerts.update_input(t_s, pair.status == PAIR_INVALID)
        sample = None
        if pair.status == PAIR_OK:
            sample = self._judge(t_s, pair.speed_rad_s, pair.torque_n_m, given)
        elif pair.status == PAIR_UNPAIRED:
            self.unpaired += 1
        warning = self._update_state(t_s, pair)
        return _output(t_s, self._state, pair, self.latest if sample is not None else None,
                       (self.paired - 1) % self.config.decimation == 0, warning)

    def _judge(self, t_s: float, speed: float, torque: float,
               given: Optional[Given]) -> Optional[SurfaceSample]:
        """Judge a paired sample: the criteria, the bands, the latches and the state."""
        self.paired += 1
        self.last_paired_t_s = t_s
        speed_abs = abs(speed)
        sample = self.surface.query(speed, torque)
        if given is None:
            self.trend.add(t_s, speed_abs)
            rate = self.trend.rate()
            j, self._judging = judge_sample(sample, t_s, speed, torque, self.config,
                                            self.limits, self.safety, self._judging)

            def predicted(critical):
                return self.prediction.predicted(critical, speed, torque)
        else:
            rate, j, predicted = given
        judged = j.judged
        safety = None if math.isnan(j.safety[0]) else j.safety
        self.latest = Latest(sample, speed, torque, rate, judged, j.light, _none_if_nan(j.kv),
                             safety, j.cycles, _none_if_nan(j.amplitude))
        self.bands = judge_bands(self.index, self.config, self.limits, speed_abs, rate,
                                 sample.flank, predicted if judged else None)
        conditions = dict(j.conditions)
        conditions.update(self.bands.conditions())
        self.alerts.update(t_s, conditions)
        status = STATUS_OF_CODE[j.status]
        self._sample_level, self._sample_state = report.sample_state(self.alerts, status,
                                                                     judged)
        return sample if status != STATUS_INVALID else None

    def _update_state(self, t_s: float, pair: Pair) -> Optional[WarningEvent]:
        blocked = report.input_state(self, t_s, pair)
        if blocked is report.HOLD:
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
                self.bands = _NO_BANDS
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
            self._message = report.alert_message(self, self._state[1])

    @property
    def message(self) -> str:
        """Text of the current state (as in its resonance_warning and /diagnostics)."""
        self._compose_message()
        return self._message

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
        return self.diagnostic_numbers(t_s).formatted()

    def diagnostic_numbers(self, t_s: float) -> DiagnosticNumbers:
        """Return :meth:`diagnostics` with its values as numbers, to be formatted later."""
        blocked = report.input_state(self, t_s, self.pairing.pair(t_s))
        if blocked is not None and blocked is not report.HOLD:
            level, code, message = blocked
            state = (code,)
        elif self._state is None:
            level, message, state = Level.STALE, 'not evaluated yet', (STATE_NO_INPUT,)
        else:
            (level, state), message = self._state, self.message
        return DiagnosticNumbers(level, message, state, report.numbers(self, t_s, state))

    def values(self, t_s: float, state: Optional[Tuple[str, ...]] = None) -> KeyValues:
        """Key/value pairs with units in the keys, from the latest sample."""
        if state is None:
            state = self._state[1] if self._state else (STATE_NO_INPUT,)
        return report.values(self, t_s, state)
