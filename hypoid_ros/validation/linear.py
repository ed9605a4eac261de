"""
The validation cases of the dynamics core (docs/theory.md section 9), one function each.

Each function computes one check from the library and returns a :class:`CaseResult`: the
measured error, the tolerance it is held to and whether it passed. The test suite asserts
``passed`` (and the details); the validation report prints the same results, so both speak
of the same numbers. Cases that run over several model variants take the variant as
arguments; the tuples below list the variants that the tests and the report cover.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import dataclasses
from dataclasses import dataclass
import functools
import inspect
import math
import warnings

from hypoid_ros.common.conventions import RPM_TO_RAD_S as RPM  # rad/s per rpm
from hypoid_ros.dynamics import analysis as ana
from hypoid_ros.dynamics import config as cfg
from hypoid_ros.dynamics import excitation as exc
from hypoid_ros.dynamics import geometry as geo
from hypoid_ros.dynamics import model as mdl
from hypoid_ros.dynamics import modes as mds
from hypoid_ros.dynamics import response as rsp
from hypoid_ros.dynamics import timedomain as td
import numpy as np

# Pinion torque of the static-load, time-domain and stiffness-variation cases (N m).
TORQUE = 100.0
# The 0.37 factor keeps the off-resonance speed away from every critical speed of the
# default model (and from the harmonics of the mesh mode).
OFF_RESONANCE_FACTOR = 0.37

MODAL_DOF_MODELS = ('14dof', '10dof', '2dof')
RECEPTANCE_DOF_MODELS = ('14dof', '10dof')
RECEPTANCE_DAMPING_MODELS = ('element', 'modal')
STATIC_DOF_MODELS = ('14dof', '10dof')
TIME_DAMPING_MODELS = ('element', 'modal')
TIME_WHERE = ('on_resonance', 'off_resonance')


@dataclass(frozen=True)
class CaseResult:
    """
    Outcome of one validation case.

    ``measured`` is the error (or the quantity) held to ``tolerance``; ``passed`` also
    covers the case's side conditions listed in ``details`` (name, value) pairs.
    """

    key: str
    title: str
    measured: float
    tolerance: float
    unit_or_note: str
    passed: bool
    variant: str = ''
    details: tuple = ()

    def detail(self, name):
        """Return the value of the detail called ``name``."""
        for label, value in self.details:
            if label == name:
                return value
        raise KeyError(name)


def _case(key, title, measured, tolerance, note, variant='', strict=False, conditions=(),
          details=()):
    measured = float(measured)
    within = measured < tolerance if strict else measured <= tolerance
    return CaseResult(key=key, title=title, measured=measured, tolerance=float(tolerance),
                      unit_or_note=note, passed=bool(within and all(conditions)),
                      variant=variant, details=tuple(details))


def _config(config):
    return cfg.load_gear_pair() if config is None else config


def computed_once(case):
    """
    Compute ``case`` once per process for each variant and gear pair; return that result.

    The test suite asserts the cases one at a time and the validation report lists them all
    (often in the same process); both read one computation of the same numbers. The key is
    the variant arguments and the gear pair by value (``config=None`` is the example pair
    read from its file, a frozen dataclass that compares by content), so an edited pair is
    computed anew. Results are immutable (:class:`CaseResult` is frozen).
    """
    signature = inspect.signature(case)

    @functools.lru_cache(maxsize=None)
    def computed(*arguments):
        return case(*arguments)

    @functools.wraps(case)
    def run(*args, **kwargs):
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        if 'config' in bound.arguments:
            bound.arguments['config'] = _config(bound.arguments['config'])
        arguments = tuple(bound.arguments.values())
        try:
            hash(arguments)
        except TypeError:  # an argument of unhashable content: nothing to share it by
            return case(*arguments)
        return computed(*arguments)
    return run


def _used(config):
    """Return the gear pair with its ``options.ratio_identity`` choice applied (3.1)."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        return geo.resolve_ratio_identity(_config(config))[0]


def quiet_analysis(config, **kwargs):
    # The article's data violate the ratio identity; the warning is reported elsewhere.
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        return ana.GearPairAnalysis(config, **kwargs)


def effective_mesh_mass(config):
    """m_e of the single torsional DOF (theory 9, case 1), kg."""
    p, g = config.pinion, config.gear
    lam_p = p.mean_radius_m * math.cos(p.pressure_angle_rad) * math.cos(p.spiral_angle_rad)
    lam_g = g.mean_radius_m * math.cos(g.pressure_angle_rad) * math.cos(g.spiral_angle_rad)
    return 1.0 / (lam_p ** 2 / p.polar_inertia_kg_m2 + lam_g ** 2 / g.polar_inertia_kg_m2)


@computed_once
def sdof_transmission_error_oracle(config=None):
    """Case 1: the 2dof TE harmonic against m_e y'' + c y' + k y = -m_e e''."""
    config = _used(config)
    pair = quiet_analysis(config, dof_model='2dof')
    m_e = effective_mesh_mass(config)
    k = config.mesh_stiffness_n_per_m
    zeta = config.damping_ratio
    c = 2.0 * zeta * math.sqrt(k * m_e)
    w_n = math.sqrt(k / m_e)
    e_1 = 1.0e-6
    excitation = exc.make_excitation(te=[e_1])
    # Sweep through the resonance: mesh frequency from 0.05 w_n to 3 w_n, then w_n itself.
    teeth = config.pinion.teeth
    speeds = np.append(np.linspace(0.05, 3.0, 400) * w_n / teeth, w_n / teeth)
    result = rsp.mesh_force_harmonics(pair.model(), excitation, speeds)
    w = teeth * speeds
    z = k + 1j * c * w
    oracle = m_e * w ** 2 * z * e_1 / (z - m_e * w ** 2)
    complex_error = float(np.abs(result.te[:, 0] / oracle - 1.0).max())
    amplitude = m_e * w ** 2 * e_1 * np.abs(z) / np.abs(k - m_e * w ** 2 + 1j * c * w)
    amplitude_error = float(np.abs(np.abs(result.te[:, 0]) / amplitude - 1.0).max())
    at_resonance = k * e_1 * math.sqrt(1.0 + 4.0 * zeta ** 2) / (2.0 * zeta)
    resonance_error = abs(abs(result.te[-1, 0]) / at_resonance - 1.0)
    return _case(
        'sdof_oracle', 'Single torsional DOF: TE harmonic vs closed form (401 speeds)',
        max(complex_error, amplitude_error, resonance_error), 1e-6, 'relative',
        details=(('complex error', complex_error), ('amplitude error', amplitude_error),
                 ('resonance amplitude error', resonance_error)))


def _modes(config, dof_model):
    model = mdl.build_model(_used(config), 'drive', dof_model)
    return model, mds.modes(model)


@computed_once
def modal_mass_orthonormality(dof_model, config=None):
    """Case 2a: Phi^T M Phi = I with the rigid-body mode included."""
    model, modes = _modes(config, dof_model)
    phi = np.column_stack([modes.rigid_shape, modes.shapes])
    n = model.n_dof
    square = phi.shape == (n, n)
    error = np.abs(phi.T @ model.mass @ phi - np.eye(n)).max() if square else math.inf
    return _case('modal_orthonormality', 'Modes: Phi^T M Phi = I', error, 1e-12, 'absolute',
                 variant=dof_model, strict=True, conditions=(square,),
                 details=(('complete basis', square),))


@computed_once
def modal_inverse_mass(dof_model, config=None):
    """Case 2b: Phi Phi^T = M^-1 (completeness of the mass-normalised basis)."""
    model, modes = _modes(config, dof_model)
    phi = np.column_stack([modes.rigid_shape, modes.shapes])
    m_inv = np.linalg.inv(model.mass)
    error = np.abs(phi @ phi.T - m_inv).max() / np.abs(m_inv).max()
    return _case('modal_inverse_mass', 'Modes: Phi Phi^T = M^-1', error, 1e-10,
                 'relative to max |M^-1|', variant=dof_model, strict=True)


@computed_once
def modal_eigen_equation(dof_model, config=None):
    """Case 2c: K Phi = M Phi diag(w^2) for the elastic modes."""
    model, modes = _modes(config, dof_model)
    k_phi = model.stiffness @ modes.shapes
    m_phi = model.mass @ modes.shapes * modes.omegas_rad_s ** 2
    error = np.abs(k_phi - m_phi).max() / np.abs(model.stiffness).max()
    return _case('modal_eigen_equation', 'Modes: K Phi = M Phi diag(w^2)', error, 1e-8,
                 'relative to max |K|', variant=dof_model, strict=True)


@computed_once
def modal_rigid_mode(dof_model, config=None):
    """Case 2d: the rigid-body mode has zero stiffness; every elastic mode is above 1 Hz."""
    model, modes = _modes(config, dof_model)
    error = (np.abs(model.stiffness @ modes.rigid_shape).max()
             / np.abs(model.stiffness).max())
    lowest = float(modes.frequencies_hz.min())
    return _case('modal_rigid_mode', 'Modes: K phi_0 = 0, elastic modes above 1 Hz', error,
                 1e-9, 'relative to max |K|', variant=dof_model, strict=True,
                 conditions=(lowest > 1.0,), details=(('lowest elastic frequency Hz', lowest),))


@computed_once
def modal_sum_vs_direct(config=None):
    """Case 2e: the modal sum equals the direct inverse with proportional (modal) damping."""
    model = mdl.build_model(_used(config), 'drive', '14dof', 'modal')
    modes = mds.modes(model)
    zeta = model.damping_ratio
    w_r = modes.omegas_rad_s
    errors = []
    for omega in (50.0, 2 * math.pi * 300.0, w_r[-1], 3.0e4):
        direct = np.linalg.inv(model.stiffness - omega ** 2 * model.mass
                               + 1j * omega * model.damping)
        modal = (modes.shapes / (w_r ** 2 - omega ** 2 + 2j * zeta * w_r * omega)) @ \
            modes.shapes.T
        modal -= np.outer(modes.rigid_shape, modes.rigid_shape) / omega ** 2
        errors.append(np.abs(modal - direct).max() / np.abs(direct).max())
    return _case('modal_sum', 'Modal sum = direct inverse, proportional damping (4 freqs)',
                 max(errors), 1e-9, 'relative to max |H|', variant='14dof modal',
                 strict=True, details=(('errors', tuple(errors)),))


@computed_once
def kv_tends_to_one_at_low_speed(config=None):
    """Case 3: K_v -> 1 as speed -> 0 (the free rigid-body mode carries the excitation)."""
    pair = quiet_analysis(_config(config))
    speeds_rpm = np.array([100.0, 10.0, 1.0, 0.1])
    excess = pair.kv(speeds_rpm) - 1.0
    at_rest = float(pair.kv([0.0])[0])
    not_below = bool(np.all(excess >= -1e-12))
    monotone = bool(np.all(np.diff(excess) < 0.0))
    at_rest_ok = abs(at_rest - 1.0) <= 1e-12
    return _case('kv_low_speed', 'K_v - 1 at 0.1 rpm (monotone over 100..0.1 rpm, 1 at 0)',
                 excess[-1], 1e-6, 'K_v - 1', strict=True,
                 conditions=(not_below, monotone, at_rest_ok),
                 details=(('speeds rpm', tuple(speeds_rpm)), ('excess', tuple(excess)),
                          ('K_v at rest', at_rest)))


def mesh_mode_speed(pair, harmonic):
    """Pinion speed (rad/s) at which mesh harmonic ``harmonic`` meets the mesh mode."""
    modes = pair.modes()
    mode = int(np.argmax(modes.energy['mesh']))
    return 2.0 * math.pi * modes.frequencies_hz[mode] / (pair.pinion_teeth * harmonic)


@dataclass(frozen=True, eq=False)
class ForceCycle:
    """Mesh force over one mesh cycle from time integration and from the harmonics."""

    speed_rad_s: float
    static_force: float
    phase_rad: np.ndarray
    time_domain: np.ndarray      # total mesh force F_bar + F_dyn (N), shooting
    frequency_domain: np.ndarray  # the same from the harmonic solution (N)
    residual: float               # periodicity residual of the shooting solution
    kv_time: float
    kv_frequency: float


def force_cycle(pair, speed_rad_s, torque_n_m=TORQUE):
    """Mesh force over one cycle at one speed, both ways (theory 8.1 and 9.4)."""
    force = float(pair.static_force(torque_n_m))
    phase, dynamic, residual = td.periodic_steady_state(pair.model(), pair.excitation,
                                                        speed_rad_s, force)
    coefficients = pair.harmonics([speed_rad_s]).coefficients([force])[0, 0]
    orders = pair.excitation.orders
    harmonic = force + (coefficients * np.exp(1j * np.multiply.outer(phase, orders))).real.sum(
        axis=1)
    kv_freq = float(pair.steady_state([speed_rad_s], [torque_n_m]).kv[0, 0])
    return ForceCycle(speed_rad_s=float(speed_rad_s), static_force=force, phase_rad=phase,
                      time_domain=force + dynamic, frequency_domain=harmonic,
                      residual=float(residual),
                      kv_time=float(np.abs(force + dynamic).max() / force),
                      kv_frequency=kv_freq)


@computed_once
def time_vs_frequency(damping_model, where, config=None):
    """Case 4: K_v of the periodic time-domain solution against the frequency domain."""
    pair = quiet_analysis(_config(config), damping_model=damping_model)
    on = mesh_mode_speed(pair, harmonic=2)
    off = OFF_RESONANCE_FACTOR * on
    cycle = force_cycle(pair, on if where == 'on_resonance' else off)
    error = abs(cycle.kv_time / cycle.kv_frequency - 1.0)
    conditions = [cycle.residual < 1e-8]
    details = [('periodicity residual', cycle.residual), ('K_v time', cycle.kv_time),
               ('K_v frequency', cycle.kv_frequency), ('speed rpm', cycle.speed_rad_s / RPM)]
    if where == 'on_resonance':
        # Not a trivial agreement: the resonance must be visible against the off speed.
        kv_off = float(pair.steady_state([off], [TORQUE]).kv[0, 0])
        conditions.append(cycle.kv_frequency - 1.0 > 2.0 * (kv_off - 1.0))
        details.append(('K_v off resonance', kv_off))
    return _case('time_vs_frequency', 'Time integration (shooting) vs frequency-domain K_v',
                 error, 0.01, 'relative', variant='{} {}'.format(damping_model, where),
                 conditions=conditions, details=details)


@computed_once
def march_from_rest(config=None):
    """Case 4b: plain marching of the 2dof model from rest reaches the same K_v."""
    pair = quiet_analysis(_config(config), dof_model='2dof')
    speed = mesh_mode_speed(pair, harmonic=1)
    force = float(pair.static_force(TORQUE))
    # The 2-DOF transient decays as exp(-zeta w_n t): 60 mesh periods leave e^-19.
    _, dynamic = td.march(pair.model(), pair.excitation, speed, force, cycles=60)
    kv_time = float(np.abs(force + dynamic).max() / force)
    kv_freq = float(pair.steady_state([speed], [TORQUE]).kv[0, 0])
    return _case('march_from_rest', 'Marching from rest (60 cycles) vs frequency-domain K_v',
                 abs(kv_time / kv_freq - 1.0), 0.01, 'relative', variant='2dof',
                 conditions=(kv_freq > 1.3,),
                 details=(('K_v time', kv_time), ('K_v frequency', kv_freq)))


def _without_gyroscopics(model):
    return dataclasses.replace(model, gyroscopic_per_speed=np.zeros_like(
        model.gyroscopic_per_speed))


def gyroscopic_speed(pair, speeds_rpm=np.linspace(500.0, 10000.0, 951)):
    """Pinion speed (rad/s) where the gyroscopic terms change the mesh force most (4.8)."""
    model = pair.model()
    force = float(pair.static_force(TORQUE))
    speeds = speeds_rpm * RPM
    with_g = rsp.mesh_force_harmonics(model, pair.excitation, speeds).coefficients([force])
    without = rsp.mesh_force_harmonics(_without_gyroscopics(model), pair.excitation,
                                       speeds).coefficients([force])
    change = np.abs(with_g - without).sum(axis=-1) / np.abs(without).sum(axis=-1)
    return float(speeds[int(np.argmax(change[:, 0]))])


@computed_once
def gyroscopic_time_vs_frequency(config=None):
    """
    Case 4c: where G matters, shooting (own assembly) reproduces the harmonic force cycle.

    The measure is the largest difference over the cycle between the two dynamic mesh
    forces relative to the force swing; the side condition is that leaving the gyroscopic
    terms out of the frequency domain changes the cycle by at least ten times that much,
    so the agreement could not hold without them.
    """
    pair = quiet_analysis(_config(config))
    speed = gyroscopic_speed(pair)
    cycle = force_cycle(pair, speed)
    swing = float(cycle.frequency_domain.max() - cycle.frequency_domain.min())
    error = float(np.abs(cycle.time_domain - cycle.frequency_domain).max()) / swing
    force = cycle.static_force
    coefficients = rsp.mesh_force_harmonics(
        _without_gyroscopics(pair.model()), pair.excitation, [speed]).coefficients([force])
    orders = pair.excitation.orders
    plain = force + (coefficients[0, 0] * np.exp(
        1j * np.multiply.outer(cycle.phase_rad, orders))).real.sum(axis=1)
    effect = float(np.abs(plain - cycle.frequency_domain).max()) / swing
    return _case('gyroscopic_time_vs_frequency',
                 'Time integration with gyroscopic moments vs frequency domain with G',
                 error, 1e-4, 'relative to the force swing', variant='14dof element',
                 conditions=(cycle.residual < 1e-8, effect > 10.0 * error),
                 details=(('speed rpm', speed / RPM), ('periodicity residual', cycle.residual),
                          ('gyroscopic effect on the cycle', effect),
                          ('K_v time', cycle.kv_time), ('K_v frequency', cycle.kv_frequency)))


@computed_once
def spinning_disc_whirl(spins_rad_s=(0.0, 300.0, 1500.0, -800.0)):
    """
    Case 7a: a spinning disc's whirl against the Jeffcott closed form (theory 4.8).

    A disc of polar inertia I_p and diametral inertia I_d on a tilt stiffness k, its axis
    oblique to the coordinates: ``w_fb = (+-I_p W + sqrt((I_p W)^2 + 4 I_d k)) / (2 I_d)``
    from :func:`~hypoid_ros.dynamics.model.body_gyroscopic`; the side condition is that
    the faster whirl turns with the spin.
    """
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    i_p, i_d, k_tilt, k_spin = 0.05, 0.025, 2.0e5, 1.0e4
    outer = np.outer(axis, axis)
    m_inv = np.linalg.inv(i_p * outer + i_d * (np.eye(3) - outer))
    stiffness = k_tilt * (np.eye(3) - outer) + k_spin * outer
    error, forward_turns_with_spin = 0.0, True
    for spin in spins_rad_s:
        gyro = mdl.body_gyroscopic(i_p, axis, spin)
        state = np.block([[np.zeros((3, 3)), np.eye(3)],
                          [-m_inv @ stiffness, -m_inv @ gyro]])
        poles, vectors = np.linalg.eig(state)
        upper = np.flatnonzero(poles.imag > 0.0)
        root = math.sqrt((i_p * spin) ** 2 + 4.0 * i_d * k_tilt)
        forward = (i_p * abs(spin) + root) / (2.0 * i_d)
        expected = np.sort([forward, (root - i_p * abs(spin)) / (2.0 * i_d),
                            math.sqrt(k_spin / i_p)])
        error = max(error, float(np.abs(np.sort(poles.imag[upper]) / expected - 1.0).max()))
        if spin != 0.0:
            k = upper[np.argmin(np.abs(poles.imag[upper] - forward))]
            v = vectors[:3, k]
            sense = -float(np.imag(np.cross(np.conj(v), v)) @ axis)
            forward_turns_with_spin &= sense * spin > 0.0
    return _case('disc_whirl', 'Spinning disc: whirl frequencies vs Jeffcott closed form',
                 error, 1e-10, 'relative', variant='{} spins'.format(len(spins_rad_s)),
                 conditions=(forward_turns_with_spin,),
                 details=(('forward whirl turns with the spin', forward_turns_with_spin),))


def full_quadratic_frequencies(model, speed_rad_s):
    """
    Natural frequencies (Hz) of M q'' + (C + G) q' + K q = 0 in the physical DOFs.

    Assembled from the model's matrices with M^-1, without the elastic basis, the reduction
    or the pole selection of :mod:`modes`; the two zero poles of the driveline rotation are
    dropped.
    """
    n = model.n_dof
    m_inv = np.linalg.inv(model.mass)
    state = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-m_inv @ model.stiffness,
                       -m_inv @ (model.damping + model.gyroscopic(speed_rad_s))]])
    poles = np.linalg.eigvals(state)
    poles = poles[poles.imag > 1e-6 * np.abs(poles).max()]
    return np.sort(np.abs(poles)) / (2.0 * math.pi)


@computed_once
def campbell_intersections(flank, config=None):
    """
    Case 7b: every Campbell critical speed is a mode of the full model at its mesh order.

    At each intersection (theory eq. 5.5) the full quadratic eigenproblem at Omega_c must
    have a natural frequency at h z_p Omega_c / 2 pi.
    """
    pair = quiet_analysis(_config(config))
    model = pair.model(flank)
    items = pair.critical_speeds(flank=flank)
    error = 0.0
    for c in items:
        order = c.harmonic * pair.pinion_teeth * c.speed_rad_s / (2.0 * math.pi)
        frequencies = full_quadratic_frequencies(model, c.speed_rad_s)
        error = max(error, float(np.abs(frequencies - order).min()) / order)
    return _case('campbell', 'Campbell critical speeds: full model has a mode at h z_p n / 60',
                 error, 1e-7, 'relative', variant='14dof {}'.format(flank),
                 conditions=(len(items) > 50,), details=(('critical speeds', len(items)),))


def _static(config, dof_model, flank):
    torque = TORQUE if flank == geo.FLANK_DRIVE else -TORQUE
    model = mdl.build_model(config, flank, dof_model)
    q = mdl.static_solution(model, torque)
    return model, q, torque, model.mesh_stiffness * model.h @ q


@computed_once
def static_mesh_force(dof_model, flank, config=None):
    """Case 5a: the static solution's mesh force equals eq. 3.6 at 100 N m."""
    config = _used(config)
    _, _, torque, force = _static(config, dof_model, flank)
    expected = float(geo.static_mesh_force(config, torque))
    return _case('static_mesh_force', 'Static solution: mesh force = |T| / lambda_p (eq. 3.6)',
                 abs(force / expected - 1.0), 1e-10, 'relative',
                 variant='{} {}'.format(dof_model, flank), details=(('force N', force),))


@computed_once
def static_support_balance(dof_model, flank, config=None):
    """Case 5b: equal and opposite mesh forces, each carried exactly by its body's supports."""
    model, q, _, force = _static(_used(config), dof_model, flank)
    g = model.geometry
    bearing = model.bearing_stiffness * np.einsum('mdq,q->md', model.bearing_map, q)
    on_pinion = g.frame_pinion.T @ bearing[0] + force * g.n
    on_gear = g.frame_gear.T @ bearing[1] - force * g.n
    error = max(np.abs(on_pinion).max(), np.abs(on_gear).max()) / force
    return _case('static_support_balance', 'Static loads: supports carry -F n and +F n',
                 error, 1e-9, 'relative to F_bar', variant='{} {}'.format(dof_model, flank))


def power_ratio(config):
    """Output torque x speed ratio / input torque of the 14dof static solution at 100 N m."""
    model = mdl.build_model(config, 'drive', '14dof')
    q = mdl.static_solution(model, TORQUE)
    k_out = config.gear.shaft_torsional_stiffness_n_m_per_rad
    out_torque = k_out * (q[model.index('theta_g_z')] - q[model.index('theta_out')])
    speed_ratio = config.pinion.teeth / config.gear.teeth
    return out_torque * speed_ratio / TORQUE


def derived_config(config=None):
    """Return the gear pair with the pinion radius derived from the ratio identity (3.1)."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', geo.RatioIdentityWarning)
        return geo.resolve_ratio_identity(
            dataclasses.replace(_config(config), ratio_identity='derive'))[0]


@computed_once
def power_balance_consistent(config=None):
    """Case 5c: power out = power in when the geometry satisfies the ratio identity."""
    ratio = power_ratio(derived_config(config))
    return _case('power_balance', 'Power balance, consistent geometry (ratio derived)',
                 abs(ratio - 1.0), 1e-10, 'relative', details=(('power ratio', ratio),))


@computed_once
def power_imbalance_of_the_data(config=None):
    """Case 5d: with the article's data kept the power ratio equals the identity mismatch."""
    config = dataclasses.replace(_config(config), ratio_identity='keep')
    check = geo.ratio_check(config)
    ratio = power_ratio(_used(config))
    expected = check.geometry_ratio / check.teeth_ratio
    return _case('power_imbalance', "Power ratio of the article's data = identity ratio",
                 abs(ratio / expected - 1.0), 1e-10, 'relative',
                 details=(('power ratio', ratio), ('identity ratio', expected)))


@computed_once
def stiffness_variation_alone(config=None):
    """Case 6: stiffness variation alone gives F_dyn -> 0 at low speed, and not at speed."""
    config = _config(config)
    base = quiet_analysis(config)
    pair = quiet_analysis(config, excitation=base.excitation.stiffness_only())
    speeds = np.array([100.0, 10.0, 1.0, 0.1]) * RPM
    harmonics = pair.harmonics(speeds)
    te_max = float(np.abs(harmonics.te).max())
    force = float(pair.static_force(TORQUE))
    dynamic = np.abs(harmonics.stiffness).max(axis=1) * force
    at_speed = float(np.abs(pair.harmonics([5000.0 * RPM]).stiffness).max() * force)
    monotone = bool(np.all(np.diff(dynamic) < 0.0))
    return _case('stiffness_alone', 'Stiffness variation alone: F_dyn / F_bar at 0.1 rpm',
                 dynamic[-1] / force, 1e-6, 'relative to F_bar', strict=True,
                 conditions=(te_max == 0.0, monotone, at_speed > 1.0),
                 details=(('TE harmonic max', te_max), ('dynamic force N', tuple(dynamic)),
                          ('force at 5000 rpm N', at_speed)))


@computed_once
def diagonalised_receptance(dof_model, damping_model, flank, config=None):
    """Diagonalised mesh and bearing receptances against dense solves (theory 7.3)."""
    pair = quiet_analysis(_config(config), dof_model=dof_model, damping_model=damping_model)
    model = pair.model(flank)
    response = rsp.frequency_response(model)
    # From 30 rad/s up: below that the dense matrix is nearly singular (the rigid mode's
    # -w^2 M against K ~ 1e8) and the reference itself loses digits.
    omega = np.geomspace(30.0, 3.0e5, 1500)
    g_direct, b_direct = rsp.direct_receptance(model, omega)
    mesh_error = float(np.abs(response.mesh_receptance(omega) / g_direct - 1.0).max())
    difference = np.abs(response.bearing_receptance(omega) - b_direct)
    scale = np.abs(b_direct).max(axis=(1, 2))[:, None, None]
    bearing_error = float((difference / scale).max())
    bearing_global = float(difference.max() / scale.max())
    return _case('receptance', 'Diagonalised receptance vs dense solve (1500 freqs)',
                 max(mesh_error, bearing_error, bearing_global), 1e-9, 'relative',
                 variant='{} {} {}'.format(dof_model, damping_model, flank),
                 details=(('mesh error', mesh_error), ('bearing error', bearing_error),
                          ('bearing error vs global scale', bearing_global)))


def linear_cases(config=None):
    """Run every linear case over every variant, in the order of docs/theory.md section 9."""
    config = _config(config)
    results = [sdof_transmission_error_oracle(config)]
    for case in (modal_mass_orthonormality, modal_inverse_mass, modal_eigen_equation,
                 modal_rigid_mode):
        results += [case(dof, config) for dof in MODAL_DOF_MODELS]
    results.append(modal_sum_vs_direct(config))
    results.append(kv_tends_to_one_at_low_speed(config))
    results += [time_vs_frequency(damping, where, config)
                for damping in TIME_DAMPING_MODELS for where in TIME_WHERE]
    results.append(march_from_rest(config))
    results.append(gyroscopic_time_vs_frequency(config))
    results.append(spinning_disc_whirl())
    results += [campbell_intersections(flank, config) for flank in geo.FLANKS]
    for case in (static_mesh_force, static_support_balance):
        results += [case(dof, flank, config)
                    for dof in STATIC_DOF_MODELS for flank in geo.FLANKS]
    results.append(power_balance_consistent(config))
    results.append(power_imbalance_of_the_data(config))
    results.append(stiffness_variation_alone(config))
    results += [diagonalised_receptance(dof, damping, flank, config)
                for dof in RECEPTANCE_DOF_MODELS for damping in RECEPTANCE_DAMPING_MODELS
                for flank in geo.FLANKS]
    return results
