"""
Build a response surface from the dynamics core (docs/theory.md section 12).

The dynamic solve runs once per speed node and flank: while the teeth stay in contact the
mesh-force harmonics of the physical mesh law are ``te_n + F_bar * stiffness_n`` (a
transmission-error part independent of torque plus a part proportional to the static force,
:mod:`hypoid_ros.dynamics.contact`, theory 13.8), so every torque node is evaluated exactly
from the same harmonics; only the cycle extremes are tabulated. Below each speed's
separation torque the separating nodes sit at fractions of it, solved with the nonlinear
mesh (:mod:`hypoid_ros.surface.levels`, theory 12.4). The bounds over the assumed
ranges (P5/P50/P95, theory 14) add the spread of the samples under the linearised law to
these nominal values, chunk by chunk (:mod:`hypoid_ros.dynamics.uncertainty`).
"""

# Copyright 2026 The hypoid_ros Authors
# Licensed under the Apache License, Version 2.0 (the "License"); you may not use this file except
# in compliance with the License. You may obtain a copy of the License at
# http://www.apache.org/licenses/LICENSE-2.0
# Unless required by applicable law or agreed to in writing, software distributed under the License
# is distributed on an "AS IS" BASIS, WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express
# or implied. See the License for the specific language governing permissions and limitations under
# the License.

from concurrent.futures import as_completed, ProcessPoolExecutor
import dataclasses
import math
import multiprocessing
import time

from hypoid_ros.dynamics import geometry as geo, nonlinear as nl
from hypoid_ros.dynamics.analysis import GearPairAnalysis
from hypoid_ros.dynamics.response import cycle_extrema
from hypoid_ros.dynamics.uncertainty import BoundsSolver
from hypoid_ros.surface import above_boundary, beyond_range, levels as lv
from hypoid_ros.surface import marched_levels as marched
from hypoid_ros.surface import nonlinear_nodes as nln, two_motions, upper_orbits
from hypoid_ros.surface.options import SurfaceOptions
from hypoid_ros.surface.table import FLANKS, FlankTable, P95, Surface
import numpy as np

# Speed nodes per dynamics call: bounds memory and paces the progress report.
_CHUNK = 256


def smallest_modal_damping(analysis):
    """Return the smallest damping ratio -Re(s)/|s| over the poles of both flanks."""
    ratios = []
    for flank in FLANKS:
        poles = analysis.response(flank).poles
        ratios.append(np.min(-poles.real / np.abs(poles)))
    return float(min(ratios))


def speed_grid(speed_max_rad_s, zeta, points_per_width, low_fraction, extra=()):
    """
    Speed nodes (rad/s) from 0 to ``speed_max_rad_s``, docs/theory.md section 12.1.

    Geometric above ``low_fraction * speed_max`` with ratio ``1 + zeta / points_per_width``
    (constant nodes per half-power band 2 zeta n_crit), uniform below with the first
    geometric step; ``extra`` nodes (critical speeds) are inserted.
    """
    low = low_fraction * speed_max_rad_s
    ratio = 1.0 + zeta / points_per_width
    count = int(math.ceil(math.log(speed_max_rad_s / low) / math.log(ratio)))
    geometric = low * ratio ** np.arange(count + 1)
    geometric = geometric[geometric < speed_max_rad_s]
    step = low * (ratio - 1.0)
    uniform = np.linspace(0.0, low, int(math.ceil(low / step)) + 1)[:-1]
    nodes = np.concatenate([uniform, geometric, [speed_max_rad_s],
                            [s for s in extra if 0.0 < s < speed_max_rad_s]])
    nodes = np.unique(nodes)
    # Drop near-duplicates that an inserted node creates (they add nothing but round-off).
    keep = np.concatenate([[True], np.diff(nodes) > 1e-9 * speed_max_rad_s])
    return nodes[keep]


def build_surface(gear_pair, options=None, metadata=None, progress=None, processes=1):
    """
    Build a :class:`~hypoid_ros.surface.table.Surface`.

    :param gear_pair: a GearPairConfig, a path to a gear pair file, or a GearPairAnalysis.
    :param options: :class:`~hypoid_ros.surface.options.SurfaceOptions` (default: defaults).
    :param metadata: extra metadata to store (the input hash, sources).
    :param progress: callable(done, total) called as the build advances.
    :param processes: 2 builds the two flanks side by side in processes of their own (the
        same values; about half the time on two CPUs, a second more for a small surface).
    """
    options = SurfaceOptions() if options is None else options
    started = time.perf_counter()
    analysis = (gear_pair if isinstance(gear_pair, GearPairAnalysis)
                else GearPairAnalysis(gear_pair, warn=False))
    speed_max = options.speed_max_rad_s()
    # Both flanks' modes: the coast line of action changes the stiffness matrix and shifts
    # the modes by several percent (theory 5.4).
    critical = analysis.critical_speeds(
        (0.0, options.speed_max_rpm), flank=FLANKS,
        min_mesh_energy_fraction=options.min_mesh_energy_fraction)
    # The grid resolves the narrowest band: the least damped pole at rest or at a critical.
    zeta = min([smallest_modal_damping(analysis)] + [c.damping_ratio for c in critical])
    speeds = speed_grid(speed_max, zeta, options.points_per_damping_width,
                        options.low_speed_fraction, [c.speed_rad_s for c in critical])
    solver = bounds_solver(analysis, options)
    flanks = _build_flanks(analysis, speeds, options, processes, progress)
    tables = {flank: table for flank, (table, _) in flanks.items()}
    separating = {flank: levels for flank, (_, levels) in flanks.items()}
    items = _with_band_peaks(critical, speeds, tables)
    info = dict(metadata or {})
    info.update({
        'build_seconds': time.perf_counter() - started,
        'options': options.as_dict(),
        'dof_model': analysis.dof_model,
        'damping_model': analysis.damping_model,
        'bound_samples': solver.design.count,
        'bound_damping_cases': len(list(solver.design.cases())),
        # The achieved interpolation error of the separating regime (theory 12.4).
        'separating_error': {flank: {
            'worst_over_tolerance': r.error_ratio, 'worst_n': r.error_n,
            'midpoint_checks': r.checks, 'unchecked_cells': r.unchecked,
            'levels': int(r.levels.size),
            'solved_share': float(r.solved.mean()),
            'marched_share': r.marched_share, 'marched_periodic_share': r.periodic_share,
            'defined_share': float((r.solved | r.marched).mean()),
            'two_motion_nodes': int(r.two_motions.sum()),
            'two_motion_marches': r.two_motion_marches,
            'upper_orbit_nodes': int(r.upper_orbits.sum()),
            'upper_orbit_solves': r.upper_orbit_solves}
            for flank, r in separating.items()},
    })
    return Surface(speeds, tables, analysis.pinion_teeth, items, zeta, info)


def build_flank(analysis, flank, speeds, options, chunk_done=None):
    """
    Return (FlankTable, separating levels) of ``flank`` over ``speeds`` (rad/s).

    A flank's table depends on nothing of the other flank's: the two build side by side.
    ``chunk_done()`` is called after each chunk of speed nodes.
    """
    per_torque = float(analysis.static_force(1.0))
    floor = float(analysis.floor_force)
    solver = bounds_solver(analysis, options)
    free_orbit_fits = nl.unloaded_orbit_fits(analysis.excitation, analysis.config.backlash_m)
    chunks = speed_chunks(speeds)
    # Contact values of the physical mesh law (theory 13.8), the same law as the
    # separating nodes; the linearisation of section 7 gives the bounds' spread (14).
    responses = [analysis.response_at(chunk, flank) for chunk in chunks]
    every = [analysis.contact_harmonics(chunk, flank, response)
             for chunk, response in zip(chunks, responses)]
    t_sep = np.concatenate([nln.separation_torque(h, per_torque) for h in every])
    boundary_max = nln.boundary_force_max(every, t_sep, per_torque)
    balance, march = nln.balance_of(analysis, flank), nln.march_of(analysis, flank)
    levels = lv.solve_levels(
        balance, speeds, t_sep, per_torque,
        (nln.boundary_coefficients(every, t_sep, per_torque), boundary_max),
        options.separating_level_cells, options.separating_tolerance_fraction,
        options.separating_tolerance_n, options.separating_min_level_step,
        options.separating_max_depth, options.separating_check_every,
        options.separating_low_halvings)
    levels = marched.with_marched(
        levels, march, speeds, per_torque * t_sep,
        options.separating_march_every, options.separating_march_periods,
        options.separating_march_window, options.separating_march_retry)
    levels = two_motions.with_two_motions(
        levels, march, speeds, per_torque * t_sep,
        options.separating_two_motion_every, options.separating_march_periods,
        options.separating_march_window, options.separating_tolerance_fraction,
        options.separating_tolerance_n)
    levels = above_boundary.with_contact_above(
        levels, above_boundary.levels_above(options.separating_levels_above,
                                            options.separating_step_above),
        every, t_sep, per_torque)
    levels = upper_orbits.with_upper_orbits(
        levels, balance, march, speeds, per_torque * t_sep,
        options.separating_two_motion_every, options.separating_march_periods,
        options.separating_march_window, options.separating_tolerance_fraction,
        options.separating_tolerance_n, options.separating_fold_every)
    torques = np.linspace(0.0, options.torque_max_n_m(flank),
                          options.torque_node_count(flank))
    static = per_torque * torques
    f_max, f_min, s_max, s_min, bounds = [], [], [], [], []
    for chunk, harmonics, response in zip(chunks, every, responses):
        extrema = cycle_extrema(harmonics.coefficients(static), static[None, :],
                                n_phase=options.phase_samples)
        f_max.append(extrema.peak)
        f_min.append(extrema.minimum)
        linearised = analysis.harmonics(chunk, flank, response)
        bounds.append(solver.bounds(flank, chunk, static, linearised, extrema.peak,
                                    extrema.minimum))
        factors = beyond_range.stiffness_factors(harmonics, options.phase_samples)
        s_max.append(factors[0])
        s_min.append(factors[1])
        if chunk_done:
            chunk_done()
    f_max, f_min = np.concatenate(f_max), np.concatenate(f_min)
    solved = levels.solved | levels.marched
    table = FlankTable(
        torques_n_m=torques, force_max_n=f_max, force_min_n=f_min,
        static_force_per_torque=per_torque, floor_force_n=floor,
        pinion_direction=tuple(float(v) for v in geo.pinion_flank_split(
            analysis.config, 1.0, flank)),
        nonlinear_force_max_n=f_max.copy(), nonlinear_force_min_n=f_min.copy(),
        validity=np.where(f_min < 0.0, nln.VALID_UNDEFINED, nln.VALID_LINEAR).astype(
            np.int8),
        separation_fraction=np.zeros_like(f_max),
        impact=np.zeros(f_max.shape, dtype=np.int8),
        solver=np.full(f_max.shape, nln.SOLVER_LINEAR, dtype=np.int8),
        separation_torque_n_m=t_sep,
        stiffness_factor_max=np.concatenate(s_max),
        stiffness_factor_min=np.concatenate(s_min),
        force_max_bounds_n=np.concatenate([b.force_max_n for b in bounds], axis=1),
        peak_abs_bounds_n=np.concatenate([b.peak_abs_n for b in bounds], axis=1),
        bound_separating=np.concatenate([b.separating for b in bounds]),
        separating_levels=levels.levels,
        level_force_max_n=np.where(solved, levels.force_max_n, 0.0),
        level_force_min_n=np.where(solved, levels.force_min_n, 0.0),
        level_separation_fraction=np.where(solved, levels.separation_fraction, 0.0),
        level_impact=np.where(solved, levels.impact, 0).astype(np.int8),
        level_validity=np.where(solved, nln.VALID_NONLINEAR, nln.VALID_UNDEFINED).astype(
            np.int8),
        level_solver=np.select(
            [levels.upper_orbits, levels.two_motions, levels.solved, levels.marched],
            [nln.SOLVER_HARMONIC_BALANCE, nln.SOLVER_TIME_INTEGRATION,
             nln.SOLVER_HARMONIC_BALANCE, nln.SOLVER_TIME_INTEGRATION],
            nln.SOLVER_LINEAR).astype(np.int8),
        level_two_motions=levels.two_motions.astype(np.int8),
        level_lower_force_max_n=np.where(levels.two_motions, levels.lower_force_max_n, 0.0),
        level_lower_force_min_n=np.where(levels.two_motions, levels.lower_force_min_n, 0.0))
    table = nln.zero_torque_nodes(table, free_orbit_fits)
    return lv.torque_nodes_below_separation(table), levels


def speed_chunks(speeds):
    """Return the speed nodes in the chunks a dynamics call takes."""
    return [speeds[i:i + _CHUNK] for i in range(0, len(speeds), _CHUNK)]


def bounds_solver(analysis, options):
    """Return the BoundsSolver of the options' samples and damping levels (theory 14)."""
    return BoundsSolver(analysis, options.uncertainty_samples, options.damping_levels,
                        options.bound_phase_samples)


def _build_flanks(analysis, speeds, options, processes, progress):
    """
    Return {flank: build_flank(...)}: in this process, or one process per flank.

    The processes are spawned (a fresh interpreter, safe beside the threads of a caller
    such as a ROS node); each reports its chunks when its flank is done.
    """
    total = len(FLANKS) * len(speed_chunks(speeds))
    done = 0

    def chunk_done():
        nonlocal done
        done += 1
        if progress:
            progress(done, total)
    if processes < 2:
        return {flank: build_flank(analysis, flank, speeds, options, chunk_done)
                for flank in FLANKS}
    built = {}
    context = multiprocessing.get_context('spawn')
    with ProcessPoolExecutor(max_workers=min(processes, len(FLANKS)),
                             mp_context=context) as pool:
        futures = {pool.submit(build_flank, analysis, flank, speeds, options): flank
                   for flank in FLANKS}
        for future in as_completed(futures):
            built[futures[future]] = future.result()
            for _ in speed_chunks(speeds):
                chunk_done()
    return {flank: built[flank] for flank in FLANKS}


def _with_band_peaks(critical, speeds, tables):
    """
    Attach to each critical speed the highest K_v in its own half-power band (any torque).

    Nominal (``kv_peak``) and P95 over the assumed ranges (``kv_peak_p95``, theory 14).
    The band is ``n_c (1 +/- zeta_c)`` with the mode's own damping ratio, on the table of
    the flank the critical speed belongs to. Only linear-valid loaded nodes count (theory
    12.4): a node where the linear solution separates, or where nothing is known, never
    makes a band dangerous.
    """
    items = []
    loaded_kv = {flank: (table.loaded_kv(), table.loaded_kv(P95))
                 for flank, table in tables.items()}
    for c in critical:
        zeta = c.damping_ratio
        band = (speeds >= c.speed_rad_s * (1.0 - zeta)) & (speeds <= c.speed_rad_s * (1.0 + zeta))
        peak, peak_p95 = (_band_peak(band, valid, kv) for valid, kv in loaded_kv[c.flank])
        items.append(dataclasses.replace(
            c, speed_rad_s=float(c.speed_rad_s), frequency_hz=float(c.frequency_hz),
            mode_index=int(c.mode_index), harmonic=int(c.harmonic), flank=str(c.flank),
            damping_ratio=float(zeta), mesh_energy_fraction=float(c.mesh_energy_fraction),
            kv_peak=peak, kv_peak_p95=peak_p95))
    return items


def _band_peak(band, valid, kv):
    """Highest K_v over the valid nodes of the speed band (at least 1: no dynamic load)."""
    if band.any() and valid[band].any():
        return max(1.0, float(np.nanmax(kv[band])))
    return 1.0
