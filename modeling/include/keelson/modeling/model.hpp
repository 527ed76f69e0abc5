// keelson/modeling/model.hpp: the nonlinear 6-DOF vehicle model, written once for every scalar.
//
// A Model is built from a Vehicle (vehicle.hpp) and evaluates the state derivative
//     xdot = f(x, u; environment)
// as the sum of force modules (DESIGN.md principle 2; Fossen 2011 eq. 7.190 in relative
// velocity nu_r = nu - nu_c):
//     (M_RB + M_A) nu_dot = tau_coefficients(nu_r) + tau_fins + tau_propellers + tau_crossflow
//                           + tau_rudders + tau_trim_tabs + tau_wind (surface_forces.hpp)
//                           + tau_mmg (hull, propeller, rudder: mmg.hpp)
//                           - C_RB(nu) nu - C_A(nu_r) nu_r - g(eta) + M_A nu_c_dot + tau_external
//     eta_dot = J(eta) nu,   actuator and motor states by their own first-order dynamics.
// The current is constant and irrotational in NED, so nu_c_dot = [-omega x v_c^b; 0] exactly.
// C_A is computed from M_A (Fossen) or, when the vehicle file says `coriolis: terms`, left to
// explicit coefficient terms (the REMUS style of Prestero 2001, where Xwq etc. carry it).
//
// Usage:
//   const Model model = load_model("remus100");
//   Eigen::VectorXd x = model.rest_state();
//   x[model.state_index("u")] = 1.5;
//   Eigen::VectorXd u = model.input_vector({{"n", 1500.0}});
//   Eigen::VectorXd xdot = model.derivative(x, u);
//
// The template `derivative<T>` is defined in model_impl.hpp; model.cpp instantiates it for double
// and std::complex<double>. Code that needs it for ceres::Jet includes model_impl.hpp.
//
// WARNING: with Euler kinematics the model throws NumericalError at |theta| -> 90 deg (T(Theta)
// is singular); vehicles that loop use `kinematics: quaternion`.
#pragma once

#include <array>
#include <cmath>
#include <complex>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/modeling/expression.hpp"
#include "keelson/modeling/vehicle.hpp"

namespace keelson::modeling {

// What the water and the world do to the vehicle. Constant during one derivative evaluation.
struct Environment {
  Eigen::Vector3d current_n = Eigen::Vector3d::Zero();  // current velocity in NED [m/s]
  Vector6d tau_external = Vector6d::Zero();             // extra body-axis force/moment (waves)
  // Wind velocity in NED [m/s]: the velocity of the air, i.e. pointing where the wind blows TO
  // (wind_from_direction converts the meteorological "from" direction). Acts on vehicles with a
  // `wind` section.
  Eigen::Vector3d wind_n = Eigen::Vector3d::Zero();
};

// NED wind velocity of a wind of `speed` [m/s] coming FROM the compass direction `from` [rad]
// (0: from north, pi/2: from east), the convention of Browning's (1990) absolute wind direction
// gamma.
inline Eigen::Vector3d wind_from_direction(double speed, double from) {
  return {-speed * std::cos(from), -speed * std::sin(from), 0.0};
};

// Upper bound on the symbols a term can read (11 motion symbols + inputs + motor speeds).
inline constexpr int kMaxModelSymbols = 48;

class Model {
 public:
  explicit Model(Vehicle vehicle);

  const Vehicle& vehicle() const { return vehicle_; }
  int num_states() const { return static_cast<int>(state_names_.size()); }
  int num_inputs() const { return static_cast<int>(input_names_.size()); }
  const std::vector<std::string>& state_names() const { return state_names_; }
  const std::vector<std::string>& input_names() const { return input_names_; }
  // Index of a state or input by name, or -1.
  int state_index(const std::string& name) const;
  int input_index(const std::string& name) const;
  Eigen::VectorXd input_lower() const;
  Eigen::VectorXd input_upper() const;

  // Index in the state vector of each velocity u..r (or -1 where the DOF is not modelled).
  int velocity_index(int dof) const { return nu_index_[dof]; }
  bool uses_quaternion() const { return vehicle_.kinematics == Kinematics::kQuaternion; }

  // All zero, unit quaternion where used.
  Eigen::VectorXd rest_state() const;
  // State from named values (others from rest_state()). Attitude may be given as phi theta psi
  // also for quaternion vehicles. Throws InputError naming an unknown name (and the known ones).
  Eigen::VectorXd state_vector(const std::map<std::string, double>& values) const;
  Eigen::VectorXd input_vector(const std::map<std::string, double>& values) const;

  // xdot = f(x, u). x and u hold num_states() and num_inputs() values.
  template <typename T>
  void derivative(const T* x, const T* u, const Environment& env, T* xdot) const;
  template <typename T>
  void derivative(const T* x, const T* u, T* xdot) const {
    derivative(x, u, Environment{}, xdot);
  }
  Eigen::VectorXd derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                             const Environment& env = {}) const;

  // The same derivative with the parameter values taken from `coefficients`
  // (modeling/parameters.hpp: one per vehicle().coefficients entry, same order and form, then
  // kMmgParameterCount for an `mmg` vehicle) instead of the vehicle file. This is how
  // identification differentiates the one model with respect to its parameters (T = ceres::Jet);
  // include model_impl.hpp to use it.
  template <typename T>
  void derivative_with_coefficients(const T* x, const T* u, const T* coefficients,
                                    const Environment& env, T* xdot) const;

  // The generalised force of each module at (x, u), for diagnostics and tests (double only).
  std::map<std::string, Vector6d> force_breakdown(const Eigen::VectorXd& x,
                                                  const Eigen::VectorXd& u,
                                                  const Environment& env = {}) const;

  // M_RB + M_A (full 6x6, dimensional).
  const Matrix6d& mass_matrix() const { return M_; }
  const Matrix6d& rigid_body_mass_matrix() const { return M_RB_; }

 private:
  void index_states();  // the constructor's steps, in order
  void compile_terms();
  void index_force_modules();
  struct CompiledCoefficient {
    double value;  // dimensional, or primed
    int equation;
    Expression term;
  };
  // tau of all force modules (the right-hand side of the nu_dot equation) at the attitude
  // R = attitude(x) (computed once by the caller, which needs it for the kinematics too),
  // optionally recorded per module.
  template <typename T>
  Eigen::Matrix<T, 6, 1> total_force(const T* x, const T* u, const T* coefficients,
                                     const Environment& env, const Eigen::Matrix<T, 3, 3>& R,
                                     std::map<std::string, Vector6d>* breakdown) const;
  // R_b^n from the attitude states (unmodelled angles are zero).
  template <typename T>
  Eigen::Matrix<T, 3, 3> attitude(const T* x) const;

  Vehicle vehicle_;
  std::vector<std::string> state_names_, input_names_;
  std::array<int, 6> nu_index_{};
  int x_index_ = -1, y_index_ = -1, z_index_ = -1;
  std::array<int, 3> euler_index_{-1, -1, -1};  // phi theta psi
  int quaternion_index_ = -1;                   // e0, then e1..e3
  std::vector<int> actuator_index_;             // per input: its actuator state or -1
  std::vector<int> motor_current_index_, motor_speed_index_;
  std::vector<int> propeller_symbol_;          // symbol slot holding each propeller's n
  std::vector<double> propeller_speed_scale_;  // n in the symbol's unit -> rps (kt_table)
  std::vector<int> motor_propeller_;           // per motor: the propeller it drives, or -1
  std::vector<int> rudder_propeller_, trim_tab_propeller_;  // slipstream source, or -1
  // Input index of each fin, rudder, trim tab and motor, resolved once here so the force
  // evaluation (the simulation hot path) never searches a name.
  std::vector<int> fin_input_, rudder_input_, trim_tab_input_, motor_input_;
  int mmg_rudder_input_ = -1, mmg_propeller_input_ = -1;  // the `mmg` section's inputs
  double mmg_speed_scale_ = 1.0;                          // its shaft speed unit -> rev/s
  Matrix6d M_RB_, M_A_, M_;
  Eigen::MatrixXd Minv_;  // inverse of M on the modelled DOFs
  std::vector<CompiledCoefficient> coefficients_;
  int num_symbols_ = 0;
};

// load_vehicle + Model.
Model load_model(const std::string& name_or_path);

extern template void Model::derivative<double>(const double*, const double*, const Environment&,
                                               double*) const;
extern template void Model::derivative<std::complex<double>>(const std::complex<double>*,
                                                             const std::complex<double>*,
                                                             const Environment&,
                                                             std::complex<double>*) const;

}  // namespace keelson::modeling
