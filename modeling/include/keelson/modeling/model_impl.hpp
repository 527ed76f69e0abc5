// keelson/modeling/model_impl.hpp: the templated body of Model::derivative. Include it only where
// the model is evaluated with a scalar other than double or std::complex<double> (e.g.
// ceres::Jet); everything else includes model.hpp.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>

#include "keelson/common/error.hpp"
#include "keelson/modeling/kinematics.hpp"
#include "keelson/modeling/mmg.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/modeling/propeller.hpp"
#include "keelson/modeling/rigid_body.hpp"
#include "keelson/modeling/scalar.hpp"
#include "keelson/modeling/surface_forces.hpp"

namespace keelson::modeling {

namespace model_detail {

template <typename T>
void accumulate(std::map<std::string, Vector6d>* breakdown, const char* name,
                const Eigen::Matrix<T, 6, 1>& f) {
  if (!breakdown) return;
  Vector6d& slot = breakdown->try_emplace(name, Vector6d::Zero()).first->second;
  for (int i = 0; i < 6; ++i) slot[i] += value_of(f[i]);
}

// Force and moment of a force F applied at r.
template <typename T>
Eigen::Matrix<T, 6, 1> wrench(const Eigen::Vector3d& r, const Eigen::Matrix<T, 3, 1>& F) {
  Eigen::Matrix<T, 6, 1> out;
  out.template head<3>() = F;
  out.template tail<3>() = cross(r.cast<T>(), F);
  return out;
}

// Lift of one fin set (AUV-disturbance slides, "Control surfaces", after Prestero 2001): product
// form u^2 alpha_e, no division by u.
template <typename T>
Eigen::Matrix<T, 6, 1> fin_force(const Fin& fin, double rho, const Eigen::Matrix<T, 6, 1>& nu_r,
                                 const T& delta) {
  const Eigen::Matrix<T, 3, 1> v_fin =
      nu_r.template head<3>() + cross(nu_r.template tail<3>(), fin.position.cast<T>());
  const int axis = fin.axis == Fin::Axis::kHorizontal ? 2 : 1;
  const T u = nu_r[0];
  // The cross-flow part opposes the local flow whatever the direction of travel, hence |u|.
  const T u2_alpha = T(fin.deflection_sign) * u * u * delta - safe_abs(u) * v_fin[axis];
  Eigen::Matrix<T, 3, 1> F = Eigen::Matrix<T, 3, 1>::Zero();
  F[axis] = T(0.5 * rho * fin.area * fin.CL_alpha * fin.count) * u2_alpha;
  return wrench(fin.position, F);
}

// Thrust and shaft torque of a propeller at shaft speed n (rps for kt_table) and relative surge
// speed u_r: the advance speed is V_a = (1 - w) u_r (propeller.hpp has the equation).
template <typename T>
std::pair<T, T> thrust_torque(const Propeller& p, double rho, const T& n, const T& u_r) {
  return propeller_thrust_torque<T>(p, rho, n, T(1.0 - p.wake_fraction) * u_r);
}

// Cross-flow drag by trapezoidal strip integration (Feldman 1979 integrals, as used by Yoon et al.
// 2018).
template <typename T>
Eigen::Matrix<T, 6, 1> cross_flow_force(const CrossFlow& cf, double rho,
                                        const Eigen::Matrix<T, 6, 1>& nu_r) {
  Eigen::Matrix<T, 6, 1> f = Eigen::Matrix<T, 6, 1>::Zero();
  const T k = T(0.5 * rho * cf.Cd);
  for (size_t i = 0; i + 1 < cf.x.size(); ++i) {
    const double h = cf.x[i + 1] - cf.x[i];
    for (size_t j : {i, i + 1}) {
      const double x = cf.x[j], b = cf.b[j];
      const T vx = nu_r[1] + T(x) * nu_r[5];
      const T wx = nu_r[2] - T(x) * nu_r[4];
      const T Ucf = safe_sqrt(vx * vx + wx * wx);
      const T weight = T(0.5 * h * b) * k * Ucf;
      f[1] -= weight * vx;
      f[2] -= weight * wx;
      f[4] += weight * T(x) * wx;
      f[5] -= weight * T(x) * vx;
    }
  }
  return f;
}

}  // namespace model_detail

template <typename T>
Eigen::Matrix<T, 3, 3> Model::attitude(const T* x) const {
  if (quaternion_index_ >= 0) {
    Eigen::Matrix<T, 4, 1> q;
    for (int i = 0; i < 4; ++i) q[i] = x[quaternion_index_ + i];
    return rotation_from_quaternion<T>(q);
  }
  auto angle = [&](int k) { return euler_index_[k] >= 0 ? x[euler_index_[k]] : T(0.0); };
  return rotation_from_euler<T>(angle(0), angle(1), angle(2));
}

template <typename T>
Eigen::Matrix<T, 6, 1> Model::total_force(const T* x, const T* u, const T* coefficients,
                                          const Environment& env, const Eigen::Matrix<T, 3, 3>& R,
                                          std::map<std::string, Vector6d>* breakdown) const {
  using model_detail::accumulate;
  using Vec6 = Eigen::Matrix<T, 6, 1>;
  Vec6 nu = Vec6::Zero();
  for (int d = 0; d < 6; ++d)
    if (nu_index_[d] >= 0) nu[d] = x[nu_index_[d]];

  // Relative velocity (Fossen eq. 8.1): nu_r = nu - [R' v_c^n; 0].
  const Eigen::Matrix<T, 3, 1> v_c = R.transpose() * env.current_n.cast<T>();
  Vec6 nu_r = nu;
  nu_r.template head<3>() -= v_c;

  // Symbol values for the coefficient terms.
  std::array<T, kMaxModelSymbols> s;
  s.fill(T(0.0));
  for (int d = 0; d < 6; ++d) s[d] = nu_r[d];
  s[6] = safe_sqrt(nu_r[0] * nu_r[0] + nu_r[1] * nu_r[1] + nu_r[2] * nu_r[2]);
  if (quaternion_index_ >= 0) {
    using std::asin;
    s[7] = safe_atan2(R(2, 1), R(2, 2));
    s[8] = -asin(R(2, 0));
    s[9] = safe_atan2(R(1, 0), R(0, 0));
  } else {
    for (int k = 0; k < 3; ++k)
      if (euler_index_[k] >= 0) s[7 + k] = x[euler_index_[k]];
  }
  if (z_index_ >= 0) s[10] = x[z_index_];
  const int first_input = 11;
  for (size_t j = 0; j < vehicle_.inputs.size(); ++j) {
    const Input& in = vehicle_.inputs[j];
    // The physical deflection: the actuator state, or the command within its limits.
    s[first_input + j] =
        actuator_index_[j] >= 0 ? x[actuator_index_[j]] : clamp(u[j], in.min, in.max);
  }
  for (size_t k = 0; k < vehicle_.motors.size(); ++k)
    s[first_input + vehicle_.inputs.size() + k] = x[motor_speed_index_[k]];

  Vec6 tau = Vec6::Zero();

  // Hydrodynamic coefficient terms, dimensional or primed (SNAME 1950).
  {
    Vec6 f = Vec6::Zero();
    auto value = [&](size_t k) {
      return coefficients ? coefficients[k] : T(coefficients_[k].value);
    };
    if (!vehicle_.primed) {
      for (size_t k = 0; k < coefficients_.size(); ++k) {
        const CompiledCoefficient& c = coefficients_[k];
        f[c.equation] += value(k) * c.term.evaluate(s.data());
      }
    } else {
      const double L = vehicle_.L;
      // Below 1 mm/s the instantaneous reference speed is held at 1 mm/s (documented
      // regularisation: primed terms are undefined at rest).
      const T U = vehicle_.U_ref ? T(*vehicle_.U_ref) : (value_of(s[6]) > 1e-3 ? s[6] : T(1e-3));
      std::array<T, kMaxModelSymbols> sp = s;
      for (int d = 0; d < 3; ++d) sp[d] = s[d] / U;
      for (int d = 3; d < 6; ++d) sp[d] = s[d] * T(L) / U;
      sp[6] = s[6] / U;
      sp[10] = s[10] / T(L);
      const T q_force = T(0.5 * vehicle_.rho * L * L) * U * U;
      for (size_t k = 0; k < coefficients_.size(); ++k) {
        const CompiledCoefficient& c = coefficients_[k];
        const T scale = c.equation >= 3 ? q_force * T(L) : q_force;
        f[c.equation] += scale * value(k) * c.term.evaluate(sp.data());
      }
    }
    accumulate(breakdown, "coefficients", f);
    tau += f;
  }

  // Rigid-body Coriolis on the absolute velocity; added-mass Coriolis on the relative one.
  {
    const Vec6 f = -coriolis_vector<T>(M_RB_, nu);
    accumulate(breakdown, "rigid_body_coriolis", f);
    tau += f;
  }
  {
    Vec6 f = Vec6::Zero();
    if (vehicle_.added_mass_coriolis == AddedMassCoriolis::kComputed)
      f -= coriolis_vector<T>(M_A_, nu_r);
    // M_A nu_c_dot with nu_c_dot = [-omega x v_c^b; 0] for a constant irrotational current.
    Vec6 nu_c_dot = Vec6::Zero();
    nu_c_dot.template head<3>() = -cross(nu.template tail<3>(), v_c);
    f += M_A_.cast<T>() * nu_c_dot;
    accumulate(breakdown, "added_mass", f);
    tau += f;
  }
  {
    const Vec6 f = -restoring_forces<T>(R, vehicle_.W, vehicle_.B, vehicle_.r_G, vehicle_.r_B);
    accumulate(breakdown, "restoring", f);
    tau += f;
  }
  if (!vehicle_.fins.empty()) {
    Vec6 f = Vec6::Zero();
    for (size_t i = 0; i < vehicle_.fins.size(); ++i)
      f += model_detail::fin_force<T>(vehicle_.fins[i], vehicle_.rho, nu_r,
                                      s[first_input + fin_input_[i]]);
    accumulate(breakdown, "fins", f);
    tau += f;
  }
  if (!vehicle_.propellers.empty()) {
    Vec6 f = Vec6::Zero();
    for (size_t k = 0; k < vehicle_.propellers.size(); ++k) {
      const Propeller& p = vehicle_.propellers[k];
      const T n = s[propeller_symbol_[k]] * T(propeller_speed_scale_[k]);
      const auto [thrust, torque] = model_detail::thrust_torque<T>(p, vehicle_.rho, n, nu_r[0]);
      Eigen::Matrix<T, 3, 1> F(T(1.0 - p.thrust_deduction) * thrust, T(0.0), T(0.0));
      Vec6 w = model_detail::wrench(p.position, F);
      w[3] += T(p.roll_sign) * torque;
      f += w;
    }
    accumulate(breakdown, "propellers", f);
    tau += f;
  }
  // Rudders and trim tabs (Browning 1990, sec. 6.11, 6.13), each washed by its propeller's
  // slipstream where it has one.
  auto surfaces = [&](const std::vector<NormalForceSurface>& list, const std::vector<int>& prop,
                      const std::vector<int>& input, const Eigen::Vector3d& e_n, const char* name) {
    if (list.empty()) return;
    Vec6 f = Vec6::Zero();
    for (size_t i = 0; i < list.size(); ++i) {
      T thrust(0.0), V_A(0.0);
      double diameter = 0.0;
      if (prop[i] >= 0) {
        const size_t k = static_cast<size_t>(prop[i]);
        const Propeller& p = vehicle_.propellers[k];
        const T n = s[propeller_symbol_[k]] * T(propeller_speed_scale_[k]);
        thrust = model_detail::thrust_torque<T>(p, vehicle_.rho, n, nu_r[0]).first;
        V_A = T(1.0 - p.wake_fraction) * nu_r[0];
        diameter = p.diameter;
      }
      const T delta = s[first_input + input[i]];
      f += normal_surface_force<T>(list[i], e_n, vehicle_.rho, nu_r, delta, thrust, V_A, diameter);
    }
    accumulate(breakdown, name, f);
    tau += f;
  };
  surfaces(vehicle_.rudders, rudder_propeller_, rudder_input_, Eigen::Vector3d::UnitY(), "rudders");
  surfaces(vehicle_.trim_tabs, trim_tab_propeller_, trim_tab_input_, -Eigen::Vector3d::UnitZ(),
           "trim_tabs");
  if (vehicle_.mmg) {
    // The identified MMG parameters follow the coefficients (mmg.hpp, MmgParameter).
    const T* theta = coefficients ? coefficients + vehicle_.coefficients.size() : nullptr;
    const MmgForces<T> f =
        mmg_forces<T>(*vehicle_.mmg, vehicle_.rho, nu_r, s[first_input + mmg_rudder_input_],
                      s[first_input + mmg_propeller_input_] * T(mmg_speed_scale_), theta);
    accumulate(breakdown, "mmg_hull", f.hull);
    accumulate(breakdown, "mmg_propeller", f.propeller);
    accumulate(breakdown, "mmg_rudder", f.rudder);
    accumulate(breakdown, "mmg_added_mass", f.added_mass);
    tau += f.hull + f.propeller + f.rudder + f.added_mass;
  }
  if (vehicle_.wind) {
    const Vec6 f = wind_force<T>(*vehicle_.wind, R, nu, env.wind_n);
    accumulate(breakdown, "wind", f);
    tau += f;
  }
  if (vehicle_.cross_flow) {
    const Vec6 f = model_detail::cross_flow_force<T>(*vehicle_.cross_flow, vehicle_.rho, nu_r);
    accumulate(breakdown, "cross_flow", f);
    tau += f;
  }
  {
    const Vec6 f = env.tau_external.cast<T>();
    accumulate(breakdown, "external", f);
    tau += f;
  }
  return tau;
}

template <typename T>
void Model::derivative(const T* x, const T* u, const Environment& env, T* xdot) const {
  derivative_with_coefficients<T>(x, u, nullptr, env, xdot);
}

template <typename T>
void Model::derivative_with_coefficients(const T* x, const T* u, const T* coefficients,
                                         const Environment& env, T* xdot) const {
  using Vec6 = Eigen::Matrix<T, 6, 1>;
  const Eigen::Matrix<T, 3, 3> R = attitude(x);
  const Vec6 tau = total_force(x, u, coefficients, env, R, nullptr);

  // nu_dot on the modelled DOFs: M_r nu_dot_r = tau_r (the others are held at rest).
  const int k = static_cast<int>(vehicle_.dofs.size());
  for (int i = 0; i < k; ++i) {
    T acc(0.0);
    for (int j = 0; j < k; ++j) acc += T(Minv_(i, j)) * tau[vehicle_.dofs[j]];
    xdot[nu_index_[vehicle_.dofs[i]]] = acc;
  }

  // Kinematics eta_dot = J(eta) nu.
  Vec6 nu = Vec6::Zero();
  for (int d = 0; d < 6; ++d)
    if (nu_index_[d] >= 0) nu[d] = x[nu_index_[d]];
  const Eigen::Matrix<T, 3, 1> p_dot = R * nu.template head<3>();
  xdot[x_index_] = p_dot[0];
  xdot[y_index_] = p_dot[1];
  if (z_index_ >= 0) xdot[z_index_] = p_dot[2];
  if (quaternion_index_ >= 0) {
    Eigen::Matrix<T, 4, 1> q;
    for (int i = 0; i < 4; ++i) q[i] = x[quaternion_index_ + i];
    const Eigen::Matrix<T, 4, 1> qd = quaternion_rate<T>(q, nu.template tail<3>());
    for (int i = 0; i < 4; ++i) xdot[quaternion_index_ + i] = qd[i];
  } else {
    const T phi = euler_index_[0] >= 0 ? x[euler_index_[0]] : T(0.0);
    const T theta = euler_index_[1] >= 0 ? x[euler_index_[1]] : T(0.0);
    if (std::fabs(std::cos(value_of(theta))) < 1e-6)
      throw NumericalError(
          "Euler-angle kinematics are singular at theta = +-90 deg (T(Theta) has 1/cos(theta)): "
          "use `kinematics: quaternion` in the vehicle file");
    const Eigen::Matrix<T, 3, 1> rates =
        euler_rate_transform<T>(phi, theta) * nu.template tail<3>();
    for (int a = 0; a < 3; ++a)
      if (euler_index_[a] >= 0) xdot[euler_index_[a]] = rates[a];
  }

  // Actuators: first-order lag towards the saturated command, rate limited.
  for (size_t j = 0; j < vehicle_.inputs.size(); ++j) {
    if (actuator_index_[j] < 0) continue;
    const Input& in = vehicle_.inputs[j];
    const T rate =
        (clamp(u[j], in.min, in.max) - x[actuator_index_[j]]) / T(in.actuator->time_constant);
    xdot[actuator_index_[j]] = clamp(rate, -in.actuator->rate_limit, in.actuator->rate_limit);
  }

  // DC motors (AUV-disturbance slides):
  //   L_a di/dt = -R_a i - 2 pi K_M n + u_a;  2 pi J_m dn/dt = K_M i - Q.
  for (size_t k2 = 0; k2 < vehicle_.motors.size(); ++k2) {
    const Motor& m = vehicle_.motors[k2];
    const T i_a = x[motor_current_index_[k2]];
    const T n = x[motor_speed_index_[k2]];
    const T u_a = u[motor_input_[k2]];
    T Q(0.0);
    if (motor_propeller_[k2] >= 0) {
      const Propeller& p = vehicle_.propellers[static_cast<size_t>(motor_propeller_[k2])];
      const T u_r = nu[0] - (R.transpose() * env.current_n.cast<T>())[0];
      Q = model_detail::thrust_torque<T>(p, vehicle_.rho, n, u_r).second;
    }
    xdot[motor_current_index_[k2]] = (-T(m.Ra) * i_a - T(2.0 * M_PI * m.KM) * n + u_a) / T(m.La);
    xdot[motor_speed_index_[k2]] = (T(m.KM) * i_a - Q) / T(2.0 * M_PI * m.Jm);
  }
}

}  // namespace keelson::modeling
