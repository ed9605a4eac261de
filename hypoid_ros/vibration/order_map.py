"""
Order maps and order cuts of tracked revolution blocks (docs/vibration.md section 6).

:func:`order_map` bins the blocks by |pinion speed| into an rpm x order matrix of mean
amplitudes (the colour map of a run-up or coast-down, as MATLAB's rpmordermap draws it);
:func:`order_cut` is one order's amplitude against speed, block by block.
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

from hypoid_ros.common.errors import ConfigError
import numpy as np


@dataclass(frozen=True, eq=False)
class OrderMap:
    """
    Mean order amplitudes [m/s^2] per speed bin: ``amplitude[i, j]`` at ``speed_rpm[i]``.

    ``speed_rpm`` are the bin centres (|pinion speed|), ``count[i, j]`` the blocks that
    gave a number there (NaN where none did: no block, or the order unobservable).
    """

    speed_rpm: np.ndarray
    orders: np.ndarray
    amplitude: np.ndarray
    count: np.ndarray


def _stack(amplitudes):
    if not amplitudes:
        raise ConfigError('amplitudes', '[]', 'at least one revolution block')
    orders = amplitudes[0].orders
    for item in amplitudes:
        if not np.array_equal(item.orders, orders):
            raise ConfigError('amplitudes', 'orders {}'.format(item.orders.tolist()),
                              'one set of orders in every block ({})'.format(orders.tolist()))
    speed = np.array([item.speed_rpm for item in amplitudes])
    return speed, orders, np.array([item.amplitude for item in amplitudes])


def order_map(amplitudes, speed_step_rpm=50.0):
    """Bin OrderAmplitudes by |speed| into an :class:`OrderMap` (bins ``speed_step_rpm`` wide)."""
    if not (isinstance(speed_step_rpm, (int, float)) and math.isfinite(speed_step_rpm)
            and speed_step_rpm > 0.0):
        raise ConfigError('speed_step_rpm', speed_step_rpm, 'a positive number [rpm]')
    speed, orders, values = _stack(amplitudes)
    speed = np.abs(speed)
    first = math.floor(speed.min() / speed_step_rpm)
    index = np.floor(speed / speed_step_rpm).astype(int) - first
    bins = int(index.max()) + 1
    finite = np.isfinite(values)
    count = np.zeros((bins, len(orders)), dtype=int)
    total = np.zeros((bins, len(orders)))
    np.add.at(count, index, finite.astype(int))
    np.add.at(total, index, np.where(finite, values, 0.0))
    with np.errstate(invalid='ignore', divide='ignore'):
        mean = np.where(count > 0, total / count, np.nan)
    centres = (first + np.arange(bins) + 0.5) * speed_step_rpm
    return OrderMap(centres, orders.copy(), mean, count)


def order_cut(amplitudes, order):
    """
    Return (speed_rpm, amplitude) arrays of ``order`` over the blocks, in their order.

    The speeds are as tracked (signed); an unobservable order's amplitude is NaN.
    """
    speed, orders, values = _stack(amplitudes)
    column = np.flatnonzero(np.isclose(orders, order))
    if not len(column):
        raise ConfigError('order', order, 'a tracked order ({})'.format(
            ', '.join('{:g}'.format(q) for q in orders)))
    return speed, values[:, column[0]].copy()
