"""
Mesh excitation: transmission-error and mesh-stiffness Fourier series (theory section 6).

Complex amplitudes follow ``x(t) = Re sum_n X_n exp(i n w_m t)``:
TE_n = c_n exp(i phi_n) (m) and, for k(t) = k_m + sum a_n cos + b_n sin,
dK_n / k_m = (a_n - i b_n) / k_m (dimensionless).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, replace

import numpy as np


@dataclass(frozen=True, eq=False)
class Excitation:
    """Harmonics n = 1..N of TE (m) and of the relative stiffness variation (theory 6.1)."""

    orders: np.ndarray
    te: np.ndarray
    stiffness: np.ndarray

    @property
    def count(self):
        """Return the number of harmonics N."""
        return len(self.orders)

    def stiffness_only(self):
        """Return the same excitation without transmission error."""
        return replace(self, te=np.zeros_like(self.te))

    def te_at(self, phase):
        """TE(phase) and dTE/dphase (m, m/rad) at mesh phase ``phase`` = w_m t (rad)."""
        return _series(self.te, self.orders, phase)

    def stiffness_at(self, phase):
        """(k(phase) - k_m) / k_m and its phase derivative (theory eq. 6.2)."""
        return _series(self.stiffness, self.orders, phase)


def _series(coefficients, orders, phase):
    phase = np.asarray(phase, dtype=float)
    rotor = np.exp(1j * np.multiply.outer(phase, orders))
    value = (rotor * coefficients).real.sum(axis=-1)
    slope = (rotor * (1j * orders * coefficients)).real.sum(axis=-1)
    return value, slope


def excitation_from_config(config):
    """Build the :class:`Excitation` of a validated config (theory 6.1, 6.3)."""
    data = config.excitation
    orders = np.arange(1, data.harmonics + 1)
    te = np.asarray(data.te_amplitude_m) * np.exp(1j * np.asarray(data.te_phase_rad))
    stiffness = (np.asarray(data.stiffness_cos_fraction)
                 - 1j * np.asarray(data.stiffness_sin_fraction))
    return Excitation(orders=orders, te=te, stiffness=stiffness)


def make_excitation(te=(), stiffness=()):
    """
    Excitation from complex amplitudes: ``te[n-1]`` in m, ``stiffness[n-1]`` = dK_n / k_m.

    The shorter list is padded with zeros; at most 10 harmonics (theory 6.1).
    """
    count = max(len(te), len(stiffness))
    if not 1 <= count <= 10:
        raise ValueError('between 1 and 10 harmonics expected, got {}'.format(count))
    te_arr = np.zeros(count, dtype=complex)
    te_arr[:len(te)] = te
    st_arr = np.zeros(count, dtype=complex)
    st_arr[:len(stiffness)] = stiffness
    return Excitation(orders=np.arange(1, count + 1), te=te_arr, stiffness=st_arr)
