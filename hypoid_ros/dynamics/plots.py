# Copyright 2026 The hypoid_ros Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""PNG plots of the dynamics report: K_v against speed and a Campbell diagram."""

import os

import numpy as np


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    return pyplot


def plot_kv(path, speeds_rpm, kv, critical=(), article=None, title='', standards=None):
    """
    Write K_v against pinion speed to ``path`` (PNG).

    :param critical: :class:`~hypoid_ros.dynamics.modes.CriticalSpeed` items to mark.
    :param article: optional ((rpm, ...), (K_v, ...)) reference points.
    :param standards: optional {name: K_v at ``speeds_rpm``} curves of the rating standards
        (ISO 10300-1, AGMA 2003), drawn dashed.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.plot(speeds_rpm, kv, color='C0', label='model K_v')
    top = float(np.nanmax(kv))
    for item in critical:
        ax.axvline(item.speed_rpm, color='0.6', lw=0.7, ls='--')
        ax.annotate('m{} h{}'.format(item.mode_index + 1, item.harmonic),
                    (item.speed_rpm, top), rotation=90, fontsize=7, va='top', ha='right',
                    color='0.4')
    for i, (name, curve) in enumerate((standards or {}).items()):
        ax.plot(speeds_rpm, curve, ls='--', lw=1.2, color='C{}'.format(i + 4), label=name)
    if article is not None:
        ax.plot(article[0], article[1], 'o', color='C3', label='article table')
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('dynamic load factor K_v')
    ax.set_xlim(0.0, float(np.max(speeds_rpm)))
    ax.grid(alpha=0.3)
    ax.legend(loc='upper left')
    ax.set_title(title or 'Dynamic load factor (dashed: critical speeds, mode m, harmonic h)')
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


def plot_campbell(path, frequencies_hz, labels, pinion_teeth, harmonics, speed_max_rpm):
    """Write a Campbell diagram (natural frequencies and mesh-harmonic lines) to ``path``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 6))
    rpm = np.array([0.0, speed_max_rpm])
    f_top = max(float(np.max(frequencies_hz)) * 1.1,
                pinion_teeth * speed_max_rpm / 60.0)
    for h in harmonics:
        ax.plot(rpm, h * pinion_teeth * rpm / 60.0, color='C0', lw=0.8)
        end = min(speed_max_rpm, 60.0 * f_top / (h * pinion_teeth))
        ax.annotate('{}x'.format(h), (end, h * pinion_teeth * end / 60.0), fontsize=7,
                    color='C0')
    for r, (f, label) in enumerate(zip(frequencies_hz, labels)):
        ax.axhline(f, color='C3', lw=0.7)
        ax.annotate('m{} {:.0f} Hz {}'.format(r + 1, f, label), (speed_max_rpm, f),
                    fontsize=6, ha='right', va='bottom', color='C3')
        crossings = [60.0 * f / (h * pinion_teeth) for h in harmonics]
        crossings = [c for c in crossings if c <= speed_max_rpm]
        ax.plot(crossings, [f] * len(crossings), 'k.', ms=3)
    ax.set_xlim(0.0, speed_max_rpm)
    ax.set_ylim(0.0, f_top)
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('frequency (Hz)')
    ax.set_title('Campbell diagram: mesh harmonics h z_p n / 60 against natural frequencies')
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)
