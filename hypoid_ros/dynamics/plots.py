"""PNG plots of the dynamics report: K_v against speed and a Campbell diagram."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import os

from hypoid_ros.common.conventions import RAD_S_TO_RPM
import numpy as np


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib import pyplot
    return pyplot


def plot_kv(path, speeds_rpm, kv, critical=(), article=None, title='', standards=None,
            band=None):
    """
    Write K_v against pinion speed to ``path`` (PNG).

    :param critical: :class:`~hypoid_ros.dynamics.modes.CriticalSpeed` items to mark, each
        with its half-power band n_c (1 +/- zeta_c) shaded.
    :param article: optional ((rpm, ...), (K_v, ...)) reference points.
    :param standards: optional {name: K_v at ``speeds_rpm``} curves of the rating standards
        (ISO 10300-1, AGMA 2003), drawn dashed.
    :param band: optional (P5, P95) of K_v at ``speeds_rpm`` over the assumed ranges
        (docs/theory.md section 14), shaded.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5))
    if band is not None:
        ax.fill_between(speeds_rpm, band[0], band[1], color='C0', alpha=0.2, lw=0,
                        label='K_v P5..P95 (assumed ranges)')
    ax.plot(speeds_rpm, kv, color='C0', label='model K_v')
    top = float(np.nanmax(kv if band is None else np.maximum(kv, band[1])))
    for item in critical:
        ax.axvline(item.speed_rpm, color='0.6', lw=0.7, ls='--')
        if item.damping_ratio is not None:
            # The half-power band of this critical from its own mode's damping (5.4).
            ax.axvspan(item.speed_rpm * (1.0 - item.damping_ratio),
                       item.speed_rpm * (1.0 + item.damping_ratio), color='C1', alpha=0.12,
                       lw=0)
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
    ax.set_title(title or 'Dynamic load factor (dashed: critical speeds, mode m, harmonic h; '
                 'shaded: their half-power bands)')
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


def plot_campbell(path, campbell, pinion_teeth, harmonics, critical=(), min_mesh_share=0.01,
                  zoom_hz=1000.0, title=''):
    """
    Write a Campbell diagram to ``path`` (PNG), theory 5.4.

    :param campbell: {flank: :class:`~hypoid_ros.dynamics.modes.SpeedModes`} over the same
        pinion speeds (rad/s); drive solid, coast dashed.
    :param harmonics: mesh orders h drawn as the lines f = h z_p n / 60.
    :param critical: :class:`~hypoid_ros.dynamics.modes.CriticalSpeed` items, the
        intersections: filled markers for modes with at least ``min_mesh_share`` of their
        strain energy in the mesh (the listed critical speeds), open for the others.
    :param zoom_hz: upper frequency of the second panel (the crowded low modes).
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(14, 6.5))
    f_top = max(float(t.frequencies_hz.max()) for t in campbell.values()) * 1.08
    for ax, top in zip(axes, (f_top, min(zoom_hz, f_top))):
        _campbell_panel(ax, campbell, pinion_teeth, harmonics, critical, min_mesh_share, top)
    axes[1].set_title('low modes (0..{:.0f} Hz)'.format(axes[1].get_ylim()[1]), fontsize=9)
    axes[0].legend(loc='upper left', fontsize=7)
    fig.suptitle(title or 'Campbell diagram: speed-dependent modes (gyroscopic coupling) and '
                 'mesh orders f = h z_p n / 60; markers: critical speeds')
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return os.fspath(path)


_CAMPBELL_STYLES = {'drive': ('C3', '-'), 'coast': ('C2', '--')}


def _campbell_panel(ax, campbell, pinion_teeth, harmonics, critical, min_mesh_share, f_top):
    speed_max = 0.0
    for flank, table in campbell.items():
        rpm = table.speeds_rad_s * RAD_S_TO_RPM
        speed_max = max(speed_max, float(rpm.max()))
        color, style = _CAMPBELL_STYLES.get(flank, ('C4', ':'))
        for r in range(table.frequencies_hz.shape[1]):
            ax.plot(rpm, table.frequencies_hz[:, r], color=color, ls=style, lw=0.9,
                    label='{} flank modes'.format(flank) if r == 0 else None)
    line = np.array([0.0, speed_max])
    for h in harmonics:
        ax.plot(line, h * pinion_teeth * line / 60.0, color='C0', lw=0.6, alpha=0.7)
        end = min(speed_max, 60.0 * f_top / (h * pinion_teeth))
        ax.annotate('{}x'.format(h), (end, h * pinion_teeth * end / 60.0), fontsize=7,
                    color='C0', ha='right', va='bottom')
    for flank in campbell:
        color = _CAMPBELL_STYLES.get(flank, ('C4', ':'))[0]
        mine = [c for c in critical if c.flank == flank and c.frequency_hz <= f_top]
        strong = [c for c in mine if c.mesh_energy_fraction >= min_mesh_share]
        weak = [c for c in mine if c.mesh_energy_fraction < min_mesh_share]
        ax.plot([c.speed_rpm for c in weak], [c.frequency_hz for c in weak], 'o', ms=3,
                mfc='none', color=color, lw=0)
        ax.plot([c.speed_rpm for c in strong], [c.frequency_hz for c in strong], 'o', ms=4.5,
                color=color, lw=0,
                label='{} critical speeds (mesh share >= {:g})'.format(flank, min_mesh_share))
    ax.set_xlim(0.0, speed_max)
    ax.set_ylim(0.0, f_top)
    ax.set_xlabel('pinion speed (rpm)')
    ax.set_ylabel('natural frequency |s| / 2 pi (Hz)')
    ax.grid(alpha=0.3)
