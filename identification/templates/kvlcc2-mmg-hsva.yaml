# KVLCC2 1/45.7 model as HSVA and HMRI tested it (SIMMAN 2008, ../shared/data/kvlcc2, not part of
# this repository), in the MMG standard method (Yasukawa & Yoshimura 2015): the start and the fixed
# part of the MMG identification (identification/specs/kvlcc2-mmg-captive.yaml, then
# kvlcc2-mmg-zigzag.yaml; docs/identification.md, "Identifying the MMG model").
# Ship data from the HSVA run files' ship_data.yml: d 0.455 m, m 3272 kg, x_G 0.2436 m, I_z
# 9908.58 kg m^2 about G (Izz about midship = I_z + m x_G^2 = 10102.75), D_P 0.204 m (HSVA's model
# propeller), x_P -3.3862 m, x_R -3.5 m, A_R 0.0539 m^2, H_R 0.345 m.
# K_T(J): the quadratic least-squares fit over J <= 0.6 of HSVA's open-water table
# (open_water_characteristics.csv): k = [0.32318, -0.20863, -0.17023], within 6.2e-4 of the table.
# Hull, interaction and rudder values: Yasukawa & Yoshimura's published KVLCC2 coefficients (as the
# built-in kvlcc2-mmg), the start values of the fits. No rudder actuator: the fits read the
# measured rudder angle (delta positive to starboard, the paper's sign: the HSVA and HMRI columns,
# positive to port, take scale -1).
name: kvlcc2-mmg-hsva
description: "KVLCC2 1/45.7 model (L_pp 7.00 m), HSVA/HMRI particulars, MMG standard method, Yasukawa & Yoshimura (2015) start values"
source: "SIMMAN 2008 HSVA ship data; Yasukawa & Yoshimura 2015, J. Mar. Sci. Technol. 20:37-52"
notes:
  - "Rudder sign: positive delta turns the ship to starboard (the MMG paper's), opposite to the HSVA and HMRI files."
  - "t_P 0.220: the paper's, as the HMRI captive ship data; HSVA's run files give 0.25. The zig-zag fit frees R_0, which takes up the surge balance."
dofs: [surge, sway, yaw]
kinematics: euler
constants: {rho: 1000, g: 9.81}
mass:
  m: 3272
  inertia: {Ixx: 844.3, Iyy: 10102.75, Izz: 10102.75}
  r_G: [0.2436, 0, 0]
  r_B: [0.2436, 0, 0]
inputs:
  delta: {min: -40, max: 40, unit: deg}
  n: {min: 0, max: 30, unit: rps}
mmg:
  rudder_input: delta
  propeller_input: n
  ship: {L: 7.00, d: 0.455, D_P: 0.204, H_R: 0.345, A_R: 0.0539, x_P: -3.3862, x_R: -3.5}
  added_mass: {m_x: 0.022, m_y: 0.223, J_z: 0.011}
  hull:
    R_0: 0.022
    X_vv: -0.040
    X_vr: 0.002
    X_rr: 0.011
    X_vvvv: 0.771
    Y_v: -0.315
    Y_r: 0.083
    Y_vvv: -1.607
    Y_vvr: 0.379
    Y_vrr: -0.391
    Y_rrr: 0.008
    N_v: -0.137
    N_r: -0.049
    N_vvv: -0.030
    N_vvr: -0.294
    N_vrr: 0.055
    N_rrr: -0.013
  propeller: {t_P: 0.220, w_P0: 0.40, k: [0.32318, -0.20863, -0.17023]}
  rudder:
    t_R: 0.387
    a_H: 0.312
    x_H_prime: -0.464
    epsilon: 1.09
    kappa: 0.50
    l_R_prime: -0.710
    gamma_R_minus: 0.395
    gamma_R_plus: 0.640
    aspect_ratio: 1.827
