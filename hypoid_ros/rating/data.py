"""
Rating data: read a YAML file once, check every value, freeze it (docs/rating.md section 2).

Keys are named after the symbols of ISO 10300 with the unit in the name (``d_m_mm``,
``beta_m_deg``, ``T_1_N_m``). The standard works in mm, N and N/mm^2 (MPa), so lengths stay
in mm here; angles are converted to radians once, at load. Any problem raises
:class:`RatingDataError`, whose message names the key, the value and the accepted range.

A top-level ``gear_pair: FILE`` (relative to the rating file) takes the geometry the
dynamic model also uses -- teeth, mean diameters, pitch-cone, spiral and pressure angles,
face width, cutter radius, offset, shaft angle, load torque, inertias, accuracy grade --
from that gear pair file, so it is entered once; the rating file then must not repeat it.
The model's ``options.ratio_identity`` choice is applied first (docs/theory.md 3.1): with
``derive`` the rating uses the pinion mean radius the hypoid ratio identity requires, the
one the model's mesh forces come from, while the gear pair file keeps the data value.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

import copy
from dataclasses import dataclass
import math
import os

from hypoid_ros.common import safe_yaml
from hypoid_ros.common.fields import FieldReader
from hypoid_ros.dynamics.config import ConfigError, load_gear_pair
from hypoid_ros.dynamics.geometry import resolve_ratio_identity
from hypoid_ros.rating import hypoid_inputs
from hypoid_ros.rating.consistency import check_consistency

# One error type for every bad value: the gear pair loader's, so that the message format
# (``file: key = value: expected range``) is the same across the package.
RatingDataError = ConfigError

MOUNTINGS = ('both_straddle', 'one_cantilever', 'both_cantilever')
CONTACT_PATTERNS = ('full_load', 'light_load', 'not_checked')
CROWNINGS = ('low', 'high')
REDUCED_MASS = ('solid_blanks', 'inertias')
_DEG = math.pi / 180.0


@dataclass(frozen=True)
class MemberRating:
    """Pinion or wheel data, mm / rad / um; ISO 10300-1 Table 1 symbols."""

    d_m_mm: float
    delta_rad: float
    beta_m_rad: float
    h_am_mm: float
    h_fm_mm: float
    x_hm: float
    x_sm: float
    rho_a0_mm: float
    s_pr_mm: float
    f_pt_um: float
    N_L_cycles: float
    # Polar mass moment of inertia (kg m^2); only read when reduced_mass = inertias.
    J_kg_m2: float


@dataclass(frozen=True)
class RatingData:
    """The whole rating data set (docs/rating.md section 2)."""

    z_1: int
    z_2: int
    Sigma_rad: float
    a_mm: float
    T_1_N_m: float
    n_1_rpm: float
    # Outer cone distance, outer pitch diameter and outer transverse module of the wheel:
    # any of them given, the others derived (hypoid_inputs.outer_wheel_size).
    R_e2_mm: float
    d_e2_mm: float
    m_et2_mm: float
    # Offset angles in the pitch plane and the axial plane (derived from the spiral angles,
    # a given value checked) and in the root plane (only as given, None when absent).
    zeta_mp_rad: float
    zeta_m_rad: float
    zeta_R_rad: object
    b_mm: float
    b_eff_to_b: float
    m_mn_mm: float
    alpha_nD_rad: float
    alpha_nC_rad: float
    alpha_lim_rad: float
    r_c0_mm: float
    k_hfp: float
    pinion: MemberRating
    wheel: MemberRating
    K_A: float
    mounting: str
    contact_pattern: str
    profile_crowning: str
    reduced_mass: str
    # ISO 17485 accuracy grade (K_v Method C) and AGMA transmission accuracy number
    # (AGMA 2003 K_v); None when the data set does not give them.
    B_ISO17485: object
    Q_v_AGMA: object
    rho_kg_per_mm3: float
    E_MPa: float
    nu: float
    sigma_Hlim_MPa: float
    sigma_Flim_MPa: float
    nu_40_mm2_per_s: float
    Rz_flank_um: float
    Rz_root_um: float
    S_Hmin: float
    S_Fmin: float
    # True: Z_NT, Y_NT stay 1.0 beyond their knee (optimum material, lubrication and
    # manufacturing); False: they fall to 0.85 at 1e10 cycles (docs/rating.md section 6).
    life_optimum: bool
    source: str

    @property
    def u(self):
        """Gear ratio z_2 / z_1."""
        return self.z_2 / self.z_1

    @property
    def alpha_eD_rad(self):
        """Effective pressure angle of the drive flank, alpha_nD - alpha_lim (rad)."""
        return hypoid_inputs.effective_pressure_angles(
            self.alpha_nD_rad, self.alpha_nC_rad, self.alpha_lim_rad)[0]

    @property
    def alpha_eC_rad(self):
        """Effective pressure angle of the coast flank, alpha_nC + alpha_lim (rad)."""
        return hypoid_inputs.effective_pressure_angles(
            self.alpha_nD_rad, self.alpha_nC_rad, self.alpha_lim_rad)[1]


# The bundled gear pair's rating data, below the package root (common.paths.share_path).
BUNDLED_RATING = ('config', 'rating', 'gear_pair_rating.yaml')


def rating_file(rating_path: str = '') -> str:
    """Return the rating data file of a ``rating_path`` (empty: the bundled pair's)."""
    if rating_path:
        return rating_path
    from hypoid_ros.common.paths import share_path
    return share_path(*BUNDLED_RATING)


def _optional(reader, key, read):
    return read(key) if key in reader.data else None


def _member(reader, need_inertia):
    member = MemberRating(
        d_m_mm=reader.number('d_m_mm', 0.0, 5000.0, unit='mm'),
        delta_rad=reader.number('delta_deg', 0.0, 90.0, unit='deg') * _DEG,
        beta_m_rad=reader.number('beta_m_deg', 0.0, 60.0, lo_open=False, unit='deg') * _DEG,
        h_am_mm=reader.number('h_am_mm', 0.0, 100.0, unit='mm'),
        h_fm_mm=reader.number('h_fm_mm', 0.0, 100.0, unit='mm'),
        x_hm=reader.number('x_hm', -1.0, 1.0, lo_open=False, hi_open=False),
        x_sm=reader.number('x_sm', -0.5, 0.5, lo_open=False, hi_open=False),
        rho_a0_mm=reader.number('rho_a0_mm', 0.0, 50.0, lo_open=False, unit='mm'),
        s_pr_mm=reader.number('s_pr_mm', 0.0, 5.0, lo_open=False, hi_open=False, unit='mm'),
        f_pt_um=reader.number('f_pt_um', 0.0, 500.0, lo_open=False, unit='um'),
        N_L_cycles=reader.number('N_L_cycles', 1.0, 1.0e+12, lo_open=False, hi_open=False),
        J_kg_m2=(reader.number('J_kg_m2', 0.0, unit='kg m^2') if need_inertia
                 else _optional(reader, 'J_kg_m2',
                                lambda k: reader.number(k, 0.0, unit='kg m^2'))))
    reader.finish()
    return member


def load_rating_data(path):
    """
    Load and check a rating YAML file; return a frozen :class:`RatingData`.

    :raises RatingDataError: a key is missing, unknown or out of range (the message names
        it and the accepted range), also in a linked gear pair file, or that linked file
        cannot be read (the message names the ``gear_pair`` key and the file).
    :raises OSError: the rating file cannot be read.
    """
    path = os.fspath(path)
    source = os.path.basename(path)
    try:
        raw = safe_yaml.load_file(path)
    except safe_yaml.YamlError as exc:
        raise RatingDataError('<file>', exc.problem, 'valid YAML', source) from None
    return rating_data_from_dict(raw, source, os.path.dirname(os.path.abspath(path)))


def _mm(metres):
    return metres * 1e3


def _deg(radians):
    return math.degrees(radians)


def shared_geometry(model):
    """
    Return {block: {key: value}} of the rating keys a gear pair file gives (YAML units).

    :param model: :class:`hypoid_ros.dynamics.config.GearPairConfig` as the model uses it,
        i.e. after :func:`hypoid_ros.dynamics.geometry.resolve_ratio_identity` (this function
        copies what it is given and applies no choice of its own).
    """
    p, g = model.pinion, model.gear
    if p.pressure_angle_rad != g.pressure_angle_rad:
        raise RatingDataError('gear.pressure_angle_deg', _deg(g.pressure_angle_rad),
                              'equal to the pinion pressure angle (one normal pressure '
                              'angle per flank in the rating)', model.source)

    def member(m):
        return dict(d_m_mm=_mm(2.0 * m.mean_radius_m), delta_deg=_deg(m.pitch_cone_angle_rad),
                    beta_m_deg=_deg(m.spiral_angle_rad), J_kg_m2=m.polar_inertia_kg_m2)

    pressure = _deg(p.pressure_angle_rad)
    return {
        'pair': dict(z_1=p.teeth, z_2=g.teeth, Sigma_deg=_deg(model.shaft_angle_rad),
                     a_mm=_mm(model.offset_m), T_1_N_m=model.load_torque_n_m,
                     b_mm=_mm(g.face_width_m), alpha_nD_deg=pressure, alpha_nC_deg=pressure,
                     r_c0_mm=_mm(g.cutter_diameter_m) / 2.0),
        'pinion': member(p),
        'wheel': member(g),
        # The coarser of the two grades governs.
        'factors': dict(B_ISO17485=max(p.accuracy_grade, g.accuracy_grade)),
    }


def _merge_gear_pair(raw, source, base_dir):
    """
    Fill the geometry a linked gear pair file gives into the raw rating mapping.

    The geometry is the model's (``ratio_identity`` applied, docs/theory.md 3.1), so that
    the rating's stresses and the model's mesh forces come from one pinion mean radius.
    """
    if not isinstance(raw, dict) or 'gear_pair' not in raw:
        return raw
    raw = copy.deepcopy(raw)
    link = raw.pop('gear_pair')
    if not isinstance(link, str) or not link:
        raise RatingDataError('gear_pair', link, 'the path of a gear pair YAML file', source)
    path = link if os.path.isabs(link) else os.path.join(base_dir or '.', link)
    try:
        given = load_gear_pair(path)
    except OSError as exc:
        # The file at fault is the linked one, not the rating file that names it.
        raise RatingDataError('gear_pair', link, 'a readable gear pair YAML file ({}: {})'
                              .format(path, exc.strerror or exc), source) from None
    # One geometry for the model's forces and the rating's stresses; the warning about the
    # data as given is the model's to issue, not repeated by every rating load.
    model, _ = resolve_ratio_identity(given, warn=False)
    for block, values in shared_geometry(model).items():
        target = raw.setdefault(block, {})
        if not isinstance(target, dict):
            continue  # the reader reports the malformed block
        for key, value in values.items():
            if key in target:
                raise RatingDataError('{}.{}'.format(block, key), target[key],
                                      'not given here: the gear pair file {} gives it'
                                      .format(link), source)
            target[key] = value
    return raw


def rating_data_from_dict(raw, source='<dict>', base_dir=None):
    """
    Check a parsed rating mapping (the YAML structure) and freeze it.

    :param base_dir: folder a relative ``gear_pair`` link is resolved against.
    """
    raw = _merge_gear_pair(raw, source, base_dir)
    root = FieldReader(raw, '', source)
    pair = root.child('pair')
    factors = root.child('factors')
    material = root.child('material')
    lubrication = root.child('lubrication')
    safety = root.child('safety')
    reduced_mass = factors.choice('reduced_mass', REDUCED_MASS)
    need_inertia = reduced_mass == 'inertias'
    pinion = _member(root.child('pinion'), need_inertia)
    wheel = _member(root.child('wheel'), need_inertia)
    b_grade = _optional(factors, 'B_ISO17485', lambda k: factors.integer(k, 5, 11))
    q_v = _optional(factors, 'Q_v_AGMA', lambda k: factors.integer(k, 5, 12))
    life = root.child('life')
    optimum = life._raw('optimum')
    if not isinstance(optimum, bool):
        raise RatingDataError('life.optimum', optimum, 'true or false', source)
    z_2 = pair.integer('z_2', 5, 400)
    sigma = pair.number('Sigma_deg', 0.0, 180.0, unit='deg') * _DEG
    a_mm = pair.number('a_mm', 0.0, 1000.0, lo_open=False, unit='mm')
    alpha_nD = pair.number('alpha_nD_deg', 0.0, 45.0, unit='deg') * _DEG
    alpha_nC = pair.number('alpha_nC_deg', 0.0, 45.0, unit='deg') * _DEG
    R_e2, d_e2, m_et2 = hypoid_inputs.outer_wheel_size(pair, z_2, wheel.delta_rad)
    zeta_mp, zeta_m, zeta_R = hypoid_inputs.offset_angles(
        pair, pinion.beta_m_rad, wheel.beta_m_rad, wheel.delta_rad, sigma, a_mm)
    data = RatingData(
        z_1=pair.integer('z_1', 5, 200),
        z_2=z_2,
        Sigma_rad=sigma,
        a_mm=a_mm,
        T_1_N_m=pair.number('T_1_N_m', 0.0, unit='N m'),
        n_1_rpm=pair.number('n_1_rpm', 0.0, 100000.0, unit='rpm'),
        R_e2_mm=R_e2, d_e2_mm=d_e2, m_et2_mm=m_et2,
        zeta_mp_rad=zeta_mp, zeta_m_rad=zeta_m, zeta_R_rad=zeta_R,
        b_mm=pair.number('b_mm', 0.0, 1000.0, unit='mm'),
        b_eff_to_b=pair.number('b_eff_to_b', 0.0, 1.0, hi_open=False),
        m_mn_mm=pair.number('m_mn_mm', 0.0, 100.0, unit='mm'),
        alpha_nD_rad=alpha_nD,
        alpha_nC_rad=alpha_nC,
        alpha_lim_rad=hypoid_inputs.limit_pressure_angle(pair, alpha_nD, alpha_nC),
        r_c0_mm=pair.number('r_c0_mm', 0.0, 5000.0, unit='mm'),
        k_hfp=pair.number('k_hfp', 0.8, 1.6, lo_open=False, hi_open=False),
        pinion=pinion, wheel=wheel,
        K_A=factors.number('K_A', 1.0, 5.0, lo_open=False, hi_open=False),
        mounting=factors.choice('mounting', MOUNTINGS),
        contact_pattern=factors.choice('contact_pattern', CONTACT_PATTERNS),
        profile_crowning=factors.choice('profile_crowning', CROWNINGS),
        reduced_mass=reduced_mass, B_ISO17485=b_grade, Q_v_AGMA=q_v,
        rho_kg_per_mm3=material.number('rho_kg_per_mm3', 1.0e-6, 2.0e-5, unit='kg/mm^3'),
        E_MPa=material.number('E_MPa', 1.0e+4, 1.0e+6, unit='MPa'),
        nu=material.number('nu', 0.0, 0.5),
        sigma_Hlim_MPa=material.number('sigma_Hlim_MPa', 100.0, 3000.0, unit='MPa'),
        sigma_Flim_MPa=material.number('sigma_Flim_MPa', 50.0, 1500.0, unit='MPa'),
        nu_40_mm2_per_s=lubrication.number('nu_40_mm2_per_s', 1.0, 10000.0, unit='mm^2/s'),
        Rz_flank_um=lubrication.number('Rz_flank_um', 0.0, 100.0, unit='um'),
        Rz_root_um=lubrication.number('Rz_root_um', 1.0, 40.0, lo_open=False,
                                      hi_open=False, unit='um'),
        S_Hmin=safety.number('S_Hmin', 0.5, 5.0, lo_open=False, hi_open=False),
        S_Fmin=safety.number('S_Fmin', 0.5, 5.0, lo_open=False, hi_open=False),
        life_optimum=optimum, source=source)
    for reader in (pair, factors, material, lubrication, safety, life, root):
        reader.finish()
    # The values also have to describe one gear pair (ISO 23509 relations).
    check_consistency(data)
    return data
