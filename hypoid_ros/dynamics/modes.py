"""
Natural modes, strain-energy fractions, labels and critical speeds (theory section 5).

The rigid-body rotation of the free-free driveline (0 Hz) is excluded from every list:
the elastic modes are computed on the M-orthogonal complement of the rigid mode. With
gyroscopic terms the modes depend on the pinion speed (theory 5.4): the Campbell diagram
and the critical speeds at its intersections with the mesh orders.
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

from hypoid_ros.common.conventions import FLANK_DRIVE, RPM_TO_RAD_S
from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics.critical_speed import CriticalSpeed  # noqa: F401 (re-export)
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
        # Real shapes: phi^T K phi; complex (gyroscopic) shapes: the time-averaged energy.
        value = float(np.real(np.conj(shape) @ matrix @ shape))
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
                    speed_rad_s=rpm * RPM_TO_RAD_S, frequency_hz=float(f),
                    mode_index=r, mode_label=mode_set.labels[r], harmonic=int(h),
                    flank=FLANK_DRIVE, mesh_energy_fraction=share))
    return sorted(items, key=lambda item: item.speed_rpm)


@dataclass(frozen=True, eq=False)
class SpeedModes:
    """
    Speed-dependent elastic modes (theory 5.4): one row per pinion speed.

    ``frequencies_hz[i, r]`` = |s_r| / 2 pi of the r-th pole pair at ``speeds_rad_s[i]``,
    ascending in r (sorted branches are continuous in speed); ``damping_ratios`` =
    -Re(s_r)/|s_r|; ``mesh_energy`` the share of the mode's time-averaged strain energy
    in the mesh; ``shapes[i, :, r]`` the complex displacement shape over the kept DOFs.
    """

    speeds_rad_s: np.ndarray
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    mesh_energy: np.ndarray
    shapes: np.ndarray


def pole_pairs(poles, count):
    """
    Return the indices of the ``count`` poles of largest imaginary part, ascending in |s|.

    For an underdamped system these are the upper half-plane member of each conjugate pair.
    """
    upper = np.argsort(-poles.imag, axis=-1)[..., :count]
    magnitude = np.take_along_axis(np.abs(poles), upper, axis=-1)
    return np.take_along_axis(upper, np.argsort(magnitude, axis=-1), axis=-1)


def speed_dependent_modes(model, speeds_rad_s):
    """
    Modes of ``M q'' + (C + G(Omega)) q' + K q = 0`` at each pinion speed (theory 5.4).

    The complex, non-symmetric first-order eigenproblem of the elastic subsystem
    (:func:`~hypoid_ros.dynamics.model.elastic_state_system`), batched over speeds.
    """
    speeds = np.atleast_1d(np.asarray(speeds_rad_s, dtype=float))
    state, _, n = mdl.elastic_state_system(model, np.abs(speeds))
    poles, vectors = np.linalg.eig(state)
    pick = pole_pairs(poles, n)
    poles = np.take_along_axis(poles, pick, axis=-1)
    elastic = np.take_along_axis(vectors[:, :n, :], pick[:, None, :], axis=-1)
    shapes = np.einsum('qr,srk->sqk', model.elastic_basis, elastic)
    total = _energy(shapes, model.stiffness)
    mesh = np.clip(_energy(shapes, model.group_stiffness['mesh']) / total, 0.0, None)
    magnitude = np.abs(poles)
    return SpeedModes(speeds_rad_s=speeds, frequencies_hz=magnitude / (2.0 * math.pi),
                      damping_ratios=-poles.real / magnitude, mesh_energy=mesh,
                      shapes=shapes)


def _energy(shapes, matrix):
    return np.einsum('sqk,qp,spk->sk', np.conj(shapes), matrix, shapes).real


def campbell_critical_speeds(model, pinion_teeth, speed_range_rpm=(0.0, 10000.0),
                             harmonics=range(1, 11), min_mesh_energy_fraction=0.0,
                             samples=129, tolerance=1e-11):
    """
    Critical speeds at the Campbell intersections f_r(Omega) = h z_p Omega / 2 pi (5.4).

    For each speed-dependent mode branch r and mesh order h the intersection is bracketed
    on ``samples`` speeds over the range and refined on the sorted branch by the Illinois
    (modified regula falsi) method, all brackets at once, to ``tolerance`` relative in
    speed. Each critical speed carries its flank (the model's) and the mode's damping
    ratio and mesh energy share at that speed; modes with less than
    ``min_mesh_energy_fraction`` of their strain energy in the mesh there are dropped.
    """
    lo, hi = (v * RPM_TO_RAD_S for v in speed_range_rpm)
    grid = np.linspace(0.0, hi, samples)
    frequencies = speed_dependent_modes(model, grid).frequencies_hz
    brackets = []
    for h in harmonics:
        rate = int(h) * pinion_teeth / (2.0 * math.pi)
        gap = frequencies - rate * grid[:, None]
        for i, r in zip(*np.nonzero((gap[:-1] > 0.0) & (gap[1:] <= 0.0))):
            brackets.append((r, int(h), rate, grid[i], grid[i + 1], gap[i, r], gap[i + 1, r]))
    if not brackets:
        return []
    branch, order, rate, a, b, f_a, f_b = (np.array(v) for v in zip(*brackets))
    rows = np.arange(len(branch))
    side = np.zeros(len(branch))
    for _ in range(100):
        c = b - f_b * (b - a) / (f_b - f_a)
        f_c = speed_dependent_modes(model, c).frequencies_hz[rows, branch] - rate * c
        # Keep the root bracketed; halve the stale end's value when one end is retained
        # twice in a row (Illinois), which restores superlinear convergence.
        same = np.sign(f_c) == np.sign(f_b)
        a, f_a = np.where(same, a, b), np.where(same, f_a, f_b)
        f_a = np.where(same & (side > 0), 0.5 * f_a, f_a)
        side = np.where(same, side + 1, 0)
        b, f_b = c, f_c
        if np.all((np.abs(b - a) <= tolerance * np.abs(b)) | (f_b == 0.0)):
            break
    items = []
    for speed, r, h in zip(b, branch, order):
        if not lo <= speed <= hi:
            continue
        item = _critical_at(model, float(speed), int(r), int(h))
        if item.mesh_energy_fraction >= min_mesh_energy_fraction:
            items.append(item)
    return sorted(items, key=lambda item: item.speed_rpm)


def _critical_at(model, speed, r, harmonic):
    at = speed_dependent_modes(model, [speed])
    shape = at.shapes[0, :, r]
    total = float(np.real(np.conj(shape) @ model.stiffness @ shape))
    fractions = {g: max(0.0, float(np.real(np.conj(shape) @ k @ shape)) / total)
                 for g, k in model.group_stiffness.items()}
    return CriticalSpeed(
        speed_rad_s=float(speed),
        frequency_hz=float(at.frequencies_hz[0, r]), mode_index=int(r),
        mode_label=_label(model, shape, fractions), harmonic=int(harmonic),
        mesh_energy_fraction=float(at.mesh_energy[0, r]), flank=model.flank,
        damping_ratio=float(at.damping_ratios[0, r]))
