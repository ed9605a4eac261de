"""
One revolution block: anti-alias filter, resampling to shaft angle, order spectrum.

The time signal is upsampled and low-pass filtered in one polyphase FIR pass
(scipy.signal.upfirdn, a Kaiser-window design whose delay is compensated), then sampled at
constant shaft-angle increments by cubic-spline interpolation (scipy.ndimage), and the
windowed block of an integer number of revolutions is transformed (scipy.fft.rfft): order
q falls on bin q x revolutions_per_block. The filter's band follows the block's speed so
that nothing above the angle-domain Nyquist order folds (docs/vibration.md sections 2-4).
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
from functools import lru_cache
import math

from hypoid_ros.vibration.records import order_frequency_hz
import numpy as np
from scipy import fft, ndimage, signal

# Input samples kept beyond the filter's reach on either side: the cubic spline's prefilter
# (a recursive filter, pole 2 - sqrt(3)) has decayed below 1e-17 after 32 upsampled samples.
SPLINE_MARGIN = 8
# The passband ends at this share of the stopband edge (a transition of a third of it keeps
# the filter short at every speed).
PASS_TO_STOP = 2.0 / 3.0


@dataclass(frozen=True)
class Band:
    """The anti-alias filter's passband and stopband edges [Hz] for one revolution block."""

    pass_hz: float
    stop_hz: float


def antialias_band(sample_rate_hz, speed_lo_rpm, settings):
    """
    Return the filter band for a block whose slowest speed is ``speed_lo_rpm``.

    The stopband starts at the lower of the images of the trusted input band (fs - f_in,
    f_in = antialias_fraction x fs / 2) and the angle-domain Nyquist frequency at the
    slowest speed (samples_per_revolution / 2 x speed / 60); the passband ends at the
    trusted input band or at PASS_TO_STOP of the stopband edge, whichever is lower.
    """
    trusted = settings.antialias_fraction * 0.5 * sample_rate_hz
    nyquist_order_hz = order_frequency_hz(0.5 * settings.samples_per_revolution,
                                          abs(speed_lo_rpm))
    stop = min(sample_rate_hz - trusted, nyquist_order_hz)
    return Band(min(trusted, PASS_TO_STOP * stop), stop)


@lru_cache(maxsize=256)
def _filter(sample_rate_hz, pass_hz, stop_hz, upsampling, attenuation_db):
    rate = upsampling * sample_rate_hz
    numtaps, beta = signal.kaiserord(attenuation_db, (stop_hz - pass_hz) / (0.5 * rate))
    numtaps |= 1  # odd: a whole-sample delay of (numtaps - 1) / 2
    taps = signal.firwin(numtaps, 0.5 * (pass_hz + stop_hz), window=('kaiser', beta),
                         fs=rate)
    return taps * upsampling  # the gain of zero-stuffed upsampling restored


def antialias_filter(sample_rate_hz, band, settings):
    """Return the FIR taps (odd length, at upsampling x the input rate) for ``band``."""
    return _filter(float(sample_rate_hz), float(band.pass_hz), float(band.stop_hz),
                   settings.upsampling, settings.stopband_attenuation_db)


def margin_samples(taps, settings):
    """Return the input samples a block needs beyond its span on either side."""
    delay = (len(taps) - 1) // 2
    return int(math.ceil(delay / settings.upsampling)) + SPLINE_MARGIN


def resample(samples, positions, taps, settings):
    """
    Return the filtered signal at fractional sample ``positions`` of ``samples``.

    ``positions`` count input samples from ``samples[0]``; each must be at least
    margin_samples(taps) from either end.
    """
    up = settings.upsampling
    filtered = signal.upfirdn(taps, samples, up=up)
    # Output index m of the upsampled, filtered signal is input position
    # (m - delay) / up: the linear-phase delay compensated.
    index = up * np.asarray(positions, dtype=float) + (len(taps) - 1) // 2
    return ndimage.map_coordinates(filtered, index[None, :], order=3, mode='nearest')


@lru_cache(maxsize=16)
def _window(name, length):
    window = signal.get_window(name, length, fftbins=True)
    # Peak amplitude of an on-bin order: 2 |X_k| / sum(w) (the window's coherent gain).
    return window, 2.0 / window.sum()


def order_spectrum(angle_samples, settings):
    """
    Return the peak amplitude spectrum of one revolution block (bin k: order k / R).

    ``angle_samples``: revolutions_per_block x samples_per_revolution values at constant
    angle increments.
    """
    window, scale = _window(settings.window, len(angle_samples))
    return scale * np.abs(fft.rfft(window * angle_samples))


def order_bins(orders, settings):
    """Return the spectrum bin of each (integer) order."""
    return np.rint(np.asarray(orders) * settings.revolutions_per_block).astype(int)
