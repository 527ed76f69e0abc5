// The generated PID controller (loops, decoupler, saturation, anti-windup, derivative filter,
// setpoint weights, bumpless transfer) and its self-test (export.hpp).
//
// The generated step() is synthesis::PidController::step (pid_controller.hpp documents the
// arithmetic, which is followed here operation by operation), plus the export's rule for
// non-finite samples: hold the last output, leave the state unchanged, set a status bit.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include "codegen.hpp"
#include "keelson/common/format.hpp"
#include "keelson/export/export.hpp"

namespace keelson::exporting {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using synthesis::PidControllerConfig;

// Per-loop constants of PidController's constructor: a_d, b_d, Ki Ts (and Kp, b, c).
struct LoopConstants {
  VectorXd Kp, b, c, a_d, b_d, ki_ts;
};

LoopConstants loop_constants(const PidControllerConfig& cfg) {
  const int n = static_cast<int>(cfg.loops.size());
  LoopConstants k{VectorXd(n), VectorXd(n), VectorXd(n), VectorXd(n), VectorXd(n), VectorXd(n)};
  const bool tustin = cfg.discretisation == synthesis::Discretisation::tustin;
  for (int i = 0; i < n; ++i) {
    const synthesis::Pid& p = cfg.loops[i].pid;
    const double den = tustin ? 2.0 * p.Tf + cfg.Ts : p.Tf + cfg.Ts;
    k.Kp[i] = p.Kp;
    k.b[i] = p.b;
    k.c[i] = p.c;
    k.a_d[i] = p.Kd == 0.0 ? 0.0 : (tustin ? 2.0 * p.Tf - cfg.Ts : p.Tf) / den;
    k.b_d[i] = p.Kd == 0.0 ? 0.0 : (tustin ? 2.0 : 1.0) * p.Kd / den;
    k.ki_ts[i] = p.Ki * cfg.Ts;
  }
  return k;
}

// Actuator limits as PidController uses them: per actuator, from the loops or actuator_limits.
void actuator_limits(const PidControllerConfig& cfg, VectorXd& lo, VectorXd& hi) {
  const bool dec = cfg.decoupler.size() > 0;
  const int a = dec ? static_cast<int>(cfg.decoupler.rows()) : static_cast<int>(cfg.loops.size());
  lo.resize(a);
  hi.resize(a);
  for (int i = 0; i < a; ++i) {
    lo[i] = dec ? cfg.actuator_limits[i].first : cfg.loops[i].u_min;
    hi[i] = dec ? cfg.actuator_limits[i].second : cfg.loops[i].u_max;
  }
}

std::string vector_array(const std::string& name, const VectorXd& v) {
  return detail::constexpr_array(name, MatrixXd(v.transpose()), "  ");
}

std::string names_of(const std::string& prefix, const std::vector<std::string>& names) {
  std::ostringstream s;
  for (size_t i = 0; i < names.size(); ++i)
    s << "  static constexpr int " << prefix << detail::identifier(names[i]) << " = " << i << ";\n";
  return s.str();
}

std::string clamp_code(const std::string& var, const VectorXd& lo, const VectorXd& hi, bool flag) {
  std::ostringstream b;
  for (int i = 0; i < lo.size(); ++i) {
    for (const bool upper : {false, true}) {
      const double bound = upper ? hi[i] : lo[i];
      if (!std::isfinite(bound)) continue;
      b << "    if (" << var << "[" << i << "] " << (upper ? ">" : "<") << " "
        << detail::scalar_literal(bound) << ") {\n      " << var << "[" << i
        << "] = " << detail::scalar_literal(bound) << ";\n"
        << (flag ? "      status = kStatusSaturated;\n" : "") << "    }\n";
    }
  }
  return b.str();
}

// out = M in (M rows x cols) as loops over a constexpr array, or a copy without a decoupler.
std::string product(const std::string& out, const std::string& M, const std::string& in, bool has,
                    const std::string& rows, const std::string& cols) {
  if (!has) return "    " + out + " = " + in + ";\n";
  return "    for (int i = 0; i < " + rows +
         "; ++i) {\n      Scalar sum = Scalar(0);\n"
         "      for (int k = 0; k < " +
         cols + "; ++k) sum += " + M + "[i * " + cols + " + k] * " + in + "[k];\n      " + out +
         "[i] = sum;\n    }\n";
}

std::string anti_windup_code(const PidControllerConfig& cfg) {
  std::ostringstream b;
  for (size_t i = 0; i < cfg.loops.size(); ++i) {
    const synthesis::PidLoop& loop = cfg.loops[i];
    if (loop.pid.Ki == 0.0) continue;  // no integrator, nothing to wind up
    const std::string I = "integral_[" + std::to_string(i) + "]",
                      Ik = "integral_k[" + std::to_string(i) + "]",
                      excess = "(v[" + std::to_string(i) + "] - v_sat[" + std::to_string(i) + "])";
    switch (loop.anti_windup) {
      case synthesis::AntiWindup::back_calculation:
        b << "    " << I << " = " << Ik << " - " << detail::scalar_literal(cfg.Ts / loop.Tt)
          << " * " << excess << ";  // back-calculation, Tt = " << format_double(loop.Tt) << " s\n";
        break;
      case synthesis::AntiWindup::clamping:
        b << "    if (" << excess << " * (" << Ik << " - " << I << ") <= Scalar(0)) " << I << " = "
          << Ik << ";  // clamping\n";
        break;
      case synthesis::AntiWindup::none:
        b << "    " << I << " = " << Ik << ";\n";
        break;
    }
  }
  return b.str();
}

std::string step_code(const PidControllerConfig& cfg, const VectorXd& lo, const VectorXd& hi) {
  const bool dec = cfg.decoupler.size() > 0;
  const bool tustin = cfg.discretisation == synthesis::Discretisation::tustin;
  std::ostringstream b;
  b << "    for (int i = 0; i < kNumLoops; ++i) {\n"
       "      if (!std::isfinite(r[i]) || !std::isfinite(y[i])) {\n"
       "        status_ = kStatusNonFiniteInput;\n"
       "        return u_;\n"
       "      }\n"
       "    }\n"
       "    Loops e{}, e_d{}, d{}, integral_k{}, v{};\n"
       "    for (int i = 0; i < kNumLoops; ++i) {\n"
       "      e[i] = r[i] - y[i];\n"
       "      e_d[i] = kC[i] * r[i] - y[i];\n"
       "    }\n"
       "    const Loops e_d_prev = started_ ? e_d_prev_ : e_d;  // no kick after reset()\n"
    << (tustin ? "    const Loops e_prev = started_ ? e_prev_ : e;\n" : "")
    << "    for (int i = 0; i < kNumLoops; ++i) {\n"
       "      d[i] = kAd[i] * derivative_[i] + kBd[i] * (e_d[i] - e_d_prev[i]);\n"
    << (tustin
            ? "      integral_k[i] = integral_[i] + kKiTs[i] * Scalar(0.5) * (e[i] + e_prev[i]);\n"
            : "      integral_k[i] = integral_[i] + kKiTs[i] * e[i];\n")
    << "      v[i] = kKp[i] * (kB[i] * r[i] - y[i]) + integral_k[i] + d[i];\n"
       "    }\n"
       "    Actuators u{};\n"
    << product("u", "kDecoupler", "v", dec, "kNumActuators", "kNumLoops")
    << "    for (int i = 0; i < kNumActuators; ++i) {\n"
       "      if (!std::isfinite(u[i])) {\n"
       "        status_ = kStatusNonFiniteOutput;\n"
       "        return u_;\n"
       "      }\n"
       "    }\n"
       "    unsigned status = 0u;\n"
    << clamp_code("u", lo, hi, true) << "    Loops v_sat{};\n"
    << product("v_sat", "kDecouplerPinv", "u", dec, "kNumLoops", "kNumActuators")
    << (dec ? "    if (status == 0u) v_sat = v;  // nothing clipped: v is realised exactly\n" : "")
    << anti_windup_code(cfg)
    << "    derivative_ = d;\n"
       "    e_prev_ = e;\n"
       "    e_d_prev_ = e_d;\n"
       "    started_ = true;\n"
       "    u_ = u;\n"
       "    status_ = status;\n"
       "    return u_;\n";
  return b.str();
}

std::string transfer_code(const PidControllerConfig& cfg, const VectorXd& lo, const VectorXd& hi) {
  const bool dec = cfg.decoupler.size() > 0;
  std::ostringstream b;
  b << "    Actuators u = actuator_output;\n"
    << clamp_code("u", lo, hi, false) << "    Loops v{};\n"
    << product("v", "kDecouplerPinv", "u", dec, "kNumLoops", "kNumActuators")
    << "    for (int i = 0; i < kNumLoops; ++i) {\n"
       "      e_prev_[i] = r[i] - y[i];\n"
       "      derivative_[i] = Scalar(0);\n"
       "      e_d_prev_[i] = kC[i] * r[i] - y[i];\n"
       "      integral_[i] = v[i] - kKp[i] * (kB[i] * r[i] - y[i]) - kKiTs[i] * e_prev_[i];\n"
       "    }\n"
       "    started_ = true;\n"
       "    u_ = u;\n"
       "    status_ = 0u;\n";
  return b.str();
}

std::vector<std::string> loop_names(const PidControllerConfig& cfg) {
  std::vector<std::string> names;
  for (const auto& l : cfg.loops) names.push_back(l.name);
  return names;
}

}  // namespace

std::string pid_header(const PidControllerConfig& cfg, const ExportOptions& options) {
  const LoopConstants k = loop_constants(cfg);
  VectorXd lo, hi;
  actuator_limits(cfg, lo, hi);
  const bool dec = cfg.decoupler.size() > 0;
  const bool tustin = cfg.discretisation == synthesis::Discretisation::tustin;
  std::vector<std::string> facts = {
      "PID controller, Ts = " + format_double(cfg.Ts) + " s, " + std::to_string(cfg.loops.size()) +
          " loops -> " + std::to_string(lo.size()) + " actuators" +
          (dec ? " through a static decoupler" : "") + ", " +
          (tustin ? "Tustin" : "backward Euler") + " discretisation.",
      "As keelson::synthesis::PidController (pid_controller.hpp; Astrom & Hagglund, Advanced",
      "PID Control, 2006, sec. 3.5 and ch. 13): P = Kp (b r - y), filtered D on c r - y, I with",
      "back-calculation / clamping anti-windup on the realised loop output D^+ sat(D v).",
      "A non-finite reference, measurement or output holds the last output and sets a status bit."};
  for (const auto& l : cfg.loops)
    facts.push_back("  loop " + l.name + ": " + l.measurement + " -> " + l.output + ", Kp " +
                    format_double(l.pid.Kp) + ", Ki " + format_double(l.pid.Ki) + ", Kd " +
                    format_double(l.pid.Kd) + ", Tf " + format_double(l.pid.Tf) + " s");
  std::ostringstream body;
  body << "inline constexpr unsigned kStatusSaturated = 1u;        // an actuator was clipped\n"
          "inline constexpr unsigned kStatusNonFiniteInput = 2u;   // NaN/inf input: held\n"
          "inline constexpr unsigned kStatusNonFiniteOutput = 4u;  // output overflow: held\n\n"
          "template <typename Scalar = "
       << options.scalar << ">\nclass Controller {\n public:\n"
       << "  static constexpr int kNumLoops = " << cfg.loops.size() << ";\n"
       << "  static constexpr int kNumActuators = " << lo.size() << ";\n"
       << "  static constexpr double kSampleTime = " << format_double(cfg.Ts) << ";  // [s]\n"
       << names_of("kLoop_", loop_names(cfg)) << names_of("kActuator_", cfg.actuators)
       << "  using Loops = std::array<Scalar, kNumLoops>;          // references, measurements\n"
          "  using Actuators = std::array<Scalar, kNumActuators>;  // commands\n\n"
          "  // One sample: references r and measurements y in loop order -> actuator commands.\n"
          "  const Actuators& step(const Loops& r, const Loops& y) noexcept {\n"
       << step_code(cfg, lo, hi)
       << "  }\n\n"
          "  // Integrators and filters cleared; the next step() starts without a kick.\n"
          "  void reset() noexcept {\n"
          "    integral_ = derivative_ = e_prev_ = e_d_prev_ = Loops{};\n"
          "    u_ = Actuators{};\n"
          "    started_ = false;\n"
          "    status_ = 0u;\n"
          "  }\n\n"
          "  // Bumpless transfer: the next step() with the same r and y returns actuator_output\n"
          "  // (clipped to the limits), e.g. when switching from manual control.\n"
          "  void transfer(const Loops& r, const Loops& y, const Actuators& actuator_output) "
          "noexcept {\n"
       << transfer_code(cfg, lo, hi)
       << "  }\n"
          "  unsigned status() const noexcept { return status_; }\n"
          "  const Actuators& output() const noexcept { return u_; }\n"
          "  const Loops& integrators() const noexcept { return integral_; }\n\n"
          " private:\n"
       << vector_array("kKp", k.Kp) << vector_array("kB", k.b) << vector_array("kC", k.c)
       << vector_array("kAd", k.a_d) << vector_array("kBd", k.b_d)
       << vector_array("kKiTs", k.ki_ts);
  if (dec) {
    const MatrixXd pinv = cfg.decoupler.completeOrthogonalDecomposition().pseudoInverse();
    body << detail::constexpr_array("kDecoupler", cfg.decoupler, "  ")
         << detail::constexpr_array("kDecouplerPinv", pinv, "  ");
  }
  body << "  Loops integral_{}, derivative_{}, e_prev_{}, e_d_prev_{};\n"
          "  Actuators u_{};\n"
          "  bool started_ = false;\n"
          "  unsigned status_ = 0u;\n"
          "};\n";
  std::string out =
      detail::banner(options.name_space + ".hpp: PID controller exported by keelson.", facts);
  out +=
      "//\n// Header-only C++17: no heap, no exceptions, no RTTI, only the standard library.\n"
      "#pragma once\n\n#include <array>\n#include <cmath>\n\n";
  out += detail::in_namespace(options.name_space, body.str());
  return out;
}

PidReference::PidReference(PidControllerConfig config) : pid_(std::move(config)) {
  u_ = VectorXd::Zero(pid_.num_actuators());
}

VectorXd PidReference::step(const VectorXd& r, const VectorXd& y) {
  if (!r.allFinite() || !y.allFinite()) {
    status_ = kStatusNonFiniteInput;
    return u_;
  }
  u_ = pid_.step(r, y);
  const auto& cfg = pid_.config();
  const VectorXd v = pid_.loop_outputs();
  const VectorXd w = cfg.decoupler.size() ? VectorXd(cfg.decoupler * v) : v;
  status_ = (w.array() != u_.array()).any() ? kStatusSaturated : 0u;
  return u_;
}

void PidReference::reset() {
  pid_.reset();
  u_.setZero();
  status_ = 0;
}

void PidReference::transfer(const VectorXd& r, const VectorXd& y, const VectorXd& u) {
  pid_.transfer(r, y, u);
  VectorXd lo, hi;
  actuator_limits(pid_.config(), lo, hi);
  u_ = u.cwiseMax(lo).cwiseMin(hi);
  status_ = 0;
}

std::string pid_selftest(const PidControllerConfig& cfg, const ExportOptions& options) {
  // Rows: [event, r (n), y (n), manual u (a)]; event 1: reset() before the step, 2: transfer()
  // to the manual u before the step. References and measurements are random levels held for 8
  // samples, large enough to saturate; a NaN measurement and an infinite reference in between.
  PidReference ref(cfg);
  const int n = ref.pid().num_loops(), a = ref.pid().num_actuators(), N = options.selftest_samples;
  VectorXd lo, hi;
  actuator_limits(cfg, lo, hi);
  std::mt19937 rng(20260913u);
  std::uniform_real_distribution<double> level(-1.0, 1.0);
  VectorXd r = VectorXd::Zero(n), y = VectorXd::Zero(n), manual = VectorXd::Zero(a);
  std::ostringstream in, out, st;
  for (int k = 0; k < N; ++k) {
    if (k % 8 == 0)
      for (int i = 0; i < n; ++i) {
        r[i] = 2.0 * level(rng);
        y[i] = 2.0 * level(rng);
      }
    const int event = k == N / 3 ? 2 : k == (2 * N) / 3 ? 1 : 0;
    VectorXd rk = r, yk = y;
    if (k == N / 2) yk[0] = std::numeric_limits<double>::quiet_NaN();
    if (k == N / 2 + 1) rk[n - 1] = std::numeric_limits<double>::infinity();
    if (event == 2)
      for (int i = 0; i < a; ++i)
        manual[i] = std::isfinite(hi[i]) ? 0.5 * hi[i] : 0.3;  // a hand-set command
    if (event == 1) ref.reset();
    if (event == 2) ref.transfer(rk, yk, manual);
    const VectorXd u = ref.step(rk, yk);
    in << "    {" << event;
    for (int i = 0; i < n; ++i) in << ", " << detail::data_literal(rk[i]);
    for (int i = 0; i < n; ++i) in << ", " << detail::data_literal(yk[i]);
    for (int i = 0; i < a; ++i) in << ", " << detail::data_literal(manual[i]);
    in << "},\n";
    out << "    {";
    for (int i = 0; i < a; ++i) out << (i ? ", " : "") << detail::data_literal(u[i]);
    out << "},\n";
    st << ref.status() << (k + 1 < N ? ", " : "");
  }
  return detail::selftest(options.name_space, {1 + 2 * n + a, a, in.str(), out.str(), st.str(), N},
                          R"(    typename C::Loops r{}, y{};
    typename C::Actuators manual{};
    for (int i = 0; i < C::kNumLoops; ++i) r[i] = static_cast<Scalar>(row[1 + i]);
    for (int i = 0; i < C::kNumLoops; ++i) y[i] = static_cast<Scalar>(row[1 + C::kNumLoops + i]);
    for (int i = 0; i < C::kNumActuators; ++i)
      manual[i] = static_cast<Scalar>(row[1 + 2 * C::kNumLoops + i]);
    if (row[0] == 1.0) k.reset();
    if (row[0] == 2.0) k.transfer(r, y, manual);
    return k.step(r, y);
)");
}

}  // namespace keelson::exporting
