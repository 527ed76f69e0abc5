# RNLI Arun-class lifeboat, the trials boat of Browning (1990; docs/references.md), in 4 DOF (surge,
# sway, roll, yaw): rudder, propeller and underwater-area data from the thesis' Appendix A, hull
# derivatives from the Clarke (1983) regressions and Lamb's k-factors (modeling/empirical.hpp),
# Fujii rudder forces with propeller slipstream, trim tabs and Browning's wind coefficients.
# Body origin CO: amidships at the longitudinal centre of gravity, on the waterline; the
# Appendix A coordinates x_R, y_R, z_R, x_P, y_P, z_P are taken in these axes (z down).
# SNAME primes on L = L_OA = 15.76 m and the total relative speed.
name: arun-lifeboat
description: "RNLI Arun-class lifeboat (15.76 m), 4-DOF, Browning (1990) Appendix A geometry"
source: "Browning 1990, A Mathematical Model to Simulate Small Boat Behaviour (PhD thesis), sec. 6.11-6.14, ch. 7 and Appendix A; Clarke, Gedling & Hine 1983"
notes:
  - "From Appendix A: L_OA 15.76 m; underwater lateral area A_UL 18.65 m^2 (transverse A_UT 2.93 m^2); 2 rudders, span 0.762 m, area 0.290 m^2 each (aspect ratio 2.00) at x -5.42, y +-0.91, z +0.96 m; 2 four-bladed propellers, D 0.826 m, pitch 0.772 m (P/D 0.935), developed area ratio 0.70, at x -4.90, y +-0.83, z +1.07 m."
  - "MISSING in Browning 1990 and ASSUMED: beam 5.2 m and displacement 31 t (published Arun particulars, 31-37 t depending on the source); the hull draught for the Clarke formulas is the mean lateral draught T = A_UL / L_OA = 1.183 m, so C_B = 0.312. The Clarke data set (merchant hulls, C_B 0.5-0.85, B/L < 0.2) does not cover this semi-displacement boat (B/L 0.33): treat the derivatives as first estimates."
  - "Clarke (1983) primed derivatives from L, B, T, C_B: Y'_v, Y'_r, N'_v, N'_r, Y'_vdot, Y'_rdot, N'_vdot. N'_rdot from Clarke comes out positive (+4e-5, outside its data set) and is REPLACED by Lamb's k' = 0.794 of the prolate spheroid L / (2 T) = 6.66 (the double-body hull) on the displaced mass' yaw inertia m (L^2/4 + T^2) / 5; X'_udot = -k1 m' with k1 = 0.0387 of the same spheroid."
  - "Mass properties ASSUMED: CG on the centreline 0.5 m above the waterline, radii of gyration 2.0 m (roll, 0.38 B) and 0.25 L (pitch, yaw), K'_pdot 10 % of I_xx. Roll restoring: GM = 1.0 m ASSUMED; r_B holds the transverse metacentre (1.5 m above the waterline) so that the engine's restoring moment is -W GM sin(phi) (small-angle; heave and pitch are not modelled)."
  - "Roll coupling: the hull side force acts at half draught, K'_v = -(T/2) Y'_v / L, K'_r = -(T/2) Y'_r / L; roll damping K'_p, K'_pp ASSUMED for a damping ratio near 0.1 at 7 m/s and 0.2 rad/s. Added-mass Coriolis is inside the captive-test (Clarke) derivatives: coriolis: terms."
  - "Resistance X'_uu ASSUMED so that 900 rpm gives about 18 kn (the published top speed): X'_uu = -0.00291."
  - "Propeller curve ASSUMED: Wageningen B4-70-like for P/D 0.935, K_T = 0.41 - 0.28 J - 0.12 J^2, K_Q = 0.056 - 0.025 J - 0.015 J^2; wake fraction and thrust deduction 0.08; counter-rotating (the roll torques cancel)."
  - "Rudders: Fujii normal force (Browning 1990), rudder wake fraction 0.10, hull flow straightening C_H 0.5 (Browning 1990), a_H 0.2 and slipstream factor k_m 0.6 ASSUMED (the rudders sit 0.52 m behind the propellers, where the slipstream has not fully contracted). Rudder servo 10 deg/s, time constant 0.2 s, limit 35 deg ASSUMED."
  - "Trim tabs ASSUMED (Browning gives their settings in the trials, not their size): two tabs of 0.25 m^2, span 0.8 m, at the transom x -7.6 m, y +-1.6 m, z 0.3 m; in this 4-DOF model only their drag and roll moment act."
  - "Cross-flow drag ASSUMED: draught profile T(x) with area 18.64 m^2 (A_UL), Hoerner 2-D coefficient C_D = 0.68 for B / (2 T) = 1.7."
  - "Wave loads (surge, sway, yaw; keelson/modeling/wave_loads.hpp) ASSUMED: Browning 1990 gives no wave-load data in these DOF (his X = Y = N = 0 are left to trials). The hull is taken as wall-sided down to the mean lateral draught T = 1.183 m, the waterline from the transom (x -7.6 m, 4.4 m wide) to the stem (x 7.4 m) with the assumed 5.2 m beam from x -3 to 0 m (stations as the cross_flow profile; waterplane area 66.7 m^2, C_WP 0.85 on 15.0 m x 5.2 m). First order: Froude-Krylov (no diffraction); mean and slowly varying drift: Faltinsen's wall-sided formula scaled by Ursell's barrier reflection R(kT)^2, Newman's approximation."
  - "Wind: Browning's coefficient set; windage ASSUMED: A_front 15.7 m^2, A_lateral 41 m^2 (hull freeboard 1.5 m plus wheelhouse), H = A_lateral / L_OA = 2.6 m."
dofs: [surge, sway, roll, yaw]
kinematics: euler
constants: {rho: 1025, g: 9.81}
reference: {L: 15.76, U: total}
mass:
  m: 31000
  inertia: {Ixx: 131750, Iyy: 488857, Izz: 481232}
  r_G: [0, 0, -0.5]
  r_B: [0, 0, -1.5]
added_mass:
  form: primed
  coriolis: terms
  derivatives:
    Xudot: -0.000597
    Yvdot: -0.0117619
    Yrdot: -0.00278701
    Kpdot: -0.00002644
    Nvdot: -0.00323754
    Nrdot: -0.0006273
hydrodynamics:
  form: primed
  coefficients:
    Xuu: {value: -0.00291, term: "u*abs(u)"}
    Yv: {value: -0.0274217, term: "u*v"}
    Yr: {value: 0.00222556, term: "u*r"}
    Kv: {value: 0.00102951, term: "u*v"}
    Kr: {value: -0.0000835557, term: "u*r"}
    Kp: {value: -0.00019, term: "u*p"}
    Kpp: {value: -0.00042, term: "p*abs(p)"}
    Nv: {value: -0.0120483, term: "u*v"}
    Nr: {value: -0.00419085, term: "u*r"}
inputs:
  delta_r:
    min: -0.6108652381980153
    max: 0.6108652381980153
    unit: rad
    actuator: {time_constant: 0.2, rate_limit: 0.17453292519943295}
  n: {min: -600, max: 900, unit: rpm}
  delta_t: {min: 0, max: 0.35, unit: rad}
propellers:
  - name: port
    input: n
    model: kt_table
    diameter: 0.826
    J: [0, 0.2, 0.4, 0.6, 0.8, 1.0]
    KT: [0.41, 0.3492, 0.2788, 0.1988, 0.1092, 0.01]
    KQ: [0.056, 0.0504, 0.0436, 0.0356, 0.0264, 0.016]
    wake_fraction: 0.08
    thrust_deduction: 0.08
    roll_sign: -1
    position: [-4.9, -0.83, 1.07]
  - name: starboard
    input: n
    model: kt_table
    diameter: 0.826
    J: [0, 0.2, 0.4, 0.6, 0.8, 1.0]
    KT: [0.41, 0.3492, 0.2788, 0.1988, 0.1092, 0.01]
    KQ: [0.056, 0.0504, 0.0436, 0.0356, 0.0264, 0.016]
    wake_fraction: 0.08
    thrust_deduction: 0.08
    roll_sign: 1
    position: [-4.9, 0.83, 1.07]
cross_flow:
  Cd: 0.68
  x: [-7.6, -6.0, -3.0, 0, 3.0, 5.5, 7.4]
  b: [1.0, 1.35, 1.5, 1.5, 1.35, 0.92, 0]
rudders:
  - {name: port, input: delta_r, area: 0.29, aspect_ratio: 2.0022, wake_fraction: 0.1, flow_straightening: 0.5, hull_interaction: 0.2, propeller: port, slipstream_factor: 0.6, position: [-5.42, -0.91, 0.96]}
  - {name: starboard, input: delta_r, area: 0.29, aspect_ratio: 2.0022, wake_fraction: 0.1, flow_straightening: 0.5, hull_interaction: 0.2, propeller: starboard, slipstream_factor: 0.6, position: [-5.42, 0.91, 0.96]}
trim_tabs:
  - {name: port, input: delta_t, area: 0.25, aspect_ratio: 2.56, position: [-7.6, -1.6, 0.3]}
  - {name: starboard, input: delta_t, area: 0.25, aspect_ratio: 2.56, position: [-7.6, 1.6, 0.3]}
wind: {rho_air: 1.226, A_front: 15.7, A_lateral: 41, L: 15.76, H: 2.6}
wave_loads:
  draft: 1.183
  x: [-7.6, -6.0, -3.0, 0, 3.0, 5.5, 7.4]
  b: [4.4, 4.9, 5.2, 5.2, 4.8, 3.4, 0]
  hull_offsets: [0]
