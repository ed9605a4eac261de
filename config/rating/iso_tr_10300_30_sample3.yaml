# ISO/TR 10300-30:2024, Annex C, Sample 3: hypoid gear pair with the larger offset
# a = 31.75 mm (face contact ratio below 1), rated by ISO 10300 Method B1 (drive flank).
# Inputs and published results as transcribed in the public implementation
# afuentesaz/AGMAStandards (ISO10300Calc); docs/rating.md section 10 lists the published
# results the tests check. Keys follow the standard's symbols, units in the names.
#
# Taken as in Sample 1 (config/rating/iso_tr_10300_30_sample1.yaml), the transcription giving
# them so: the shaft angle, density, mounting, contact pattern, profile crowning, elasticity,
# the minimum safety factors and the endurance-limit life (Z_NT = Y_NT = 1). ASSUMED: no
# protuberance (s_pr = 0).
#
# The outer wheel size is entered as m_et2 = 4.997 mm (d_e2 = z_2 m_et2 = 169.90 mm). The
# transcription's "d_e2 = 95.168 mm" is the wheel's outer cone distance R_e2 (= R_m2 + b/2 =
# 95.17 mm, and 2 R_e2 sin delta_2 = 169.90 mm = z_2 m_et2), so it is entered as R_e2_mm and
# checked against m_et2; its "R_e = 76.756 mm" fits neither member's pitch cone and is not
# entered.

pair:
  z_1: 9
  z_2: 34
  Sigma_deg: 90.0
  a_mm: 31.75
  zeta_mp_deg: 23.981
  zeta_m_deg: 21.647
  zeta_R_deg: 21.647
  T_1_N_m: 250.0
  n_1_rpm: 4500.0
  R_e2_mm: 95.168
  m_et2_mm: 4.997
  b_mm: 26.0
  b_eff_to_b: 0.85
  m_mn_mm: 4.028
  alpha_nD_deg: 15.868
  alpha_nC_deg: 24.132
  alpha_lim_deg: -4.132
  alpha_eD_deg: 20.0
  alpha_eC_deg: 20.0
  r_c0_mm: 76.0
  k_hfp: 1.25

pinion:
  d_m_mm: 51.258
  delta_deg: 24.763
  beta_m_deg: 44.991
  h_am_mm: 5.840
  h_fm_mm: 3.222
  x_hm: 0.450
  x_sm: 0.040
  rho_a0_mm: 0.8
  s_pr_mm: 0.0
  f_pt_um: 12.0
  N_L_cycles: 5.0e+7

wheel:
  d_m_mm: 146.700
  delta_deg: 63.212
  beta_m_deg: 21.009
  h_am_mm: 2.215
  h_fm_mm: 6.847
  x_hm: -0.450
  x_sm: -0.060
  rho_a0_mm: 1.2
  s_pr_mm: 0.0
  f_pt_um: 25.0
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
  sigma_Hlim_MPa: 1510.0
  sigma_Flim_MPa: 500.0

lubrication:
  nu_40_mm2_per_s: 100.0
  Rz_flank_um: 3.0
  Rz_root_um: 10.0

safety:
  S_Hmin: 1.0
  S_Fmin: 1.3

life:
  optimum: true
