# Maritime Robotics Otter USV: a 2.0 m twin-pontoon (catamaran) unmanned surface vessel steered
# by differential thrust of two fixed propellers, in 6 DOF. Every number is Fossen's: T. I. Fossen
# (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Wiley (ch. 3 rigid
# body, ch. 4 hydrostatics, ch. 6 damping and cross-flow drag), as coded in the `otter` class of
# his PythonVehicleSimulator (github.com/cybergalactic/PythonVehicleSimulator, MIT licence,
# src/python_vehicle_simulator/vehicles/otter.py at commit 61a8f411, and lib/gnc.py crossFlowDrag
# and Hoerner at commit 445c588c), which follows the MSS toolbox VESSELS/otter.m. Numbers marked
# DERIVED are computed here from the otter.py inputs by the otter.py formulas (the derivation is
# spelt out in the notes); none is estimated by keelson.
# Body origin CO: midships on the centreline, on the loaded waterline (otter.py: KG = T - z_G).
# Shaft speeds are in rev/s: otter.py's are in rad/s, so its thrust coefficients are multiplied by
# (2 pi)^2 and its speed limits divided by 2 pi.
name: otter
description: "Maritime Robotics Otter USV (2.0 m, twin propellers), 6-DOF, Fossen (2021) otter.py"
source: "Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed., Wiley; PythonVehicleSimulator otter.py (commit 61a8f41) and gnc.py crossFlowDrag"
notes:
  - "otter.py inputs: L = 2.0 m, B = 1.08 m; hull mass m = 55 kg with its CG at [0.2, 0, -0.2] m; payload mp = 25 kg at r_p = [0.05, 0, -0.35] m; radii of gyration R44 = 0.4 B, R55 = R66 = 0.25 L (hull only); one pontoon: beam 0.25 m, centreline offset y_pont = 0.395 m, C_w = 0.75, C_b = 0.4; rho = 1025 kg/m^3, g = 9.81 m/s^2."
  - "DERIVED mass properties (Fossen 2021, ch. 3, M_RB = H(r_G)' M_RB_CG H(r_G) as otter.py builds it): m = m_hull + mp = 80 kg; r_G = (m_hull r_G,hull + mp r_p) / m = [0.153125, 0, -0.246875] m; otter.py's Ig = m_hull diag(R44^2, R55^2, R66^2) - m_hull S(r_G)^2 - mp S(r_p)^2 = [16.6789, 0, 2.5167; 0, 21.5167, 0; 2.5167, 0, 15.1021] kg m^2, used by otter.py as the inertia about the CG, and the inertia about CO is Ig - m S(r_G)^2 = [21.5547, 0, 5.5409; 0, 28.2683, 0; 5.5409, 0, 16.9779] (the tensor element (1,3) is +5.5409, so Ixz = -5.5409 in keelson's product-of-inertia convention)."
  - "Added mass, otter.py 'best practice': Xudot = -0.1 m_hull, Yvdot = -1.5 m_hull, Zwdot = -1.0 m_hull, Kpdot = -0.2 Ig_11, Mqdot = -0.8 Ig_22, Nrdot = -1.7 Ig_33 (Ig as above). Its Coriolis C_A(nu_r) nu_r is computed (otter.py at 61a8f41 keeps the Munk moment; its earlier versions zeroed it). The Munk moment makes the hull open-loop unstable in sway-yaw at speed: eigenvalue +0.307 at 1.5 m/s (docs/vehicle-format.md)."
  - "DERIVED hydrostatics (Fossen 2021, ch. 4, as otter.py): displaced volume nabla = m / rho = 0.078049 m^3, draught T = nabla / (2 C_b B_pont L) = 0.195122 m; waterplane area of one pontoon A_w = C_w L B_pont = 0.375 m^2; I_T = 2 (1/12) L B_pont^3 6 C_w^3 / ((1 + C_w)(1 + 2 C_w)) + 2 A_w y_pont^2, I_L = 0.8 * 2 (1/12) B_pont L^3; KB = (1/3)(5 T / 2 - nabla / (2 L B_pont)) = 0.136585 m, BM_T = 1.537912 m, BM_L = 3.416667 m, KG = T - z_G = 0.441997 m, GM_T = 1.232500 m, GM_L = 3.111255 m; G33 = 2 rho g A_w = 7541.4375 N/m, G44 = rho g nabla GM_T = 967.2662 N m, G55 = rho g nabla GM_L = 2441.7130 N m, taken from the centre of flotation (LCF = -0.2 m) to CO by G = H(LCF)' G_CF H(LCF): Z = -G33 z - 1508.2875 theta, K = -G44 phi, M = -1508.2875 z - 2743.3705 theta. keelson's restoring vector is the submerged-body one (W, B, r_G, r_B), so W = B and r_B = r_G null it and the linear spring G eta of otter.py is written as the coefficients Zz, Ztheta, Kphi, Mz, Mtheta."
  - "Payload gravity: otter.py adds the payload weight as an external force g_0 = [R' [0 0 mp g]; S(r_p) R' [0 0 mp g]] on the spring about the empty-hull waterline (MSS otter.m: 'mp = 25 kg gives z = 0.04 m in steady state'). Here z, phi, theta are measured from the loaded equilibrium instead, as MSS otter.m does since its 2024-02-28 revision (G (eta - eta_0)); the attitude dependence of g_0 (e.g. +0.35 mp g phi in roll, already inside GM_T through KG) is NOT reproduced."
  - "DERIVED linear damping (otter.py, Fossen 2021 ch. 6 'specified by time constants / relative damping'), on the mass matrix M = M_RB + M_A at CO (diagonal 85.5, 162.5, 135.0, 24.8905, 45.4816, 42.6515): Xu = -24.4 g / U_max with U_max = 6 kn = 3.0864 m/s (the bollard thrust 24.4 kgf balances the linear drag at 6 kn); Yv = -M22 / T_sway, T_sway = 1 s; Zw = -2 (0.3) w3 M33, Kp = -2 (0.2) w4 M44, Mq = -2 (0.4) w5 M55 with the natural frequencies w_i = sqrt(G_ii / M_ii) = 7.4741, 6.2338, 7.3271 rad/s; Nr = -M66 / T_yaw, T_yaw = 1 s. Quadratic yaw damping Nrr = 10 Nr (otter.py: tau_N -= 10 D66 |r| r). otter.py has no quadratic surge damping: the steady speed is linear in the total thrust."
  - "Cross-flow drag (Fossen 2021, ch. 6, strip theory; gnc.py crossFlowDrag): local lateral height T = 0.195122 m along the hull, C_D = Hoerner's 2-D coefficient at B_pont / (2 T) = 0.640625, interpolated in gnc.py's Hoerner table: 1.004184. gnc.py sums 21 strips of width L/20 (21 dx = 1.05 L) with rho = 1026; keelson integrates by the trapezoidal rule over the 21 stations of the hull length with rho = 1025, so the source's cross-flow sway force is 5 % and its yaw moment for pure yaw 21 % larger than here (0.605 against 0.505 of the exact 0.5 for the integral of x^2 |x| over [-1, 1]). keelson's strips also see w (U_cf = sqrt(v(x)^2 + w(x)^2)) and add heave/pitch cross-flow forces, which gnc.py does not; both vanish when w = q = 0."
  - "Propellers (otter.py 'experimental propeller data'): thrust k_pos n|n| for n > 0 and k_neg n|n| for n < 0 per propeller, k_pos = 0.02216 / 2 = 0.01108 N/(rad/s)^2, k_neg = 0.01289 / 2 = 0.006445 N/(rad/s)^2, i.e. T_nn = 0.4374209 and T_nn_astern = 0.2544384 N/rps^2; limits n_max = sqrt(0.5 * 24.4 g / k_pos) = 103.9309 rad/s = 16.5411 rps and n_min = -sqrt(0.5 * 13.6 g / k_neg) = -101.7367 rad/s = -16.1919 rps (bollard pull 24.4 kgf ahead, 13.6 kgf astern, both propellers). No wake, thrust deduction or shaft torque in the source (Q_nn = 0: no roll reaction). Lever arms y = -+0.395 m (port n1, starboard n2), so N = 0.395 (T1 - T2). The source gives no x or z of the propellers and applies the thrust in X and N only: z = 0 here (no pitch moment) and x = 0 (the thrust is along x, so its x does not enter any force)."
  - "Wave loads (surge, sway, yaw; keelson/modeling/wave_loads.hpp): otter.py has none. DERIVED from its pontoon data: two wall-sided pontoons at y = -+0.395 m, draught T = 0.195122 m, 2.0 m long, 0.25 m wide; the waterline shape is ASSUMED (parallel aft half, straight taper to a point at the bow), which gives otter.py's C_w = 0.75 exactly (A_w = 0.375 m^2 per pontoon). First order: Froude-Krylov (no diffraction, no interaction of the pontoons); drift: Faltinsen's wall-sided formula scaled by Ursell's barrier reflection R(kT)^2, each pontoon lit as if alone (no shielding by the other: an upper bound in beam seas), Newman's approximation."
  - "Propeller dynamics: first-order lag n_dot = (n_cmd - n) / T_n, T_n = 0.1 s (otter.py at 61a8f41; earlier versions used 1.0 s), no rate limit; otter.py saturates the lagged state, keelson the command (the same while the state starts within the limits)."
  - "Not in this file: otter.py's heading autopilot and control allocation (controller, not vehicle). In a current otter.py writes C_RB(nu) nu_r and adds the full current acceleration [-omega x v_c; 0]; keelson uses C_RB(nu) nu and M_A nu_c_dot (identical without current). MSS otter.m's 2026 recalibration (T_sway 0.5 s, surge damping blended Xu exp(-3|u|) u + Xuu |u| u, KB from the pontoon waterplane area, surge added mass from the loaded displacement) is a later, different parameter set, not this one."
dofs: [surge, sway, heave, roll, pitch, yaw]
kinematics: euler
constants: {rho: 1025, g: 9.81}
mass:
  m: 80
  inertia: {Ixx: 21.554700859375, Iyy: 28.26826171875, Izz: 16.977880859375, Ixz: -5.540869140625}
  r_G: [0.153125, 0, -0.246875]
  r_B: [0.153125, 0, -0.246875]
added_mass:
  form: dimensional
  coriolis: computed
  derivatives:
    Xudot: -5.5
    Yvdot: -82.5
    Zwdot: -55
    Kpdot: -3.335783921875
    Mqdot: -17.213359375
    Nrdot: -25.6735693359375
hydrodynamics:
  form: dimensional
  coefficients:
    Xu: {value: -77.55443234836703, term: "u"}
    Yv: {value: -162.5, term: "v"}
    Zw: {value: -605.4038837833798, term: "w"}
    Kp: {value: -62.06541637735884, term: "p"}
    Mq: {value: -266.5970021509226, term: "q"}
    Nr: {value: -42.65145019531249, term: "r"}
    Nrr: {value: -426.5145019531249, term: "r*abs(r)"}
    Zz: {value: -7541.4375, term: "z"}
    Ztheta: {value: -1508.2875, term: "theta"}
    Kphi: {value: -967.2661922691639, term: "phi"}
    Mz: {value: -1508.2875, term: "z"}
    Mtheta: {value: -2743.3704878048784, term: "theta"}
inputs:
  n1:
    min: -16.191893208619174
    max: 16.541110789016795
    unit: rps
    actuator: {time_constant: 0.1}
  n2:
    min: -16.191893208619174
    max: 16.541110789016795
    unit: rps
    actuator: {time_constant: 0.1}
propellers:
  - name: port
    input: n1
    model: bilinear
    T_nn: 0.4374208670562803
    T_nn_astern: 0.2544384014600837
    position: [0, -0.395, 0]
  - name: starboard
    input: n2
    model: bilinear
    T_nn: 0.4374208670562803
    T_nn_astern: 0.2544384014600837
    position: [0, 0.395, 0]
cross_flow:
  Cd: 1.004184470989761
  x: [-1.0, -0.9, -0.8, -0.7, -0.6, -0.5, -0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  b: [0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217, 0.19512195121951217]
wave_loads:
  draft: 0.195122
  x: [-1.0, 0.0, 1.0]
  b: [0.25, 0.25, 0]
  hull_offsets: [-0.395, 0.395]
