"""
Synthetic recordings with known order content for the order-tracking tests.

A run-up of constant acceleration: speed n(t) = n0 + alpha t [rpm], shaft angle
theta(t) = 2 pi (n0 t / 60 + alpha t^2 / 120), and a(t) = sum A_q cos(q theta(t) + phi_q)
(or complex amplitudes that follow the frequency q n / 60, for resonances), sampled at
``rate`` and cut into stamped blocks; speed samples on their own clock.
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
from types import SimpleNamespace
from typing import Callable, Dict, List, Optional

from hypoid_ros.vibration.records import VibrationBlock
import numpy as np
import pytest

EPOCH_NS = 5_000_000_000


@dataclass
class Recording:
    """Blocks, speed samples and the truth they were made from."""

    blocks: List[VibrationBlock]
    speed_t_ns: np.ndarray
    speed_rpm: np.ndarray
    torque_n_m: np.ndarray
    n0: float
    alpha: float
    noise_sigma: float

    def speed_at(self, t_ns):
        """Return the true speed [rpm] at stamps [ns]."""
        return self.n0 + self.alpha * (np.asarray(t_ns) - EPOCH_NS) * 1e-9


def make_runup(components: Dict[float, complex], n0=4500.0, n1=9500.0, duration=4.0,
               rate=20000.0, block=200, snr_db=None, seed=0, speed_rate=1000.0,
               torque=100.0, response: Optional[Callable] = None):
    """
    Return a Recording of a run-up from n0 to n1 [rpm] in ``duration`` [s].

    ``components``: order -> complex amplitude c (a = Re(c e^{i q theta})); ``response``
    (optional): order, frequency [Hz] array -> complex factor multiplying c.
    ``snr_db``: white noise with that signal-to-noise power ratio.
    """
    alpha = (n1 - n0) / duration
    t = np.arange(int(round(duration * rate))) / rate
    revolutions = n0 * t / 60.0 + alpha * t * t / 120.0
    speed = n0 + alpha * t
    signal = np.zeros_like(t)
    for order, c in components.items():
        gain = c if response is None else c * response(order, order * speed / 60.0)
        signal += np.real(gain * np.exp(2j * np.pi * order * revolutions))
    sigma = 0.0
    if snr_db is not None:
        sigma = float(np.sqrt(np.mean(signal ** 2) / 10.0 ** (snr_db / 10.0)))
        signal = signal + np.random.default_rng(seed).normal(0.0, sigma, t.size)
    blocks = [VibrationBlock(EPOCH_NS + int(round(i * 1e9 / rate)), rate, signal[i:i + block])
              for i in range(0, t.size, block)]
    ts = np.arange(-0.05, duration + 0.3, 1.0 / speed_rate)
    return Recording(blocks, EPOCH_NS + np.round(ts * 1e9).astype(np.int64), n0 + alpha * ts,
                     np.full(ts.shape, torque), n0, alpha, sigma)


def sdof(f_n, zeta):
    """Return the receptance-form SDOF factor 2 zeta / (1 - r^2 + 2 i zeta r) of f [Hz]."""
    def response(order, f):
        r = f / f_n
        return 2.0 * zeta / (1.0 - r * r + 2j * zeta * r)
    return response


@pytest.fixture(scope='session')
def synthetic():
    """Return the helpers: make_runup, sdof, EPOCH_NS."""
    return SimpleNamespace(make_runup=make_runup, sdof=sdof, EPOCH_NS=EPOCH_NS)
