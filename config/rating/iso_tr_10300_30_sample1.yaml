# ISO/TR 10300-30:2024, Annex A, Sample 1: spiral bevel gear pair without offset, rated
# by ISO 10300 Method B1 (drive flank). Inputs as transcribed in the public implementation
# afuentesaz/AGMAStandards (ISO10300Calc); docs/rating.md lists the published results the
# tests check. Keys follow the standard's symbols, units in the names. Write large numbers
# with an explicit exponent sign (5.0e+7): YAML 1.1 reads 5.0e7 as text.

pair:
  z_1: 14
  z_2: 39
  Sigma_deg: 90.0
  a_mm: 0.0
  T_1_N_m: 300.0
  n_1_rpm: 1200.0
  R_e2_mm: 93.973
  b_mm: 25.4
  b_eff_to_b: 0.85
  m_mn_mm: 3.213
  alpha_nD_deg: 20.0
  alpha_nC_deg: 20.0
  alpha_lim_deg: 0.0
  r_c0_mm: 114.3
  k_hfp: 1.25

pinion:
  d_m_mm: 54.918
  delta_deg: 19.747
  beta_m_deg: 35.0
  h_am_mm: 4.837
  h_fm_mm: 2.393
  x_hm: 0.505
  x_sm: 0.036
  rho_a0_mm: 0.8
  s_pr_mm: 0.0
  f_pt_um: 12.0
  # The report rates at the endurance limit (Z_NT = Y_NT = 1.0): any N_L at or beyond
  # both knees on the optimum reading (docs/rating.md section 6).
  N_L_cycles: 5.0e+7

wheel:
  d_m_mm: 152.987
  delta_deg: 70.253
  beta_m_deg: 35.0
  h_am_mm: 1.590
  h_fm_mm: 5.640
  x_hm: -0.505
  x_sm: -0.055
  rho_a0_mm: 1.2
  s_pr_mm: 0.0
  f_pt_um: 26.0
  N_L_cycles: 5.0e+7

factors:
  K_A: 1.1
  mounting: one_cantilever
  contact_pattern: light_load
  profile_crowning: low
  reduced_mass: solid_blanks

material:
  rho_kg_per_mm3: 7.86e-6
  E_MPa: 210000.0
  nu: 0.3
  sigma_Hlim_MPa: 1500.0
  sigma_Flim_MPa: 480.0

lubrication:
  nu_40_mm2_per_s: 150.0
  Rz_flank_um: 8.0
  Rz_root_um: 16.0

safety:
  S_Hmin: 1.0
  S_Fmin: 1.3

life:
  optimum: true
