// Control allocation: the redistributed pseudo-inverse, the QP allocator on the project's
// DualActiveSetQp, and the exact inverse of the propeller thrust equation (allocation.hpp).
#include "keelson/synthesis/allocation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "keelson/common/error.hpp"
#include "keelson/modeling/propeller.hpp"

namespace keelson::synthesis {

namespace {

// positive_thrust_roots, bilinear_shaft_speed: the one source of the thrust inversion, which
// export/ also embeds in generated allocation code.
#include "thrust_kernel.inc"

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

[[noreturn]] void refuse(const std::string& what) {
  throw InputError("allocation: " + what);
}

std::string str(double v) {
  std::ostringstream out;
  out.precision(6);
  out << v;
  return out.str();
}

std::string entry(const char* field, Index i, double v) {
  return std::string(field) + "[" + std::to_string(i) + "] = " + str(v);
}

void check_size(const char* field, const VectorXd& v, Index n, const char* what) {
  if (v.size() != n)
    refuse(std::string(field) + " has " + std::to_string(v.size()) + " entries, expected " +
           std::to_string(n) + " (" + what + ")");
}

void check_finite(const char* field, const VectorXd& v) {
  for (Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) refuse(entry(field, i, v[i]) + " is not finite");
}

// Weights and rate limits: > 0; an infinite rate limit means none.
void check_positive(const char* field, const VectorXd& v, bool allow_infinite) {
  for (Index i = 0; i < v.size(); ++i)
    if (!(v[i] > 0.0) || (!allow_infinite && std::isinf(v[i])))
      refuse(entry(field, i, v[i]) + " must be > 0" + (allow_infinite ? "" : " and finite"));
}

void check_optional(const char* field, const VectorXd& v, Index n, const char* what) {
  if (v.size() != 0) check_size(field, v, n, what);
}

void validate(const AllocationSpec& s) {
  const Index n_tau = s.B.rows(), n_u = s.B.cols();
  if (n_tau == 0 || n_u == 0)
    refuse("B is empty: give one row per tau component, one column per actuator");
  for (Index j = 0; j < n_u; ++j)
    for (Index i = 0; i < n_tau; ++i)
      if (!std::isfinite(s.B(i, j)))
        refuse("B(" + std::to_string(i) + ", " + std::to_string(j) + ") = " + str(s.B(i, j)) +
               " is not finite");
  check_size("u_min", s.u_min, n_u, "one per column of B");
  check_size("u_max", s.u_max, n_u, "one per column of B");
  check_finite("u_min", s.u_min);
  check_finite("u_max", s.u_max);
  for (Index i = 0; i < n_u; ++i)
    if (s.u_min[i] > s.u_max[i])
      refuse(entry("u_min", i, s.u_min[i]) + " > " + entry("u_max", i, s.u_max[i]));
  check_optional("actuator_weight", s.actuator_weight, n_u, "one per column of B");
  check_positive("actuator_weight", s.actuator_weight, false);
  check_optional("tau_weight", s.tau_weight, n_tau, "one per row of B");
  check_positive("tau_weight", s.tau_weight, false);
  check_optional("rate_limit", s.rate_limit, n_u, "one per column of B");
  check_positive("rate_limit", s.rate_limit, true);
  if (s.rate_limit.size() != 0 && !(std::isfinite(s.Ts) && s.Ts > 0.0))
    refuse("Ts = " + str(s.Ts) + " must be > 0 and finite with rate_limit");
  check_optional("u_pref", s.u_pref, n_u, "one per column of B");
  check_finite("u_pref", s.u_pref);
  if (!(std::isfinite(s.preference_weight) && s.preference_weight >= 0.0))
    refuse("preference_weight = " + str(s.preference_weight) + " must be >= 0 and finite");
  if (!(std::isfinite(s.attain_tolerance) && s.attain_tolerance >= 0.0))
    refuse("attain_tolerance = " + str(s.attain_tolerance) + " must be >= 0 and finite");
}

VectorXd or_constant(const VectorXd& v, Index n, double value) {
  return v.size() != 0 ? v : VectorXd::Constant(n, value);
}

// The demand, and u_prev clamped into the limits (a previous QP command may sit outside them by
// the solver's feasibility tolerance); farther outside is refused.
VectorXd checked_call(const AllocationSpec& s, const VectorXd& tau, const VectorXd& u_prev) {
  check_size("tau", tau, s.B.rows(), "one per row of B");
  check_finite("tau", tau);
  if (u_prev.size() == 0) {
    if (s.rate_limit.size() != 0) refuse("u_prev is needed with rate_limit (the previous command)");
    return u_prev;
  }
  check_size("u_prev", u_prev, s.B.cols(), "one per column of B");
  check_finite("u_prev", u_prev);
  for (Index i = 0; i < u_prev.size(); ++i) {
    const double slack = 1e-9 * (1.0 + s.u_max[i] - s.u_min[i]);
    if (u_prev[i] < s.u_min[i] - slack || u_prev[i] > s.u_max[i] + slack)
      refuse(entry("u_prev", i, u_prev[i]) + " is outside [u_min, u_max] = [" + str(s.u_min[i]) +
             ", " + str(s.u_max[i]) + "]");
  }
  return u_prev.cwiseMax(s.u_min).cwiseMin(s.u_max);
}

// The limits of this step: [u_min, u_max] intersected with u_prev -+ rate_limit Ts.
struct Box {
  VectorXd lo, hi;
  std::vector<bool> rate_lo, rate_hi;  // the bound is the rate window's
};

Box effective_box(const AllocationSpec& s, const VectorXd& u_prev) {
  const Index n = s.B.cols();
  Box box{s.u_min, s.u_max, std::vector<bool>(n, false), std::vector<bool>(n, false)};
  if (s.rate_limit.size() == 0) return box;
  for (Index i = 0; i < n; ++i) {
    const double step = s.rate_limit[i] * s.Ts;  // inf for an actuator without a rate limit
    if (u_prev[i] - step > box.lo[i]) box.lo[i] = u_prev[i] - step, box.rate_lo[i] = true;
    if (u_prev[i] + step < box.hi[i]) box.hi[i] = u_prev[i] + step, box.rate_hi[i] = true;
  }
  return box;
}

std::string actuator_list(const std::vector<bool>& flags) {
  std::string out;
  for (size_t i = 0; i < flags.size(); ++i)
    if (flags[i]) out += (out.empty() ? "" : ", ") + std::to_string(i);
  return out;
}

std::string describe(const AllocationResult& r, double weighted_residual, double scale) {
  const std::string at_limit = actuator_list(r.saturated);
  const std::string by_rate = actuator_list(r.rate_limited);
  std::string limits = at_limit.empty() ? "" : "; at a limit: actuators " + at_limit;
  if (!by_rate.empty()) limits += " (by the rate limit: " + by_rate + ")";
  if (r.status == AllocationStatus::Attained) return "attained" + limits;
  const std::string size =
      "|Q^(1/2) (tau - B u)| = " + str(weighted_residual) + " against " + str(scale) + limits;
  if (r.status == AllocationStatus::MaxIterations)
    return "the QP stopped at its iteration limit (" + std::to_string(r.iterations) +
           "): u is clamped into the limits but not optimal; " + size;
  return "tau is not attainable within the actuator limits: " + size;
}

// Everything but u and the iteration count: achieved tau, residual, saturation flags, status.
AllocationResult finish(const AllocationSpec& s, const VectorXd& tau, VectorXd u, const Box& box,
                        int iterations, bool stopped) {
  AllocationResult r;
  r.u = std::move(u);
  r.tau = s.B * r.u;
  r.residual = tau - r.tau;
  r.iterations = iterations;
  const Index n = s.B.cols();
  r.saturated.assign(n, false);
  r.rate_limited.assign(n, false);
  for (Index i = 0; i < n; ++i) {
    const double tol_lo = 1e-9 * (1.0 + std::abs(box.lo[i]));
    const double tol_hi = 1e-9 * (1.0 + std::abs(box.hi[i]));
    const bool lo = r.u[i] <= box.lo[i] + tol_lo, hi = r.u[i] >= box.hi[i] - tol_hi;
    r.saturated[i] = lo || hi;
    r.rate_limited[i] = (lo && box.rate_lo[i]) || (hi && box.rate_hi[i]);
  }
  const VectorXd sqrt_q = or_constant(s.tau_weight, s.B.rows(), 1.0).cwiseSqrt();
  const double weighted_residual = sqrt_q.cwiseProduct(r.residual).norm();
  const double scale =
      sqrt_q.cwiseProduct(tau).norm() + (sqrt_q.asDiagonal() * s.B).norm() * r.u.norm();
  r.status = stopped                                           ? AllocationStatus::MaxIterations
             : weighted_residual <= s.attain_tolerance * scale ? AllocationStatus::Attained
                                                               : AllocationStatus::Unattainable;
  r.message = describe(r, weighted_residual, scale);
  return r;
}

// One generalised-inverse solve on the free actuators `cols`: the minimum-norm solution of
// min |Q^(1/2) (B_f u_f - tau_rem)| in the metric W (header), via the rank-revealing complete
// orthogonal decomposition so that a rank-deficient B_f (too few free actuators) is handled.
void solve_free(const MatrixXd& B, const VectorXd& sqrt_q, const VectorXd& w, const VectorXd& pref,
                const std::vector<Index>& cols, const VectorXd& tau_rem, VectorXd* u) {
  const Index k = static_cast<Index>(cols.size());
  MatrixXd M(B.rows(), k);
  VectorXd rhs = tau_rem;
  for (Index j = 0; j < k; ++j) {
    const Index c = cols[static_cast<size_t>(j)];
    M.col(j) = sqrt_q.cwiseProduct(B.col(c)) / std::sqrt(w[c]);
    rhs -= B.col(c) * pref[c];
  }
  const VectorXd v = M.completeOrthogonalDecomposition().solve(sqrt_q.cwiseProduct(rhs));
  for (Index j = 0; j < k; ++j) {
    const Index c = cols[static_cast<size_t>(j)];
    (*u)[c] = pref[c] + v[j] / std::sqrt(w[c]);
  }
}

// Each iteration of the QP adds a row; a box has at most n active rows, so this bound is never
// reached unless rounding makes the active set cycle.
int max_iterations(Index n) {
  return 10 * static_cast<int>(2 * n) + 10;
}

// ---- thrust_inverse ----

void validate_propeller(const modeling::Propeller& p, double rho) {
  const std::string who = "thrust_inverse: propeller '" + p.name + "': ";
  if (p.model == modeling::Propeller::Model::kBilinear) {
    if (!(std::isfinite(p.T_nn) && p.T_nn > 0.0))
      refuse(who + "T_nn = " + str(p.T_nn) + " must be > 0 and finite (thrust grows with n|n|)");
    if (p.T_nn_astern && !(std::isfinite(*p.T_nn_astern) && *p.T_nn_astern > 0.0))
      refuse(who + "T_nn_astern = " + str(*p.T_nn_astern) + " must be > 0 and finite");
    if (!std::isfinite(p.T_nVa)) refuse(who + "T_nVa = " + str(p.T_nVa) + " is not finite");
    return;
  }
  if (!(std::isfinite(rho) && rho > 0.0)) refuse(who + "rho = " + str(rho) + " must be > 0");
  if (!(std::isfinite(p.diameter) && p.diameter > 0.0))
    refuse(who + "diameter = " + str(p.diameter) + " must be > 0");
  if (p.J.size() < 2 || p.J.size() != p.KT.size())
    refuse(who + "J and KT need the same number of entries, at least 2");
  for (size_t k = 0; k < p.J.size(); ++k) {
    if (!std::isfinite(p.J[k]) || !std::isfinite(p.KT[k]))
      refuse(who + "J[" + std::to_string(k) + "] or KT[" + std::to_string(k) + "] is not finite");
    if (k > 0 && !(p.J[k] > p.J[k - 1])) refuse(who + "J must increase strictly");
  }
}

// The K_T segment at advance ratio J as K_T = alpha + slope J, clamped at the table's ends like
// model_detail::interpolate.
std::pair<double, double> kt_segment(const modeling::Propeller& p, double J) {
  if (J <= p.J.front()) return {p.KT.front(), 0.0};
  if (J >= p.J.back()) return {p.KT.back(), 0.0};
  size_t k = 1;
  while (p.J[k] < J) ++k;
  const double slope = (p.KT[k] - p.KT[k - 1]) / (p.J[k] - p.J[k - 1]);
  return {p.KT[k - 1] - slope * p.J[k - 1], slope};
}

// Smallest m = |n| > 0 with rho D^4 K_T(V_a / (m D)) m^2 = thrust_abs, or -1. Between the speeds
// m_k = V_a / (J_k D) at which J crosses a table entry, K_T is linear in J = V_a / (m D), so the
// thrust is (alpha m^2 + slope V_a m / D) rho D^4: a quadratic per interval, scanned upwards.
double kt_table_speed(const modeling::Propeller& p, double rho, double thrust_abs, double V_a) {
  const double D = p.diameter, t = thrust_abs / (rho * std::pow(D, 4));
  std::vector<double> edges{0.0};
  for (const double J : p.J)
    if (J * V_a > 0.0) edges.push_back(V_a / (J * D));
  std::sort(edges.begin(), edges.end());
  edges.push_back(std::numeric_limits<double>::infinity());
  for (size_t k = 0; k + 1 < edges.size(); ++k) {
    const double lo = edges[k], hi = edges[k + 1];
    const double probe = lo == 0.0 ? (std::isinf(hi) ? 1.0 : 0.5 * hi)
                                   : (std::isinf(hi) ? 2.0 * lo : 0.5 * (lo + hi));
    const auto [alpha, slope] = kt_segment(p, V_a / (probe * D));
    double roots[2];
    const int count = positive_thrust_roots(alpha, slope * V_a / D, t, roots);
    for (int i = 0; i < count; ++i)
      if (roots[i] >= lo * (1.0 - 1e-12) && roots[i] <= hi * (1.0 + 1e-12)) return roots[i];
  }
  return -1.0;
}

// thrust_inverse of a K_T-table propeller into r (n, saturated, message).
void kt_table_inverse(const modeling::Propeller& p, double rho, double thrust, double V_a,
                      double n_min, double n_max, ThrustInverse& r) {
  const double m = thrust == 0.0 ? 0.0 : kt_table_speed(p, rho, std::abs(thrust), V_a);
  const double direction = thrust > 0.0 ? n_max : n_min;  // the limit on T's side
  if (m < 0.0) {
    r.n = std::isfinite(direction) ? direction : 0.0;
    r.saturated = true;
    r.message = "thrust " + str(thrust) + " N is not reached at any shaft speed (K_T <= 0 where " +
                "the propeller would run at V_a = " + str(V_a) + " m/s)";
    return;
  }
  const double n = std::copysign(m, thrust);
  r.n = std::clamp(n, n_min, n_max);
  r.saturated = r.n != n;
  if (r.saturated)
    r.message = "thrust " + str(thrust) + " N needs n = " + str(n) +
                ", outside [n_min, n_max] = [" + str(n_min) + ", " + str(n_max) + "]";
}

}  // namespace

const char* to_string(AllocationStatus status) {
  switch (status) {
    case AllocationStatus::Attained:
      return "attained";
    case AllocationStatus::Unattainable:
      return "unattainable";
    case AllocationStatus::MaxIterations:
      return "max-iterations";
  }
  return "unknown";
}

AllocationResult allocate_pseudo_inverse(const AllocationSpec& spec, const VectorXd& tau,
                                         const VectorXd& u_prev) {
  validate(spec);
  const Box box = effective_box(spec, checked_call(spec, tau, u_prev));
  const Index n = spec.B.cols();
  const VectorXd sqrt_q = or_constant(spec.tau_weight, spec.B.rows(), 1.0).cwiseSqrt();
  const VectorXd w = or_constant(spec.actuator_weight, n, 1.0);
  const VectorXd pref = or_constant(spec.u_pref, n, 0.0);
  VectorXd u = VectorXd::Zero(n);
  std::vector<bool> fixed(static_cast<size_t>(n), false);
  int iterations = 0;
  for (;;) {
    std::vector<Index> cols;
    VectorXd tau_rem = tau;
    for (Index i = 0; i < n; ++i) {
      if (fixed[static_cast<size_t>(i)])
        tau_rem -= spec.B.col(i) * u[i];
      else
        cols.push_back(i);
    }
    if (cols.empty()) break;
    solve_free(spec.B, sqrt_q, w, pref, cols, tau_rem, &u);
    ++iterations;
    // Clip every actuator past a limit and take it out of the next solve (redistribution).
    bool clipped = false;
    for (const Index i : cols) {
      if (u[i] < box.lo[i] || u[i] > box.hi[i]) {
        u[i] = std::clamp(u[i], box.lo[i], box.hi[i]);
        fixed[static_cast<size_t>(i)] = clipped = true;
      }
    }
    if (!clipped) break;
  }
  return finish(spec, tau, std::move(u), box, iterations, false);
}

QpAllocator::QpAllocator(AllocationSpec spec) : spec_(std::move(spec)) {
  validate(spec_);
  const Index n_tau = spec_.B.rows(), n = spec_.B.cols();
  spec_.actuator_weight = or_constant(spec_.actuator_weight, n, 1.0);
  spec_.tau_weight = or_constant(spec_.tau_weight, n_tau, 1.0);
  spec_.u_pref = or_constant(spec_.u_pref, n, 0.0);
  // 1/2 u' H u + g' u is the cost halved: H = B' Q B + eps W, g = -(B' Q tau + eps W u_pref).
  BtQ_ = spec_.B.transpose() * spec_.tau_weight.asDiagonal();
  MatrixXd H = BtQ_ * spec_.B;
  const double scale = H.trace() / spec_.actuator_weight.sum();
  if (!(scale > 0.0)) refuse("B is zero: no actuator has an effect on tau");
  eps_W_ = spec_.preference_weight * scale * spec_.actuator_weight;
  H.diagonal() += eps_W_;
  const int n_int = static_cast<int>(n);
  if (!qp_.setup(n_int, 2 * n_int, H.data()))
    refuse(
        "B' Q B + eps W is singular: the columns of B are dependent; give preference_weight > 0");
  A_.assign(static_cast<size_t>(2 * n * n), 0.0);
  for (Index i = 0; i < n; ++i) {
    A_[static_cast<size_t>(2 * i * n + i)] = 1.0;         // u_i >= lo_i
    A_[static_cast<size_t>((2 * i + 1) * n + i)] = -1.0;  // -u_i >= -hi_i
  }
  g_.resize(n);
  b_.resize(2 * n);
  z_.resize(n);
}

QpAllocator::Constants QpAllocator::constants() const {
  const Index n = spec_.B.cols();
  return {BtQ_, Eigen::Map<const MatrixXd>(qp_.inverse_factor().data(), n, n),
          eps_W_.cwiseProduct(spec_.u_pref), max_iterations(n)};
}

AllocationResult QpAllocator::allocate(const VectorXd& tau, const VectorXd& u_prev) {
  const Box box = effective_box(spec_, checked_call(spec_, tau, u_prev));
  const Index n = spec_.B.cols();
  g_ = -(BtQ_ * tau + eps_W_.cwiseProduct(spec_.u_pref));
  for (Index i = 0; i < n; ++i) {
    b_[2 * i] = box.lo[i];
    b_[2 * i + 1] = -box.hi[i];
  }
  const QpStatus status = qp_.solve(g_.data(), A_.data(), b_.data(), hint_.data(),
                                    static_cast<int>(hint_.size()), max_iterations(n), z_.data());
  if (status == QpStatus::Infeasible)  // lo <= hi was established above: an internal fault
    throw NumericalError("allocation: the QP found the actuator box infeasible (lo <= hi holds)");
  hint_.assign(qp_.active_set(), qp_.active_set() + qp_.num_active());
  return finish(spec_, tau, z_.cwiseMax(box.lo).cwiseMin(box.hi), box, qp_.iterations(),
                status == QpStatus::MaxIterations);
}

ThrustInverse thrust_inverse(const modeling::Propeller& propeller, double rho, double thrust,
                             double V_a, double n_min, double n_max) {
  validate_propeller(propeller, rho);
  if (!std::isfinite(thrust)) refuse("thrust_inverse: thrust = " + str(thrust) + " is not finite");
  if (!std::isfinite(V_a)) refuse("thrust_inverse: V_a = " + str(V_a) + " is not finite");
  if (std::isnan(n_min) || std::isnan(n_max) || n_min > n_max)
    refuse("thrust_inverse: n_min = " + str(n_min) + " must be <= n_max = " + str(n_max));
  ThrustInverse r;
  if (propeller.model == modeling::Propeller::Model::kBilinear) {
    r.n = bilinear_shaft_speed(propeller.T_nn, propeller.T_nn_astern.value_or(0.0),
                               propeller.T_nVa * V_a, thrust, n_min, n_max, r.saturated);
    if (r.saturated) {
      bool unbounded = false;
      const double inf = std::numeric_limits<double>::infinity();
      const double n = bilinear_shaft_speed(propeller.T_nn, propeller.T_nn_astern.value_or(0.0),
                                            propeller.T_nVa * V_a, thrust, -inf, inf, unbounded);
      r.message = "thrust " + str(thrust) + " N needs n = " + str(n) +
                  ", outside [n_min, n_max] = [" + str(n_min) + ", " + str(n_max) + "]";
    }
  } else {
    kt_table_inverse(propeller, rho, thrust, V_a, n_min, n_max, r);
  }
  // The forward direction is the vehicle model's own equation, evaluated once here.
  r.thrust = modeling::propeller_thrust_torque<double>(propeller, rho, r.n, V_a).first;
  if (r.saturated) r.message += "; n = " + str(r.n) + " gives " + str(r.thrust) + " N";
  return r;
}

}  // namespace keelson::synthesis
