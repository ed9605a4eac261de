"""
How housing vibration is order-tracked: one frozen, validated record (docs/vibration.md).

A bad value raises ConfigError naming the field (the validation and the parameter metadata
are the monitor configuration's, hypoid_ros.monitor.config), so the node can declare these
fields as ROS parameters as it declares the monitor's.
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

from hypoid_ros.common.errors import ConfigError
from hypoid_ros.monitor.config import config_param, ValidatedConfig
import numpy as np

# Windows whose coherent gain corrects an on-bin order exactly (scipy.signal.get_window names).
WINDOWS = ('hann', 'boxcar', 'flattop', 'blackmanharris', 'hamming')


@dataclass(frozen=True)
class TrackingSettings(ValidatedConfig):
    """Order tracking of a housing accelerometer against the pinion speed. Speeds in rpm."""

    pinion_teeth: int = config_param(
        10, 'Pinion teeth: the mesh order', low=1, high=1000)
    mesh_harmonics: int = config_param(
        3, 'Mesh harmonics tracked (orders pinion_teeth x 1 .. x this)', low=1, high=50)
    sidebands: int = config_param(
        2, 'Pinion shaft orders tracked either side of each mesh harmonic', low=0, high=50)
    revolutions_per_block: int = config_param(
        10, 'Pinion revolutions per order spectrum (order resolution 1 / this)', low=1,
        high=1000)
    samples_per_revolution: int = config_param(
        256, 'Samples per pinion revolution after resampling (angle-domain Nyquist: half '
        'this, in orders)', low=8, high=8192)
    window: str = config_param(
        'hann', 'Window of each order spectrum (amplitude-corrected by its coherent gain)',
        choices=WINDOWS)
    antialias_fraction: float = config_param(
        0.8, "Share of the input's Nyquist frequency trusted (the sensor's own anti-alias "
        'filter rolls off above); orders above it are unobservable', low=0.1, high=0.95)
    stopband_attenuation_db: float = config_param(
        80.0, 'Stopband attenuation of the anti-alias filter [dB] (its passband ripple is '
        'the same figure)', low=20.0, high=150.0)
    upsampling: int = config_param(
        4, 'Time-domain upsampling before the cubic-spline resampling to shaft angle',
        low=1, high=32)
    min_speed_rpm: float = config_param(
        500.0, 'Below this |pinion speed| [rpm] the orders are not tracked', low=1.0,
        high=1e5)
    max_gap_s: float = config_param(
        0.0, "Largest deviation [s] of a block's stamp from the previous block's end taken "
        'as clock jitter (0: half a sample interval, the most that never bridges a missing '
        'sample); a larger one is a gap (the revolution block in progress is discarded)',
        low=0.0, high=1.0)
    speed_fit_degree: int = config_param(
        1, 'Degree of the polynomial in time fitted to the speed samples of each revolution '
        'block and integrated to shaft angle (0: the samples linearly interpolated); it '
        'keeps random speed errors (tacho jitter) from walking the angle away', low=0,
        high=3)
    max_speed_interval_s: float = config_param(
        0.05, 'Longest interval [s] between speed samples inside a revolution block; a '
        'longer one is a stale speed reference', low=1e-4, high=10.0)
    reorder_window_s: float = config_param(
        0.1, 'How long [s] behind the newest stamp of either input the tracker waits for '
        'samples delivered out of order (the latency it adds)', low=0.0, high=60.0)
    speed_timeout_s: float = config_param(
        0.5, 'Without a speed reference for this long [s] behind the vibration (or the '
        'reverse), the older input is given up', low=0.01, high=600.0)

    def _check_relations(self) -> None:
        if self.speed_timeout_s <= self.reorder_window_s:
            raise ConfigError('speed_timeout_s', self.speed_timeout_s,
                              f'more than reorder_window_s ({self.reorder_window_s})')
        if 4 * self.top_order > self.samples_per_revolution:
            raise ConfigError('samples_per_revolution', self.samples_per_revolution,
                              f'at least 4 x the highest tracked order {self.top_order} '
                              '(the anti-alias passband ends at a third of it)')

    @property
    def top_order(self) -> int:
        """Return the highest tracked order (the top mesh harmonic's upper sideband)."""
        return self.pinion_teeth * self.mesh_harmonics + self.sidebands

    @property
    def orders(self) -> np.ndarray:
        """Return the tracked pinion orders, ascending: mesh harmonics and their sidebands."""
        mesh = self.pinion_teeth * np.arange(1, self.mesh_harmonics + 1)
        offsets = np.arange(-self.sidebands, self.sidebands + 1)
        orders = np.unique((mesh[:, None] + offsets[None, :]).ravel())
        return orders[orders > 0].astype(float)

    @property
    def order_resolution(self) -> float:
        """Return the order spacing of the spectrum bins, 1 / revolutions_per_block."""
        return 1.0 / self.revolutions_per_block
