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

"""
Natural modes, strain-energy fractions, labels and critical speeds (theory section 5).

The rigid-body rotation of the free-free driveline (0 Hz) is excluded from every list:
the elastic modes are computed on the M-orthogonal complement of the rigid mode.
"""

from dataclasses import dataclass
import math

import numpy as np
import scipy.linalg

_GROUP_LABELS = {
    'mesh': 'gear-pair mesh',
    'supports': 'support',
    'tilt': 'tilting',
    'shafts': 'shaft torsional',
}
# A second energy group is named in the label when it holds at least this share.
_SECOND_GROUP_SHARE = 0.25


@dataclass(frozen=True, eq=False)
class Modes:
    """
    Elastic modes of a :class:`~hypoid_ros.dynamics.model.LinearModel` (theory 5.1, 5.2).

    ``shapes[:, r]`` is mass-normalised (Phi^T M Phi = I); ``frequencies_hz`` ascending;
    ``energy[g][r]`` the strain-energy fraction of element group g in mode r (they sum to
    1 over the groups); ``labels[r]`` names the dominant group (and the body holding most
    of that energy); ``rigid_shape`` is the mass-normalised 0 Hz mode, not in ``shapes``.
    """

    frequencies_hz: np.ndarray
    omegas_rad_s: np.ndarray
    shapes: np.ndarray
    rigid_shape: np.ndarray
    energy: dict
    labels: tuple

    @property
    def count(self):
        """Return the number of elastic modes."""
        return len(self.frequencies_hz)


@dataclass(frozen=True)
class CriticalSpeed:
    """Pinion speed at which mesh harmonic ``harmonic`` excites elastic mode ``mode_index``."""

    speed_rad_s: float
    speed_rpm: float
    frequency_hz: float
    mode_index: int
    mode_label: str
    harmonic: int
    # Share of the mode's strain energy in the mesh: how strongly the mesh excites it.
    mesh_energy_fraction: float


def modes(model):
    """Undamped elastic modes of ``model`` (theory eq. 5.1, 5.2)."""
    basis = model.elastic_basis
    omega2, psi = scipy.linalg.eigh(basis.T @ model.stiffness @ basis)
    shapes = basis @ psi
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    energy = {}
    total = np.einsum('ir,ij,jr->r', shapes, model.stiffness, shapes)
    for name, matrix in model.group_stiffness.items():
        # Round-off can leave -1e-19 for a group a mode does not strain: clip at 0.
        energy[name] = np.clip(np.einsum('ir,ij,jr->r', shapes, matrix, shapes) / total,
                               0.0, None)
    labels = tuple(_label(model, shapes[:, r], {g: e[r] for g, e in energy.items()})
                   for r in range(shapes.shape[1]))
    return Modes(frequencies_hz=omega / (2.0 * math.pi), omegas_rad_s=omega, shapes=shapes,
                 rigid_shape=model.rigid_mode, energy=energy, labels=labels)


def _body_share(model, shape, group):
    """Which body holds most of this group's strain energy (for support/tilt/shafts)."""
    best, best_energy = '', -1.0
    for body in _bodies(group):
        matrix = _body_matrix(model, group, body)
        value = float(shape @ matrix @ shape)
        if value > best_energy:
            best, best_energy = body, value
    return best


def _bodies(group):
    if group == 'shafts':
        return ('input', 'output')
    return ('pinion', 'gear')


def _body_matrix(model, group, body):
    """Stiffness of ``group`` restricted to ``body``'s DOFs (shafts: one spring each)."""
    names = model.dof_names
    if group == 'shafts':
        end = 'theta_in' if body == 'input' else 'theta_out'
        keep = [names.index(end)]
    else:
        prefix = ('u_p', 'theta_p') if body == 'pinion' else ('u_g', 'theta_g')
        keep = [i for i, n in enumerate(names) if n.startswith(prefix)]
    mask = np.zeros(len(names))
    mask[keep] = 1.0
    if group == 'shafts':
        # A shaft spring couples its end inertia to a gear: pick the spring by its end.
        matrix = model.group_stiffness['shafts']
        column = matrix[:, keep[0]]
        return np.outer(column, column) / matrix[keep[0], keep[0]]
    return model.group_stiffness[group] * np.outer(mask, mask)


def _label(model, shape, fractions):
    order = sorted(fractions, key=fractions.get, reverse=True)
    first = order[0]
    label = _GROUP_LABELS[first]
    if first != 'mesh':
        label += ' ({})'.format(_body_share(model, shape, first))
    second = order[1] if len(order) > 1 else None
    if second is not None and fractions[second] >= _SECOND_GROUP_SHARE:
        label += ' + ' + _GROUP_LABELS[second]
    return label


def critical_speeds(mode_set, pinion_teeth, speed_range_rpm=(0.0, 10000.0),
                    harmonics=range(1, 11), min_mesh_energy_fraction=0.0):
    """
    Critical pinion speeds ``60 f_r / (z_p h)`` rpm inside ``speed_range_rpm`` (theory 5.3).

    :param mode_set: :class:`Modes` (rigid mode already excluded).
    :param pinion_teeth: z_p.
    :param harmonics: mesh harmonics h to consider (default 1..10).
    :param min_mesh_energy_fraction: drop modes the mesh hardly strains (0 keeps all).
    :returns: list of :class:`CriticalSpeed`, ascending in speed.
    """
    lo, hi = speed_range_rpm
    items = []
    for r, f in enumerate(mode_set.frequencies_hz):
        share = float(mode_set.energy['mesh'][r])
        if share < min_mesh_energy_fraction:
            continue
        for h in harmonics:
            rpm = 60.0 * f / (pinion_teeth * h)
            if lo <= rpm <= hi:
                items.append(CriticalSpeed(
                    speed_rad_s=rpm * math.pi / 30.0, speed_rpm=rpm, frequency_hz=float(f),
                    mode_index=r, mode_label=mode_set.labels[r], harmonic=int(h),
                    mesh_energy_fraction=share))
    return sorted(items, key=lambda item: item.speed_rpm)
