# ISO/TR 10300-30:2024, Annex B, Sample 2: hypoid gear pair with offset a = 15 mm, rated by
# ISO 10300 Method B1 (drive flank). Inputs and published results as transcribed in the public
# implementation afuentesaz/AGMAStandards (ISO10300Calc); docs/rating.md section 10 lists the
# published results the tests check. Keys follow the standard's symbols, units in the names.
#
# Taken as in Sample 1 (config/rating/iso_tr_10300_30_sample1.yaml), the transcription giving
# them "as Sample 1": the shaft angle, density, mounting, contact pattern, profile crowning,
# lubricant, roughness, elasticity, the minimum safety factors and the endurance-limit life
# (Z_NT = Y_NT = 1). Not given in the transcription and ASSUMED: no protuberance
# (s_pr = 0). The addendum modifications x_hm1 = -x_hm2 = 0.30 are the transcription's, derived
# there from the addenda (x_hm = h_am / m_mn - 1 with the mean addendum of the pair).
#
# The outer wheel size is entered as d_e2 and m_et2 (d_e2 = z_2 m_et2 = 170.0 mm); the
# transcription's outer cone distance R_e = 89.600 mm is not entered: the wheel's pitch cone
# gives R_e2 = d_e2 / (2 sin delta_2) = 91.47 mm (= R_m2 + b/2 = 91.34 mm to 0.15 %), so
# 89.600 mm is not the wheel's outer cone distance. It enters only Method C's v_et2.
# The offset angles and the effective pressure angles are the report's and are checked
# against the ones the geometry gives (hypoid_ros/rating/hypoid_inputs.py).

pair:
  z_1: 13
  z_2: 42
  Sigma_deg: 90.0
  a_mm: 15.0
  zeta_mp_deg: 11.390
  zeta_m_deg: 10.603
  zeta_R_deg: 10.319
  T_1_N_m: 250.0
  n_1_rpm: 1200.0
  d_e2_mm: 170.0
  m_et2_mm: 4.048
  b_mm: 30.0
  b_eff_to_b: 0.85
  m_mn_mm: 2.640
  alpha_nD_deg: 17.748
  alpha_nC_deg: 22.252
  alpha_lim_deg: -2.252
  alpha_eD_deg: 20.0
  alpha_eC_deg: 20.0
  r_c0_mm: 63.5
  k_hfp: 1.25

pinion:
  d_m_mm: 53.384
  delta_deg: 21.291
  beta_m_deg: 50.0
  h_am_mm: 3.432
  h_fm_mm: 2.508
  x_hm: 0.30
  x_sm: 0.038
  rho_a0_mm: 0.8
  s_pr_mm: 0.0
  f_pt_um: 11.6
  # Endurance limit, as Sample 1 (docs/rating.md section 6).
  N_L_cycles: 5.0e+7

wheel:
  d_m_mm: 141.877
  delta_deg: 68.321
  beta_m_deg: 38.610
  h_am_mm: 1.848
  h_fm_mm: 4.092
  x_hm: -0.30
  x_sm: -0.062
  rho_a0_mm: 1.2
  s_pr_mm: 0.0
  f_pt_um: 23.5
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
