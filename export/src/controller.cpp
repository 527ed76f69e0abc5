// The reference discrete controller and its preparation for export (controller.hpp).
#include "keelson/export/controller.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/synthesis/lqr.hpp"

namespace keelson::exporting {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

DiscretisationRecord discretise(lti::StateSpace& sys, const DiscretisationOptions& o,
                                double crossover_rad_s, const std::string& context) {
  DiscretisationRecord rec;
  if (sys.is_discrete()) {
    if (o.Ts > 0.0 && std::abs(o.Ts - sys.Ts) > 1e-12 * sys.Ts)
      throw InputError(context + ": the controller is discrete with Ts = " +
                       std::to_string(sys.Ts) + " s; " + o.ts_option + " " + std::to_string(o.Ts) +
                       " would need resampling (design at the target sample time instead)");
    rec.method = "none (discrete)";
    return rec;
  }
  rec.was_continuous = true;
  if (!(o.Ts > 0.0))
    throw InputError(context +
                     ": the controller is continuous (Ts = 0); give the sample time "
                     "(" +
                     o.ts_option + ") to discretise it");
  if (o.method == lti::Discretization::Foh)
    throw InputError(context + ": export discretises by tustin or zoh only");
  double prewarp = 0.0;
  if (o.method == lti::Discretization::Tustin)
    prewarp = o.prewarp_rad_s >= 0.0 ? o.prewarp_rad_s : std::max(crossover_rad_s, 0.0);
  sys = lti::c2d(sys, o.Ts, o.method, prewarp);
  rec.method = o.method == lti::Discretization::Zoh ? "zoh"
               : prewarp > 0.0                      ? "tustin prewarped"
                                                    : "tustin";
  rec.prewarp_rad_s = prewarp;
  return rec;
}

bool schur_stable(const MatrixXd& A) {
  if (A.rows() == 0) return true;
  return Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff() < 1.0;
}

// Hanus gain B D^-1 when D is square, well conditioned and A - B D^-1 C stable; empty otherwise.
MatrixXd hanus_gain(const lti::StateSpace& sys) {
  if (sys.D.rows() != sys.D.cols() || sys.D.size() == 0) return {};
  const Eigen::FullPivLU<MatrixXd> lu(sys.D);
  if (!lu.isInvertible() || lu.rcond() < 1e-10) return {};
  const MatrixXd L = sys.B * lu.inverse();
  if (!schur_stable(sys.A - L * sys.C)) return {};
  return L;
}

// Steady-state Kalman predictor gain of (A, C): A - L C stable. Unit process noise, measurement
// noise 1/100 of the mean square entry of C: a fast conditioning whatever the output scaling.
MatrixXd observer_gain(const lti::StateSpace& sys, const std::string& option,
                       const std::string& context) {
  const int n = sys.num_states(), p = sys.num_outputs();
  const double r = 1e-2 * sys.C.squaredNorm() / static_cast<double>(p * n);
  try {
    return synthesis::lqe(sys, MatrixXd::Identity(n, n), MatrixXd::Identity(n, n),
                          r * MatrixXd::Identity(p, p))
        .L;
  } catch (const NumericalError& e) {
    throw NumericalError(context + ": no stable observer anti-windup gain (" +
                         std::string(e.what()) + "); use " + option +
                         " none or give \"anti_windup_gain\"");
  }
}

void choose_anti_windup(DiscreteController& c, AntiWindup kind, const MatrixXd& given,
                        const std::string& option, const std::string& context) {
  const lti::StateSpace& s = c.sys;
  const int n = s.num_states(), m = s.num_outputs();
  if (n == 0) kind = AntiWindup::None;  // a static gain has no state to keep consistent
  if (kind == AntiWindup::Auto)
    kind = given.size() != 0      ? AntiWindup::Given
           : hanus_gain(s).size() ? AntiWindup::Hanus
                                  : AntiWindup::Observer;
  c.anti_windup_kind = kind;
  switch (kind) {
    case AntiWindup::None:
    case AntiWindup::Auto:
      c.anti_windup = MatrixXd::Zero(n, m);
      c.anti_windup_kind = AntiWindup::None;
      return;
    case AntiWindup::Hanus:
      c.anti_windup = hanus_gain(s);
      if (c.anti_windup.size() == 0)
        throw InputError(context +
                         ": Hanus anti-windup needs D square and invertible with "
                         "A - B D^-1 C stable; use " +
                         option + " observer");
      return;
    case AntiWindup::Observer:
      c.anti_windup = observer_gain(s, option, context);
      return;
    case AntiWindup::Given:
      if (given.rows() != n || given.cols() != m)
        throw InputError(context + ": anti_windup_gain must be " + std::to_string(n) + "x" +
                         std::to_string(m) + " (states x outputs), is " +
                         std::to_string(given.rows()) + "x" + std::to_string(given.cols()));
      c.anti_windup = given;
      return;
  }
}

}  // namespace

const char* to_string(AntiWindup a) {
  switch (a) {
    case AntiWindup::Auto:
      return "auto";
    case AntiWindup::Hanus:
      return "hanus";
    case AntiWindup::Observer:
      return "observer";
    case AntiWindup::Given:
      return "given";
    case AntiWindup::None:
      return "none";
  }
  return "unknown";
}

AntiWindup anti_windup_named(const std::string& name, const std::string& option) {
  for (auto a : {AntiWindup::Auto, AntiWindup::Hanus, AntiWindup::Observer, AntiWindup::None})
    if (name == to_string(a)) return a;
  throw InputError(option + " must be auto, hanus, observer or none, got '" + name + "'");
}

DiscretisationOptions discretisation_named(double Ts, const std::string& method,
                                           double prewarp_rad_s, const std::string& ts_option,
                                           const std::string& method_option) {
  if (Ts != 0.0 && !(Ts > 0.0 && std::isfinite(Ts)))  // 0: not given
    throw InputError(ts_option + " must be a positive, finite sample time in s, got " +
                     format_double(Ts));
  DiscretisationOptions d;
  d.Ts = Ts;
  d.prewarp_rad_s = prewarp_rad_s;
  d.ts_option = ts_option;
  if (method == "zoh")
    d.method = lti::Discretization::Zoh;
  else if (method != "tustin")
    throw InputError(method_option + " must be tustin or zoh, got '" + method + "'");
  return d;
}

DiscreteController prepare(const lti::StateSpace& controller, const VectorXd& u_min,
                           const VectorXd& u_max, AntiWindup anti_windup,
                           const MatrixXd& given_gain, const DiscretisationOptions& options,
                           double crossover_rad_s, const std::string& context) {
  controller.validate(context);
  DiscreteController c;
  c.sys = controller;
  assign_default_names(c.sys);
  c.discretisation = discretise(c.sys, options, crossover_rad_s, context);
  const int m = c.sys.num_outputs();
  const double inf = std::numeric_limits<double>::infinity();
  c.u_min = u_min.size() ? u_min : VectorXd::Constant(m, -inf);
  c.u_max = u_max.size() ? u_max : VectorXd::Constant(m, inf);
  if (c.u_min.size() != m || c.u_max.size() != m)
    throw InputError(context + ": u_min and u_max need one entry per controller output (" +
                     std::to_string(m) + ")");
  for (int i = 0; i < m; ++i)
    if (std::isnan(c.u_min[i]) || std::isnan(c.u_max[i]) || !(c.u_min[i] < c.u_max[i]))
      throw InputError(context + ": limits of output '" + c.sys.outputs[i] +
                       "' must satisfy u_min < u_max");
  choose_anti_windup(c, anti_windup, given_gain, options.anti_windup_option, context);
  // Hanus: B = L D by construction (L = B D^-1); a given L may be that gain too.
  const double residual = (c.sys.B - c.anti_windup * c.sys.D).norm();
  c.conditioned = c.anti_windup_kind == AntiWindup::Hanus ||
                  (c.anti_windup.size() > 0 && c.anti_windup.norm() > 0.0 &&
                   residual <= 1e-12 * c.sys.B.norm());
  return c;
}

StateSpaceController::StateSpaceController(DiscreteController c) : c_(std::move(c)) {
  reset();
}

void StateSpaceController::reset() {
  x_ = VectorXd::Zero(c_.sys.num_states());
  u_ = VectorXd::Zero(c_.sys.num_outputs()).cwiseMax(c_.u_min).cwiseMin(c_.u_max);
  status_ = 0;
}

VectorXd StateSpaceController::step(const VectorXd& e) {
  if (!e.allFinite()) {
    status_ = kStatusNonFiniteInput;
    return u_;
  }
  const VectorXd cx = c_.sys.C * x_, w = c_.sys.D * e, v = cx + w;
  if (!v.allFinite()) {
    status_ = kStatusNonFiniteOutput;
    return u_;
  }
  const VectorXd u = v.cwiseMax(c_.u_min).cwiseMin(c_.u_max);
  VectorXd next;
  if (c_.conditioned) {
    // w_r: what D e would have been for the applied u (see the top of controller.hpp).
    VectorXd w_r = w;
    for (Eigen::Index i = 0; i < u.size(); ++i)
      if (u[i] != v[i]) w_r[i] = u[i] - cx[i];
    next = c_.sys.A * x_ + c_.anti_windup * w_r;
  } else {
    next = c_.sys.A * x_ + c_.sys.B * e + c_.anti_windup * (u - v);
  }
  if (!next.allFinite()) {
    status_ = kStatusNonFiniteOutput;
    return u_;
  }
  u_ = u;
  status_ = (u.array() != v.array()).any() ? kStatusSaturated : 0u;
  x_ = next;
  return u_;
}

}  // namespace keelson::exporting
