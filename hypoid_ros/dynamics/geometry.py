"""
Hypoid pair geometry: ratio identity, mesh point, line of action, static loads.

Everything follows docs/theory.md section 3. Frames: the global frame has x along the
pinion axis and z along the gear axis (shaft angle 90 deg), y = z x x. Positive spin of
either member is the sense in which a positive pinion rotation drives the gear.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from dataclasses import dataclass, replace
import math
import warnings

from hypoid_ros.common.conventions import (  # noqa: F401 (FLANK_* for the callers)
    FLANK_COAST, FLANK_DRIVE, FLANK_NONE, FLANKS)
import numpy as np


class RatioIdentityWarning(UserWarning):
    """The gear data violate z_g/z_p = r_g cos b_g / (r_p cos b_p) (theory 3.1)."""


@dataclass(frozen=True)
class RatioCheck:
    """Result of the hypoid ratio identity check (theory 3.1)."""

    teeth_ratio: float
    geometry_ratio: float
    # 100 * (geometry_ratio / teeth_ratio - 1)
    mismatch_percent: float
    tolerance_percent: float
    # Pinion mean radius (m) that satisfies the identity with the other data unchanged.
    pinion_radius_from_identity_m: float
    choice: str

    @property
    def consistent(self):
        """Tell whether the mismatch is within the tolerance."""
        return abs(self.mismatch_percent) <= self.tolerance_percent


def ratio_check(config):
    """Check the hypoid ratio identity on the data as given (theory 3.1, eq. 3.1)."""
    p, g = config.pinion, config.gear
    teeth = g.teeth / p.teeth
    geometric = (g.mean_radius_m * math.cos(g.spiral_angle_rad)
                 / (p.mean_radius_m * math.cos(p.spiral_angle_rad)))
    derived = (g.mean_radius_m * math.cos(g.spiral_angle_rad) * p.teeth
               / (g.teeth * math.cos(p.spiral_angle_rad)))
    return RatioCheck(teeth_ratio=teeth, geometry_ratio=geometric,
                      mismatch_percent=100.0 * (geometric / teeth - 1.0),
                      tolerance_percent=config.ratio_tolerance_percent,
                      pinion_radius_from_identity_m=derived, choice=config.ratio_identity)


def resolve_ratio_identity(config, warn=True):
    """
    Apply the ``options.ratio_identity`` choice (theory 3.1).

    :returns: ``(config_used, check)``: with ``derive`` the pinion mean radius is replaced by
        the value the identity requires; with ``keep`` the data are unchanged.
    :warns RatioIdentityWarning: when the data as given violate the identity beyond the
        tolerance (issued in both cases, so the user sees what was done).
    """
    check = ratio_check(config)
    if not check.consistent and warn:
        action = ('pinion mean radius set to {:.3f} mm'.format(
            check.pinion_radius_from_identity_m * 1e3) if check.choice == 'derive'
            else 'data kept as given')
        warnings.warn(RatioIdentityWarning(
            'hypoid ratio identity violated: r_g cos b_g / (r_p cos b_p) = {:.3f} against '
            'z_g/z_p = {:.3f} ({:+.1f} %); {}'.format(
                check.geometry_ratio, check.teeth_ratio, check.mismatch_percent, action)),
            stacklevel=2)
    if check.choice == 'derive':
        pinion = replace(config.pinion, mean_radius_m=check.pinion_radius_from_identity_m)
        config = replace(config, pinion=pinion)
    return config, check


@dataclass(frozen=True)
class MeshGeometry:
    """
    Mesh point and line of action in the global frame (theory 3.2, 3.3), SI units.

    ``frame_pinion`` and ``frame_gear`` hold, as rows, the member's tangential (direction
    of its pitch-point velocity for positive spin), radial (axis towards the mesh point)
    and axial (positive spin axis) unit vectors. ``n`` is the unit normal along which the
    pinion pushes the gear on the loaded flank; ``lambda_pinion = r_p x n`` and
    ``lambda_gear = r_g x n`` are the directional rotation radii (m).
    """

    flank: str
    spiral_sign: int
    frame_pinion: np.ndarray
    frame_gear: np.ndarray
    r_pinion: np.ndarray
    r_gear: np.ndarray
    n: np.ndarray
    lambda_pinion: np.ndarray
    lambda_gear: np.ndarray
    # Pitch-plane angle between the members' tangential directions: b_p - b_g (rad).
    offset_angle_rad: float
    # Gear pitch-cone angle that makes the shaft angle exactly 90 deg (rad).
    gear_pitch_cone_used_rad: float
    # Shortest distance between the axes implied by the construction (m).
    implied_offset_m: float
    # Common pitch-plane normal (pinion towards gear) and the members' pitch-cone
    # generators (away from each apex), global frame.
    pitch_normal: np.ndarray
    generator_pinion: np.ndarray
    generator_gear: np.ndarray

    @property
    def pinion_spin_radius_m(self):
        """lambda_p . a_p = r_p cos(a) cos(b_p) (signed: negative on the coast flank)."""
        return float(self.lambda_pinion @ self.frame_pinion[2])

    @property
    def gear_spin_radius_m(self):
        """lambda_g . a_g = r_g cos(a) cos(b_g) (signed: negative on the coast flank)."""
        return float(self.lambda_gear @ self.frame_gear[2])


def mesh_geometry(config, flank=FLANK_DRIVE):
    """
    Build the pitch-plane construction of theory 3.2 for the loaded ``flank``.

    Basis (T, G, N) at the mesh point: T the pinion tangential direction, G the pinion
    pitch-cone generator (away from the apex), N the common pitch-plane normal (pinion to
    gear). The gear's tangential direction is T turned by b_p - b_g in the pitch plane, so
    both members see the article's tooth-frame split exactly.
    """
    if flank not in FLANKS:
        raise ValueError('flank must be one of {}, got {!r}'.format(FLANKS, flank))
    p, g = config.pinion, config.gear
    s = config.spiral_sign
    e_t, e_g, e_n = np.eye(3)
    dp = p.pitch_cone_angle_rad
    eps = p.spiral_angle_rad - g.spiral_angle_rad
    # Pinion frame.
    a_p = math.cos(dp) * e_g - math.sin(dp) * e_n
    rho_p = math.sin(dp) * e_g + math.cos(dp) * e_n
    t_p = np.cross(a_p, rho_p)
    # Gear frame: the pitch plane turned by eps about N.
    t_g = math.cos(eps) * e_t - s * math.sin(eps) * e_g
    g_g = math.cos(eps) * e_g + s * math.sin(eps) * e_t
    dg = math.atan2(math.cos(eps), math.tan(dp))
    away_g = math.cos(dg) * g_g + math.sin(dg) * e_n
    rho_g = math.sin(dg) * g_g - math.cos(dg) * e_n
    a_g = -away_g
    # Tooth normal (theory eq. 3.4): in-plane part at the spiral angle, pressure angle
    # out of the pitch plane; the coast flank mirrors the in-plane part.
    alpha = p.pressure_angle_rad
    m = math.cos(p.spiral_angle_rad) * e_t - s * math.sin(p.spiral_angle_rad) * e_g
    side = 1.0 if flank == FLANK_DRIVE else -1.0
    n = side * math.cos(alpha) * m + math.sin(alpha) * e_n
    # Rotate into the global frame x = a_p, z = a_g.
    e_z = a_g
    rot = np.array([a_p, np.cross(e_z, a_p), e_z])
    frame_p = np.array([t_p, rho_p, a_p]) @ rot.T
    frame_g = np.array([t_g, rho_g, a_g]) @ rot.T
    n = rot @ n
    r_p = p.mean_radius_m * frame_p[1]
    r_g = g.mean_radius_m * frame_g[1]
    offset = abs(float((r_g - r_p)[1]))
    return MeshGeometry(
        flank=flank, spiral_sign=s, frame_pinion=frame_p, frame_gear=frame_g,
        r_pinion=r_p, r_gear=r_g, n=n, lambda_pinion=np.cross(r_p, n),
        lambda_gear=np.cross(r_g, n), offset_angle_rad=eps, gear_pitch_cone_used_rad=dg,
        implied_offset_m=offset, pitch_normal=rot @ e_n, generator_pinion=rot @ e_g,
        generator_gear=rot @ g_g)


def static_mesh_force(config, torque_n_m):
    """
    Compute the static normal mesh force F_bar = |T| / (r_p cos a cos b_p), N (eq. 3.6).

    Vectorised over ``torque_n_m`` (pinion torque, N m). Always >= 0: the loaded flank
    carries compression.
    """
    p = config.pinion
    arm = p.mean_radius_m * math.cos(p.pressure_angle_rad) * math.cos(p.spiral_angle_rad)
    return np.abs(np.asarray(torque_n_m, dtype=float)) / arm


@dataclass(frozen=True)
class MemberForces:
    """
    Force components on one member for a normal force (theory 3.4, 3.5), N.

    Tooth frame (the article's split): tangential F cos a cos b, radial F sin a, along the
    generator F cos a sin b. Bearing frame (rotated by the pitch cone): tangential,
    radial (positive separating, i.e. towards the member's own axis) and axial (positive
    away from the member's pitch-cone apex).
    """

    tooth_tangential: float
    tooth_radial: float
    tooth_axial: float
    bearing_tangential: float
    bearing_radial: float
    bearing_axial: float


def member_forces(geometry, member, normal_force):
    """
    Components on ``member`` ('pinion' or 'gear') of the normal force, N (theory 3.4, 3.5).

    Signed: the tooth-frame generator component and the bearing axial component are
    positive away from the member's apex, the radial components positive when separating.
    """
    if member == 'pinion':
        frame, generator, force = geometry.frame_pinion, geometry.generator_pinion, -1.0
        away = geometry.frame_pinion[2]
    elif member == 'gear':
        frame, generator, force = geometry.frame_gear, geometry.generator_gear, 1.0
        away = -geometry.frame_gear[2]
    else:
        raise ValueError("member must be 'pinion' or 'gear', got {!r}".format(member))
    f = force * normal_force * geometry.n
    # Separating = away from the mate: -N for the pinion, +N for the gear.
    return MemberForces(
        tooth_tangential=abs(float(f @ frame[0])),
        tooth_radial=float(f @ geometry.pitch_normal) * force,
        tooth_axial=float(f @ generator),
        bearing_tangential=abs(float(f @ frame[0])),
        bearing_radial=-float(f @ frame[1]),
        bearing_axial=float(f @ away))


def article_split(member, normal_force):
    """Split F as the article does: F cos a cos b, F sin a, F cos a sin b (theory 3.4)."""
    a, b = member.pressure_angle_rad, member.spiral_angle_rad
    return (normal_force * math.cos(a) * math.cos(b), normal_force * math.sin(a),
            normal_force * math.cos(a) * math.sin(b))


def pinion_flank_split(config, normal_force, flank):
    """
    Return the pinion's share of F on ``flank``: (tangential, radial, axial along the tooth).

    The article's split (F cos a cos b, F sin a, F cos a sin b) with the axial part signed
    positive away from the pinion's apex, as :func:`member_forces`: the spiral's part of the
    normal force points along the generator by the hand of spiral (``spiral_sign``, +1 when
    the drive flank thrusts the pinion away from its apex) and changes sign with the flank,
    the normal force meeting the coast flank from the other side (tested against the tooth
    components of :func:`member_forces` on both flanks and both hands).
    """
    tangential, radial, axial = article_split(config.pinion, normal_force)
    side = 1.0 if flank == FLANK_DRIVE else -1.0
    return tangential, radial, side * config.spiral_sign * axial


def gleason_bearing_forces(member, pitch_cone_rad, normal_force, thrust_sign):
    """
    Compute the standard bevel/hypoid bearing-frame components (theory eq. 3.8), N.

    Returns (radial separating, axial away from apex) for the pressure and spiral angles
    of ``member`` and the pitch-cone angle ``pitch_cone_rad``;
    ``thrust_sign`` = +1 adds the spiral part to the axial force, -1 subtracts it.
    """
    a, b, d = member.pressure_angle_rad, member.spiral_angle_rad, pitch_cone_rad
    axial = normal_force * (math.sin(a) * math.sin(d)
                            + thrust_sign * math.cos(a) * math.sin(b) * math.cos(d))
    radial = normal_force * (math.sin(a) * math.cos(d)
                             - thrust_sign * math.cos(a) * math.sin(b) * math.sin(d))
    return radial, axial
