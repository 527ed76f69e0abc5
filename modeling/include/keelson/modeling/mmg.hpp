// keelson/modeling/mmg.hpp: the MMG standard method for ship manoeuvring (Yasukawa & Yoshimura
// 2015, "Introduction of MMG standard method for ship maneuvering predictions", J. Mar. Sci.
// Technol. 20:37-52; docs/references.md): hull, propeller and rudder forces of a single-screw,
// single-rudder ship in surge, sway and yaw, the force module of a vehicle's `mmg` section
// (vehicle.hpp, struct Mmg; docs/vehicle-format.md). Written once on the scalar (scalar.hpp).
//
//   const MmgForces<T> f = mmg_forces<T>(*vehicle.mmg, rho, nu_r, delta, n);
//   tau += f.hull + f.propeller + f.rudder + f.added_mass;
//
// Where the paper's equations meet keelson's rigid body. The paper writes its motion equations
// (eq. 4) at midship with the centre of gravity at x_G:
//   (m + m_x) u_dot - (m + m_y) v_m r - x_G m r^2 = X_H + X_R + X_P
//   (m + m_y) v_m_dot + (m + m_x) u r + x_G m r_dot = Y_H + Y_R
//   (I_zG + x_G^2 m + J_z) r_dot + x_G m (v_m_dot + u r) = N_H + N_R
// keelson's rigid body is written about its origin CO (Fossen's M_RB and C_RB with r_G). With CO
// at midship, r_G = [x_G, 0, 0] and Izz about CO = I_zG + m x_G^2, M_RB + diag(m_x, m_y, J_z) is
// the paper's mass matrix and -C_RB(nu) nu gives its m v r + x_G m r^2, -m u r and -x_G m u r
// exactly; the paper's added-mass terms m_y v r (surge) and -m_x u r (sway) come from this module
// (`added_mass`), and no Munk moment: the paper's N'_v holds it (the reader sets
// `coriolis: terms` and the added masses from the section).
//
// WARNING: first quadrant only, as the paper: u > 0 and n >= 0. At rest the primed hull terms use
// U >= 1 mm/s (the documented regularisation of the primed coefficients, model_impl.hpp).
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "keelson/modeling/propeller.hpp"
#include "keelson/modeling/rigid_body.hpp"
#include "keelson/modeling/scalar.hpp"
#include "keelson/modeling/surface_forces.hpp"
#include "keelson/modeling/vehicle.hpp"

namespace keelson::modeling {

template <typename T>
struct MmgForces {
  Vector6<T> hull = Vector6<T>::Zero();
  Vector6<T> propeller = Vector6<T>::Zero();
  Vector6<T> rudder = Vector6<T>::Zero();
  Vector6<T> added_mass = Vector6<T>::Zero();
};

// The MMG numbers identification fits, named `mmg.<name>` in fits and in the `uncertainty`
// section (vehicle.hpp, parameter_value): the hull coefficients of eq. (5)-(8), the propeller's t_P
// and w_P0 and the rudder's interaction and inflow parameters of eq. (17)-(26).
// Model::derivative_with_coefficients reads them, in this order, after the vehicle's coefficients;
// mmg_forces reads them from `theta` (T-valued, for AD) or from the section (theta null). f_alpha
// is stored as the rudder's aspect ratio Lambda (Fujii: f_alpha = 6.13 Lambda / (Lambda + 2.25)).
enum MmgParameter : int {
  kMmgR_0,
  kMmgX_vv,
  kMmgX_vr,
  kMmgX_rr,
  kMmgX_vvvv,
  kMmgY_v,
  kMmgY_r,
  kMmgY_vvv,
  kMmgY_vvr,
  kMmgY_vrr,
  kMmgY_rrr,
  kMmgN_v,
  kMmgN_r,
  kMmgN_vvv,
  kMmgN_vvr,
  kMmgN_vrr,
  kMmgN_rrr,
  kMmgt_P,
  kMmgw_P0,
  kMmgt_R,
  kMmga_H,
  kMmgx_H_prime,
  kMmgepsilon,
  kMmgkappa,
  kMmgl_R_prime,
  kMmggamma_R_minus,
  kMmggamma_R_plus,
  kMmgf_alpha,
  kMmgParameterCount
};
inline constexpr std::array<const char*, kMmgParameterCount> kMmgParameterNames = {
    "R_0",       "X_vv",    "X_vr",  "X_rr",      "X_vvvv",        "Y_v",          "Y_r",
    "Y_vvv",     "Y_vvr",   "Y_vrr", "Y_rrr",     "N_v",           "N_r",          "N_vvv",
    "N_vvr",     "N_vrr",   "N_rrr", "t_P",       "w_P0",          "t_R",          "a_H",
    "x_H_prime", "epsilon", "kappa", "l_R_prime", "gamma_R_minus", "gamma_R_plus", "f_alpha"};

namespace mmg_detail {
inline constexpr std::array<double MmgHull::*, 17> kHullFields = {
    &MmgHull::R_0,   &MmgHull::X_vv, &MmgHull::X_vr,  &MmgHull::X_rr,  &MmgHull::X_vvvv,
    &MmgHull::Y_v,   &MmgHull::Y_r,  &MmgHull::Y_vvv, &MmgHull::Y_vvr, &MmgHull::Y_vrr,
    &MmgHull::Y_rrr, &MmgHull::N_v,  &MmgHull::N_r,   &MmgHull::N_vvv, &MmgHull::N_vvr,
    &MmgHull::N_vrr, &MmgHull::N_rrr};
inline constexpr std::array<double Mmg::*, 10> kOtherFields = {
    &Mmg::t_P,     &Mmg::w_P0,  &Mmg::t_R,       &Mmg::a_H,           &Mmg::x_H_prime,
    &Mmg::epsilon, &Mmg::kappa, &Mmg::l_R_prime, &Mmg::gamma_R_minus, &Mmg::gamma_R_plus};
}  // namespace mmg_detail

// The parameters' values in the section, in MmgParameter order.
inline std::array<double, kMmgParameterCount> mmg_parameter_values(const Mmg& p) {
  std::array<double, kMmgParameterCount> out{};
  for (size_t i = 0; i < mmg_detail::kHullFields.size(); ++i)
    out[i] = p.hull.*mmg_detail::kHullFields[i];
  for (size_t i = 0; i < mmg_detail::kOtherFields.size(); ++i)
    out[kMmgt_P + i] = p.*mmg_detail::kOtherFields[i];
  out[kMmgf_alpha] = fujii_normal_coefficient(p.aspect_ratio);
  return out;
}

// Index of `name` (without the `mmg.` prefix) in MmgParameter order, or -1.
inline int mmg_parameter_index(const std::string& name) {
  for (int i = 0; i < kMmgParameterCount; ++i)
    if (name == kMmgParameterNames[i]) return i;
  return -1;
}

// The range a vehicle file admits for parameter i (vehicle.cpp's reader): t_P, w_P0, t_R in
// [0, 1); epsilon, gamma_R > 0; a_H, kappa >= 0; f_alpha in (0, 6.13) (Fujii's limit); the rest
// any finite value. Returns "" inside it, else the range as text.
inline std::string mmg_parameter_range_violation(int i, double value) {
  if (!std::isfinite(value)) return "a finite number";
  if (i == kMmgt_P || i == kMmgw_P0 || i == kMmgt_R)
    return value >= 0.0 && value < 1.0 ? "" : "[0, 1)";
  if (i == kMmgepsilon || i == kMmggamma_R_minus || i == kMmggamma_R_plus)
    return value > 0.0 ? "" : "> 0";
  if (i == kMmga_H || i == kMmgkappa) return value >= 0.0 ? "" : ">= 0";
  if (i == kMmgf_alpha) return value > 0.0 && value < 6.13 ? "" : "(0, 6.13), Fujii's limit";
  return "";
}

// Sets parameter i; false (nothing changed) outside the range above. f_alpha becomes the aspect
// ratio 2.25 f / (6.13 - f) (Fujii inverted).
inline bool set_mmg_parameter(Mmg& p, int i, double value) {
  if (i < 0 || i >= kMmgParameterCount || !mmg_parameter_range_violation(i, value).empty())
    return false;
  if (i == kMmgf_alpha) {
    p.aspect_ratio = 2.25 * value / (6.13 - value);
  } else if (i < kMmgt_P) {
    p.hull.*mmg_detail::kHullFields[static_cast<size_t>(i)] = value;
  } else {
    p.*mmg_detail::kOtherFields[static_cast<size_t>(i - kMmgt_P)] = value;
  }
  return true;
}

namespace mmg_detail {

// The parameters as T: from theta where given, else from the section.
template <typename T>
std::array<T, kMmgParameterCount> parameters(const Mmg& p, const T* theta) {
  std::array<T, kMmgParameterCount> out;
  if (theta) {
    for (int i = 0; i < kMmgParameterCount; ++i) out[i] = theta[i];
  } else {
    const std::array<double, kMmgParameterCount> v = mmg_parameter_values(p);
    for (int i = 0; i < kMmgParameterCount; ++i) out[i] = T(v[i]);
  }
  return out;
}

template <typename T>
using MmgTheta = std::array<T, kMmgParameterCount>;

// The kinematics every part reads: U, the drift angle beta = atan(-v_m / u) (eq. 2) and the
// non-dimensional yaw rate r' = r L / U.
template <typename T>
struct MmgMotion {
  T u, v, r, U, U_reg, beta, r_prime;
};

template <typename T>
MmgMotion<T> motion(const Mmg& p, const Vector6<T>& nu_r) {
  MmgMotion<T> m{nu_r[0], nu_r[1], nu_r[5], T(0.0), T(0.0), T(0.0), T(0.0)};
  m.U = safe_sqrt(m.u * m.u + m.v * m.v);
  m.U_reg = value_of(m.U) > 1e-3 ? m.U : T(1e-3);
  m.beta = safe_atan2(-m.v, m.u);
  m.r_prime = m.r * T(p.L) / m.U_reg;
  return m;
}

// Hull forces (eq. 5-8): X'_H = -R'_0 + X'_vv v'^2 + X'_vr v' r' + X'_rr r'^2 + X'_vvvv v'^4,
// Y'_H and N'_H the cubic polynomials in v' = v_m / U, r' = r L / U, scaled by 1/2 rho L d U^2
// (N: 1/2 rho L^2 d U^2). Written as U^2 v'^a r'^b = v^a (r L)^b U^(2-a-b): no division by U for
// the quadratic terms, U >= 1 mm/s for the cubic ones.
template <typename T>
Vector6<T> hull_force(const Mmg& p, double rho, const MmgMotion<T>& m, const MmgTheta<T>& c) {
  const T v = m.v, w = m.r * T(p.L), U2 = m.u * m.u + m.v * m.v, U = m.U, Ui = T(1.0) / m.U_reg;
  const T q = T(0.5 * rho * p.L * p.d);
  Vector6<T> f = Vector6<T>::Zero();
  f[0] = q * (-c[kMmgR_0] * U2 + c[kMmgX_vv] * v * v + c[kMmgX_vr] * v * w + c[kMmgX_rr] * w * w +
              c[kMmgX_vvvv] * v * v * v * v * Ui * Ui);
  const T v3 = v * v * v, v2w = v * v * w, vw2 = v * w * w, w3 = w * w * w;
  f[1] =
      q * (c[kMmgY_v] * v * U + c[kMmgY_r] * w * U +
           (c[kMmgY_vvv] * v3 + c[kMmgY_vvr] * v2w + c[kMmgY_vrr] * vw2 + c[kMmgY_rrr] * w3) * Ui);
  f[5] = q * T(p.L) *
         (c[kMmgN_v] * v * U + c[kMmgN_r] * w * U +
          (c[kMmgN_vvv] * v3 + c[kMmgN_vvr] * v2w + c[kMmgN_vrr] * vw2 + c[kMmgN_rrr] * w3) * Ui);
  return f;
}

// Propeller thrust T = rho n^2 D_P^4 K_T(J_P) (eq. 10-11) with J_P = u (1 - w_P) / (n D_P): the
// paper's quadratic K_T = k_0 + k_1 J + k_2 J^2 (eq. 12) multiplied out, n^2 K_T = k_0 n|n| +
// k_1 |n| u_P / D_P + k_2 u_P^2 / D_P^2 (no division by n), or the open-water table through the
// kt_table propeller of propeller.hpp.
template <typename T>
T thrust(const Mmg& p, double rho, const T& n, const T& u_P) {
  if (p.k.empty()) return propeller_thrust_torque<T>(p.open_water, rho, n, u_P).first;
  const double D = p.D_P;
  const T n_abs = safe_abs(n);
  return T(rho * std::pow(D, 4)) *
         (T(p.k[0]) * n * n_abs + T(p.k[1] / D) * n_abs * u_P + T(p.k[2] / (D * D)) * u_P * u_P);
}

// The rudder's inflow (eq. 21-24): u_R = epsilon u_P sqrt(eta {1 + kappa (sqrt(1 + 8 K_T /
// (pi J^2)) - 1)}^2 + (1 - eta)) with eta = D_P / H_R, written with u_P sqrt(1 + 8 K_T / (pi J^2))
// = sqrt(u_P^2 + 8 T / (rho pi D_P^2)) (momentum theory, as the slipstream of surface_forces.hpp),
// finite at n = 0; v_R = U gamma_R beta_R, beta_R = beta - l'_R r', gamma_R by the sign of beta_R.
template <typename T>
Vector6<T> rudder_force(const Mmg& p, double rho, const MmgMotion<T>& m, const MmgTheta<T>& c,
                        const T& u_P, const T& thrust_N, const T& delta) {
  using std::cos;
  using std::sin;
  const double D = p.D_P, eta = D / p.H_R;
  const T T_plus = value_of(thrust_N) > 0.0 ? thrust_N : T(0.0);
  const T V_far = safe_sqrt(u_P * u_P + T(8.0 / (rho * M_PI * D * D)) * T_plus);
  const T loaded = u_P + c[kMmgkappa] * (V_far - u_P);
  const T u_R = c[kMmgepsilon] * safe_sqrt(T(eta) * loaded * loaded + T(1.0 - eta) * u_P * u_P);
  const T beta_R = m.beta - c[kMmgl_R_prime] * m.r_prime;
  const T gamma_R = value_of(beta_R) > 0.0 ? c[kMmggamma_R_plus] : c[kMmggamma_R_minus];
  const T v_R = m.U * gamma_R * beta_R;
  const T alpha_R = delta - safe_atan2(v_R, u_R);
  // F_N = 1/2 rho A_R U_R^2 f_alpha sin(alpha_R) (eq. 18), f_alpha by Fujii's formula.
  const T F_N = T(0.5 * rho * p.A_R) * c[kMmgf_alpha] * (u_R * u_R + v_R * v_R) * sin(alpha_R);
  // X_R = -(1 - t_R) F_N sin(delta), Y_R = -(1 + a_H) F_N cos(delta),
  // N_R = -(x_R + a_H x_H) F_N cos(delta) (eq. 17).
  Vector6<T> f = Vector6<T>::Zero();
  f[0] = -(T(1.0) - c[kMmgt_R]) * F_N * sin(delta);
  f[1] = -(T(1.0) + c[kMmga_H]) * F_N * cos(delta);
  f[5] = -(T(p.x_R) + c[kMmga_H] * c[kMmgx_H_prime] * T(p.L)) * F_N * cos(delta);
  return f;
}

}  // namespace mmg_detail

// The MMG forces at the water-relative body velocity nu_r (about CO = midship), rudder angle
// delta [rad] and shaft speed n [rev/s]; the MmgParameter values from theta (kMmgParameterCount of
// them, T-valued for identification) or, theta null, from the section.
template <typename T>
MmgForces<T> mmg_forces(const Mmg& p, double rho, const Vector6<T>& nu_r, const T& delta,
                        const T& n, const T* theta = nullptr) {
  using std::exp;
  const mmg_detail::MmgMotion<T> m = mmg_detail::motion(p, nu_r);
  const mmg_detail::MmgTheta<T> c = mmg_detail::parameters(p, theta);
  MmgForces<T> f;
  f.hull = mmg_detail::hull_force(p, rho, m, c);
  // Wake at the propeller in manoeuvring, w_P = w_P0 exp(-4 beta_P^2), beta_P = beta - x'_P r'
  // (eq. 16); X_P = (1 - t_P) T (eq. 9).
  const T beta_P = m.beta - T(p.x_P / p.L) * m.r_prime;
  const T u_P = (T(1.0) - c[kMmgw_P0] * exp(T(-4.0) * beta_P * beta_P)) * m.u;
  const T thrust_N = mmg_detail::thrust(p, rho, n, u_P);
  f.propeller[0] = (T(1.0) - c[kMmgt_P]) * thrust_N;
  f.rudder = mmg_detail::rudder_force(p, rho, m, c, u_P, thrust_N, delta);
  // The paper's added-mass terms of eq. (4), moved to the right-hand side.
  const double q_m = 0.5 * rho * p.L * p.L * p.d;
  f.added_mass[0] = T(p.m_y * q_m) * m.v * m.r;
  f.added_mass[1] = -T(p.m_x * q_m) * m.u * m.r;
  return f;
}

}  // namespace keelson::modeling
