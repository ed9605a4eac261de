"""
The conditions the monitor judges samples by, each defined once.

The rules of the criteria (hypoid_ros.monitor.criteria), of the judging of a sample
(hypoid_ros.monitor.judging) and of breach predictions are each one expression that takes
either the plain numbers of one sample (the live core) or numpy arrays of samples (offline
analysis, a whole bag; evaluated with numpy's invalid-value warnings off); an unknown value
(K_v not defined, no safety factor) is NaN. The pairing of the inputs and the bands of the
critical speeds keep a scalar form (``pair_status``, ``CriticalIndex.in_band``, ...; the
live core) beside their array form (suffix ``_array``: offline analysis), which give the
same answer for the same inputs; test/monitor/test_conditions.py holds them against each
other. Units are SI (rad/s, N*m, s).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from bisect import bisect_left, bisect_right
import itertools
import math
from typing import Callable, Iterable, List, NamedTuple, Optional, Sequence, Tuple

from hypoid_ros.surface.sample import (
    CriticalSpeed, FLANK_COAST, FLANK_DRIVE, FLANK_NONE, STATUS_BEYOND_RANGE, STATUS_OK)
from hypoid_ros.surface.table import (
    nearest_critical_index, nearest_critical_index_array, STATUS_OF_CODE)
import numpy as np

TWO_PI = 2.0 * math.pi

# -- one expression for one sample's plain numbers and for arrays of samples -----------------
#
# The live core judges its one sample in plain floats and bools (a numpy call on a value of
# one sample costs more than the arithmetic), the offline pass a whole bag in arrays: the
# rules below take either, through these helpers.


def is_nan(x):
    """Whether ``x`` is NaN, element-wise for an array (NaN is the one value unequal to itself)."""
    return x != x


def negation(flags):
    """Logical not of a bool or, element-wise, of a bool array (``~`` of a bool is an int)."""
    return ~flags if isinstance(flags, np.ndarray) else not flags


def fmin(a, b):
    """Return the smaller of ``a`` and ``b``, NaN only where both are (numpy.fmin, floats too)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.fmin(a, b)
    return b if a != a or b < a else a


def constant_like(x, value: bool):
    """``value`` for each sample of ``x``: a bool array for an array, else the bool."""
    return np.full(np.shape(x), value) if isinstance(x, np.ndarray) else value


def choose(condition, if_true, if_false):
    """``if_true`` where ``condition`` holds, else ``if_false``: numpy.where, for a bool too."""
    if isinstance(condition, np.ndarray):
        return np.where(condition, if_true, if_false)
    return if_true if condition else if_false


def safety_columns(safety):
    """(S_H, S_F1, S_F2): a sample's triple as it is, the columns of a [sample, 3] array."""
    if isinstance(safety, np.ndarray):
        return safety[:, 0], safety[:, 1], safety[:, 2]
    return safety


# -- input samples and their pairing ---------------------------------------------------------

# Pairing outcomes (InputPairing.pair); the array form gives their index in PAIR_CODES.
PAIR_OK = 'ok'
PAIR_UNPAIRED = 'unpaired'
PAIR_NO_INPUT = 'no_input'
PAIR_STALE = 'stale'
PAIR_INVALID = 'invalid'
PAIR_CODES = (PAIR_OK, PAIR_UNPAIRED, PAIR_NO_INPUT, PAIR_STALE, PAIR_INVALID)

# Whether the inputs keep the monitor from judging samples (MonitorCore reports these).
BLOCK_NONE, BLOCK_NO_INPUT, BLOCK_STALE, BLOCK_INVALID = range(4)
_BLOCK_OF_PAIR = {PAIR_NO_INPUT: BLOCK_NO_INPUT, PAIR_STALE: BLOCK_STALE,
                  PAIR_INVALID: BLOCK_INVALID}


def value_valid(value_si: Optional[float], limit: float) -> bool:
    """Whether a sensor value [SI] is usable: present, finite and within +/- ``limit``."""
    return value_si is not None and math.isfinite(value_si) and abs(value_si) <= limit


def value_valid_array(values_si: np.ndarray, limit: float,
                      missing: Optional[np.ndarray] = None) -> np.ndarray:
    """Array form of :func:`value_valid`; ``missing`` marks values absent from a message."""
    with np.errstate(invalid='ignore'):
        ok = np.isfinite(values_si) & ~(np.abs(values_si) > limit)
    return ok if missing is None else ok & ~missing


def pair_status(t_s: float, speed_t_s: Optional[float], torque_t_s: Optional[float],
                speed_valid: bool, torque_valid: bool, timeout_s: float,
                max_pairing_age_s: float) -> str:
    """
    Pair the latest speed and torque at time ``t_s``: one of PAIR_CODES.

    ``*_t_s``: times of the latest samples (None before the first). In order: a channel
    without samples, one older than ``timeout_s``, one invalid, samples further apart than
    ``max_pairing_age_s``; otherwise paired.
    """
    if speed_t_s is None or torque_t_s is None:
        return PAIR_NO_INPUT
    if t_s - speed_t_s > timeout_s or t_s - torque_t_s > timeout_s:
        return PAIR_STALE
    if not (speed_valid and torque_valid):
        return PAIR_INVALID
    if abs(speed_t_s - torque_t_s) > max_pairing_age_s:
        return PAIR_UNPAIRED
    return PAIR_OK


def pair_status_array(t_s, speed_t_s, torque_t_s, speed_valid, torque_valid,
                      timeout_s: float, max_pairing_age_s: float) -> np.ndarray:
    """Array form of :func:`pair_status`: indices into PAIR_CODES (NaN time: no sample)."""
    with np.errstate(invalid='ignore'):
        status = np.select(
            [np.isnan(speed_t_s) | np.isnan(torque_t_s),
             (t_s - speed_t_s > timeout_s) | (t_s - torque_t_s > timeout_s),
             ~(speed_valid & torque_valid),
             np.abs(speed_t_s - torque_t_s) > max_pairing_age_s],
            [PAIR_CODES.index(PAIR_NO_INPUT), PAIR_CODES.index(PAIR_STALE),
             PAIR_CODES.index(PAIR_INVALID), PAIR_CODES.index(PAIR_UNPAIRED)],
            PAIR_CODES.index(PAIR_OK))
    return status.astype(np.int8)


def blocking(status: str, t_s: float, last_paired_t_s: Optional[float],
             timeout_s: float) -> int:
    """
    Whether the inputs keep the monitor from judging (BLOCK_*), from a pairing ``status``.

    Missing, stale and invalid inputs block; unpaired samples block (as stale) once no
    sample has been paired for ``timeout_s``.
    """
    block = _BLOCK_OF_PAIR.get(status, BLOCK_NONE)
    if block == BLOCK_NONE and status != PAIR_OK and (
            last_paired_t_s is None or t_s - last_paired_t_s > timeout_s):
        return BLOCK_STALE
    return block


# The blocking of each pairing status code (index into PAIR_CODES), for a lookup.
_BLOCK_OF_PAIR_CODE = np.array([_BLOCK_OF_PAIR.get(pair, BLOCK_NONE) for pair in PAIR_CODES],
                               dtype=np.int8)


def blocking_array(status, t_s, last_paired_t_s, timeout_s: float) -> np.ndarray:
    """Array form of :func:`blocking` (``status`` from pair_status_array; NaN: never paired)."""
    block = _BLOCK_OF_PAIR_CODE.take(status)
    with np.errstate(invalid='ignore'):
        timed_out = (status == PAIR_CODES.index(PAIR_UNPAIRED)) & (
            np.isnan(last_paired_t_s) | (t_s - last_paired_t_s > timeout_s))
    block[timed_out] = BLOCK_STALE
    return block


# -- judging a paired sample -----------------------------------------------------------------

# Surface statuses whose numbers are judged: in range, and the bound beyond the torque
# range (docs/theory.md section 12.5; the bound is judged as the sample, conservatively).
JUDGED_STATUSES = (STATUS_OK, STATUS_BEYOND_RANGE)
_JUDGED_CODES = tuple(STATUS_OF_CODE.index(s) for s in JUDGED_STATUSES)


def surface_judged(status: str) -> bool:
    """Whether a surface sample of ``status`` carries numbers the monitor judges."""
    return status in JUDGED_STATUSES


# Whether each status code is judged: a lookup, cheaper than np.isin on a few codes.
_JUDGED_OF_CODE = np.isin(np.arange(len(STATUS_OF_CODE)), _JUDGED_CODES)


def surface_judged_array(status_codes: np.ndarray) -> np.ndarray:
    """Array form of :func:`surface_judged` (codes index table.STATUS_OF_CODE)."""
    return _JUDGED_OF_CODE.take(status_codes)


def light_load(judged, surface_light, torque_n_m, light_load_torque_n_m: float):
    """
    Whether a judged sample is lightly loaded (K_v not defined, rattle risk).

    Light when the surface says the static mesh force is below its floor, or |torque| is
    below ``light_load_torque_n_m``; ``judged``: the surface query is valid and in range.
    """
    return judged & (surface_light | (abs(torque_n_m) < light_load_torque_n_m))


def kv_reached(kv, threshold: float, on: bool = True):
    """
    Whether K_v is defined (not NaN) and at least ``threshold`` (the raise condition).

    ``on``: whether the K_v threshold is in use (MonitorConfig: not KV_OFF); off, never.
    """
    if not on:
        return constant_like(kv, False)
    return kv >= threshold


def kv_below(kv, threshold: float, on: bool = True):
    """Whether K_v is undefined (NaN) or below ``threshold`` (the clear condition); off, always."""
    if not on:
        return constant_like(kv, True)
    return is_nan(kv) | (kv < threshold)


# -- what harms the gear: tooth stress, separation, force amplitude (docs/rating.md 13) ------

# Safety factors of a sample: (S_H, S_F1, S_F2), None where not defined (in the [sample, 3]
# arrays the rules take: a NaN row).
Safety = Optional[Tuple[float, float, float]]


def force_amplitude(peak_force_n, min_force_n):
    """
    Dynamic mesh force amplitude [N]: half the swing of the total mesh force over a cycle.

    Plain arithmetic: one expression for floats and arrays.
    """
    return 0.5 * (peak_force_n - min_force_n)


def safety_below(safety, s_h_min: float, s_f_min: float):
    """
    Whether S_H < ``s_h_min`` or S_F1 or S_F2 < ``s_f_min`` (a minimum 0 is off).

    ``safety``: (S_H, S_F1, S_F2) of a sample, or [sample, 3] (safety_columns).
    """
    s_h, s_f1, s_f2 = safety_columns(safety)
    return (s_h < s_h_min) | (fmin(s_f1, s_f2) < s_f_min)


def safety_clear(safety, s_h_min: float, s_f_min: float, clear_fraction: float):
    """Whether undefined, or every safety factor is at least (1 + clear_fraction) its minimum."""
    k = 1.0 + clear_fraction
    s_h, s_f1, s_f2 = safety_columns(safety)
    return is_nan(s_h) | ((s_h >= s_h_min * k) & (fmin(s_f1, s_f2) >= s_f_min * k))


# -- stress runs: the load cycles run at a stress level (docs/rating.md section 14) ----------
#
# A stress is judged against the permissible stress at the load cycles it has been run for:
# a short overload against the static (low-cycle) strength, a sustained one against the
# fatigue strength. The pinion revolutions are counted over the paired samples (each adds
# |speed| times the time since the previous one, at most the input timeout, over 2 pi); a
# run of the contact (of the root) lasts while the safety factor at the fatigue strength
# (design life, ToothSafety.with_life without cycles) stays below the run level, and its
# cycles are the pinion revolutions since the run began (each pinion tooth is loaded once
# per revolution; ToothSafety gives the wheel its share 1/u).

def run_levels(config) -> Tuple[float, float]:
    """
    Return the levels (S_H, S_F) below which the fatigue-strength safety starts a run.

    The larger of the WARN and ERROR minima: the lowest stress at which either acts. (An
    ERROR is judged with the cycles run above the WARN level: conservative, one count.)
    """
    return (max(config.s_h_warn, config.s_h_error), max(config.s_f_warn, config.s_f_error))


def in_stress_run(fatigue, s_h_level: float, s_f_level: float):
    """
    Whether the contact and the root are in a run: fatigue safety below the levels.

    ``fatigue``: the safety factors at the fatigue strength, (S_H, S_F1, S_F2) of a sample
    or [sample, 3] (safety_columns); NaN: none.
    """
    s_h, s_f1, s_f2 = safety_columns(fatigue)
    return (s_h < s_h_level, fmin(s_f1, s_f2) < s_f_level)


def amplitude_above(amplitude_n, limit_n: float):
    """Whether the force amplitude [N] exceeds ``limit_n`` (a limit 0 is off; NaN: undefined)."""
    if not limit_n > 0.0:
        return constant_like(amplitude_n, False)
    return amplitude_n > limit_n


def amplitude_clear(amplitude_n, limit_n: float, clear_fraction: float):
    """Whether the amplitude is undefined or at most (1 - clear_fraction) times the limit."""
    if not limit_n > 0.0:
        return constant_like(amplitude_n, True)
    return is_nan(amplitude_n) | (amplitude_n <= limit_n * (1.0 - clear_fraction))


def separating(contact_loss, light, nonlinear):
    """
    Whether the teeth are predicted to separate over the mesh cycle.

    At light load, contact loss is what rattle is, reported as light load; there it counts
    only where the surface's nonlinear mesh describes the separation (a defined result,
    docs/theory.md section 12.4). Boolean operators only: one expression for bools and
    numpy arrays.
    """
    return contact_loss & (~light | nonlinear) if isinstance(light, np.ndarray) else (
        contact_loss and (not light or nonlinear))


def separation(judged, sep, speed_abs, on: bool, min_speed_rad_s: float):
    """
    Whether a judged sample raises separation: predicted, alert on, and fast enough.

    Of bools or element-wise of arrays.
    """
    if not on:
        return constant_like(judged, False)
    return judged & sep & (speed_abs >= min_speed_rad_s)


def separation_margin(min_force_n, static_force_n):
    """
    Return the separation's margin F_bar / (F_bar - F_min): below 1 where F_min < 0.

    The static force over its swing down to the minimum: 1 where F_min reaches 0, towards 0
    as the load vanishes against the pull apart; infinite (no separation to judge) where
    F_min >= F_bar or a value is NaN. Of numbers or element-wise of arrays (F_bar > 0).
    """
    swing = static_force_n - min_force_n
    if isinstance(swing, np.ndarray):
        with np.errstate(divide='ignore', invalid='ignore'):
            return np.where(swing > 0.0, static_force_n / swing, np.inf)
    return static_force_n / swing if swing > 0.0 else math.inf


def governing(safety: Safety, s_h_min: float, s_f_min: float, amplitude_n: Optional[float],
              amplitude_limit_n: float, min_force_n: Optional[float],
              static_force_n: Optional[float]) -> Optional[Tuple[str, float]]:
    """
    Return the criterion with the smallest margin, and that margin as a ratio (< 1: breached).

    Ratios of capacity to demand: S_H / s_h_min, S_F1 / s_f_min, S_F2 / s_f_min, limit /
    amplitude, and for separation F_bar / (F_bar - F_min) (1 where F_min reaches 0). Off
    criteria (minimum or limit 0) and undefined values take no part; None when none does.
    """
    ratios = []
    if safety is not None:
        for name, s, minimum in (('S_H', safety[0], s_h_min), ('S_F1', safety[1], s_f_min),
                                 ('S_F2', safety[2], s_f_min)):
            if minimum > 0.0:
                ratios.append((s / minimum, name))
    if amplitude_n is not None and amplitude_limit_n > 0.0:
        ratios.append((amplitude_limit_n / amplitude_n if amplitude_n > 0.0 else math.inf,
                       'amplitude'))
    if min_force_n is not None and static_force_n is not None and static_force_n > 0.0:
        ratios.append((separation_margin(min_force_n, static_force_n), 'separation'))
    if not ratios:
        return None
    ratio, name = min(ratios)
    return name, ratio


class Limits(NamedTuple):
    """
    The thresholds that make a band dangerous, and a prediction a breach (absolute units).

    ``kv_warn`` 0 is off; so are ``s_h_warn``, ``s_f_warn`` and ``amplitude_warn_n`` at 0.
    """

    kv_warn: float = 0.0
    s_h_warn: float = 0.0
    s_f_warn: float = 0.0
    amplitude_warn_n: float = 0.0
    separation: bool = False
    separation_min_speed_rad_s: float = 0.0
    light_load_torque_n_m: float = 0.0
    # Which K_v peak and predicted K_v judge (BAND_NOMINAL or BAND_P95, below).
    band_statistic: str = 'nominal'

    @classmethod
    def of(cls, config, rated_normal_force_n: Optional[float]) -> 'Limits':
        """From a MonitorConfig and the rating's static force at T_1 (None: no rating)."""
        amplitude = 0.0 if rated_normal_force_n is None else (
            config.amplitude_warn_fraction * rated_normal_force_n)
        return cls(config.kv_warn, config.s_h_warn, config.s_f_warn, amplitude,
                   config.separation_alert, config.separation_min_speed_rad_s,
                   config.light_load_torque_n_m, config.band_statistic)


def trend_usable(rate: Optional[float], horizon_s: float, min_rate_rad_s2: float) -> bool:
    """Whether the speed trend [rad/s^2] is looked at for an approach warning."""
    return horizon_s > 0.0 and rate is not None and abs(rate) >= min_rate_rad_s2


def trend_usable_array(rate, horizon_s: float, min_rate_rad_s2: float):
    """Array form of :func:`trend_usable` (NaN: no trend)."""
    if horizon_s <= 0.0:
        return np.zeros(np.shape(rate), dtype=bool)
    with np.errstate(invalid='ignore'):
        return np.abs(rate) >= min_rate_rad_s2


def time_to_reach(speed_abs: float, rate: Optional[float], target_rad_s: float) -> float:
    """Time [s] to reach ``target_rad_s`` at constant ``rate``; inf when moving away or still."""
    if rate is None or rate == 0.0:
        return math.inf
    t = (target_rad_s - speed_abs) / rate
    return t if t >= 0.0 else math.inf


def band_ahead(edge, speed_abs, rate, horizon_s: float):
    """
    Time [s] to a band's ``edge`` [rad/s] at constant ``rate`` [rad/s^2], and whether ahead.

    Ahead: in the direction of travel (already inside is "in band") and reached within
    ``horizon_s``. Plain arithmetic: one expression for floats and arrays alike.
    """
    distance = edge - speed_abs
    t = distance / rate
    return t, (distance * rate > 0.0) & (t <= horizon_s)


# -- critical speeds and their bands ---------------------------------------------------------

def band_half_width(critical: CriticalSpeed, zeta: float, multiple: float) -> float:
    """
    Half-width [rad/s] of the band of ``critical``: multiple * zeta_c * omega_c.

    zeta_c is the critical's own modal damping ratio (docs/theory.md section 5.4); ``zeta``
    stands in when it has none.
    """
    own = critical.damping_ratio
    return multiple * (zeta if own is None else own) * critical.speed_rad_s


class Approach(NamedTuple):
    """A dangerous critical band the speed trend reaches, and when."""

    critical: CriticalSpeed
    time_s: float


# Whether the surface predicts a criterion breach at a critical speed for the torque now
# applied (scalar form). The array form is asked about many criticals at once, so that
# the surface is queried once: ``predicted(criticals, samples, bounds)``, critical i for
# the samples ``samples[bounds[i]:bounds[i + 1]]``; it returns one boolean per sample.
Predicted = Callable[[CriticalSpeed], bool]
PredictedArray = Callable[[Sequence[CriticalSpeed], np.ndarray, np.ndarray], np.ndarray]


# Which K_v judges a critical band (MonitorConfig.band_statistic): the nominal one or the
# P95 over the assumed ranges (docs/theory.md section 14).
BAND_NOMINAL = 'nominal'
BAND_P95 = 'p95'
BAND_STATISTICS = (BAND_NOMINAL, BAND_P95)


def statistic_label(statistic: str) -> str:
    """Return how messages and /diagnostics name a band statistic: 'P95' or 'nominal'."""
    return 'P95' if statistic == BAND_P95 else 'nominal'


def band_kv_peak(critical: CriticalSpeed, statistic: str = BAND_NOMINAL) -> float:
    """K_v peak of a critical's band by ``statistic`` (no P95 known: the nominal)."""
    if statistic == BAND_P95 and critical.kv_peak_p95 is not None:
        return critical.kv_peak_p95
    return critical.kv_peak


def predicted_kv(arrays, statistic: str = BAND_NOMINAL) -> np.ndarray:
    """K_v of SurfaceArrays by ``statistic`` (lookups without a P95: the nominal)."""
    bound = getattr(arrays, 'kv_p95', None)
    return bound if statistic == BAND_P95 and bound is not None else arrays.kv


def predicted_peak_force(arrays, statistic: str = BAND_NOMINAL) -> np.ndarray:
    """Peak mesh force [N] of SurfaceArrays by ``statistic`` (no P95: the nominal)."""
    bound = getattr(arrays, 'peak_force_p95_n', None)
    return bound if statistic == BAND_P95 and bound is not None else arrays.peak_force_n


def is_dangerous(critical: CriticalSpeed, limits: Limits) -> bool:
    """
    Whether a critical speed is dangerous: its band's figures breach a WARN criterion.

    The figures are the surface's over the band and its torque range (docs/rating.md
    section 12): K_v peak (when ``kv_warn`` is on; nominal or P95 by
    ``limits.band_statistic``), smallest S_H, S_F1, S_F2, largest force
    amplitude, and the highest torque at which the teeth separate (dangerous above the
    light-load torque, below which the monitor reports light load). A figure the record does
    not carry (None) takes no part.
    """
    c = critical
    if limits.kv_warn > 0.0 and c.kv_peak is not None and (
            band_kv_peak(c, limits.band_statistic) >= limits.kv_warn):
        return True
    if c.s_h_min is not None and c.s_h_min < limits.s_h_warn:
        return True
    if c.s_f_min is not None and c.s_f_min < limits.s_f_warn:
        return True
    if (c.amplitude_max_n is not None and limits.amplitude_warn_n > 0.0 and
            c.amplitude_max_n > limits.amplitude_warn_n):
        return True
    return (limits.separation and c.separation_torque_n_m is not None and
            c.speed_rad_s >= limits.separation_min_speed_rad_s and
            c.separation_torque_n_m > limits.light_load_torque_n_m)


def breach(critical: CriticalSpeed, limits: Limits, defined, kv, safety, amplitude_n,
           sep, below: Optional[CriticalSpeed] = None) -> np.ndarray:
    """
    Whether predictions at ``critical`` (for the current torques) breach a WARN criterion.

    Element-wise over lookups at the critical speed (or of one lookup's plain numbers):
    ``defined``, the prediction has a solution (validity not undefined); ``kv`` by the band
    statistic; ``safety`` [sample, 3] (one lookup: its triple);
    ``amplitude_n``; ``sep``: the teeth separate. Where there is no solution the band's
    figures below separation judge (``below``, band_figures.figures_below_separation; None:
    the band's own figures) by :func:`is_dangerous`.
    """
    out = (kv_reached(kv, limits.kv_warn, limits.kv_warn > 0.0) |
           safety_below(safety, limits.s_h_warn, limits.s_f_warn) |
           amplitude_above(amplitude_n, limits.amplitude_warn_n) |
           separation(True, sep, critical.speed_rad_s, limits.separation,
                      limits.separation_min_speed_rad_s))
    return choose(defined, out, is_dangerous(critical if below is None else below, limits))


class CriticalIndex:
    """
    The critical speeds of a surface, sorted, with their bands; lookups by |speed|.

    A critical speed is *dangerous* when its figures breach ``limits`` (:func:`is_dangerous`);
    its band is
    omega_c +/- m * zeta_c * omega_c with its own mode's damping ratio zeta_c
    (docs/theory.md section 5.4: m = 1 is the half-power band). :meth:`for_flank` gives the
    index of the loaded flank's critical speeds.
    """

    def __init__(self, criticals: Iterable[CriticalSpeed], zeta: float):
        self.criticals: Tuple[CriticalSpeed, ...] = tuple(
            sorted(criticals, key=lambda c: c.speed_rad_s))
        self.speeds = [c.speed_rad_s for c in self.criticals]
        self.zeta = zeta
        self._band_cache = {}
        self._flank_cache = {}

    def for_flank(self, flank: Optional[str]) -> 'CriticalIndex':
        """
        Return the index of the critical speeds of ``flank``'s modes (or of either flank).

        'none' (zero torque) is evaluated on the drive flank, as the surface does; None
        keeps every critical speed.
        """
        if flank is None:
            return self
        sub = self._flank_cache.get(flank)
        if sub is None:
            loaded = FLANK_DRIVE if flank == FLANK_NONE else flank
            sub = CriticalIndex([c for c in self.criticals if c.flank in (None, loaded)],
                                self.zeta)
            self._flank_cache[flank] = sub
        return sub

    # nearest -------------------------------------------------------------------------------

    def nearest(self, speed_abs: float) -> Optional[CriticalSpeed]:
        """Critical speed nearest to ``speed_abs`` [rad/s] (the lower on a tie), or None."""
        i = nearest_critical_index(self.speeds, speed_abs)
        return self.criticals[i] if i >= 0 else None

    def nearest_array(self, speed_abs: np.ndarray) -> np.ndarray:
        """Array form of :meth:`nearest`: indices into ``criticals``, -1 when there are none."""
        return nearest_critical_index_array(self.speeds, speed_abs)

    # bands ---------------------------------------------------------------------------------

    def dangerous(self, limits: Limits) -> Sequence[CriticalSpeed]:
        """Critical speeds whose band figures breach ``limits``."""
        return [c for c in self.criticals if is_dangerous(c, limits)]

    def bands(self, limits: Limits, multiple: float):
        """Dangerous criticals and the lower and upper edges [rad/s] of their bands."""
        key = (limits, multiple)
        bands = self._band_cache.get(key)
        if bands is None:
            dangerous = self.dangerous(limits)
            highs = [c.speed_rad_s + band_half_width(c, self.zeta, multiple) for c in dangerous]
            lows = [c.speed_rad_s - band_half_width(c, self.zeta, multiple) for c in dangerous]
            bands = (dangerous, lows, highs)
            if len(self._band_cache) > 16:
                self._band_cache.clear()
            self._band_cache[key] = bands
        return bands

    def in_band(self, speed_abs: float, limits: Limits, multiple: float,
                predicted: Optional[Predicted] = None) -> Optional[CriticalSpeed]:
        """
        Return the dangerous critical whose band holds ``speed_abs`` (closest of several).

        When ``predicted`` is given, a band counts only if the surface predicts a breach at
        the critical speed for the current torque too.
        """
        dangerous, lows, highs = self.bands(limits, multiple)
        reach, floor = self._search(limits, multiple)
        hit = None
        # Bands at and after the first one whose upper edge reaches the speed.
        for i in range(bisect_left(reach, speed_abs), len(dangerous)):
            if floor[i] > speed_abs:
                break
            if lows[i] > speed_abs or highs[i] < speed_abs:
                continue
            c = dangerous[i]
            if predicted is not None and not predicted(c):
                continue
            if hit is None or abs(speed_abs - c.speed_rad_s) < abs(speed_abs - hit.speed_rad_s):
                hit = c
        return hit

    def _search(self, limits: Limits, multiple: float):
        """
        Ascending search keys of the bands: running maximum of the upper edges, and floors.

        Each band has its own zeta, so its edges need not ascend with omega_c. The running
        maximum of the upper edges does: bands before the first one reaching a speed cannot
        hold it. omega_c (1 - widest relative half-width) ascends too: once it passes the
        speed, no later band can hold it.
        """
        key = ('search', limits, multiple)
        found = self._band_cache.get(key)
        if found is None:
            dangerous, lows, highs = self.bands(limits, multiple)
            widest = max([(c.speed_rad_s - lo) / c.speed_rad_s
                          for c, lo in zip(dangerous, lows) if c.speed_rad_s > 0.0] + [0.0])
            found = (list(itertools.accumulate(highs, max)),
                     [c.speed_rad_s * (1.0 - widest) for c in dangerous])
            self._band_cache[key] = found
        return found

    def in_band_array(self, speed_abs: np.ndarray, limits: Limits, multiple: float,
                      judged: np.ndarray, predicted: PredictedArray,
                      coast: Optional[np.ndarray] = None,
                      order: Optional['SpeedOrder'] = None) -> np.ndarray:
        """
        Array form of :meth:`in_band`: whether a band holds each speed.

        ``judged``: the samples whose bands are judged by the predicted K_v (the scalar form
        is given ``predicted`` for them, None for the others); ``coast``: the samples on the
        coast flank, whose index is ``for_flank('coast')`` (None: one index for all);
        ``order``: ``SpeedOrder(speed_abs, coast)`` when already made.
        """
        dangerous, lows, highs = self.bands(limits, multiple)
        order = order if order is not None else SpeedOrder(speed_abs, coast)
        ranges = order.in_ranges(dangerous, lows, highs)
        return _any_confirmed(dangerous, np.concatenate(ranges) if ranges else _NO_SAMPLES,
                              np.cumsum([0] + [idx.size for idx in ranges]), judged,
                              predicted)

    # approach ------------------------------------------------------------------------------

    def _half_widths(self, limits: Limits, multiple: float):
        """Return [(critical, band half width [rad/s])] of the dangerous criticals."""
        key = ('ahead', limits, multiple)
        widths = self._band_cache.get(key)
        if widths is None:
            widths = [(c, band_half_width(c, self.zeta, multiple))
                      for c in self.bands(limits, multiple)[0]]
            self._band_cache[key] = widths
        return widths

    def _edges(self, limits: Limits, multiple: float, direction: float):
        """
        Return the band edges [rad/s] met travelling in ``direction``, ascending, and theirs.

        ``direction`` +1.0 (rising: each dangerous critical's lower edge) or -1.0 (falling:
        the upper edge); the edges as a list, and the (position among the dangerous
        criticals, critical) of each.
        """
        key = ('edges', limits, multiple, direction)
        found = self._band_cache.get(key)
        if found is None:
            rows = sorted((c.speed_rad_s - direction * half_width, k, c)
                          for k, (c, half_width) in enumerate(self._half_widths(limits,
                                                                                multiple)))
            found = ([edge for edge, _, _ in rows], [(k, c) for _, k, c in rows])
            self._band_cache[key] = found
        return found

    def approach(self, speed_abs: float, rate: Optional[float], limits: Limits,
                 multiple: float, predicted: Optional[Predicted] = None,
                 horizon_s: float = math.inf) -> Optional[Approach]:
        """
        First dangerous band the speed reaches at constant ``rate`` [rad/s^2], or None.

        Dangerous as in :meth:`in_band`; bands reached later than ``horizon_s`` are ignored.
        """
        if rate is None or rate == 0.0:
            return None
        direction = math.copysign(1.0, rate)
        edges, bands = self._edges(limits, multiple, direction)
        # The distance to an edge has the sign of their difference: only the edges beyond
        # the speed in the direction of travel can be ahead (band_ahead decides each).
        if direction > 0.0:
            first, stop = bisect_right(edges, speed_abs), len(edges)
        else:
            first, stop = 0, bisect_left(edges, speed_abs)
        ahead = []
        for i in range(first, stop):
            t, is_ahead = band_ahead(edges[i], speed_abs, rate, horizon_s)
            if is_ahead:
                k, c = bands[i]
                ahead.append((t, c.speed_rad_s, k, c))
        # The prediction costs a surface query: ask in order of arrival, stop at the first
        # (of equal times the lower critical speed, then the earlier dangerous critical).
        for t, _, _, c in sorted(ahead, key=lambda item: item[:3]):
            if predicted is None or predicted(c):
                return Approach(c, t)
        return None

    def approach_array(self, speed_abs: np.ndarray, rate: np.ndarray, limits: Limits,
                       multiple: float, judged: np.ndarray, predicted: PredictedArray,
                       horizon_s: float = math.inf,
                       coast: Optional[np.ndarray] = None) -> np.ndarray:
        """
        Array form of :meth:`approach`: whether a band is reached (NaN rate: no trend).

        ``coast`` as in :meth:`in_band_array`.
        """
        found = np.zeros(speed_abs.size, dtype=bool)
        moving = np.isfinite(rate) & (rate != 0.0)
        if not moving.any():
            return found
        r = np.where(moving, rate, 1.0)
        criticals, centre, half, flank = self._ahead_arrays(limits, multiple)
        if not criticals:
            return found
        # Only the pairs of a band of the sample's loaded flank (or of no flank): the
        # samples of each flank with those bands.
        if coast is None:
            groups = [(moving, np.arange(len(criticals)))]
        else:
            groups = [(moving & ~coast, np.flatnonzero(flank != _COAST)),
                      (moving & coast, np.flatnonzero(flank != _DRIVE))]
        # 1e-9 of the speed scale: the rounding of the ends.
        slack = 1e-9 * max(1.0, float(np.max(centre + half)))
        pairs = []
        for members, bands in groups:
            if bands.size:
                samples, which = _ahead_pairs(speed_abs, r, members, centre[bands],
                                              half[bands], horizon_s, slack)
                pairs.append((samples, bands[which]))
        samples = np.concatenate([p[0] for p in pairs]) if pairs else _NO_SAMPLES
        which = np.concatenate([p[1] for p in pairs]) if pairs else _NO_SAMPLES
        # band_ahead on each (sample, band) pair that can hold, at the edge of its direction.
        direction = np.where(r[samples] > 0.0, 1.0, -1.0)
        _, ahead = band_ahead(centre[which] - direction * half[which], speed_abs[samples],
                              r[samples], horizon_s)
        samples, which = samples[ahead], which[ahead]
        # Band numbers in the smallest integer type: numpy sorts those of 16 bits or less
        # by radix, in one pass.
        by_band = np.argsort(which.astype(np.min_scalar_type(len(criticals))),
                             kind='stable')
        ends = np.cumsum(np.bincount(which, minlength=len(criticals)))
        return _any_confirmed(criticals, samples[by_band], np.concatenate([[0], ends]),
                              judged, predicted)

    def _ahead_arrays(self, limits: Limits, multiple: float):
        """Return the dangerous criticals and their speeds, band half widths, flank codes."""
        key = ('ahead arrays', limits, multiple)
        found = self._band_cache.get(key)
        if found is None:
            widths = self._half_widths(limits, multiple)
            criticals = [c for c, _ in widths]
            found = (criticals, np.array([c.speed_rad_s for c in criticals]),
                     np.array([h for _, h in widths]),
                     np.array([_flank_code(c) for c in criticals], dtype=np.int8))
            self._band_cache[key] = found
        return found


class SpeedOrder:
    """
    Sample |speeds| sorted once, so that the samples of a speed range come by bisection.

    The array forms of the band and approach conditions ask for the samples near each
    dangerous band; a mask over all samples per band costs more than the band's samples.
    ``coast``: True where the coast flank is loaded (None: flanks not told apart). The
    samples of each flank are kept in the same sorted order, so a band of one flank finds
    its samples by bisection too.
    """

    def __init__(self, speed_abs: np.ndarray, coast: Optional[np.ndarray] = None):
        order = np.argsort(speed_abs, kind='stable')
        values = np.asarray(speed_abs)[order]
        self._orders = [(order, values)]
        if coast is not None:
            on_coast = coast[order]
            self._orders += [(order[on_coast], values[on_coast]),
                             (order[~on_coast], values[~on_coast])]

    def in_ranges(self, criticals: Sequence[CriticalSpeed], lows, highs) -> List[np.ndarray]:
        """
        Return, per critical, the samples of its flank with low <= |speed| <= high.

        A critical counts for the samples of the loaded flank's modes; one of no flank, or
        any when the flanks are not told apart, for all (in sorted |speed| order).
        """
        ranges = [(order, np.searchsorted(values, lows, side='left').tolist(),
                   np.searchsorted(values, highs, side='right').tolist())
                  for order, values in self._orders]
        out = []
        for i, c in enumerate(criticals):
            order, a, b = ranges[_flank_code(c) if len(ranges) > 1 else _ANY_FLANK]
            out.append(order[a[i]:b[i]])
        return out


def _ahead_pairs(speed_abs, rate, moving, centre, half, horizon_s, slack):
    """
    Return (sample, band) index pairs where a band may lie ahead within ``horizon_s``.

    ``centre``, ``half``: the bands' critical speeds and half widths [rad/s]. A rising
    sample reaches a band's lower edge e in time when s < e <= s + horizon * rate, a
    falling one its upper edge when s - horizon * |rate| <= e < s: each sample's edges
    form one run of the sorted edges, found by bisection. The ranges are widened for
    rounding (relative 1e-6 on the reach, ``slack`` [rad/s] on the ends); the caller
    decides each pair with the exact expression.
    """
    idx = np.flatnonzero(moving)
    s, r = speed_abs[idx], rate[idx]
    with np.errstate(invalid='ignore'):
        reach = horizon_s * np.abs(r) * (1.0 + 1e-6)
    pairs = []
    rising = r > 0.0
    for members, edges in ((rising, centre - half), (~rising, centre + half)):
        if not members.any():
            continue
        sm, rm = s[members], reach[members]
        lo, hi = ((sm - slack, sm + rm + slack) if members is rising else
                  (sm - rm - slack, sm + slack))
        order = np.argsort(edges, kind='stable')
        sorted_edges = edges[order]
        a = np.searchsorted(sorted_edges, lo, side='left')
        b = np.searchsorted(sorted_edges, hi, side='right')
        counts = b - a
        run = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        pairs.append((np.repeat(idx[members], counts), order[np.repeat(a, counts) + run]))
    if not pairs:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    return (np.concatenate([p[0] for p in pairs]), np.concatenate([p[1] for p in pairs]))


_NO_SAMPLES = np.zeros(0, dtype=np.intp)

# A critical's flank as SpeedOrder keeps its samples: any flank, coast, drive.
_ANY_FLANK, _COAST, _DRIVE = 0, 1, 2


def _flank_code(critical: CriticalSpeed) -> int:
    """
    Return which samples ``critical`` counts for: those of the loaded flank's modes.

    Zero torque counts as drive; a critical of no flank counts for both.
    """
    if critical.flank is None:
        return _ANY_FLANK
    return _COAST if critical.flank == FLANK_COAST else _DRIVE


def _any_confirmed(criticals, candidates, bounds, judged,
                   predicted: PredictedArray) -> np.ndarray:
    """
    Whether any candidate critical holds at each sample.

    ``candidates[bounds[i]:bounds[i + 1]]``: the samples critical i may hold at. A
    candidate holds unless the sample is ``judged`` and the surface predicts no breach at
    the critical (the scalar forms skip such a critical).
    """
    found = np.zeros(judged.size, dtype=bool)
    if not criticals:
        return found
    asking = judged[candidates]
    found[candidates[~asking]] = True
    # Each critical's asked samples stay one run of them.
    ends = np.concatenate([[0], np.cumsum(asking)])[bounds]
    asked = candidates[asking]
    found[asked[predicted(criticals, asked, ends)]] = True
    return found
