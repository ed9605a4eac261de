# Response surface coverage and resolution (docs/theory.md section 12). These options are
# part of the surface's input hash: a surface built with other options is rebuilt, never
# used silently.
surface:
  # Pinion speed magnitudes 0 .. speed_max_rpm; above it a query is out of range.
  speed_max_rpm: 10000.0
  # Pinion torque magnitudes per flank (drive: power from pinion to gear; coast: overrun).
  # At least 1.25 times the pair's rated torque on each flank (docs/theory.md section 12.5):
  # 635.5 N*m from config/rating/gear_pair_rating.yaml, so 794.4 N*m at least. Beyond the
  # range a query returns a conservative bound flagged beyond_range_bound.
  # 812.5 = 52 x 15.625 (drive) = 104 x 7.8125 (coast): the node spacings of the former
  # 500 / 250 N*m tables, so every former node stays a node and in-range answers are
  # unchanged (1.28 times the rated torque).
  drive_torque_max_n_m: 812.5
  coast_torque_max_n_m: 812.5
  # Speed nodes per damping width zeta_min * n (zeta_min: the least damped mode). Peaks are
  # 2 zeta n_crit wide, so a geometric grid with this density resolves each of them.
  points_per_damping_width: 8.0
  # Below this fraction of speed_max the grid is uniform (K_v is close to 1 there).
  low_speed_fraction: 0.001
  # Torque nodes from 0 to the maximum: drive (and coast when coast_torque_nodes is 0),
  # and coast (the former spacings, above).
  torque_nodes: 53
  coast_torque_nodes: 105
  # Phase samples per mesh cycle before the Newton refinement of the cycle extremes.
  phase_samples: 256
  # Critical speeds of modes with less than this share of strain energy in the mesh are not
  # listed (the mesh hardly excites them).
  min_mesh_energy_fraction: 0.01
  # Separating regime (docs/theory.md section 12.4): the separating nodes sit at fractions
  # of each speed's separation torque, [0, 1] in separating_level_cells equal cells to
  # start with, the two at each end halved; a cell between two levels is split at its midpoint
  # while the interpolated F_max or F_min there differs from the harmonic balance by more
  # than max(fraction x F_max, force) at any checked speed node (every
  # separating_check_every-th); cells narrower than the smallest step (a fraction of the
  # separation torque) are not split, and a cell of the base levels at most
  # separating_max_depth times.
  separating_level_cells: 10
  # Below the lowest of those, this many levels more, each half the one above (3: 0.025,
  # 0.0125, 0.00625): near zero torque the rattle impacts do not fade with the load.
  separating_low_halvings: 3
  separating_tolerance_fraction: 0.005
  separating_tolerance_n: 22.0
  separating_min_level_step: 0.0125
  separating_max_depth: 1
  separating_check_every: 8
  # Level nodes where no periodic solution is found take the statistics of the marched
  # motion (docs/theory.md 13.9): each run of them along a level marched at its ends and
  # every separating_march_every-th node, for separating_march_periods mesh periods, the
  # statistics over the last separating_march_window (0 periods: no march, undefined).
  separating_march_every: 16
  separating_march_periods: 150
  separating_march_window: 100
  # A marched node whose window never saw the steady motion (the teeth still floating in the
  # backlash: at low speed a point marches few of its long mesh periods) is marched again
  # separating_march_retry times longer (1: not again).
  separating_march_retry: 4
  # Where the harmonic balance settled on an orbit a larger steady motion may coexist (a
  # rattle): every separating_two_motion_every-th speed node's orbits are marched from the
  # contact start too, and every orbit node around one where the march is larger (or next
  # to a marched node); such a node holds the larger motion and is flagged (0: no check).
  separating_two_motion_every: 8
  # The upper periodic orbit of a jump region reaches above the separation torque, beside
  # contact: separating_levels_above levels above the boundary, 1 + k x separating_step_above
  # of T_sep, where the upper branch is followed (0: none, contact values above T_sep).
  separating_levels_above: 6
  separating_step_above: 0.05
  # The upper branch is also seeded from the continuation of the periodic solution through
  # its folds at every separating_fold_every-th speed node above 2000 rpm (0: not).
  separating_fold_every: 64
  # K_v bounds P5/P50/P95 (docs/theory.md section 14): Latin-hypercube samples of the
  # assumed ranges (gear_pair.yaml, assumed.uncertainty), damping-ratio levels they are
  # solved at, and phase samples per cycle of each sample's extremes.
  uncertainty_samples: 64
  damping_levels: 8
  bound_phase_samples: 32
