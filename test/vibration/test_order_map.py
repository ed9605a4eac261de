"""Order maps and order cuts of tracked revolution blocks, against hand-made blocks."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.vibration.order_map import order_cut, order_map
from hypoid_ros.vibration.records import OrderAmplitudes
import numpy as np
import pytest

pytestmark = pytest.mark.unit

ORDERS = np.array([10.0, 20.0, 30.0])


def _block(speed, amplitude):
    amplitude = np.array(amplitude, dtype=float)
    return OrderAmplitudes(t_ns=0, speed_rpm=speed, speed_spread_rpm=1.0, torque_n_m=10.0,
                           flank='drive', orders=ORDERS, amplitude=amplitude,
                           observable=np.isfinite(amplitude))


def test_order_map_bins_by_speed_and_averages_the_observable_blocks():
    blocks = [_block(4510.0, [1.0, 2.0, 3.0]), _block(4540.0, [3.0, 4.0, np.nan]),
              _block(-4620.0, [5.0, 6.0, 7.0])]
    result = order_map(blocks, speed_step_rpm=50.0)
    np.testing.assert_allclose(result.speed_rpm, [4525.0, 4575.0, 4625.0])
    np.testing.assert_allclose(result.amplitude[0], [2.0, 3.0, 3.0])
    assert np.isnan(result.amplitude[1]).all() and (result.count[1] == 0).all()
    np.testing.assert_allclose(result.amplitude[2], [5.0, 6.0, 7.0])
    np.testing.assert_array_equal(result.count[0], [2, 2, 1])
    np.testing.assert_array_equal(result.orders, ORDERS)


def test_order_cut_is_one_order_block_by_block():
    blocks = [_block(5000.0, [1.0, 2.0, 3.0]), _block(5100.0, [1.5, np.nan, 3.5])]
    speed, amplitude = order_cut(blocks, 20)
    np.testing.assert_array_equal(speed, [5000.0, 5100.0])
    assert amplitude[0] == 2.0 and np.isnan(amplitude[1])


@pytest.mark.parametrize('call, field', [
    (lambda b: order_cut(b, 25), 'order'),
    (lambda b: order_map(b, speed_step_rpm=0.0), 'speed_step_rpm'),
    (lambda b: order_map([]), 'amplitudes')])
def test_bad_map_and_cut_requests_name_the_field(call, field):
    with pytest.raises(ConfigError) as caught:
        call([_block(5000.0, [1.0, 2.0, 3.0])])
    assert caught.value.field == field
