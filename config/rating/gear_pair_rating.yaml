# Rating data of the bundled gear pair: the example pair of the article "Dynamic Load
# Calculation for Hyperboloid Gears", a hypoid pair with 45 mm offset. Keys follow
# ISO 10300's symbols, units in the names (docs/rating.md section 2).
#
# The article's geometry is entered once, in the gear pair file the dynamic model reads:
# teeth, mean pitch diameters, pitch-cone, spiral and pressure angles, face width, cutter
# diameter, offset, shaft angle, load torque, polar inertias and accuracy grade come from
# there (hypoid_ros.rating.data.shared_geometry) and must not be repeated here. Every value
# below is ASSUMED (not in the article); the comment gives the reasoning. Write large numbers
# with an explicit exponent sign (1.0e+8): YAML 1.1 reads 1.0e8 as text.

gear_pair: ../gear_pair.yaml

pair:
  # ASSUMED: a rating speed inside the article's speed range; `report` compares K_v over
  # the whole range.
  n_1_rpm: 3000.0
  # ASSUMED: outer cone distance of the wheel = mean cone distance d_m2 / (2 sin delta_2)
  # + half the face width = 121.65 + 15.
  R_e2_mm: 136.65
  # ASSUMED: effective face width 85 % of b, the usual contact pattern (as in
  # ISO/TR 10300-30 Sample 1).
  b_eff_to_b: 0.85
  # Normal module at the mean point, which both members share (ISO 23509; checked by
  # hypoid_ros.rating.consistency to 0.5 %): d_m cos beta_m / z of the geometry the rating
  # takes from the gear pair file after its `ratio_identity` choice. With `derive` the
  # pinion's d_m1 = 77.223 mm gives 77.223 cos 50 / 10 and the wheel's 235 cos 30 / 41 the
  # same 4.96380 mm. (The article's pinion diameter, 57.5 mm, would give 3.696 mm: the
  # article's data violate the hypoid ratio identity, docs/theory.md 3.1.)
  m_mn_mm: 4.9638
  # ASSUMED: one pressure angle per flank in the article, read as the effective angle, so
  # the limit pressure angle is 0.
  alpha_lim_deg: 0.0
  # ASSUMED: basic crown gear dedendum factor 1.25 (usual generating tool).
  k_hfp: 1.25

# ASSUMED (tooth depth): the usual hypoid proportions for a 10-tooth pinion: working depth
# 2 m_mn split by the profile shift x_hm1 = -x_hm2 = 0.35 (h_am1 = 1.35 m_mn,
# h_am2 = 0.65 m_mn), clearance 0.25 m_mn (h_fm = mating h_am + 0.25 m_mn, i.e.
# h_fm = (k_hfp - x_hm) m_mn with k_hfp = 1.25), no thickness modification, tool edge
# radius 0.25 m_mn, no protuberance. With m_mn = 4.9638 mm: h_am1 = 6.701, h_am2 = 3.226,
# h_fm1 = 0.9 m_mn = 4.467, h_fm2 = 1.6 m_mn = 7.942, rho_a0 = 1.241 mm.
# ASSUMED (accuracy): single pitch deviation of ISO 17485 grade 6 (the article's grade),
# f_pt = (0.003 d_m + 0.3 m_mn + 5) 2^((B-4)/2) um with the rating's d_m:
# pinion 2 (0.003 x 77.223 + 0.3 x 4.9638 + 5) = 13.44 um,
# wheel 2 (0.003 x 235 + 0.3 x 4.9638 + 5) = 14.39 um.
# ASSUMED (life): 1e8 pinion cycles (about 560 h at 3000 rpm), the wheel's u times fewer.
pinion:
  h_am_mm: 6.701
  h_fm_mm: 4.467
  x_hm: 0.35
  x_sm: 0.0
  rho_a0_mm: 1.241
  s_pr_mm: 0.0
  f_pt_um: 13.44
  N_L_cycles: 1.0e+8

wheel:
  h_am_mm: 3.226
  h_fm_mm: 7.942
  x_hm: -0.35
  x_sm: 0.0
  rho_a0_mm: 1.241
  s_pr_mm: 0.0
  f_pt_um: 14.39
  N_L_cycles: 2.44e+7

factors:
  # ASSUMED: the article's load torque is the nominal torque of a uniform drive.
  K_A: 1.0
  # ASSUMED: an overhung automotive pinion, a straddle-mounted ring gear; contact pattern
  # checked under a light test load.
  mounting: one_cantilever
  contact_pattern: light_load
  # ASSUMED: low profile crowning.
  profile_crowning: low
  # solid_blanks: Method B's reduced mass from solid discs of the mean diameters (the
  # standard's default); `inertias` uses the article's polar inertias from the gear pair
  # file, whose pinion value is about 60 times that of a solid disc of the face width and
  # the derived mean diameter.
  reduced_mass: solid_blanks
  # ASSUMED: AGMA transmission accuracy number of grade 6 by the usual conversion
  # Q_v = 17 - ISO grade.
  Q_v_AGMA: 11

# ASSUMED: case-hardened steel (ISO 6336-5 quality MQ), as usual for hypoid pairs.
material:
  rho_kg_per_mm3: 7.85e-6
  E_MPa: 210000.0
  nu: 0.3
  sigma_Hlim_MPa: 1500.0
  sigma_Flim_MPa: 480.0

# ASSUMED: an SAE 75W-90 hypoid oil; lapped flanks, ground-free roots.
lubrication:
  nu_40_mm2_per_s: 100.0
  Rz_flank_um: 6.0
  Rz_root_um: 16.0

# ASSUMED: the minimum safety factors of ISO/TR 10300-30 Sample 1.
safety:
  S_Hmin: 1.0
  S_Fmin: 1.3

# ASSUMED: no optimum-conditions claim: beyond their knees the life factors fall to 0.85 at
# 1e10 cycles.
life:
  optimum: false
