"""
The step loop of the march (theory 13.9), compiled: one point at a time, every step.

:class:`~hypoid_ros.dynamics.marching.MeshMarch` prepares each point's modal step
coefficients and phase tables with array operations; the loop over the steps, which
array operations can only take one step at a time for all points together, runs here
compiled (numba), one point after another with its state in scalars. The window's
statistics are gathered in the same loop, so that nothing per step is stored.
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

import numba
import numpy as np

# The rows of the statistics array the loop fills, one column per point: the window's
# largest and smallest force, the steps' parts apart summed, 1 where the back side was met,
# the largest and smallest of the whole periods' peaks and the count of those periods.
STATISTICS = ('peak', 'low', 'apart', 'back', 'periods_high', 'periods_low', 'completed')


@numba.njit(cache=True, inline='always')
def _remainder(a, a_rate, alpha, alpha_rate, k_part, c_part, f_0):
    """
    R at a step's end on the branch F = k delta + c delta' + f_0 (law 13.1).

    With delta = a + alpha R and delta' = a' + alpha' R, R = k_m delta + c_f delta' - F is
    one linear equation; ``k_part`` = k_m - k, ``c_part`` = c_f - c.
    """
    return (k_part * a + c_part * a_rate - f_0) / (1.0 - k_part * alpha - c_part * alpha_rate)


# Compiled with IEEE semantics (no fast-math: no reassociation, no fused multiply-add) and
# division by zero giving inf or NaN, as in array arithmetic: the parabola's curvature can
# be 0. The extremes are numpy's: np.maximum keeps a NaN (a march that left the numbers
# shows in its statistics), np.fmax ignores one (no crossing in the step).
@numba.njit(cache=True, error_model='numpy')
def march_points(decay, start_part, ramp, poles, w, remainder, alpha, alpha_rate,
                 line, line_rate, branches, offsets, steps, k_m, c_f, damping, backlash,
                 total, kept, out):
    """
    March each point ``total`` steps; its window's statistics into ``out`` (7, n).

    Per point i (row i of the modal arrays, (n, modes)): ``decay`` e^(s dt), and
    ``start_part`` / ``ramp`` the first-order hold's parts of R at the step's start and
    end; ``w`` / ``remainder`` the state at phase 0; ``alpha`` / ``alpha_rate`` delta and
    delta' per unit R at the step's end. Per point and phase (flat, the point's samples
    from ``offsets[i]``, ``steps[i]`` of them): ``line`` / ``line_rate`` L and L', and
    ``branches`` (4, samples) the law's k and f_0 of the drive side, then the back side.
    The statistics are those of the last ``kept`` steps: the extremes of the force (the
    parabola through three samples at a local extreme where all three lie in one contact
    state, the crossing's own force where the law jumps), the steps' parts apart summed,
    whether the back side was met, and the extremes and count of the whole periods' peaks.
    """
    n, modes = w.shape
    inf = math.inf
    state = w.copy()
    for i in range(n):
        r = remainder[i]
        peak, low, apart, back = -inf, inf, 0.0, False
        period, periods_high, periods_low, completed, started = -inf, -inf, inf, 0, False
        before, middle, crossed_last = -inf, -inf, False
        old, old_rate, first = 0.0, 0.0, True
        for step in range(total):
            phase = (step + 1) % steps[i]
            at = offsets[i] + phase
            # w <- e^(s dt) w + R(t) (phi_1 - phi_2), then + R(t + dt) phi_2 once R is known.
            a, a_rate = line[at], line_rate[at]
            for k in range(modes):
                state[i, k] = decay[i, k] * state[i, k] + start_part[i, k] * r
                a += state[i, k].real
                a_rate += (poles[i, k] * state[i, k]).real
            # R on each branch F = k delta + c delta' + f_0 (the gap: F = 0); the branch
            # whose deflection falls in its own range is kept, drive side first.
            drive = _remainder(a, a_rate, alpha[i], alpha_rate[i], k_m - branches[0, at],
                               c_f - damping, branches[1, at])
            back_side = _remainder(a, a_rate, alpha[i], alpha_rate[i],
                                   k_m - branches[2, at], c_f - damping, branches[3, at])
            gap = _remainder(a, a_rate, alpha[i], alpha_rate[i], k_m, c_f, 0.0)
            if a + alpha[i] * drive > 0.0:
                r = drive
            elif a + alpha[i] * back_side < -backlash:
                r = back_side
            else:
                r = gap
            delta, rate = a + alpha[i] * r, a_rate + alpha_rate[i] * r
            for k in range(modes):
                state[i, k] += ramp[i, k] * r
            if step < total - kept:
                continue
            force = k_m * delta + c_f * rate - r
            # Where delta crossed 0 or -b in the step (the law jumps there): the crossing's
            # force by linear interpolation of delta' over the step, and the step's part
            # with delta <= 0 from the same interpolation.
            crossing = math.nan
            if first:
                part_apart = 1.0 if delta <= 0.0 else 0.0
            else:
                for edge in (0.0, -backlash):
                    if (old - edge) * (delta - edge) < 0.0:
                        part = (old - edge) / (old - delta)
                        crossing = c_f * (old_rate + part * (rate - old_rate))
                if (old <= 0.0) == (delta <= 0.0):
                    part_apart = 1.0 if delta <= 0.0 else 0.0
                else:
                    part_apart = (np.maximum(-old, 0.0) + np.maximum(-delta, 0.0)) / abs(
                        old - delta)
            crossed = math.isfinite(crossing)
            smooth = not (crossed or crossed_last)
            # The first two samples of the window have no predecessors (-inf): no extreme.
            curvature = before - 2.0 * middle + force
            shift = 0.125 * ((force - before) * (force - before)) / curvature
            is_peak = smooth and middle >= before and middle >= force and curvature < 0.0
            is_trough = smooth and middle <= before and middle <= force and curvature > 0.0
            high = np.fmax(np.fmax(force, crossing), middle - shift if is_peak else -inf)
            lowest = np.fmin(np.fmin(force, crossing), middle - shift if is_trough else inf)
            peak = np.maximum(peak, high)
            period = np.maximum(period, high)
            if phase == 0:
                # A period wholly within the window: the first end only starts one.
                if started:
                    periods_high = np.maximum(periods_high, period)
                    periods_low = np.minimum(periods_low, period)
                    completed += 1
                period = -inf
                started = True
            low = np.minimum(low, lowest)
            apart += part_apart
            back = back or delta < -backlash
            before, middle, crossed_last = middle, force, crossed
            old, old_rate, first = delta, rate, False
        # In the order of STATISTICS.
        out[0, i], out[1, i], out[2, i] = peak, low, apart
        out[3, i] = 1.0 if back else 0.0
        out[4, i], out[5, i], out[6, i] = periods_high, periods_low, completed
