"""
Resonances in the order cuts of a run-up or coast-down, matched to the model's modes.

Along an order cut the excitation frequency is f = order x speed / 60, so a structural
mode is a resonance in f: each peak is fitted, in frequency, with the response of a
single-degree-of-freedom system on a smooth background (docs/vibration.md section 7),

    a(f) = A (1 + g (r - 1)) 2 zeta |1 / (1 - r^2 + 2 i zeta r)| + b0 + b1 (r - 1),
    r = f / f_n,

by scipy.optimize.curve_fit; f_n and zeta are the natural frequency and the (half-power)
damping ratio, their 95 % confidence intervals from the fit covariance (Student t). The
speed reported is 60 f_n / order, the critical speed of that mode and order, which is what
the model's CriticalSpeed lists. A peak is matched to the nearest critical speed of its
flank and mesh harmonic (order / pinion teeth) within ``tolerance``: SOURCE_GEAR, else
SOURCE_PATH (a mode the gear-pair model does not have, e.g. of the housing).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import replace
import math

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.vibration.order_map import order_cut
from hypoid_ros.vibration.records import IdentifiedResonance, order_frequency_hz
from hypoid_ros.vibration.records import order_speed_rpm, SOURCE_GEAR, SOURCE_PATH
from hypoid_ros.vibration.settings import TrackingSettings
import numpy as np
from scipy import optimize, signal, stats

HALF_POWER = 1.0 / math.sqrt(2.0)


def sdof_response(f, f_n, zeta, amplitude, b0_re, b0_im, b1_re, b1_im):
    """Return the fitted model |a(f)| (module docstring) at frequencies ``f`` [Hz]."""
    r = np.asarray(f, dtype=float) / f_n
    h = 2.0 * zeta / (1.0 - r * r + 2j * zeta * r)
    return np.abs(amplitude * h + (b0_re + 1j * b0_im) + (b1_re + 1j * b1_im) * (r - 1.0))


def _noise_level(amplitude):
    # The scatter of the cut about its local trend: differences of neighbours remove a
    # smooth curve; 1.4826 MAD is the standard deviation of normal scatter.
    step = np.diff(amplitude)
    return 1.4826 * np.median(np.abs(step - np.median(step))) / math.sqrt(2.0)


def _smooth(amplitude):
    window = min(len(amplitude) // 2 * 2 - 1, 11)
    return signal.savgol_filter(amplitude, window, 2) if window >= 5 else amplitude


def _half_power_side(smooth, frequency, index, base, step):
    """Return the half-power frequency on one side of a peak, or None before its base."""
    level = smooth[index] * HALF_POWER
    k = index
    while k != base and smooth[k + step] >= level:
        k += step
    if k == base:
        return None  # the valley (a neighbouring mode, the background) comes first
    # Linear between the last point above the level and the first below it.
    a, b = smooth[k], smooth[k + step]
    return frequency[k] + (frequency[k + step] - frequency[k]) * (a - level) / (a - b)


def find_peaks(frequency, amplitude, min_prominence_sigma=8.0, min_relative=0.05):
    """
    Return indices of resonance peaks and a first damping ratio of each (half-power width).

    A peak of the lightly smoothed cut counts when its prominence exceeds
    ``min_prominence_sigma`` times the cut's scatter and ``min_relative`` of its highest
    value, and a half-power point (peak / sqrt 2) lies before the valley or the cut's end
    on at least one side; a side that has none (a neighbouring mode's tail) is taken as
    wide as the other.
    """
    smooth = _smooth(amplitude)
    prominence = max(min_prominence_sigma * _noise_level(amplitude),
                     min_relative * float(np.max(smooth)))
    peaks, props = signal.find_peaks(smooth, prominence=prominence, width=3)
    found = []
    for index, left_base, right_base in zip(peaks, props['left_bases'],
                                            props['right_bases']):
        f_p = frequency[index]
        halves = [abs(f - f_p) for f in (
            _half_power_side(smooth, frequency, index, left_base, -1),
            _half_power_side(smooth, frequency, index, right_base, 1)) if f is not None]
        if halves:
            found.append((int(index), float(np.mean(halves)) / f_p))
    return found


def fit_peak(frequency, amplitude, index, zeta0, window_widths=2.0, confidence=0.95):
    """
    Fit the SDOF model around peak ``index``; return (params, ci pairs) or None.

    The fit takes the points within ``window_widths`` half-power half-widths of the peak.
    """
    f_p = frequency[index]
    near = np.abs(frequency / f_p - 1.0) <= window_widths * zeta0
    f, a = frequency[near], amplitude[near]
    if len(f) < 12:
        return None
    background = float(min(a[0], a[-1]))
    peak = max(amplitude[index] - background, 1e-12)
    guess = [f_p, zeta0, peak, 0.0, background, 0.0, 0.0]
    lower = [f.min(), 1e-4, 0.0, -np.inf, -np.inf, -np.inf, -np.inf]
    upper = [f.max(), 0.5, np.inf, np.inf, np.inf, np.inf, np.inf]
    try:
        params, cov = optimize.curve_fit(sdof_response, f, a, p0=guess, bounds=(lower, upper),
                                         x_scale=[f_p * zeta0, zeta0] + [peak] * 5)
    except (RuntimeError, ValueError):
        return None
    if not np.all(np.isfinite(cov)):
        return None
    half = stats.t.ppf(0.5 + 0.5 * confidence, len(f) - len(params)) * np.sqrt(np.diag(cov))
    return params, [(p - h, p + h) for p, h in zip(params, half)]


def match_critical_speed(speed_rpm, order, flank, critical_speeds, pinion_teeth, tolerance):
    """Return the nearest critical speed of this flank and harmonic within tolerance."""
    harmonic = order / pinion_teeth
    if abs(harmonic - round(harmonic)) > 1e-9:
        return None
    candidates = [cs for cs in critical_speeds if cs.harmonic == int(round(harmonic))
                  and cs.flank in (None, flank)]
    if not candidates:
        return None
    best = min(candidates, key=lambda cs: abs(speed_rpm - cs.speed_rpm))
    return best if abs(speed_rpm / best.speed_rpm - 1.0) <= tolerance else None


def identify_resonances(speed_rpm, amplitude, order, flank, critical_speeds, *,
                        pinion_teeth=None, tolerance=0.10, confidence=0.95,
                        min_prominence_sigma=8.0, window_widths=2.0):
    """
    Identify the resonances in one order cut; return IdentifiedResonance s by speed.

    ``speed_rpm`` / ``amplitude``: the cut (order_cut; NaN points are left out),
    ``critical_speeds``: the model's (GearPairAnalysis.critical_speeds), matched within
    ``tolerance`` (relative) among those of ``flank`` and harmonic order / pinion_teeth
    (default: TrackingSettings' pinion_teeth).
    """
    if pinion_teeth is None:
        pinion_teeth = TrackingSettings().pinion_teeth
    if not (order > 0 and math.isfinite(order)):
        raise ConfigError('order', order, 'a positive pinion order')
    if not 0.0 < tolerance < 1.0:
        raise ConfigError('tolerance', tolerance, 'a relative tolerance in (0, 1)')
    speed = np.abs(np.asarray(speed_rpm, dtype=float))
    values = np.asarray(amplitude, dtype=float)
    keep = np.isfinite(speed) & np.isfinite(values)
    by_speed = np.argsort(speed[keep], kind='stable')
    frequency = order_frequency_hz(order, speed[keep][by_speed])
    values = values[keep][by_speed]
    found = []
    for index, zeta0 in find_peaks(frequency, values, min_prominence_sigma):
        fit = fit_peak(frequency, values, index, zeta0, window_widths, confidence)
        if fit is None:
            continue
        params, ci = fit
        f_n, zeta = float(params[0]), float(params[1])
        fine = np.linspace(f_n * (1.0 - 3.0 * zeta), f_n * (1.0 + 3.0 * zeta), 601)
        speed_n = order_speed_rpm(order, f_n)
        matched = match_critical_speed(speed_n, order, flank, critical_speeds, pinion_teeth,
                                       tolerance)
        found.append(IdentifiedResonance(
            order=float(order), flank=flank, speed_rpm=speed_n,
            speed_ci_rpm=tuple(order_speed_rpm(order, v) for v in ci[0]), frequency_hz=f_n,
            damping_ratio=zeta, damping_ci=tuple(float(v) for v in ci[1]),
            peak_amplitude=float(sdof_response(fine, *params).max()),
            source=SOURCE_GEAR if matched else SOURCE_PATH, matched=matched,
            shift_percent=(100.0 * (speed_n - matched.speed_rpm) / matched.speed_rpm
                           if matched else None)))
    return sorted(found, key=lambda item: item.speed_rpm)


def identify_in_cuts(amplitudes, orders, flank, critical_speeds, *,
                     frequency_tolerance=0.02, **options):
    """
    Identify the resonances of several order cuts of one run; flag shared frequencies.

    Each resonance lists in ``also_on_orders`` the other orders with a resonance within
    ``frequency_tolerance`` (relative) of its frequency. ``options`` go to
    :func:`identify_resonances`.
    """
    per_order = []
    for order in orders:
        speed, amplitude = order_cut(amplitudes, order)
        per_order.extend(identify_resonances(speed, amplitude, order, flank, critical_speeds,
                                             **options))
    return flag_shared_frequencies(per_order, frequency_tolerance)


def flag_shared_frequencies(resonances, frequency_tolerance=0.02):
    """Return ``resonances``, each with the other orders that resonate at its frequency."""
    flagged = []
    for item in resonances:
        others = tuple(sorted({other.order for other in resonances if other.order != item.order
                               and abs(other.frequency_hz / item.frequency_hz - 1.0)
                               <= frequency_tolerance}))
        flagged.append(replace(item, also_on_orders=others))
    return flagged
