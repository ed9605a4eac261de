"""Plots of the durability report: LDD heat map, damage by band, damage over time."""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from hypoid_ros.durability.accumulator import FLANK_NAMES, NO_BAND
from hypoid_ros.durability.damage import MODE_NAMES
import numpy as np


def _pyplot():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def ldd_heat_map(path, acc):
    """Pinion revolutions per speed x torque bin, drive and coast side by side (log colour)."""
    plt = _pyplot()
    from matplotlib.colors import LogNorm
    cfg = acc.config
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    revs = acc.ldd_revolutions
    positive = revs[revs > 0]
    norm = LogNorm(vmin=positive.min(), vmax=positive.max()) if positive.size else None
    for f, ax in enumerate(axes):
        data = np.ma.masked_less_equal(revs[f].T, 0.0)
        mesh = ax.pcolormesh(cfg.speed_edges_rpm, cfg.torque_edges_n_m, data, norm=norm,
                             cmap='viridis')
        ax.set_title(f'{FLANK_NAMES[f]} flank')
        ax.set_xlabel('pinion speed [rpm]')
    axes[0].set_ylabel('|pinion torque| [N*m]')
    fig.colorbar(mesh, ax=axes, label='pinion revolutions')
    fig.savefig(path, dpi=110)
    plt.close(fig)


def damage_by_band(path, acc, band_names):
    """Bar chart: damage per critical band and mode, dynamic and K_v = 1."""
    plt = _pyplot()
    bands = sorted(acc.band_damage_dynamic)
    labels = ['none' if b == NO_BAND else band_names[b] for b in bands]
    fig, ax = plt.subplots(figsize=(11, 4.5))
    width = 0.8 / len(MODE_NAMES)
    x = np.arange(len(bands))
    for m, mode in enumerate(MODE_NAMES):
        dyn = [acc.band_damage_dynamic[b][m] for b in bands]
        static = [acc.band_damage_static[b][m] for b in bands]
        ax.bar(x + m * width, dyn, width, label=f'{mode} (dynamic)')
        ax.bar(x + m * width, static, width, fill=False, edgecolor='k', lw=0.6)
    ax.set_yscale('log')
    ax.set_xticks(x + 0.4 - width / 2)
    ax.set_xticklabels(labels, rotation=20, ha='right', fontsize=8)
    ax.set_ylabel('Miner damage (outline: K_v = 1)')
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def damage_over_time(path, iv):
    """
    Cumulative damage per mode over time as a fraction of the dynamic total (linear).

    Solid: with the dynamic force; dashed: K_v = 1, on the same scale, so the gap at the
    end is the share the dynamics add. Absolute values are in the damage table.
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(11, 4.5))
    if iv is not None and iv.end_time_s.size:
        t = iv.end_time_s - iv.end_time_s[0]
        for m, mode in enumerate(MODE_NAMES):
            dyn = np.cumsum(iv.damage_dynamic[:, m])
            total = dyn[-1] if dyn[-1] > 0.0 else 1.0
            line, = ax.plot(t, dyn / total, lw=1.0, label=f'{mode} (total {dyn[-1]:.3g})')
            ax.plot(t, np.cumsum(iv.damage_static[:, m]) / total, lw=1.0, ls='--',
                    color=line.get_color())
    ax.set_xlabel('time [s]')
    ax.set_ylabel('damage / dynamic total (dashed: K_v = 1)')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_all(base, acc, iv, band_names):
    """Write the three plots next to ``base``; return their paths."""
    paths = [base + '_ldd.png', base + '_damage_bands.png', base + '_damage_time.png']
    ldd_heat_map(paths[0], acc)
    damage_by_band(paths[1], acc, band_names)
    damage_over_time(paths[2], iv)
    return paths
