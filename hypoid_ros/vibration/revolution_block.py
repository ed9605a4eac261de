"""
One revolution block from its start: where it ends, what it needs, its order amplitudes.

:func:`plan_block` decides from the speed reference alone the block's end, the times of
its constant-angle samples, its speed span and so its anti-alias filter and the input
samples it needs; :func:`block_orders` turns those samples into the block's
:class:`~hypoid_ros.vibration.records.OrderAmplitudes` (docs/vibration.md sections 1-4).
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

from hypoid_ros.common.conventions import flank_of
from hypoid_ros.vibration import order_spectrum as osp
from hypoid_ros.vibration.records import order_frequency_hz, OrderAmplitudes
import numpy as np


@dataclass(frozen=True, eq=False)
class BlockPlan:
    """
    A revolution block as the speed reference defines it (times: segment seconds).

    ``times_s`` are its constant-angle sample times, ``margin`` the input samples its
    filter reaches beyond them, ``speed_lo_rpm`` / ``speed_hi_rpm`` its |speed| span.
    """

    start_s: float
    end_s: float
    times_s: np.ndarray
    speed_rpm: float
    speed_lo_rpm: float
    speed_hi_rpm: float
    torque_n_m: float
    band: osp.Band
    taps: np.ndarray
    margin: int


def plan_block(profile, t_s, torque_n_m, sign, sample_rate_hz, settings):
    """
    Plan the block that starts at ``profile.start_s``.

    ``profile`` (a RevolutionProfile or FittedProfile) must reach revolutions_per_block;
    ``torque_n_m`` are the torques at the speed sample times ``t_s`` and ``sign`` the
    speed's sign.
    """
    revolutions = settings.revolutions_per_block
    start = profile.start_s
    end = float(profile.time_at(revolutions))
    times = profile.time_at(np.arange(revolutions * settings.samples_per_revolution)
                            / settings.samples_per_revolution)
    lo, hi = profile.speed_range(end)
    band = osp.antialias_band(sample_rate_hz, lo, settings)
    taps = osp.antialias_filter(sample_rate_hz, band, settings)
    margin = osp.margin_samples(taps, settings)
    return BlockPlan(
        start_s=start, end_s=end, times_s=times,
        speed_rpm=sign * 60.0 * revolutions / (end - start), speed_lo_rpm=lo,
        speed_hi_rpm=hi,
        # The mean over equal angle steps: the torque the block's orders were made at.
        torque_n_m=float(np.interp(times, t_s, torque_n_m).mean()),
        band=band, taps=taps, margin=margin)


def block_orders(plan, samples, positions, epoch_ns, orders, settings):
    """
    Return the block's OrderAmplitudes from input ``samples`` that reach the filter's margin.

    ``positions``: fractional indices into ``samples`` of the constant-angle times. An
    order whose frequency at the block's highest speed lies above the filter's passband is
    unobservable: NaN, ``observable`` False.
    """
    values = osp.resample(samples, positions, plan.taps, settings)
    amplitude = osp.order_spectrum(values, settings)[osp.order_bins(orders, settings)]
    observable = order_frequency_hz(orders, plan.speed_hi_rpm) <= plan.band.pass_hz
    amplitude[~observable] = np.nan
    return OrderAmplitudes(
        t_ns=epoch_ns + int(round(0.5 * (plan.start_s + plan.end_s) * 1e9)),
        speed_rpm=plan.speed_rpm, speed_spread_rpm=plan.speed_hi_rpm - plan.speed_lo_rpm,
        torque_n_m=plan.torque_n_m, flank=str(flank_of(plan.speed_rpm, plan.torque_n_m)),
        orders=np.array(orders, dtype=float), amplitude=amplitude, observable=observable)
