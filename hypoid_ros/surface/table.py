"""
The response surface in memory and its queries (docs/theory.md section 12).

For each flank the surface holds, on a (speed, torque magnitude) grid, the largest and the
smallest total mesh force over one mesh cycle, linear and (where the linear solution
separates) nonlinear, a validity code per node and the separation torque per speed
(section 12.4). Above the separation torque a query interpolates the linear extremes
bilinearly; below it the nonlinear ones, with the separation boundary as a torque node
(:mod:`hypoid_ros.surface.separating`), when the separating nodes used hold a result, and
otherwise it is undefined (K_v NaN). The rest is exact: K_v = max(F_max, -F_min) / F_bar
(never below 1: the cycle maximum is at least the cycle mean, F_bar), contact loss and
light load below the separation torque. A torque beyond
the range (speed inside it) gives the bound of section 12.5 from the edge column and the
stored stiffness factors, status ``beyond_range_bound``. The scalar query
is pure Python (a few microseconds); the array query is the same arithmetic in numpy, so the
node and the offline analysis get the same numbers.
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from bisect import bisect_right
from dataclasses import dataclass
import math
from typing import Optional

from hypoid_ros.common.conventions import (  # noqa: F401 (the codes of the array query)
    CODE_COAST, CODE_DRIVE, CODE_NONE, FLANK_COAST, flank_code, FLANK_DRIVE, FLANK_NONE,
    FLANK_OF_CODE, FLANKS)
from hypoid_ros.surface.beyond_range import bound_forces
from hypoid_ros.surface.nonlinear_nodes import (
    VALID_LINEAR, VALID_NONLINEAR, VALID_UNDEFINED, VALIDITY_NAMES)
from hypoid_ros.surface.sample import (
    CriticalSpeed, STATUS_BEYOND_RANGE, STATUS_INVALID, STATUS_OK, STATUS_OUT_OF_RANGE,
    SurfaceSample)
from hypoid_ros.surface.separating import separating_values
import numpy as np

# Percentiles of the bound tables (theory 14) and the position of the P95 among them.
BOUND_PERCENTILES = (5.0, 50.0, 95.0)
P95 = 2
# Integer codes of the array query.
CODE_OK, CODE_OUT_OF_RANGE, CODE_INVALID, CODE_BEYOND_RANGE = 0, 1, 2, 3
STATUS_OF_CODE = (STATUS_OK, STATUS_OUT_OF_RANGE, STATUS_INVALID, STATUS_BEYOND_RANGE)


@dataclass(frozen=True)
class FlankTable:
    """Tabulated cycle extremes of one flank; forces in N, torques in N*m."""

    torques_n_m: np.ndarray          # torque magnitudes, ascending, first 0
    force_max_n: np.ndarray          # [speed, torque] largest total mesh force in a cycle
    force_min_n: np.ndarray          # [speed, torque] smallest total mesh force in a cycle
    static_force_per_torque: float   # F_bar / |T| (N per N*m)
    floor_force_n: float             # the gear pair's light-load floor (dynamics reports)
    # Pinion mesh-force components per unit normal force: tangential, radial, axial.
    pinion_direction: tuple
    # [speed, torque] the separating values at the torque nodes below T_sep, as the query
    # gives them from the separating nodes below (the free orbit at zero torque; the
    # linear values at the other nodes).
    nonlinear_force_max_n: np.ndarray
    nonlinear_force_min_n: np.ndarray
    validity: np.ndarray                 # [speed, torque] VALID_* codes (int8)
    separation_fraction: np.ndarray      # [speed, torque] part of the cycle apart
    impact: np.ndarray                   # [speed, torque] impact code (int8)
    separation_torque_n_m: np.ndarray    # [speed] linear contact-loss torque T_sep
    # [speed] max_t (1 + S) and min_t (1 + S): the slopes of the bound beyond the torque
    # range (theory 12.5).
    stiffness_factor_max: np.ndarray
    stiffness_factor_min: np.ndarray
    # Bounds over the assumed ranges (theory 14): [P5, P50, P95][speed, torque] of F_max and
    # of max |F| (the K_v numerator), from the linear model; the share of samples whose
    # linear solution separates.
    force_max_bounds_n: np.ndarray
    peak_abs_bounds_n: np.ndarray
    bound_separating: np.ndarray
    # The separating nodes (theory 12.4, surface.levels): fractions s = T / T_sep of each
    # speed's separation torque, ascending in (0, 1); per [speed, level] the periodic
    # solution's F_max, F_min (NaN where not found), separated part and impact code, and
    # VALID_NONLINEAR where found, else VALID_UNDEFINED; per speed the contact F_max at
    # T_sep (the boundary node s = 1).
    separating_levels: np.ndarray
    level_force_max_n: np.ndarray
    level_force_min_n: np.ndarray
    level_separation_fraction: np.ndarray
    level_impact: np.ndarray
    level_validity: np.ndarray
    # [speed, torque] solver of record (surface.nonlinear_nodes SOLVER_* codes, int8).
    # None: the linear model or the harmonic balance, by the validity.
    solver: Optional[np.ndarray] = None
    # [speed, level] solver of record of the separating nodes: the harmonic balance, the
    # marched motion's statistics (SOLVER_TIME_INTEGRATION, theory 13.9) or none where
    # undefined. None: the harmonic balance wherever nonlinear.
    level_solver: Optional[np.ndarray] = None
    # [speed, level] 1 where two steady motions coexist (surface.two_motions): the level
    # values are the larger motion, ``level_lower_force_*`` the smaller (the harmonic
    # balance's orbit; 0 where one motion). None: one motion everywhere.
    level_two_motions: Optional[np.ndarray] = None
    level_lower_force_max_n: Optional[np.ndarray] = None
    level_lower_force_min_n: Optional[np.ndarray] = None

    def loaded_kv(self, bound=None):
        """
        K_v at the linear-valid nodes with load (contact holds, F_bar > 0), theory 12.4.

        Returns ``(valid, kv)``, both [speed, torque]: the mask of those nodes and K_v,
        NaN at every other node (separating or undefined nodes never enter a K_v peak).
        ``bound``: None for the nominal K_v, else the index into BOUND_PERCENTILES.
        """
        static = self.static_force_per_torque * self.torques_n_m
        valid = (self.validity == VALID_LINEAR) & (static[None, :] > 0.0)
        peak = (np.maximum(self.force_max_n, -self.force_min_n) if bound is None
                else self.peak_abs_bounds_n[bound])
        with np.errstate(divide='ignore', invalid='ignore'):
            kv = peak / static[None, :]
        return valid, np.where(valid, kv, np.nan)


@dataclass(frozen=True)
class SurfaceArrays:
    """Result of an array query; codes index STATUS_OF_CODE and FLANK_OF_CODE."""

    status: np.ndarray
    kv: np.ndarray
    peak_force_n: np.ndarray
    min_force_n: np.ndarray
    static_force_n: np.ndarray
    mesh_frequency_hz: np.ndarray
    flank: np.ndarray
    light_load: np.ndarray
    contact_loss: np.ndarray
    # Index into Surface.critical_speeds, -1 when none (None: not asked for).
    nearest_critical: Optional[np.ndarray]
    validity: np.ndarray             # VALID_* codes, index VALIDITY_NAMES
    separation_fraction: np.ndarray
    impact: np.ndarray
    # As kv and peak_force_n, from the P95 of max |F| (theory 14.3); None: not asked for.
    kv_p95: Optional[np.ndarray]
    peak_force_p95_n: Optional[np.ndarray]
    # True where two steady motions coexist and the numbers are the larger (theory 12.4).
    two_motions: Optional[np.ndarray] = None


def nearest_critical_index(critical_speeds, speed_abs):
    """
    Return the index of the critical speed nearest to ``speed_abs`` [rad/s], else -1.

    ``critical_speeds``: ascending speeds [rad/s]; of two equally near, the lower.
    """
    if not critical_speeds:
        return -1
    i = bisect_right(critical_speeds, speed_abs)
    if i == 0:
        return 0
    if i == len(critical_speeds) or (
            speed_abs - critical_speeds[i - 1] <= critical_speeds[i] - speed_abs):
        return i - 1
    return i


def nearest_critical_index_array(critical_speeds, speed_abs):
    """Array form of :func:`nearest_critical_index` (same comparisons, element-wise)."""
    speed_abs = np.asarray(speed_abs, dtype=float)
    if not len(critical_speeds):
        return np.full(speed_abs.shape, -1, dtype=np.int64)
    crit = np.asarray(critical_speeds, dtype=float)
    k = np.searchsorted(crit, speed_abs, side='right')
    lower = np.clip(k - 1, 0, crit.size - 1)
    upper = np.clip(k, 0, crit.size - 1)
    pick_lower = (k == crit.size) | (
        (k > 0) & (speed_abs - crit[lower] <= crit[upper] - speed_abs))
    return np.where(pick_lower, lower, upper).astype(np.int64)


class Surface:
    """K_v and mesh-force response surface over pinion speed x torque."""

    def __init__(self, speeds_rad_s, tables, pinion_teeth, critical_speeds, zeta,
                 metadata):
        """
        Hold a built or loaded surface.

        ``speeds_rad_s``: ascending speed nodes from 0; ``tables``: {flank: FlankTable};
        ``critical_speeds``: CriticalSpeed items sorted by speed; ``zeta``: the smallest
        modal damping ratio (band widths); ``metadata``: inputs, hash and build facts.
        """
        self.speeds_rad_s = np.asarray(speeds_rad_s, dtype=float)
        self.tables = dict(tables)
        self.pinion_teeth = int(pinion_teeth)
        self.critical_speeds = tuple(sorted(critical_speeds, key=lambda c: c.speed_rad_s))
        self.zeta = float(zeta)
        self.metadata = dict(metadata)
        self._speeds = self.speeds_rad_s.tolist()
        self._critical = [c.speed_rad_s for c in self.critical_speeds]
        # Per loaded flank (zero torque: drive), the criticals of that flank's modes
        # (and those valid for either): positions in critical_speeds and their speeds.
        self._critical_of = {}
        for code, flank in enumerate(FLANKS):
            where = [k for k, c in enumerate(self.critical_speeds) if c.flank in (None, flank)]
            self._critical_of[code] = (where, [self._critical[k] for k in where])
        self._critical_of[CODE_NONE] = self._critical_of[CODE_DRIVE]
        self._flat = {}
        for code, flank in enumerate(FLANKS):
            table = self.tables[flank]
            self._flat[code] = (table.torques_n_m.tolist(), table.force_max_n.tolist(),
                                table.force_min_n.tolist(), table.static_force_per_torque,
                                table.separation_torque_n_m.tolist(), table.pinion_direction,
                                table,
                                table.stiffness_factor_max.tolist(),
                                table.stiffness_factor_min.tolist(),
                                table.peak_abs_bounds_n[P95].tolist())
        self._flat[CODE_NONE] = self._flat[CODE_DRIVE]

    @property
    def speed_range_rad_s(self):
        """Return the covered pinion speed magnitudes (lo, hi) in rad/s."""
        return (self._speeds[0], self._speeds[-1])

    @property
    def torque_range_n_m(self):
        """Return the covered signed torque range (-coast max, drive max) in N*m."""
        return (-float(self.tables[FLANK_COAST].torques_n_m[-1]),
                float(self.tables[FLANK_DRIVE].torques_n_m[-1]))

    def nearest_critical(self, speed_rad_s, flank=None):
        """
        Return the critical speed nearest to |speed_rad_s|, or None when there is none.

        With ``flank`` ('drive', 'coast'; 'none' counts as drive) only the critical speeds
        of that flank's modes are considered.
        """
        if not math.isfinite(speed_rad_s):
            return None
        if flank is None:
            i = nearest_critical_index(self._critical, abs(speed_rad_s))
            return self.critical_speeds[i] if i >= 0 else None
        where, crit = self._critical_of[FLANK_OF_CODE.index(flank)]
        i = nearest_critical_index(crit, abs(speed_rad_s))
        return self.critical_speeds[where[i]] if i >= 0 else None

    def query(self, speed_rad_s, torque_n_m):
        """Return the SurfaceSample at one (speed rad/s, torque N*m); NaN only as K_v."""
        speed = float(speed_rad_s)
        torque = float(torque_n_m)
        if not (math.isfinite(speed) and math.isfinite(torque)):
            return _empty(STATUS_INVALID, FLANK_NONE, None)
        code = flank_code(speed, torque)
        (torques, fmax, fmin, per_torque, t_sep, direction, table, factor_max, factor_min,
         peak_p95) = self._flat[code]
        a = abs(speed)
        t = abs(torque)
        speeds = self._speeds
        nearest = self.nearest_critical(a, FLANK_OF_CODE[code])
        if a > speeds[-1]:
            return _empty(STATUS_OUT_OF_RANGE, FLANK_OF_CODE[code], nearest)
        i = min(bisect_right(speeds, a), len(speeds) - 1) - 1
        ws = (a - speeds[i]) / (speeds[i + 1] - speeds[i])
        separation_torque = (1.0 - ws) * t_sep[i] + ws * t_sep[i + 1]
        if t > torques[-1]:
            # Beyond the torque range: the bound of theory 12.5 from the edge column.
            edge = len(torques) - 1
            f_max, f_min = bound_forces(
                (1.0 - ws) * fmax[i][edge] + ws * fmax[i + 1][edge],
                (1.0 - ws) * fmin[i][edge] + ws * fmin[i + 1][edge], per_torque * t,
                per_torque * torques[edge],
                (1.0 - ws) * factor_max[i] + ws * factor_max[i + 1],
                (1.0 - ws) * factor_min[i] + ws * factor_min[i + 1])
            static = per_torque * t
            peak = f_max if f_max >= -f_min else -f_min
            # Below T_sep the linear model separates and no nonlinear result exists here.
            separating = t < separation_torque
            kind = VALID_UNDEFINED if separating else VALID_LINEAR
            return SurfaceSample(
                status=STATUS_BEYOND_RANGE, kv=math.nan if separating else peak / static,
                peak_force_n=peak, min_force_n=f_min, static_force_n=static,
                mesh_frequency_hz=self.pinion_teeth * a / (2.0 * math.pi),
                flank=FLANK_OF_CODE[code], light_load=separating, contact_loss=separating,
                pinion_force_n=(peak * direction[0], peak * direction[1], peak * direction[2]),
                nearest_critical=nearest, validity=VALIDITY_NAMES[kind],
                # No bounds were sampled beyond the range: the conservative bound stands.
                kv_p95=math.nan if separating else peak / static, peak_force_p95_n=peak)
        j = min(bisect_right(torques, t), len(torques) - 1) - 1
        wt = (t - torques[j]) / (torques[j + 1] - torques[j])
        kind, separated, hit, two = VALID_LINEAR, 0.0, 0, False
        f_max = _bilinear_scalar(fmax, i, j, ws, wt)
        f_min = _bilinear_scalar(fmin, i, j, ws, wt)
        light = t < separation_torque
        upper = False
        if t < separation_torque * table.separating_levels[-1]:
            values = separating_values(table, i, j, ws, t)
            # Above T_sep the separating values stand where they are the upper orbit of a
            # jump region beside contact (theory 12.4), else the linear ones.
            upper = not light and bool(values[6]) and not values[4]
            if light and values[4]:
                kind = VALID_UNDEFINED  # the linear forces stand, for information
            elif light or upper:
                kind = VALID_NONLINEAR
                f_max, f_min, separated, hit, two = (
                    float(values[0]), float(values[1]), float(values[2]), int(values[3]),
                    bool(values[5]))
        static = per_torque * t
        peak = f_max if f_max >= -f_min else -f_min
        # Bounds come from the linear model; where the teeth separate the nominal stands.
        bound = peak if kind == VALID_NONLINEAR else _bilinear_scalar(peak_p95, i, j, ws, wt)
        if kind == VALID_UNDEFINED or static <= 0.0:
            # K_v is a ratio to the static force: none without load (theory 13.7).
            kv, kv_p95 = math.nan, math.nan
        else:
            kv = peak / static
            kv_p95 = bound / static
        nonlinear = kind == VALID_NONLINEAR
        return SurfaceSample(
            status=STATUS_OK, kv=kv, peak_force_n=peak, min_force_n=f_min,
            static_force_n=static,
            mesh_frequency_hz=self.pinion_teeth * a / (2.0 * math.pi),
            flank=FLANK_OF_CODE[code], light_load=light,
            # Without load the teeth float apart (theory 13.7): light load, no contact lost.
            # On the upper orbit above T_sep the teeth part (the larger motion is judged).
            contact_loss=(light and static > 0.0) or (upper and f_min < 0.0),
            pinion_force_n=(peak * direction[0], peak * direction[1], peak * direction[2]),
            nearest_critical=nearest, validity=VALIDITY_NAMES[kind],
            separation_fraction=separated if nonlinear else 0.0,
            impact=hit if nonlinear else 0,
            kv_p95=kv_p95, peak_force_p95_n=bound, two_motions=two)

    def query_arrays(self, speeds_rad_s, torques_n_m, nearest=True, bounds=True):
        """
        Query many points at once (same arithmetic as :meth:`query`).

        For a caller that does not use them, two parts can be left out: ``nearest``, each
        point's nearest critical speed (False: ``nearest_critical`` is None; a bisection
        per point), and ``bounds``, the P95 figures (False: ``kv_p95`` and
        ``peak_force_p95_n`` are None; an interpolation per point).
        """
        speed = np.asarray(speeds_rad_s, dtype=float)
        torque = np.asarray(torques_n_m, dtype=float)
        speed, torque = np.broadcast_arrays(speed, torque)
        shape = speed.shape
        speed = speed.ravel()
        torque = torque.ravel()
        n = speed.size
        valid = np.isfinite(speed) & np.isfinite(torque)
        s = np.where(valid, speed, 0.0)
        q = np.where(valid, torque, 0.0)
        flank = flank_code(s, q).astype(np.int8)
        a = np.abs(s)
        t = np.abs(q)
        out = {k: np.zeros(n) for k in ('kv', 'peak', 'fmin', 'static', 'apart') + (
            ('kv_p95', 'peak_p95') if bounds else ())}
        status = np.where(valid, CODE_OK, CODE_INVALID).astype(np.int8)
        light = np.zeros(n, dtype=bool)
        loss = np.zeros(n, dtype=bool)
        kind = np.zeros(n, dtype=np.int8)
        impact = np.zeros(n, dtype=np.int8)
        two = np.zeros(n, dtype=bool)
        speeds = self.speeds_rad_s
        for code, flank_name in enumerate(FLANKS):
            table = self.tables[flank_name]
            members = valid & ((flank == code) | ((flank == CODE_NONE) & (code == CODE_DRIVE)))
            outside = members & (a > speeds[-1])
            status[outside] = CODE_OUT_OF_RANGE
            status[members & ~outside & (t > table.torques_n_m[-1])] = CODE_BEYOND_RANGE
            idx = np.flatnonzero(members & ~outside)
            if idx.size == 0:
                continue
            torques = table.torques_n_m
            aa, t_query = a[idx], t[idx]
            beyond = t_query > torques[-1]
            # Beyond the range the in-range arithmetic runs at the edge and is replaced below.
            tt = np.where(beyond, torques[-1], t_query)
            i = np.minimum(np.searchsorted(speeds, aa, side='right'), speeds.size - 1) - 1
            j = np.minimum(np.searchsorted(torques, tt, side='right'), torques.size - 1) - 1
            ws = (aa - speeds[i]) / (speeds[i + 1] - speeds[i])
            wt = (tt - torques[j]) / (torques[j + 1] - torques[j])
            sep = table.separation_torque_n_m
            t_sep = (1.0 - ws) * sep[i] + ws * sep[i + 1]
            f_max = _bilinear(table.force_max_n, i, j, ws, wt)
            f_min = _bilinear(table.force_min_n, i, j, ws, wt)
            # Below the separation torque (few points) the level interpolation; above it, up
            # to the top level, where it is the upper orbit of a jump region beside contact.
            near = np.flatnonzero(tt < t_sep * table.separating_levels[-1])
            k = np.full(idx.size, VALID_LINEAR, dtype=np.int8)
            sep_max, sep_min, sep_apart, sep_impact, undefined, sep_two, sep_upper = \
                separating_values(table, i[near], j[near], ws[near], tt[near])
            light_near = tt[near] < t_sep[near]
            upper = ~light_near & sep_upper & ~undefined
            k[near[light_near]] = np.where(undefined[light_near], VALID_UNDEFINED,
                                           VALID_NONLINEAR)
            used = (light_near & ~undefined) | upper
            nl = near[used]
            k[nl] = VALID_NONLINEAR
            f_max[nl] = sep_max[used]
            f_min[nl] = sep_min[used]
            static = table.static_force_per_torque * tt
            peak = np.where(f_max >= -f_min, f_max, -f_min)
            k = k.astype(np.int8)
            # K_v is a ratio to the static force: none without load (theory 13.7).
            no_kv = (k == VALID_UNDEFINED) | (static <= 0.0)
            with np.errstate(divide='ignore', invalid='ignore'):
                out['kv'][idx] = np.where(no_kv, np.nan, peak / static)
            if bounds:
                bound = _bilinear(table.peak_abs_bounds_n[P95], i, j, ws, wt)
                bound[nl] = peak[nl]
                with np.errstate(divide='ignore', invalid='ignore'):
                    out['kv_p95'][idx] = np.where(no_kv, np.nan, bound / static)
                out['peak_p95'][idx] = bound
            out['peak'][idx] = peak
            out['fmin'][idx] = f_min
            out['static'][idx] = static
            out['apart'][idx[nl]] = sep_apart[used]
            impact[idx[nl]] = sep_impact[used]
            two[idx[nl]] = sep_two[used]
            kind[idx] = k
            light[idx] = tt < t_sep
            # Without load the teeth float apart (theory 13.7): light load, no contact lost.
            # On the upper orbit above T_sep the teeth part (the larger motion is judged).
            loss[idx] = (tt < t_sep) & (static > 0.0)
            loss[idx[near[upper]]] = sep_min[upper] < 0.0
            if beyond.any():
                self._bound_arrays(table, idx[beyond], i[beyond], ws[beyond],
                                   t_query[beyond], t_sep[beyond], out, kind, light, loss)
                impact[idx[beyond]] = 0
                two[idx[beyond]] = False
        nearest = self._nearest_arrays(flank, a, valid) if nearest else None
        carries = (status == CODE_OK) | (status == CODE_BEYOND_RANGE)
        mesh = np.where(carries, self.pinion_teeth * a / (2.0 * math.pi), 0.0)
        flank[~valid] = CODE_NONE
        return SurfaceArrays(
            status=status.reshape(shape), kv=out['kv'].reshape(shape),
            peak_force_n=out['peak'].reshape(shape), min_force_n=out['fmin'].reshape(shape),
            static_force_n=out['static'].reshape(shape), mesh_frequency_hz=mesh.reshape(shape),
            flank=flank.reshape(shape), light_load=light.reshape(shape),
            contact_loss=loss.reshape(shape),
            nearest_critical=None if nearest is None else nearest.reshape(shape),
            validity=kind.reshape(shape), separation_fraction=out['apart'].reshape(shape),
            impact=impact.reshape(shape),
            kv_p95=out['kv_p95'].reshape(shape) if bounds else None,
            peak_force_p95_n=out['peak_p95'].reshape(shape) if bounds else None,
            two_motions=two.reshape(shape))

    def _nearest_arrays(self, flank, speed_abs, valid):
        """Index of each point's nearest critical speed of its flank (-1: none, invalid)."""
        nearest = np.full(flank.size, -1, dtype=np.int64)
        for code in (CODE_DRIVE, CODE_COAST):
            where, crit = self._critical_of[code]
            members = (flank == code) | ((flank == CODE_NONE) & (code == CODE_DRIVE))
            if not crit or not members.any():
                continue
            pick = nearest_critical_index_array(crit, speed_abs[members])
            nearest[members] = np.asarray(where)[pick]
        nearest[~valid] = -1
        return nearest

    @staticmethod
    def _bound_arrays(table, idx, i, ws, tt, t_sep, out, kind, light, loss):
        """Array form of the scalar query's bound beyond the torque range (theory 12.5)."""
        per_torque = table.static_force_per_torque
        fmax, fmin = table.force_max_n, table.force_min_n
        factor_max, factor_min = table.stiffness_factor_max, table.stiffness_factor_min
        f_max, f_min = bound_forces(
            (1.0 - ws) * fmax[i, -1] + ws * fmax[i + 1, -1],
            (1.0 - ws) * fmin[i, -1] + ws * fmin[i + 1, -1], per_torque * tt,
            per_torque * table.torques_n_m[-1],
            (1.0 - ws) * factor_max[i] + ws * factor_max[i + 1],
            (1.0 - ws) * factor_min[i] + ws * factor_min[i + 1])
        static = per_torque * tt
        peak = np.where(f_max >= -f_min, f_max, -f_min)
        separating = tt < t_sep
        out['kv'][idx] = np.where(separating, np.nan, peak / static)
        out['peak'][idx] = peak
        if 'kv_p95' in out:
            # No bounds were sampled beyond the range: the conservative bound stands for them.
            out['kv_p95'][idx] = out['kv'][idx]
            out['peak_p95'][idx] = peak
        out['fmin'][idx] = f_min
        out['static'][idx] = static
        out['apart'][idx] = 0.0
        kind[idx] = np.where(separating, VALID_UNDEFINED, VALID_LINEAR)
        light[idx] = separating
        loss[idx] = separating


def _bilinear_scalar(values, i, j, ws, wt):
    """Bilinear interpolation on nested lists (the scalar query's plain-Python path)."""
    lo, hi = values[i], values[i + 1]
    return ((1.0 - wt) * ((1.0 - ws) * lo[j] + ws * hi[j])
            + wt * ((1.0 - ws) * lo[j + 1] + ws * hi[j + 1]))


def _corners(values, i, j):
    """
    Return values[i, j], values[i + 1, j], values[i, j + 1], values[i + 1, j + 1].

    Gathered from the flattened table (a view of a C-ordered one): four ``take`` calls cost
    half of four two-dimensional fancy indexes.
    """
    width = values.shape[1]
    flat = np.ravel(values)
    at = i * width + j
    return flat.take(at), flat.take(at + width), flat.take(at + 1), flat.take(at + (width + 1))


def _bilinear(values, i, j, ws, wt):
    lo_lo, hi_lo, lo_hi, hi_hi = _corners(values, i, j)
    return ((1.0 - wt) * ((1.0 - ws) * lo_lo + ws * hi_lo)
            + wt * ((1.0 - ws) * lo_hi + ws * hi_hi))


def _empty(status, flank, nearest):
    return SurfaceSample(
        status=status, kv=0.0, peak_force_n=0.0, min_force_n=0.0, static_force_n=0.0,
        mesh_frequency_hz=0.0, flank=flank, light_load=False, contact_loss=False,
        pinion_force_n=(0.0, 0.0, 0.0), nearest_critical=nearest, kv_p95=0.0,
        peak_force_p95_n=0.0)


def critical_speed_items(items):
    """Build CriticalSpeed objects from plain dicts (storage form)."""
    return tuple(CriticalSpeed(**item) for item in items)
