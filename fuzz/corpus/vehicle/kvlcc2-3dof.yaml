# KVLCC2 tanker, model scale 1:45.7 (L_pp = 7.0 m, SIMMAN 2008 HSVA/HMRI models), 3 DOF
# (surge, sway, yaw), MMG-style hull terms in primed form for identification (keelson identify).
# Start values: the MMG hull derivatives of Yasukawa & Yoshimura (2015, J Mar Sci Technol 20,
# Table 4) converted from their normalisation 1/2 rho L d U^2 (forces), 1/2 rho L^2 d U^2 (moment)
# to keelson's 1/2 rho L^2 U^2, 1/2 rho L^3 U^2, i.e. multiplied by d/L = 0.455/7 = 0.065.
# Origin at midship (as MMG); mass, x_G, I_z, propeller and rudder data from ship_data.yml of the
# HSVA data set; K_T, K_Q from its open_water_characteristics.csv.
name: kvlcc2-3dof
description: KVLCC2 model (L 7 m), 3 DOF, MMG hull terms in primed form (identification template)
source: "Yasukawa & Yoshimura 2015 (MMG standard method) Table 4; SIMMAN 2008 HSVA ship data"
notes:
  - "Hull: X = -R0 u|u| + Xvv v^2 + Xvr v r + Xrr r^2 + Xvvvv v^4, Y and N with the MMG cubic terms; primed, U = instantaneous speed."
  - "The MMG added-mass Coriolis terms are explicit: Xvr carries X'vr + m'y, Yur = -m'x (coriolis: terms); there is no Munk moment in MMG's yaw equation."
  - "Rudder: forces linear in delta_r (SNAME: positive trailing edge to port, turns the bow to port) plus Xdd delta_r^2, scaled with the instantaneous U^2: a simplification of the MMG rudder model (no slipstream or flow-straightening terms), meant to be identified from data."
  - "I_z about midship = I_zG 9908.58 kg m^2 (k_zz = 0.2486 L) + m x_G^2. Ixx, Iyy are placeholders (roll and pitch are not modelled)."
dofs: [surge, sway, yaw]
kinematics: euler
constants: {rho: 1000, g: 9.81}
reference: {L: 7.0, U: total}
mass:
  m: 3272
  inertia: {Ixx: 1000, Iyy: 10102.75, Izz: 10102.75}
  r_G: [0.2436, 0, 0]
  r_B: [0.2436, 0, 0]
added_mass:
  form: dimensional
  coriolis: terms
  derivatives:
    Xudot: -245.245
    Yvdot: -2485.89
    Nrdot: -6008.5
hydrodynamics:
  form: primed
  coefficients:
    Xuu: {value: -0.00143, term: "u*abs(u)"}
    Xvv: {value: -0.0026, term: "v*v"}
    Xvr: {value: 0.014625, term: "v*r"}
    Xrr: {value: 0.000715, term: "r*r"}
    Xvvvv: {value: 0.050115, term: "v^4"}
    Xdd: {value: -0.002, term: "delta_r^2"}
    Yv: {value: -0.020475, term: "v"}
    Yr: {value: 0.005395, term: "r"}
    Yur: {value: -0.00143, term: "u*r"}
    Yvvv: {value: -0.104455, term: "v^3"}
    Yvvr: {value: 0.024635, term: "v*v*r"}
    Yvrr: {value: -0.025415, term: "v*r*r"}
    Yrrr: {value: 0.00052, term: "r^3"}
    Yd: {value: 0.0031, term: "delta_r"}
    Y0: {value: 0.0, term: "1"}
    Nv: {value: -0.008905, term: "v"}
    Nr: {value: -0.003185, term: "r"}
    Nvvv: {value: -0.00195, term: "v^3"}
    Nvvr: {value: -0.01911, term: "v*v*r"}
    Nvrr: {value: 0.003575, term: "v*r*r"}
    Nrrr: {value: -0.000845, term: "r^3"}
    Nd: {value: -0.00157, term: "delta_r"}
    N0: {value: 0.0, term: "1"}
inputs:
  delta_r: {min: -0.6108652381980153, max: 0.6108652381980153, unit: rad}
  n: {min: 0, max: 20, unit: rps}
propellers:
  - name: main
    input: n
    model: kt_table
    diameter: 0.204
    J: [0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9]
    KT: [0.323, 0.312, 0.301, 0.288, 0.275, 0.261, 0.245, 0.229, 0.212, 0.195, 0.176, 0.157, 0.137, 0.117, 0.096, 0.074, 0.052, 0.029, 0.006]
    KQ: [0.03704, 0.03609, 0.0351, 0.03404, 0.03293, 0.03174, 0.03047, 0.02911, 0.02765, 0.02608, 0.0244, 0.02259, 0.02064, 0.01855, 0.0163, 0.0139, 0.01132, 0.00857, 0.00562]
    wake_fraction: 0.40
    thrust_deduction: 0.22
    roll_sign: -1
    position: [-3.386214442013129, 0, 0]
