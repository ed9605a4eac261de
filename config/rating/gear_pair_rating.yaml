# Rating data of the bundled gear pair (config/gear_pair.yaml): the example pair of the
# article "Dynamic Load Calculation for Hyperboloid Gears", a hypoid pair with 45 mm offset.
# Keys follow ISO 10300's symbols, units in the names (docs/rating.md section 2).
#
# Every value marked ARTICLE is the article's (the same number as in config/gear_pair.yaml;
# test/rating/test_gear_pair_rating.py checks they agree). Every value marked ASSUMED is not
# in the article; the comment gives the reasoning. Write large numbers with an explicit
# exponent sign (1.0e+8): YAML 1.1 reads 1.0e8 as text.

pair:
  z_1: 10                 # ARTICLE
  z_2: 41                 # ARTICLE
  Sigma_deg: 90.0         # ARTICLE
  a_mm: 45.0              # ARTICLE (hypoid offset)
  T_1_N_m: 100.0          # ARTICLE (load torque)
  # ASSUMED: a rating speed inside the article's speed range; `report` compares K_v over
  # the whole range.
  n_1_rpm: 3000.0
  # ASSUMED: outer cone distance of the wheel = mean cone distance d_m2 / (2 sin delta_2)
  # + half the face width = 121.65 + 15.
  R_e2_mm: 136.65
  b_mm: 30.0              # ARTICLE (face width)
  # ASSUMED: effective face width 85 % of b, the usual contact pattern (as in
  # ISO/TR 10300-30 Sample 1).
  b_eff_to_b: 0.85
  # ASSUMED: the article's data violate the hypoid ratio identity (docs/theory.md 3.1),
  # so the pinion (d_m1 cos beta_m1 / z_1 = 3.696 mm) and the wheel (4.964 mm) give
  # different normal modules. The pinion's is used: the rating's forces then equal the
  # dynamic model's (which keeps the pinion radius as given) and the weaker member's tooth
  # form is the consistent one.
  m_mn_mm: 3.696
  alpha_nD_deg: 22.5      # ARTICLE
  alpha_nC_deg: 22.5      # ARTICLE
  # ASSUMED: one pressure angle per flank in the article, read as the effective angle, so
  # the limit pressure angle is 0.
  alpha_lim_deg: 0.0
  r_c0_mm: 76.2           # ARTICLE (cutter diameter 152.4 mm)
  # ASSUMED: basic crown gear dedendum factor 1.25 (usual generating tool).
  k_hfp: 1.25

# ASSUMED (tooth depth): the usual hypoid proportions for a 10-tooth pinion: working depth
# 2 m_mn split by the profile shift x_hm1 = -x_hm2 = 0.35 (h_am1 = 1.35 m_mn,
# h_am2 = 0.65 m_mn), clearance 0.25 m_mn (h_fm = mating h_am + 0.25 m_mn), no thickness
# modification, tool edge radius 0.25 m_mn, no protuberance.
# ASSUMED (accuracy): single pitch deviation of ISO 17485 grade 6 (the article's grade),
# f_pt = (0.003 d_m + 0.3 m_mn + 5) 2^((B-4)/2) um.
# ASSUMED (life): 1e8 pinion cycles (about 560 h at 3000 rpm), the wheel's u times fewer.
pinion:
  d_m_mm: 57.5            # ARTICLE (mean pitch diameter)
  delta_deg: 15.0         # ARTICLE
  beta_m_deg: 50.0        # ARTICLE
  h_am_mm: 4.990
  h_fm_mm: 3.326
  x_hm: 0.35
  x_sm: 0.0
  rho_a0_mm: 0.924
  s_pr_mm: 0.0
  f_pt_um: 12.6
  N_L_cycles: 1.0e+8
  J_kg_m2: 0.05           # ARTICLE (read only with reduced_mass: inertias)

wheel:
  d_m_mm: 235.0           # ARTICLE
  delta_deg: 75.0         # ARTICLE
  beta_m_deg: 30.0        # ARTICLE
  h_am_mm: 2.402
  h_fm_mm: 5.914
  x_hm: -0.35
  x_sm: 0.0
  rho_a0_mm: 0.924
  s_pr_mm: 0.0
  f_pt_um: 13.6
  N_L_cycles: 2.44e+7
  J_kg_m2: 0.80           # ARTICLE (read only with reduced_mass: inertias)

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
  # standard's default); `inertias` uses the article's polar inertias J_kg_m2 above, whose
  # pinion value is 50 times a solid disc's (see config/gear_pair.yaml).
  reduced_mass: solid_blanks
  B_ISO17485: 6           # ARTICLE (accuracy grade 6)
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
