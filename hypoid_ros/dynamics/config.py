"""
Gear pair data: load, validate once, convert to SI, freeze (docs/theory.md section 2).

The YAML file carries units in its key names (mm, deg, kg, kg_m2, N_per_m, ...); the
dataclasses here hold SI values only (m, rad, kg, kg m^2, N/m, N m/rad, N m). Any problem
raises :class:`ConfigError`, which names the field, the value and the accepted range.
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
import os

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.errors import ConfigError
from hypoid_ros.common.fields import FieldReader

DOF_MODELS = ('14dof', '10dof', '2dof')
DAMPING_MODELS = ('element', 'modal')
RATIO_CHOICES = ('keep', 'derive')
THRUST_CHOICES = ('away_from_apex', 'toward_apex')
MAX_HARMONICS = 10


@dataclass(frozen=True)
class MemberData:
    """One member (pinion or gear), SI units; see docs/theory.md section 2."""

    teeth: int
    mean_radius_m: float
    pressure_angle_rad: float
    spiral_angle_rad: float
    face_cone_angle_rad: float
    pitch_cone_angle_rad: float
    root_cone_angle_rad: float
    cutter_diameter_m: float
    face_width_m: float
    accuracy_grade: int
    mass_kg: float
    polar_inertia_kg_m2: float
    # Support stiffness along the member's tangential, radial and axial directions (N/m).
    support_stiffness_n_per_m: tuple
    shaft_torsional_stiffness_n_m_per_rad: float
    # Assumed (not in the article).
    transverse_inertia_kg_m2: float
    bearing_span_m: float


@dataclass(frozen=True)
class ExcitationData:
    """
    Mesh excitation series (docs/theory.md section 6), harmonics n = 1..N.

    ``te_amplitude_m[n-1]`` and ``te_phase_rad[n-1]`` are c_n and phi_n of
    TE(t) = sum c_n cos(n w_m t + phi_n); ``stiffness_cos_fraction`` and
    ``stiffness_sin_fraction`` are a_n / k_m and b_n / k_m of
    k(t) = k_m + sum a_n cos(n w_m t) + b_n sin(n w_m t).
    """

    harmonics: int
    te_amplitude_m: tuple
    te_phase_rad: tuple
    stiffness_cos_fraction: tuple
    stiffness_sin_fraction: tuple


@dataclass(frozen=True)
class UncertaintyData:
    """
    Ranges of the assumed values the K_v bounds sample (docs/theory.md section 14).

    ``damping_ratio_range`` (lo, hi): uniform; ``damping_models``: the damping readings
    sampled with equal weight; ``te_scale_range`` (lo, hi): log-uniform factor on every
    transmission-error amplitude; ``te_phase_span_rad``: each harmonic's TE phase relative
    to the stiffness variation is shifted by a uniform draw from [0, span).
    """

    damping_ratio_range: tuple
    damping_models: tuple
    te_scale_range: tuple
    te_phase_span_rad: float


@dataclass(frozen=True)
class Assumption:
    """One value the article does not give, as written in the file."""

    field: str
    value: str
    unit: str


@dataclass(frozen=True)
class GearPairConfig:
    """The whole validated gear pair file, SI units (docs/theory.md section 2)."""

    pinion: MemberData
    gear: MemberData
    offset_m: float
    shaft_angle_rad: float
    input_inertia_kg_m2: float
    output_inertia_kg_m2: float
    mesh_stiffness_n_per_m: float
    damping_ratio: float
    load_torque_n_m: float
    damping_model: str
    # +1: drive-flank pinion thrust away from the pinion apex; -1: toward it.
    spiral_sign: int
    excitation: ExcitationData
    light_load_floor_fraction: float
    uncertainty: UncertaintyData
    # Assumed normal backlash along the line of action (m), theory 13.1.
    backlash_m: float
    dof_model: str
    ratio_identity: str
    ratio_tolerance_percent: float
    assumptions: tuple
    source: str


_MM = 1e-3
_DEG = math.pi / 180.0
_UM = 1e-6


# Physical envelopes of the lumped values (closed ranges). They span gear pairs from an
# instrument drive to a mill's ring gear several times over, and keep the ratio of the
# stiffest spring to the lightest body (which sets the condition of the eigenproblem and of
# the harmonic-balance solve) inside what double precision resolves: a value outside is a
# typing error (1e300 kg, a stiffness in the wrong unit), refused with its field.
MASS_KG = (1.0e-3, 1.0e5)
INERTIA_KG_M2 = (1.0e-6, 1.0e5)
SUPPORT_N_PER_M = (1.0e3, 1.0e12)
SHAFT_N_M_PER_RAD = (1.0, 1.0e10)
MESH_N_PER_M = (1.0e5, 1.0e11)


def _member(reader, assumed):
    teeth = reader.integer('teeth', 5, 200)
    diameter = reader.number('pitch_diameter_mm', 0.0, 5000.0, unit='mm')
    pressure = reader.number('pressure_angle_deg', 0.0, 45.0, unit='deg')
    spiral = reader.number('spiral_angle_deg', 0.0, 60.0, lo_open=False, unit='deg')
    face_cone = reader.number('face_cone_angle_deg', 0.0, 90.0, unit='deg')
    pitch_cone = reader.number('pitch_cone_angle_deg', 0.0, 90.0, unit='deg')
    root_cone = reader.number('root_cone_angle_deg', 0.0, 90.0, unit='deg')
    # The article's gear has its pitch cone (75 deg) outside [root, face] = [65, 70] deg:
    # a geometry warning (geometry.geometry_checks), not a load error, since the dynamics
    # do not use the face and root cones. Root above face cannot be drawn at all.
    if root_cone > face_cone:
        raise ConfigError(reader.field_name('root_cone_angle_deg'), root_cone,
                          '<= the face cone angle ({} deg)'.format(face_cone), reader.source)
    cutter = reader.number('cutter_diameter_mm', 0.0, 5000.0, unit='mm')
    width = reader.number('face_width_mm', 0.0, 1000.0, unit='mm')
    grade = reader.integer('accuracy_grade', 1, 12)
    mass = reader.within('mass_kg', MASS_KG, 'kg')
    polar = reader.within('polar_inertia_kg_m2', INERTIA_KG_M2, 'kg m^2')
    supports = tuple(
        reader.within('support_stiffness_{}_N_per_m'.format(d), SUPPORT_N_PER_M, 'N/m')
        for d in ('tangential', 'radial', 'axial'))
    shaft = reader.within('shaft_torsional_stiffness_N_m_per_rad', SHAFT_N_M_PER_RAD, 'N m/rad')
    reader.finish()
    transverse = assumed.within('transverse_inertia_kg_m2', INERTIA_KG_M2, 'kg m^2')
    span = assumed.number('bearing_span_mm', 0.0, 10000.0, unit='mm')
    assumed.finish()
    return MemberData(
        teeth=teeth, mean_radius_m=0.5 * diameter * _MM,
        pressure_angle_rad=pressure * _DEG, spiral_angle_rad=spiral * _DEG,
        face_cone_angle_rad=face_cone * _DEG, pitch_cone_angle_rad=pitch_cone * _DEG,
        root_cone_angle_rad=root_cone * _DEG, cutter_diameter_m=cutter * _MM,
        face_width_m=width * _MM, accuracy_grade=grade, mass_kg=mass,
        polar_inertia_kg_m2=polar, support_stiffness_n_per_m=supports,
        shaft_torsional_stiffness_n_m_per_rad=shaft,
        transverse_inertia_kg_m2=transverse, bearing_span_m=span * _MM)


def _excitation(reader):
    n = reader.integer('harmonics', 1, MAX_HARMONICS)
    te = reader.number_list('transmission_error_um', n, 0.0, 1000.0, unit='um')
    phase = reader.number_list('transmission_error_phase_deg', n, -360.0, 360.0, unit='deg')
    a = reader.number_list('stiffness_cos_fraction', n, -0.5, 0.5)
    b = reader.number_list('stiffness_sin_fraction', n, -0.5, 0.5)
    reader.finish()
    return ExcitationData(
        harmonics=n, te_amplitude_m=tuple(v * _UM for v in te),
        te_phase_rad=tuple(v * _DEG for v in phase),
        stiffness_cos_fraction=a, stiffness_sin_fraction=b)


def _uncertainty(reader, zeta, damping_model):
    """Read ``assumed.uncertainty``; each range must hold the nominal value it spreads."""
    damping = reader.number_list('damping_ratio_range', 2, 0.0, 1.0, lo_open=True)
    _check_range(reader, 'damping_ratio_range', damping, zeta)
    models = reader._raw('damping_models')
    if not (isinstance(models, list) and models and len(set(models)) == len(models)
            and all(m in DAMPING_MODELS for m in models) and damping_model in models):
        raise ConfigError(reader.field_name('damping_models'), models,
                          'a list of distinct entries from {} holding the nominal {}'.format(
                              ', '.join(DAMPING_MODELS), damping_model), reader.source)
    scale = reader.number_list('transmission_error_scale_range', 2, 0.0, 100.0,
                               lo_open=True)
    _check_range(reader, 'transmission_error_scale_range', scale, 1.0)
    span = reader.number('te_stiffness_phase_span_deg', 0.0, 360.0, lo_open=False, hi_open=False,
                         unit='deg')
    reader.finish()
    return UncertaintyData(damping_ratio_range=damping, damping_models=tuple(models),
                           te_scale_range=scale, te_phase_span_rad=span * _DEG)


def _check_range(reader, key, bounds, nominal):
    if not bounds[0] <= nominal <= bounds[1]:
        raise ConfigError(reader.field_name(key), list(bounds),
                          '[lo, hi] with lo <= {:g} (the nominal value) <= hi'.format(nominal),
                          reader.source)


def _flatten(data, prefix=''):
    for key, value in data.items():
        name = '{}.{}'.format(prefix, key) if prefix else key
        if isinstance(value, dict):
            yield from _flatten(value, name)
        else:
            yield name, value


def _unit_of(key):
    for suffix, unit in (('_mm', 'mm'), ('_deg', 'deg'), ('_kg_m2', 'kg m^2'), ('_um', 'um'),
                         ('_fraction', '1')):
        if key.endswith(suffix):
            return unit
    return ''


def gear_pair_from_dict(data, source='<dict>'):
    """
    Validate a parsed gear pair mapping and return a :class:`GearPairConfig`.

    :param data: the mapping as read from YAML (units in key names).
    :param source: a name for error messages (usually the file path).
    :raises ConfigError: on any missing, unknown, mistyped or non-physical field.
    """
    root = FieldReader(data, '', source)
    assumed = root.child('assumed')
    pinion = _member(root.child('pinion'), assumed.child('pinion'))
    gear = _member(root.child('gear'), assumed.child('gear'))
    pair = root.child('pair')
    offset = pair.number('offset_mm', 0.0, 5000.0, lo_open=False, unit='mm') * _MM
    if offset >= gear.mean_radius_m:
        raise ConfigError('pair.offset_mm', offset / _MM,
                          'less than the gear mean radius {} mm'.format(
                              gear.mean_radius_m / _MM), source)
    shaft_angle = pair.number('shaft_angle_deg', 90.0, 90.0, False, False, unit='deg')
    input_inertia = pair.within('input_inertia_kg_m2', INERTIA_KG_M2, 'kg m^2')
    output_inertia = pair.within('output_inertia_kg_m2', INERTIA_KG_M2, 'kg m^2')
    mesh = pair.within('mesh_stiffness_N_per_m', MESH_N_PER_M, 'N/m')
    zeta = pair.number('damping_ratio', 0.0, 1.0, lo_open=False)
    torque = pair.number('load_torque_N_m', 0.0, 1.0e6, hi_open=False, unit='N m')
    pair.finish()
    thrust = assumed.choice('drive_flank_pinion_thrust', THRUST_CHOICES)
    damping_model = assumed.choice('damping_model', DAMPING_MODELS)
    excitation = _excitation(assumed.child('excitation'))
    floor = assumed.number('light_load_floor_fraction', 0.0, 1.0)
    backlash = assumed.number('backlash_normal_um', 0.0, 5000.0, unit='um') * _UM
    uncertainty = _uncertainty(assumed.child('uncertainty'), zeta, damping_model)
    assumed.finish()
    options = root.child('options')
    dof_model = options.choice('dof_model', DOF_MODELS)
    ratio = options.choice('ratio_identity', RATIO_CHOICES)
    tolerance = options.number('ratio_tolerance_percent', 0.0, 100.0, lo_open=False)
    options.finish()
    root.finish()
    assumptions = tuple(
        Assumption(field='assumed.' + name, value=str(value), unit=_unit_of(name))
        for name, value in _flatten(data['assumed']))
    return GearPairConfig(
        pinion=pinion, gear=gear, offset_m=offset, shaft_angle_rad=shaft_angle * _DEG,
        input_inertia_kg_m2=input_inertia, output_inertia_kg_m2=output_inertia,
        mesh_stiffness_n_per_m=mesh, damping_ratio=zeta, load_torque_n_m=torque,
        damping_model=damping_model, spiral_sign=1 if thrust == THRUST_CHOICES[0] else -1,
        excitation=excitation, uncertainty=uncertainty,
        light_load_floor_fraction=floor, backlash_m=backlash, dof_model=dof_model,
        ratio_identity=ratio,
        ratio_tolerance_percent=tolerance, assumptions=assumptions, source=source)


def default_config_path():
    """Path of the package's ``config/gear_pair.yaml`` (installed share or source tree)."""
    from hypoid_ros.common.paths import share_path
    return share_path('config', 'gear_pair.yaml')


def load_gear_pair(path=None):
    """
    Read and validate a gear pair YAML file (default: the package's example pair).

    :raises ConfigError: invalid content (field, value, accepted range in the message).
    :raises OSError: the file cannot be read.
    """
    path = default_config_path() if path is None else os.fspath(path)
    try:
        data = safe_yaml.load_file(path)
    except safe_yaml.YamlError as exc:
        raise ConfigError('<file>', exc.problem, 'valid YAML', path) from None
    return gear_pair_from_dict(data, source=path)
