// The allocation header of loops on generalised FORCES (export.hpp, export_allocation): the
// demand tau* + the loops' force commands to the vehicle's absolute actuator commands, as
// studies::ForceAllocation::allocate does it. The QP is the library's QpAllocator run by the
// library's kernel (synthesis/qp_kernel.inc, embedded verbatim) on the QpAllocator's own
// constants (QpAllocator::constants: B' Q, the factor J0 of its Hessian, the preference term);
// the thrust inversion is the library's (synthesis/src/thrust_kernel.inc, embedded verbatim);
// only the command clamp (each force command to its loop's limits, so that no demand overflows),
// the box, the gradient and the attainment test around them are written here, data-driven.
// method pseudo_inverse: the redistribution loop of allocate_pseudo_inverse written out (it has
// no kernel of its own to embed) on the pseudo-inverses of every set of free actuators, computed
// here as the library's solves compute them; the test pins the two to 1e-9.
#include <cmath>
#include <sstream>

#include "codegen.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/export/export.hpp"
#include "keelson/modeling/propeller.hpp"
#include "keelson/synthesis/allocation.hpp"

namespace keelson::exporting::detail {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

bool same(double a, double b) {
  return same_to_rounding(a, b);
}

bool same(const VectorXd& a, const VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Index i = 0; i < a.size(); ++i)
    if (!same(a[i], b[i])) return false;
  return true;
}

bool same(const std::optional<ThrustLaw>& a, const std::optional<ThrustLaw>& b) {
  if (!a || !b) return !a && !b;
  return a->kt_table == b->kt_table && same(a->T_nn, b->T_nn) &&
         same(a->T_nn_astern, b->T_nn_astern) && same(a->T_nVa, b->T_nVa) &&
         same(a->advance_speed, b->advance_speed);
}

// Whether two files carry one allocation (the loops of one study): every number to 1e-9.
bool same(const Allocation& a, const Allocation& b) {
  const ForceAllocation &f = *a.force, &g = *b.force;
  if (f.qp != g.qp || !same(f.sample_time, g.sample_time) || f.forces != g.forces ||
      f.components != g.components || !same(f.priorities, g.priorities) ||
      !same(f.weights, g.weights) || !same(f.rate_limits, g.rate_limits) ||
      a.actuators.size() != b.actuators.size() || f.B.rows() != g.B.rows() ||
      f.B.cols() != g.B.cols())
    return false;
  for (size_t i = 0; i < a.actuators.size(); ++i) {
    const TrimmedSignal &s = a.actuators[i], &t = b.actuators[i];
    if (s.name != t.name || s.unit != t.unit || !same(s.trim, t.trim) || !same(s.min, t.min) ||
        !same(s.max, t.max) || !same(f.thrust[i], g.thrust[i]))
      return false;
  }
  for (Index r = 0; r < f.B.rows(); ++r)
    if (!same(VectorXd(f.B.row(r).transpose()), VectorXd(g.B.row(r).transpose()))) return false;
  return true;
}

modeling::Propeller propeller(const ThrustLaw& law) {
  modeling::Propeller p;
  p.model = modeling::Propeller::Model::kBilinear;
  p.T_nn = law.T_nn;
  if (law.T_nn_astern > 0.0) p.T_nn_astern = law.T_nn_astern;
  p.T_nVa = law.T_nVa;
  return p;
}

// The model's thrust T(n) at the trim's advance speed (a bilinear law: rho does not enter).
double thrust(const ThrustLaw& law, double n) {
  return modeling::propeller_thrust_torque<double>(propeller(law), 0.0, n, law.advance_speed).first;
}

// What the header is built from: the allocation in allocated units (thrust for a propeller), as
// studies::ForceAllocation builds it, and the QP's constants.
struct Plan {
  const Allocation* a = nullptr;
  std::vector<std::string> commands;
  std::vector<int> force_of;                     // per command: its row of B
  std::vector<double> command_min, command_max;  // per command: its loop's limits [N, N m]
  synthesis::AllocationSpec spec;
  synthesis::QpAllocator::Constants qp;
  VectorXd tau_trim, rate_step;
  MatrixXd subsets;  // pseudo_inverse: per set of free actuators, its pseudo-inverse (below)
};

// The redistributed pseudo-inverse (synthesis/allocation.cpp, solve_free) solves, on the free
// actuators S, v = M_S^+ (Q^(1/2) rhs) with M_S = Q^(1/2) B_S W_S^(-1/2): M_S^+ (the complete
// orthogonal decomposition's, as the library's solve) for every S, as rows of n_a x n_tau blocks
// (block mask - 1 for the set of bits `mask`; row j: the j-th free actuator, ascending).
MatrixXd subset_inverses(const ForceAllocation& f) {
  const Index na = f.B.cols(), nf = f.B.rows();
  if (na > 10)
    throw InputError("method pseudo_inverse: " + std::to_string(na) +
                     " actuators; the generated redistribution tabulates 2^n - 1 pseudo-inverses "
                     "and stops at 10 actuators (use method: qp)");
  const VectorXd sqrt_q = f.priorities.cwiseSqrt();
  MatrixXd out = MatrixXd::Zero(((Index(1) << na) - 1) * na, nf);
  for (Index mask = 1; mask < (Index(1) << na); ++mask) {
    std::vector<Index> cols;
    for (Index i = 0; i < na; ++i)
      if (mask >> i & 1) cols.push_back(i);
    MatrixXd M(nf, static_cast<Index>(cols.size()));
    for (size_t j = 0; j < cols.size(); ++j)
      M.col(static_cast<Index>(j)) =
          sqrt_q.cwiseProduct(f.B.col(cols[j])) / std::sqrt(f.weights[cols[j]]);
    out.block((mask - 1) * na, 0, M.cols(), nf) =
        M.completeOrthogonalDecomposition().pseudoInverse();
  }
  return out;
}

Plan plan(const Allocation& a, const std::vector<TrimmedSignal>& commands) {
  const ForceAllocation& f = *a.force;
  for (size_t i = 0; i < a.actuators.size(); ++i)
    if (f.thrust[i] && f.thrust[i]->kt_table)
      throw InputError("actuators[" + std::to_string(i) + "] (" + a.actuators[i].name +
                       "): a K_T-table propeller; only the bilinear thrust law is exported (the "
                       "generated code holds its exact inverse; a K_T table's is not generated)");
  Plan p{&a, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  p.commands.clear();
  for (const TrimmedSignal& c : commands) {
    if (!std::isfinite(c.min) || !std::isfinite(c.max))
      throw InputError("the command " + c.name +
                       " has no finite limits: the header clamps each force command to its "
                       "loop's limits");
    p.commands.push_back(c.name);
    p.command_min.push_back(c.min);
    p.command_max.push_back(c.max);
    p.force_of.push_back(
        static_cast<int>(std::find(f.forces.begin(), f.forces.end(), c.name) - f.forces.begin()));
  }
  const auto na = static_cast<Index>(a.actuators.size());
  VectorXd lo(na), hi(na), trim(na);
  for (Index i = 0; i < na; ++i) {
    const TrimmedSignal& s = a.actuators[static_cast<size_t>(i)];
    const auto& law = f.thrust[static_cast<size_t>(i)];
    lo[i] = law ? std::min(thrust(*law, s.min), thrust(*law, s.max)) : s.min;
    hi[i] = law ? std::max(thrust(*law, s.min), thrust(*law, s.max)) : s.max;
    trim[i] = law ? thrust(*law, s.trim) : s.trim;
  }
  p.spec.B = f.B;
  p.spec.u_min = lo;
  p.spec.u_max = hi;
  p.spec.actuator_weight = f.weights;
  p.spec.tau_weight = f.priorities;
  p.spec.u_pref = trim;
  if (f.rate_limits.array().isFinite().any()) {
    p.spec.rate_limit = f.rate_limits;
    p.spec.Ts = f.sample_time;
  }
  p.tau_trim = f.B * trim;
  if (f.qp)
    p.qp = synthesis::QpAllocator(p.spec).constants();  // validates: InputError by field
  else  // validates likewise; the subsets' pseudo-inverses of its solves
    synthesis::allocate_pseudo_inverse(p.spec, p.tau_trim, trim), p.subsets = subset_inverses(f);
  p.rate_step = f.rate_limits * f.sample_time;
  return p;
}

std::string unit_of(const ForceAllocation& f, size_t k) {
  return f.components[k] >= 3 ? "N m" : "N";
}

std::vector<std::string> facts(const Plan& p, const std::string& description) {
  const Allocation& a = *p.a;
  const ForceAllocation& f = *a.force;
  std::vector<std::string> lines = {
      "The loops' FORCE commands (deviations dtau: trim 0) to the vehicle's ABSOLUTE actuator",
      "commands: the demand tau = tau* + dtau (per force; a force no loop commands stays at its",
      f.qp ? "trim tau*) is allocated by the weighted QP of Johansen & Fossen 2013 within the "
             "actuator"
           : "trim tau*) is allocated by the redistributed weighted pseudo-inverse (Bordignon "
             "1996) in the",
      "limits and the rate limits about the previous command, with the trim's values preferred;",
      "a propeller is allocated in thrust and its thrust inverted exactly to its shaft speed.",
      "Designed at the operating point",
      "  " + description + ","};
  for (size_t k = 0; k < f.forces.size(); ++k)
    lines.push_back("  force " + f.forces[k] + " [" + unit_of(f, k) + "]: trim " +
                    format_double(p.tau_trim[static_cast<Index>(k)]) + ", priority " +
                    format_double(f.priorities[static_cast<Index>(k)]));
  for (size_t i = 0; i < a.actuators.size(); ++i) {
    const TrimmedSignal& s = a.actuators[i];
    const auto k = static_cast<Index>(i);
    std::string line = actuator_line(s) + ", weight " + format_double(f.weights[k]);
    if (std::isfinite(f.rate_limits[k]))
      line += ", rate limit " + format_double(f.rate_limits[k]) + (f.thrust[i] ? " N" : "") + "/s";
    lines.push_back(line);
    if (const auto& t = f.thrust[i])
      lines.push_back("    allocated in thrust T = " + format_double(t->T_nn) + " |n| n" +
                      (t->T_nn_astern > 0.0
                           ? " (n < 0: " + format_double(t->T_nn_astern) + " |n| n)"
                           : std::string()) +
                      " + " + format_double(t->T_nVa) +
                      " |n| V_a [N], V_a = " + format_double(t->advance_speed) + " m/s");
  }
  for (Index r = 0; r < f.B.rows(); ++r) {
    std::string line = "  effectiveness " + f.forces[static_cast<size_t>(r)] + ":";
    for (Index i = 0; i < f.B.cols(); ++i)
      line += " " + a.actuators[static_cast<size_t>(i)].name + " " + format_double(f.B(r, i));
    lines.push_back(line);
  }
  return lines;
}

// The clamp into the box and the saturation flags of synthesis/allocation.cpp (finish), after
// `status` is declared; a value that is not finite (an overflow) holds u and the state. The
// library's tolerance 1e-9 (1 + |bound|) is below float's resolution: at least 8 epsilon.
std::string saturation_statements(const std::string& status) {
  return status +
         "    for (int i = 0; i < kActuators; ++i)\n"
         "      if (!std::isfinite(a[i])) return kStatusNonFiniteOutput;  // u and the state kept\n"
         "    const Scalar rel = std::numeric_limits<Scalar>::epsilon() * Scalar(8) > "
         "Scalar(1e-9)\n"
         "                           ? std::numeric_limits<Scalar>::epsilon() * Scalar(8)\n"
         "                           : Scalar(1e-9);\n"
         "    for (int i = 0; i < kActuators; ++i) {\n"
         "      a[i] = a[i] < lo[i] ? lo[i] : (a[i] > hi[i] ? hi[i] : a[i]);\n"
         "      const Scalar tol_lo = rel * (Scalar(1) + std::abs(lo[i]));\n"
         "      const Scalar tol_hi = rel * (Scalar(1) + std::abs(hi[i]));\n"
         "      if (a[i] <= lo[i] + tol_lo || a[i] >= hi[i] - tol_hi) status |= kStatusSaturated;\n"
         "    }\n";
}

// allocate_pseudo_inverse (synthesis/allocation.cpp): solve on the free actuators, clip those
// past the box and fix them, re-solve the rest for what remains, until none is clipped.
std::string redistribution_statements() {
  return "    unsigned fixed = 0u;  // bit i: actuator i clipped and fixed\n"
         "    for (int pass = 0; pass < kActuators; ++pass) {  // each pass fixes one or ends\n"
         "      const unsigned free_set = ((1u << kActuators) - 1u) & ~fixed;\n"
         "      if (free_set == 0u) break;\n"
         "      std::array<Scalar, kForces> rhs{};  // Q^(1/2) (tau - B_fixed a - B_free a*)\n"
         "      for (int k = 0; k < kForces; ++k) {\n"
         "        Scalar r = tau[k];\n"
         "        for (int i = 0; i < kActuators; ++i)\n"
         "          r -= kB[k * kActuators + i] * ((fixed >> i & 1u) ? a[i] : kAllocatedTrim[i]);\n"
         "        rhs[k] = kSqrtPriority[k] * r;\n"
         "      }\n"
         "      const Scalar* inverse = &kSubsetInverse[(free_set - 1u) * kActuators * kForces];\n"
         "      for (int i = 0, j = 0; i < kActuators; ++i) {\n"
         "        if (!(free_set >> i & 1u)) continue;\n"
         "        Scalar step = Scalar(0);\n"
         "        for (int k = 0; k < kForces; ++k) step += inverse[j * kForces + k] * rhs[k];\n"
         "        a[i] = kAllocatedTrim[i] + step / kSqrtWeight[i];\n"
         "        ++j;\n"
         "      }\n"
         "      bool clipped = false;\n"
         "      for (int i = 0; i < kActuators; ++i)\n"
         "        if ((free_set >> i & 1u) && (a[i] < lo[i] || a[i] > hi[i])) {\n"
         "          a[i] = a[i] < lo[i] ? lo[i] : hi[i];\n"
         "          fixed |= 1u << i;\n"
         "          clipped = true;\n"
         "        }\n"
         "      if (!clipped) break;\n"
         "    }\n";
}

// tau, the box of this step, the gradient, the solve (the kernel), the clamp into the box.
std::string solve_statements(const Plan& p) {
  const ForceAllocation& f = *p.a->force;
  std::ostringstream b;
  b << "    for (int j = 0; j < kCommands; ++j)\n"
       "      if (!std::isfinite(v[j])) return kStatusNonFiniteInput;  // u and the state kept\n"
       "    unsigned status = 0u;\n"
       "    std::array<Scalar, kCommands> w = v;  // each command within its loop's limits\n"
       "    for (int j = 0; j < kCommands; ++j) {\n"
       "      const Scalar c = w[j] < kCommandMin[j] ? kCommandMin[j] : w[j];\n"
       "      if (c != w[j] || c > kCommandMax[j]) status |= kStatusSaturated;\n"
       "      w[j] = c > kCommandMax[j] ? kCommandMax[j] : c;\n"
       "    }\n"
       "    std::array<Scalar, kForces> tau{};  // tau* + the commands\n";
  for (size_t k = 0; k < f.forces.size(); ++k) {
    std::string sum = "Scalar(kTauTrim[" + std::to_string(k) + "])";
    for (size_t c = 0; c < p.commands.size(); ++c)
      if (p.force_of[c] == static_cast<int>(k)) sum += " + w[" + std::to_string(c) + "]";
    b << "    tau[" << k << "] = " << sum << ";\n";
  }
  const bool qp = f.qp;
  b << (qp ? "    std::array<Scalar, kActuators> lo{}, hi{}, g{}, a{};\n"
             "    std::array<Scalar, 2 * kActuators> rhs{};\n"
           : "    std::array<Scalar, kActuators> lo{}, hi{}, a{};\n")
    << "    for (int i = 0; i < kActuators; ++i) {\n"
       "      lo[i] = kLower[i];\n"
       "      hi[i] = kUpper[i];\n"
       "      if (kRateLimited[i]) {  // the rate window about the previous command\n"
       "        if (a_prev_[i] - kRateStep[i] > lo[i]) lo[i] = a_prev_[i] - kRateStep[i];\n"
       "        if (a_prev_[i] + kRateStep[i] < hi[i]) hi[i] = a_prev_[i] + kRateStep[i];\n"
       "      }\n";
  if (!qp) {
    b << "    }\n" << redistribution_statements();
    return b.str() + saturation_statements("");
  }
  b << "      rhs[2 * i] = lo[i];\n"
       "      rhs[2 * i + 1] = -hi[i];\n"
       "      Scalar sum = Scalar(0);\n"
       "      for (int k = 0; k < kForces; ++k) sum += kBtQ[i * kForces + k] * tau[k];\n"
       "      g[i] = -(sum + kPreference[i]);\n"
       "    }\n"
       "    const QpStatus qp_status = qp_.solve(kJ0.data(), g.data(), kRows.data(), rhs.data(),\n"
       "                                         hint_.data(), num_hint_, kMaxIterations, "
       "a.data());\n"
       "    num_hint_ = qp_.num_active();  // the warm start of the next call\n"
       "    for (int k = 0; k < num_hint_; ++k) hint_[k] = qp_.active_row(k);\n";
  return b.str() + saturation_statements(
                       "    if (qp_status == QpStatus::MaxIterations) status |= "
                       "kStatusMaxIterations;\n"
                       "    if (qp_status == QpStatus::Infeasible) status |= kStatusInfeasible;\n");
}

// The attainment test of the library (synthesis/allocation.cpp, finish) and the actuators'
// commands: a propeller's thrust through the thrust kernel, any other actuator as allocated.
std::string command_statements(const Plan& p) {
  const Allocation& a = *p.a;
  const ForceAllocation& f = *a.force;
  std::ostringstream b;
  b << "    Scalar residual2 = Scalar(0), tau2 = Scalar(0), a2 = Scalar(0);\n"
       "    for (int k = 0; k < kForces; ++k) {\n"
       "      Scalar achieved = Scalar(0);\n"
       "      for (int i = 0; i < kActuators; ++i) achieved += kB[k * kActuators + i] * a[i];\n"
       "      const Scalar r = tau[k] - achieved;\n"
       "      residual2 += kPriority[k] * r * r;\n"
       "      tau2 += kPriority[k] * tau[k] * tau[k];\n"
       "    }\n"
       "    for (int i = 0; i < kActuators; ++i) a2 += a[i] * a[i];\n"
       "    if ((status & ~kStatusSaturated) == 0u)\n"
       "      if (!(std::sqrt(residual2) <=\n"
       "            kAttainTolerance * (std::sqrt(tau2) + kWeightedBNorm * std::sqrt(a2))))\n"
       "        status |= kStatusUnattainable;\n"
       "    a_prev_ = a;\n"
       "    bool clamped = false;\n";
  for (size_t i = 0; i < a.actuators.size(); ++i) {
    const std::string at = "a[" + std::to_string(i) + "]";
    const auto& law = f.thrust[i];
    if (!law) {
      b << "    u[" << i << "] = " << at << ";\n";
      continue;
    }
    b << "    u[" << i << "] = bilinear_shaft_speed(" << scalar_literal(law->T_nn) << ", "
      << scalar_literal(law->T_nn_astern) << ", " << scalar_literal(law->T_nVa * law->advance_speed)
      << ", " << at << ", " << scalar_literal(a.actuators[i].min) << ", "
      << scalar_literal(a.actuators[i].max) << ", clamped);\n"
      << "    if (clamped) status |= kStatusSaturated;\n";
  }
  b << "    return status;\n";
  return b.str();
}

std::string constants(const Plan& p) {
  const Allocation& a = *p.a;
  const ForceAllocation& f = *a.force;
  const auto na = static_cast<Index>(a.actuators.size());
  MatrixXd rows = MatrixXd::Zero(2 * na, na);  // a_i >= lo_i, -a_i >= -hi_i (allocation.cpp)
  MatrixXd limited(1, na), step(1, na);
  for (Index i = 0; i < na; ++i) {
    rows(2 * i, i) = 1.0;
    rows(2 * i + 1, i) = -1.0;
    limited(0, i) = std::isfinite(p.rate_step[i]) ? 1.0 : 0.0;
    step(0, i) = std::isfinite(p.rate_step[i]) ? p.rate_step[i] : 0.0;
  }
  const VectorXd sqrt_q = f.priorities.cwiseSqrt();
  std::ostringstream c;
  c << constexpr_array("kB", f.B, "  ");
  if (f.qp)
    c << constexpr_array("kBtQ", p.qp.BtQ, "  ")
      << constexpr_array("kJ0", p.qp.J0.transpose(), "  ")  // read column-major by the kernel
      << constexpr_array("kPreference", p.qp.eps_W_pref.transpose(), "  ")
      << constexpr_array("kRows", rows, "  ");
  else
    c << constexpr_array("kSubsetInverse", p.subsets, "  ")
      << constexpr_array("kSqrtPriority", sqrt_q.transpose(), "  ")
      << constexpr_array("kSqrtWeight", f.weights.cwiseSqrt().transpose(), "  ");
  c << constexpr_array("kLower", p.spec.u_min.transpose(), "  ")
    << constexpr_array("kUpper", p.spec.u_max.transpose(), "  ")
    << constexpr_array("kAllocatedTrim", p.spec.u_pref.transpose(), "  ")
    << constexpr_array("kRateStep", step, "  ") << "  static constexpr std::array<bool, " << na
    << "> kRateLimited{{";
  for (Index i = 0; i < na; ++i) c << (i ? ", " : "") << (limited(0, i) != 0.0 ? "true" : "false");
  c << "}};\n"
    << constexpr_array("kPriority", f.priorities.transpose(), "  ")
    << "  static constexpr Scalar kWeightedBNorm = "
    << scalar_literal((sqrt_q.asDiagonal() * f.B).norm()) << ";  // |Q^(1/2) B|\n"
    << constexpr_array("kCommandMin",
                       Eigen::Map<const VectorXd>(p.command_min.data(),
                                                  static_cast<Index>(p.command_min.size()))
                           .transpose(),
                       "  ")
    << constexpr_array("kCommandMax",
                       Eigen::Map<const VectorXd>(p.command_max.data(),
                                                  static_cast<Index>(p.command_max.size()))
                           .transpose(),
                       "  ")
    << "  static constexpr Scalar kAttainTolerance = " << scalar_literal(p.spec.attain_tolerance)
    << ";\n";
  return c.str();
}

std::string force_class(const Plan& p, const std::string& scalar) {
  const Allocation& a = *p.a;
  const ForceAllocation& f = *a.force;
  std::vector<std::string> names;
  std::vector<double> trims;
  for (const TrimmedSignal& s : a.actuators) {
    names.push_back(s.name);
    trims.push_back(s.trim);
  }
  std::ostringstream body;
  body
      << "template <typename Scalar = " << scalar << ">\nclass Allocation {\n public:\n"
      << "  static constexpr int kCommands = " << p.commands.size() << ";  // the loops' dtau\n"
      << "  static constexpr int kForces = " << f.forces.size() << ";\n"
      << "  static constexpr int kActuators = " << a.actuators.size() << ";\n"
      << (f.qp ? "  static constexpr int kMaxIterations = " + std::to_string(p.qp.max_iterations) +
                     ";\n"
               : std::string())
      << "  static constexpr double kSampleTime = " << format_double(f.sample_time)
      << ";  // [s]: call allocate() once per sample\n"
      << signal_constants("commands", "kCommand_", p.commands, true)
      << signal_constants("actuators", "kActuator_", names, true)
      << "  // u_trim, in the units above\n"
      << constexpr_array(
             "kActuatorTrim",
             Eigen::Map<const VectorXd>(trims.data(), static_cast<Index>(trims.size())).transpose(),
             "  ")
      << trim_array("kTauTrim",
                    std::vector<double>(p.tau_trim.data(), p.tau_trim.data() + p.tau_trim.size()),
                    "tau* = B a*, per force [N, N m]")
      << "  // The bits of the other headers (the MPC's values) and one of its own.\n"
      << "  static constexpr unsigned kStatusSaturated = 1u;  // an actuator or command at a "
         "limit\n"
      << "  static constexpr unsigned kStatusNonFiniteInput = 2u;   // NaN/inf command: u held\n"
      << "  static constexpr unsigned kStatusNonFiniteOutput = 4u;  // overflow: u held\n"
      << "  static constexpr unsigned kStatusMaxIterations = 8u;  // QP at its cap: clamped\n"
      << "  static constexpr unsigned kStatusInfeasible = 16u;    // QP infeasible: clamped\n"
      << "  static constexpr unsigned kStatusUnattainable = 64u;  // tau not met in the limits\n\n"
      << "  Allocation() noexcept { reset(); }\n"
      << "  // The previous command (of the rate limits) back at the trim"
      << (f.qp ? "; no warm start.\n" : ".\n")
      << "  void reset() noexcept {\n    a_prev_ = kAllocatedTrim;\n"
      << (f.qp ? "    num_hint_ = 0;\n" : "") << "  }\n"
      << "  // u: the actuators' absolute commands for the demand tau* + v. Returns the status\n"
      << "  // bits; with a command not finite, u and the state are left as they were (start u\n"
      << "  // at kActuatorTrim, so that even the first call leaves a defined command).\n"
      << "  unsigned allocate(const std::array<Scalar, kCommands>& v,\n"
      << "                    std::array<Scalar, kActuators>& u) noexcept {\n"
      << solve_statements(p) << command_statements(p) << "  }\n\n private:\n"
      << constants(p)
      << (f.qp ? "  DualActiveSetKernel<Scalar, QpFixedStorage<Scalar, kActuators, 2 * "
                 "kActuators>> qp_{};\n"
               : "")
      << "  std::array<Scalar, kActuators> a_prev_{};  // the previous allocated values\n"
      << (f.qp ? "  std::array<int, kActuators + 1> hint_{};\n  int num_hint_ = 0;\n" : "")
      << "};\n";
  return body.str();
}

}  // namespace

GeneratedFile force_allocation_header(
    const std::vector<std::pair<OperatingPoint, std::string>>& files,
    const ExportOptions& options) {
  const OperatingPoint& first = files.front().first;
  std::vector<std::string> sources;
  std::vector<TrimmedSignal> commands;
  for (const auto& [op, context] : files) {
    if (!op.allocation->force)
      throw InputError(context + ": operating_point.allocation is linear (columns) while " +
                       files.front().second +
                       "'s allocates forces: the loops must share one allocation");
    if (!same(*op.allocation, *first.allocation))
      throw InputError(context + ": operating_point.allocation differs from " +
                       files.front().second + "'s: the loops must share one allocation");
    for (const TrimmedSignal& o : op.outputs) {
      for (size_t j = 0; j < commands.size(); ++j)
        if (commands[j].name == o.name)
          throw InputError(context + ": the command " + o.name + " is also the command of " +
                           sources[j] + ": each force belongs to one loop");
      commands.push_back(o);
      sources.push_back(context);
    }
  }
  Plan p;
  try {
    p = plan(*first.allocation, commands);
  } catch (const InputError& e) {
    throw InputError(files.front().second + ": operating_point.allocation: " + e.what());
  }
  const std::string& ns = options.name_space;
  std::string out =
      banner(ns + ".hpp: force allocation exported by keelson.", facts(p, first.description));
  out +=
      "//\n// Header-only C++17: no heap, no exceptions, no RTTI, only the standard library.\n"
      "// Usage: " +
      ns + "::Allocation<> allocation;\n//        std::array<double, " + ns +
      "::Allocation<>::kActuators> u = " + ns + "::Allocation<>::kActuatorTrim;\n//        " +
      "allocation.allocate({dtau...}, u);  // once per sample\n"
      "#pragma once\n\n#include <array>\n#include <cmath>\n#include <cstddef>\n#include "
      "<limits>\n\n";
  const std::string body =
      (first.allocation->force->qp ? embedded_sources().at("qp_kernel") + "\n" : std::string()) +
      embedded_sources().at("thrust_kernel") + "\n" + force_class(p, options.scalar);
  return {ns + ".hpp", out + in_namespace(ns, body)};
}

}  // namespace keelson::exporting::detail
