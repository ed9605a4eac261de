"""
Assembler of the linear(ised) hypoid pair model M, K_bar, C and mesh vector h.

Coordinates (docs/theory.md section 4.1), global frame of :mod:`geometry`:
``q = [theta_in, u_p(x, y, z), theta_p(x, y, z), u_g(x, y, z), theta_g(x, y, z),
theta_out]``; the pinion spin is theta_p,x and the gear spin theta_g,z. ``10dof`` keeps
the translations and spins, ``2dof`` only the two spins (mesh alone, for validation).
The gyroscopic matrix of the spinning bodies (theory 4.8) is stored per unit pinion speed:
the equations at pinion speed Omega are ``M q'' + (C + Omega G_1) q' + K_bar q = f``.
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

from hypoid_ros.dynamics import geometry as geo
import numpy as np
import scipy.linalg

DOF_NAMES = ('theta_in', 'u_p_x', 'u_p_y', 'u_p_z', 'theta_p_x', 'theta_p_y', 'theta_p_z',
             'u_g_x', 'u_g_y', 'u_g_z', 'theta_g_x', 'theta_g_y', 'theta_g_z', 'theta_out')
_KEEP = {
    '14dof': tuple(range(14)),
    '10dof': (0, 1, 2, 3, 4, 7, 8, 9, 12, 13),
    '2dof': (4, 12),
}
GROUPS = ('mesh', 'supports', 'tilt', 'shafts')
_U_P, _TH_P, _U_G, _TH_G = slice(1, 4), slice(4, 7), slice(7, 10), slice(10, 13)
_IN, _SPIN_P, _SPIN_G, _OUT = 0, 4, 12, 13


@dataclass(frozen=True, eq=False)
class LinearModel:
    """
    The linear time-invariant model about the static state (docs/theory.md section 4).

    Matrices are SI (kg, kg m^2, N/m, N s/m, mixed for rotations) over the kept DOFs
    ``dof_names``. ``h`` maps q to the mesh deflection along ``geometry.n``.
    ``group_stiffness[g]`` is the stiffness contributed by element group ``g`` (they sum
    to ``stiffness``); ``mesh_force_damping`` is the dashpot in the mesh force law
    (c_m with element damping, 0 with modal damping, theory 4.6). ``rigid_mode`` is the
    mass-normalised zero-frequency driveline rotation and ``elastic_basis`` an
    M-orthonormal basis of its M-orthogonal complement (theory 4.7).
    """

    dof_model: str
    damping_model: str
    flank: str
    dof_names: tuple
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    # Gyroscopic matrix per rad/s of pinion speed (skew-symmetric, N m s^2/rad per rad/s
    # on the tilts; zero without tilt DOFs), theory eq. 4.11.
    gyroscopic_per_speed: np.ndarray
    h: np.ndarray
    group_stiffness: dict
    mesh_stiffness: float
    mesh_damping: float
    mesh_force_damping: float
    equivalent_mesh_mass: float
    damping_ratio: float
    rigid_mode: np.ndarray
    elastic_basis: np.ndarray
    # Bearing forces: rows of the member frames applied to the kept translations, as
    # (2 members, 3 directions t/r/a, n_dof) maps, with the support k and c per direction.
    bearing_map: np.ndarray
    bearing_stiffness: np.ndarray
    bearing_damping: np.ndarray
    geometry: geo.MeshGeometry
    config: object

    @property
    def n_dof(self):
        """Return the number of kept degrees of freedom."""
        return len(self.dof_names)

    def index(self, name):
        """Position of DOF ``name`` (see :data:`DOF_NAMES`) in the kept vector."""
        return self.dof_names.index(name)

    @property
    def has_gyroscopics(self):
        """Whether the response depends on speed through G (tilt DOFs kept)."""
        return bool(np.any(self.gyroscopic_per_speed))

    def gyroscopic(self, speed_rad_s):
        """Gyroscopic matrix G(Omega) at pinion speed ``speed_rad_s`` (theory eq. 4.11)."""
        return float(speed_rad_s) * self.gyroscopic_per_speed


def _inertia_tensor(polar, transverse, axis):
    outer = np.outer(axis, axis)
    return polar * outer + transverse * (np.eye(3) - outer)


def _dof_vector(pairs):
    vector = np.zeros(14)
    for where, values in pairs:
        vector[where] = values
    return vector


def _elements(config, geometry, dof_model):
    """Yield (group, body, stiffness, damping-mass, dof vector) for every spring."""
    p, g = config.pinion, config.gear
    bodies = (('pinion', p, geometry.frame_pinion, _U_P, _TH_P),
              ('gear', g, geometry.frame_gear, _U_G, _TH_G))
    h = _dof_vector([(_U_P, geometry.n), (_TH_P, geometry.lambda_pinion),
                     (_U_G, -geometry.n), (_TH_G, -geometry.lambda_gear)])
    # The mesh's effective mass depends on the kept DOFs: set by the caller.
    yield 'mesh', 'mesh', config.mesh_stiffness_n_per_m, None, h
    if dof_model == '2dof':
        return
    for body, data, frame, u, th in bodies:
        for direction, k in zip(frame, data.support_stiffness_n_per_m):
            yield 'supports', body, k, data.mass_kg, _dof_vector([(u, direction)])
        if dof_model == '14dof':
            # Tilt about the tangential axis loads the bearings radially and vice versa;
            # two bearings a span L apart sharing k: k_tilt = k L^2 / 4 (theory eq. 4.4).
            k_t, k_r = data.support_stiffness_n_per_m[:2]
            span2 = data.bearing_span_m ** 2 / 4.0
            yield ('tilt', body, k_r * span2, data.transverse_inertia_kg_m2,
                   _dof_vector([(th, frame[0])]))
            yield ('tilt', body, k_t * span2, data.transverse_inertia_kg_m2,
                   _dof_vector([(th, frame[1])]))
    i_in, i_out = config.input_inertia_kg_m2, config.output_inertia_kg_m2
    i_p, i_g = p.polar_inertia_kg_m2, g.polar_inertia_kg_m2
    yield ('shafts', 'input', p.shaft_torsional_stiffness_n_m_per_rad,
           i_in * i_p / (i_in + i_p), _dof_vector([(_IN, 1.0), (_SPIN_P, -1.0)]))
    yield ('shafts', 'output', g.shaft_torsional_stiffness_n_m_per_rad,
           i_g * i_out / (i_g + i_out), _dof_vector([(_SPIN_G, 1.0), (_OUT, -1.0)]))


def _mass_matrix(config, geometry):
    p, g = config.pinion, config.gear
    mass = np.zeros((14, 14))
    mass[_IN, _IN] = config.input_inertia_kg_m2
    mass[_OUT, _OUT] = config.output_inertia_kg_m2
    mass[_U_P, _U_P] = p.mass_kg * np.eye(3)
    mass[_U_G, _U_G] = g.mass_kg * np.eye(3)
    mass[_TH_P, _TH_P] = _inertia_tensor(p.polar_inertia_kg_m2, p.transverse_inertia_kg_m2,
                                         geometry.frame_pinion[2])
    mass[_TH_G, _TH_G] = _inertia_tensor(g.polar_inertia_kg_m2, g.transverse_inertia_kg_m2,
                                         geometry.frame_gear[2])
    return mass


def cross_matrix(axis):
    """[a]x, the matrix of v -> a x v."""
    x, y, z = axis
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def body_gyroscopic(polar_inertia, axis, spin_rate):
    """
    Gyroscopic matrix of one body on its rotation vector theta (theory eq. 4.11).

    A body of polar inertia ``polar_inertia`` (kg m^2) spinning at ``spin_rate`` (rad/s)
    about the unit ``axis`` has angular momentum I_p Omega (a + theta x a) + J theta';
    its rate of change adds ``-I_p Omega [a]x theta'`` to the moment balance, so the
    equations carry ``G theta'`` with this skew-symmetric G. It has no spin component
    (G a = 0, a^T G = 0).
    """
    return -polar_inertia * spin_rate * cross_matrix(axis)


def _gyroscopic_per_speed(config, geometry):
    """G_1 over the 14 DOFs: pinion at Omega, gear at Omega z_p / z_g (theory 4.8)."""
    p, g = config.pinion, config.gear
    matrix = np.zeros((14, 14))
    matrix[_TH_P, _TH_P] = body_gyroscopic(p.polar_inertia_kg_m2, geometry.frame_pinion[2],
                                           1.0)
    matrix[_TH_G, _TH_G] = body_gyroscopic(g.polar_inertia_kg_m2, geometry.frame_gear[2],
                                           p.teeth / g.teeth)
    return matrix


def build_model(config, flank=geo.FLANK_DRIVE, dof_model=None, damping_model=None):
    """
    Assemble M, K_bar, C, h for the loaded ``flank`` (docs/theory.md section 4).

    :param config: a validated :class:`~hypoid_ros.dynamics.config.GearPairConfig`, with
        the ratio-identity choice already applied (:func:`geometry.resolve_ratio_identity`).
    :param flank: 'drive' or 'coast' (the line of action, hence h, depends on it).
    :param dof_model: '14dof', '10dof' or '2dof'; default from the config.
    :param damping_model: 'element' or 'modal'; default from the config.
    """
    dof_model = dof_model or config.dof_model
    damping_model = damping_model or config.damping_model
    if dof_model not in _KEEP:
        raise ValueError('dof_model must be one of {}, got {!r}'.format(
            tuple(_KEEP), dof_model))
    if damping_model not in ('element', 'modal'):
        raise ValueError("damping_model must be 'element' or 'modal', got {!r}".format(
            damping_model))
    geometry = geo.mesh_geometry(config, flank)
    keep = list(_KEEP[dof_model])
    zeta = config.damping_ratio
    groups = {name: np.zeros((14, 14)) for name in GROUPS}
    element_damping = np.zeros((14, 14))
    mesh_damping = 0.0
    m_e = None
    h = None
    sub = np.ix_(keep, keep)
    mass = _mass_matrix(config, geometry)[sub]
    for group, _, k, m_eff, vector in _elements(config, geometry, dof_model):
        if group == 'mesh':
            # The mass the mesh spring sees along the line of action in this model
            # (theory eq. 4.9): 1 / (h^T M^-1 h) over the kept DOFs.
            h = vector
            m_eff = 1.0 / float(h[keep] @ np.linalg.solve(mass, h[keep]))
            m_e = m_eff
        c = 2.0 * zeta * math.sqrt(k * m_eff)
        groups[group] += k * np.outer(vector, vector)
        element_damping += c * np.outer(vector, vector)
        if group == 'mesh':
            mesh_damping = c
    groups = {name: matrix[sub] for name, matrix in groups.items()}
    stiffness = sum(groups.values())
    h = h[keep]
    rigid = _rigid_mode(geometry, keep, mass)
    basis = _elastic_basis(rigid, mass)
    if damping_model == 'element':
        damping = element_damping[sub]
        force_damping = mesh_damping
    else:
        damping = modal_damping_matrix(mass, stiffness, basis, zeta)
        force_damping = 0.0
    bearing_map, k_b, c_b = _bearings(config, geometry, keep, zeta, dof_model)
    return LinearModel(
        dof_model=dof_model, damping_model=damping_model, flank=flank,
        dof_names=tuple(DOF_NAMES[i] for i in keep), mass=mass, stiffness=stiffness,
        damping=damping, gyroscopic_per_speed=_gyroscopic_per_speed(config, geometry)[sub],
        h=h, group_stiffness=groups,
        mesh_stiffness=config.mesh_stiffness_n_per_m, mesh_damping=mesh_damping,
        mesh_force_damping=force_damping, equivalent_mesh_mass=m_e, damping_ratio=zeta,
        rigid_mode=rigid, elastic_basis=basis, bearing_map=bearing_map,
        bearing_stiffness=k_b, bearing_damping=c_b, geometry=geometry, config=config)


def _rigid_mode(geometry, keep, mass):
    """Zero-frequency rotation of the free-free driveline (theory 4.7), mass-normalised."""
    ratio = geometry.pinion_spin_radius_m / geometry.gear_spin_radius_m
    full = _dof_vector([(_IN, 1.0), (_SPIN_P, 1.0), (_SPIN_G, ratio), (_OUT, ratio)])
    mode = full[keep]
    return mode / math.sqrt(mode @ mass @ mode)


def _elastic_basis(rigid, mass):
    """M-orthonormal basis of {v : rigid^T M v = 0} (theory 4.7)."""
    null = scipy.linalg.null_space((mass @ rigid)[None, :])
    reduced = null.T @ mass @ null
    factor = np.linalg.cholesky(reduced)
    return null @ np.linalg.inv(factor).T


def modal_damping_matrix(mass, stiffness, basis, zeta):
    """C = M Phi diag(2 zeta w_r) Phi^T M over the elastic modes (theory eq. 4.8)."""
    omega2, psi = scipy.linalg.eigh(basis.T @ stiffness @ basis)
    phi = basis @ psi
    omega = np.sqrt(np.clip(omega2, 0.0, None))
    m_phi = mass @ phi
    return (m_phi * (2.0 * zeta * omega)) @ m_phi.T


def _bearings(config, geometry, keep, zeta, dof_model):
    """Map q to bearing deflections along each member's (t, r, a) directions."""
    full = np.zeros((2, 3, 14))
    k = np.zeros((2, 3))
    c = np.zeros((2, 3))
    if dof_model != '2dof':
        members = ((config.pinion, geometry.frame_pinion, _U_P),
                   (config.gear, geometry.frame_gear, _U_G))
        for i, (data, frame, u) in enumerate(members):
            full[i, :, u] = frame
            k[i] = data.support_stiffness_n_per_m
            c[i] = [2.0 * zeta * math.sqrt(s * data.mass_kg) for s in k[i]]
    return full[:, :, keep], k, c


def static_solution(model, torque_n_m):
    """
    Solve for the static deflection under pinion torque ``torque_n_m`` (N m).

    The torque is reacted at the output: the free-free driveline is closed by holding
    the output DOF (theory 4.7, eq. 4.10); in the ``2dof`` model the gear spin is held.
    Returns q_bar over the kept DOFs; the mesh deflection is ``h @ q_bar`` (m) and the
    static mesh force ``k_m h @ q_bar`` (N).
    """
    names = model.dof_names
    drive = names.index('theta_in') if 'theta_in' in names else names.index('theta_p_x')
    held = names.index('theta_out') if 'theta_out' in names else names.index('theta_g_z')
    free = [i for i in range(model.n_dof) if i != held]
    force = np.zeros(model.n_dof)
    force[drive] = torque_n_m
    q = np.zeros(model.n_dof)
    q[free] = np.linalg.solve(model.stiffness[np.ix_(free, free)], force[free])
    return q


def elastic_state_system(model, speeds_rad_s=None):
    """
    First-order form of the elastic equations in the M-orthonormal elastic basis (7.3).

    Returns ``(A, b, n)``: state matrix ``A = [[0, I], [-K_r, -(C_r + G_r(Omega))]]`` of
    the state ``[x, x']`` with ``q = basis x``, the mesh direction ``b = basis^T h`` and the
    number of elastic coordinates ``n``. Without ``speeds_rad_s`` A is the stationary
    (Omega = 0) matrix; with an array of pinion speeds A has a leading speed axis
    (theory 4.8: the gyroscopic matrix does not couple the rigid mode, so the reduction
    stays exact). The time integration of :mod:`timedomain` assembles its equations on
    its own, so an error here does not pass both.
    """
    basis = model.elastic_basis
    k_r = basis.T @ model.stiffness @ basis
    c_r = basis.T @ model.damping @ basis
    n = k_r.shape[0]
    if speeds_rad_s is None:
        damping = c_r
    else:
        g_r = basis.T @ model.gyroscopic_per_speed @ basis
        speeds = np.asarray(speeds_rad_s, dtype=float)
        damping = c_r + speeds[..., None, None] * g_r
    state = np.zeros(damping.shape[:-2] + (2 * n, 2 * n))
    state[..., :n, n:] = np.eye(n)
    state[..., n:, :n] = -k_r
    state[..., n:, n:] = -damping
    return state, basis.T @ model.h, n
