// keelson/modeling/vehicle.hpp: a vehicle is data (DESIGN.md principle 3).
//
// A Vehicle holds everything the 6-DOF model needs: mass properties, added mass, named
// hydrodynamic coefficients with the terms they multiply, control surfaces, propellers, actuators.
// It is read from YAML (a built-in name or a file) and written back by `vehicle_to_yaml` in a
// canonical form, so that `keelson show` of a shown file is identical.
//
// Minimal file (every section is documented in docs/vehicle-format.md):
//
//   name: box
//   mass: {m: 100, inertia: {Ixx: 10, Iyy: 20, Izz: 20}, r_G: [0, 0, 0.02]}
//   hydrodynamics:
//     coefficients:
//       Xuu: {value: -3.9, term: "u*abs(u)"}      # first letter: the equation it adds to
//   inputs:
//     delta_r: {min: -0.24, max: 0.24, unit: rad}
//
// Conventions: SNAME names and signs, body axes x forward, y starboard, z down, origin CO;
// forces in N, moments in N m; r_G, r_B relative to CO. Coefficients are dimensional unless
// `hydrodynamics.form: primed`, in which case the term is evaluated in primed (SNAME 1950)
// variables u/U, p L/U, ... and the result scaled by 1/2 rho L^2 U^2 (forces) or 1/2 rho L^3 U^2
// (moments); added mass derivatives in primed form scale by 1/2 rho L^3, L^4 or L^5.
//
// WARNING: every error names the file, line and field. Unknown keys are errors (a misspelt
// coefficient section silently ignored is how wrong controllers are made).
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/modeling/wave_loads.hpp"

namespace keelson::modeling {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

// Degrees of freedom, in the order of nu = [u v w p q r] and tau = [X Y Z K M N].
enum Dof : int { kSurge = 0, kSway, kHeave, kRoll, kPitch, kYaw };
inline constexpr std::array<const char*, 6> kDofNames = {"surge", "sway",  "heave",
                                                         "roll",  "pitch", "yaw"};
inline constexpr std::array<const char*, 6> kVelocityNames = {"u", "v", "w", "p", "q", "r"};
inline constexpr std::array<const char*, 6> kForceNames = {"X", "Y", "Z", "K", "M", "N"};

enum class Kinematics { kEuler, kQuaternion };
enum class AddedMassCoriolis { kComputed, kTerms };

struct Coefficient {
  std::string name;  // e.g. "Yuv"; its first letter names the equation
  double value = 0.0;
  std::string term;                                                  // expression, e.g. "u*v"
  double standard_error = std::numeric_limits<double>::quiet_NaN();  // from identification
  int equation() const;                                              // 0..5 from the first letter
};

struct Actuator {
  double time_constant = 0.0;  // [s] first-order lag; 0: no dynamics
  double rate_limit = std::numeric_limits<double>::infinity();  // [unit/s]
};

struct Input {
  std::string name;  // e.g. "delta_s", "n"
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::string unit = "rad";  // "rad", "rpm", "rps", "V", "N", ...
  std::optional<Actuator> actuator;
};

// Propeller thrust along +x at `position`, roll torque from the shaft torque.
//   bilinear (AUV-disturbance slides):
//     T = T_nn |n| n + T_nVa |n| V_a,  Q = Q_nn |n| n + Q_nVa |n| V_a
//     (optional T_nn_astern replaces T_nn for n < 0: a propeller whose reverse bollard thrust
//     differs, e.g. Fossen's otter.py k_pos / k_neg; the thrust n|n| stays C1 at n = 0)
//   kt_table (Yoon et al. 2018):
//     T = rho D^4 K_T(J) n|n|, Q = rho D^5 K_Q(J) n|n|, J = V_a / (n D), n in rps
// with V_a = (1 - wake_fraction) u_r; surge force (1 - thrust_deduction) T; roll moment on the hull
// K = roll_sign * Q (the reaction to the shaft torque). Coefficients of the bilinear form are in
// the unit of the input (e.g. N/rpm^2).
struct Propeller {
  enum class Model { kBilinear, kKtTable };
  std::string name;
  std::string input;  // the input (or motor state) giving n
  Model model = Model::kBilinear;
  double T_nn = 0.0, T_nVa = 0.0, Q_nn = 0.0, Q_nVa = 0.0;
  std::optional<double> T_nn_astern;  // T_nn for n < 0 (bilinear); nullopt: T_nn both ways
  double diameter = 0.0;
  std::vector<double> J, KT, KQ;
  double wake_fraction = 0.0;
  double thrust_deduction = 0.0;
  double roll_sign = -1.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

// A lifting fin (AUV-disturbance slides, after Prestero 2001): lift L = 1/2 rho C_L_alpha S u^2
// alpha_e with the effective angle alpha_e = sign * delta - v_perp / u, v_perp the water velocity
// at the fin along the lift axis. It is evaluated in the product form u^2 alpha_e = sign * delta
// u^2 - u v_perp, which has no division by u (the documented regularisation at zero speed). The
// moment is r_fin x F.
struct Fin {
  enum class Axis { kHorizontal, kVertical };  // lift along z (stern planes) or y (rudder)
  std::string name;
  std::string input;
  Axis axis = Axis::kVertical;
  double area = 0.0;             // planform area S of one fin [m^2]
  double CL_alpha = 0.0;         // lift slope [1/rad]
  double count = 1.0;            // identical fins acting together
  double deflection_sign = 1.0;  // +1: positive deflection gives force along +axis
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

// Cross-flow drag by strip integration along the hull (Feldman 1979, as used by Yoon et al. 2018):
//   Y = -rho/2 C_D int b(x) v(x) U_cf(x) dx,  Z = -rho/2 C_D int b(x) w(x) U_cf(x) dx,
//   M = rho/2 C_D int x b(x) w(x) U_cf(x) dx, N = -rho/2 C_D int x b(x) v(x) U_cf(x) dx,
// with v(x) = v + x r, w(x) = w - x q, U_cf = sqrt(v(x)^2 + w(x)^2), trapezoidal rule on the table.
struct CrossFlow {
  double Cd = 0.0;
  std::vector<double> x, b;  // stations [m] (increasing) and local breadth [m]
};

// A control surface whose normal force follows Fujii's formula (Browning 1990, sec. 6.11,
// Fig. 6.11):
//   F_N = 6.13 Lambda / (Lambda + 2.25) (rho/2) A V_R^2 sin(alpha),  alpha = delta - C_H beta,
// beta = atan2(v_n, |u|) the drift angle of the local flow at the surface (v_n its component
// along the surface normal), inflow V_R = V_P + V_S with the hull wake V_P = (1 - w_R) V and the
// propeller slipstream V_S = k_m (sqrt(V_A^2 + 8 T / (rho pi D^2)) - V_A) (momentum theory; the
// Browning's k_m V_P (sqrt(1 + 8 K_T / (pi J^2)) - 1) with n^2 D^2 K_T written as T / (rho D^2),
// which stays finite at n = 0 and at rest). The force on the hull is
//   F = -F_N sin(delta) e_x + (1 + a_H) F_N cos(delta) e_n   at `position`,
// a_H the hull side force induced by the rudder (Browning 1990: C_RV = C_RR = 1 + a_H).
// Rudders (section `rudders`) have e_n = +y: positive delta gives a force to starboard. Trim tabs
// (section `trim_tabs`) have e_n = -z: positive delta (trailing edge down) lifts the stern.
struct NormalForceSurface {
  std::string name;
  std::string input;
  double area = 0.0;                // A [m^2]
  double aspect_ratio = 0.0;        // Lambda = span^2 / A [-]
  double wake_fraction = 0.0;       // w_R [-]
  double flow_straightening = 1.0;  // C_H, hull flow rectification of the drift angle [-]
  double hull_interaction = 0.0;    // a_H [-]
  std::string propeller;            // name of the propeller whose slipstream washes it, or ""
  double slipstream_factor = 0.0;   // k_m [-]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

// The MMG standard method (Yasukawa & Yoshimura 2015, docs/references.md; section `mmg`,
// docs/vehicle-format.md): hull, propeller and rudder forces of a single-screw, single-rudder ship
// in surge, sway and yaw, the module of mmg.hpp. Names as in the paper; a trailing prime of the
// paper is part of the name where the file could otherwise be misread (x_H_prime = x'_H).
// Conventions: the origin CO is midship, so v is the paper's v_m and r_G = [x_G, 0, 0]; the hull
// coefficients are primed with 1/2 rho L d U^2 (forces) and 1/2 rho L^2 d U^2 (moment); positive
// delta turns the ship to starboard (the paper's sign: its rudder normal force pushes the stern to
// port), n in rev/s, ahead only (u > 0, n >= 0).
struct MmgHull {  // the paper's eq. (5)-(8), all primed
  double R_0 = 0.0, X_vv = 0.0, X_vr = 0.0, X_rr = 0.0, X_vvvv = 0.0;
  double Y_v = 0.0, Y_r = 0.0, Y_vvv = 0.0, Y_vvr = 0.0, Y_vrr = 0.0, Y_rrr = 0.0;
  double N_v = 0.0, N_r = 0.0, N_vvv = 0.0, N_vvr = 0.0, N_vrr = 0.0, N_rrr = 0.0;
};

struct Mmg {
  std::string rudder_input;     // delta [rad]
  std::string propeller_input;  // n [rev/s or rpm]
  // Ship data [m]: L_pp, draught d, propeller diameter D_P, rudder span H_R, rudder area A_R
  // [m^2]; x_P and x_R the propeller and rudder positions from midship (negative aft).
  double L = 0.0, d = 0.0, D_P = 0.0, H_R = 0.0, A_R = 0.0, x_P = 0.0, x_R = 0.0;
  double m_x = 0.0, m_y = 0.0, J_z = 0.0;  // added masses, primed by 1/2 rho L^2 d (J_z: L^4 d)
  MmgHull hull;
  // Propeller (eq. 9-16): thrust deduction t_P, wake fraction w_P0 straight ahead; K_T(J) as
  // the quadratic k = [k_0, k_1, k_2], or (k empty) the open-water table J, KT.
  double t_P = 0.0, w_P0 = 0.0;
  std::vector<double> k, J, KT;
  Propeller open_water;  // the table as a kt_table propeller (set by the reader), when k is empty
  // Rudder (eq. 17-26).
  double t_R = 0.0, a_H = 0.0, x_H_prime = 0.0;    // rudder-hull interaction
  double epsilon = 1.0, kappa = 0.0;               // wake ratio, propeller-loading factor
  double l_R_prime = 0.0;                          // effective longitudinal rudder position
  double gamma_R_minus = 0.0, gamma_R_plus = 0.0;  // flow straightening for beta_R < 0, > 0
  double aspect_ratio = 0.0;  // Lambda of the movable rudder: f_alpha by Fujii (surface_forces)
};

// Wind loads (Browning 1990, sec. 6.14) from the wind relative to the moving craft, speed V_rw and
// angle gamma_r between the bow and the direction the wind comes FROM (0: head wind):
//   X = -CX cos(gamma_r) q A_front,    Y = -CY sin(gamma_r) q A_lateral,
//   K = -CK sin(gamma_r) q A_lateral H, N = -CN sin(2 gamma_r) q A_lateral L,  q = rho_air V_rw^2 /
//   2,
// Browning's coefficient set (CX = CY = 0.80, CK = 1.20, CN = 0.05) as defaults. Moments about CO
// (the formulas assume CO on the waterline). The wind velocity is environment
// (Environment::wind_n).
struct Wind {
  double rho_air = 1.226;  // [kg/m^3]
  double A_front = 0.0;    // transverse projected area above the waterline A_TS [m^2]
  double A_lateral = 0.0;  // longitudinal projected area above the waterline A_LS [m^2]
  double L = 0.0;          // length overall, the yaw-moment arm [m]
  double H = 0.0;          // roll-moment reference height above the waterline [m]
  double CX = 0.80, CY = 0.80, CK = 1.20, CN = 0.05;
};

// DC motor driving a propeller (AUV-disturbance slides): L_a di/dt = -R_a i - 2 pi K_M n + u_a,
// 2 pi J_m dn/dt = K_M i - Q(n, V_a); states i_a and n [rps], input: armature voltage.
struct Motor {
  std::string name;
  std::string input;    // voltage input name, e.g. "u_a"
  std::string speed;    // name of the shaft-speed state, e.g. "n" (the propeller's input)
  std::string current;  // name of the armature-current state, e.g. "i_a"
  double La = 0.0, Ra = 0.0, KM = 0.0, Jm = 0.0;
};

// The uncertainty of a vehicle's parameters (section `uncertainty`, docs/vehicle-format.md): what
// the studies' samplers draw from. Parameters are named hydrodynamic coefficients or added-mass
// derivatives (as the file writes them, e.g. Yvdot).
//   - covariance: the joint normal of the parameters in `names`, as an identification fit leaves
//     it (symmetric, positive semi-definite; a coefficient's standard_error is the square root
//     of its diagonal entry);
//   - standard_deviations: a stated one for a parameter outside the covariance (e.g. a
//     coefficient fixed in the fit, an empirical added mass), independent of the rest;
//   - bounds: the physically meaningful range of a parameter (a damping derivative that must
//     stay negative); a draw outside it is rejected and counted, never used.
struct ParameterBound {
  std::string name;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

struct Uncertainty {
  std::vector<std::string> names;  // rows and columns of `covariance`
  Eigen::MatrixXd covariance;
  std::vector<std::pair<std::string, double>> standard_deviations;
  std::vector<ParameterBound> bounds;

  bool empty() const { return names.empty() && standard_deviations.empty() && bounds.empty(); }
};

struct Vehicle {
  std::string name;
  std::string description;
  std::string source;
  std::vector<std::string> notes;  // assumptions and missing data, kept by show

  std::vector<int> dofs = {0, 1, 2, 3, 4, 5};  // modelled degrees of freedom (Dof values)
  Kinematics kinematics = Kinematics::kEuler;

  double rho = 1025.0;  // [kg/m^3]
  double g = 9.81;      // [m/s^2]

  double m = 0.0;                                     // [kg]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about CO [kg m^2], I_b
  Eigen::Vector3d r_G = Eigen::Vector3d::Zero();
  Eigen::Vector3d r_B = Eigen::Vector3d::Zero();
  double W = 0.0;  // weight [N]
  double B = 0.0;  // buoyancy [N]

  Matrix6d M_A = Matrix6d::Zero();                                     // dimensional added mass
  std::vector<std::pair<std::string, double>> added_mass_derivatives;  // as written in the file
  AddedMassCoriolis added_mass_coriolis = AddedMassCoriolis::kComputed;
  bool added_mass_primed = false;

  bool primed = false;          // hydrodynamic coefficients in SNAME primed form
  double L = 0.0;               // reference length for primes [m]
  std::optional<double> U_ref;  // reference speed; nullopt: instantaneous relative speed

  std::vector<Coefficient> coefficients;
  std::vector<Input> inputs;
  std::vector<Propeller> propellers;
  std::vector<Fin> fins;
  std::optional<CrossFlow> cross_flow;
  std::vector<Motor> motors;
  std::vector<NormalForceSurface> rudders;
  std::vector<NormalForceSurface> trim_tabs;
  std::optional<Wind> wind;
  // Wall-sided hull for the horizontal-plane wave loads of a surface vessel (wave_loads.hpp).
  std::optional<waves::WallSidedHull> wave_loads;
  std::optional<Mmg> mmg;
  Uncertainty uncertainty;

  bool models(int dof) const;
  const Input* find_input(const std::string& name) const;
  // Index in `propellers` of the propeller called `name`, or -1.
  int find_propeller(const std::string& name) const;
};

// Named parameters: a coefficient, an added-mass derivative as written in the file (Yvdot, primed
// if the file's added mass is) or an mmg.<name> (parameters.hpp). nullopt / false: no such name
// (or a value set_mmg_parameter refuses). set_parameter updates M_A from a derivative.
std::optional<double> parameter_value(const Vehicle& vehicle, const std::string& name);
bool set_parameter(Vehicle& vehicle, const std::string& name, double value);

// The smallest eigenvalue of the symmetric part of M_RB + M_A on the modelled degrees of freedom:
// the generalised mass is invertible only if it is > 0 (parse_vehicle refuses the others).
double generalised_mass_min_eigenvalue(const Vehicle& vehicle);

// Why `covariance` is no covariance matrix, or "" if it is one: not square, not finite, not
// symmetric (|S_ij - S_ji| > 1e-9 sqrt(S_ii S_jj)), or not positive semi-definite (an eigenvalue
// below -1e-9 times the largest: rounding of a semi-definite matrix stays above that).
std::string covariance_defect(const Eigen::MatrixXd& covariance);

// Parses a vehicle file. `source_name` (a path or "remus100 (built-in)") prefixes every message.
Vehicle parse_vehicle(const std::string& yaml_text, const std::string& source_name);

// A built-in name (see builtin_vehicle_names) or a path to a YAML file.
Vehicle load_vehicle(const std::string& name_or_path);

std::vector<std::string> builtin_vehicle_names();
// The embedded file text of a built-in vehicle; throws InputError listing the names if unknown.
const std::string& builtin_vehicle_text(const std::string& name);

// Canonical YAML: fixed key order, numbers that round-trip.
std::string vehicle_to_yaml(const Vehicle& vehicle);

}  // namespace keelson::modeling
