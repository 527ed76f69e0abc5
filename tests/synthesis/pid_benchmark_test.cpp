// The benchmark batch of issue #28 as a regression suite: PI and PID tuned at M_S <= 1.4 and 2.0
// on the test plants of Astrom & Hagglund 2006 (Advanced PID Control) and Skogestad 2003 (J.
// Process Control 13), each delay given as PidTuningOptions::delay. Every reported figure is
// checked against an evaluation written here, independent of keelson's LTI code: M_S by the
// exact-delay frequency response (Horner on the polynomials times e^{-jw theta}, a 40000-point
// grid refined by golden-section search), within 0.5 %; the load-step IAE by a fixed-step RK4
// simulation of controllable-canonical blocks, within 0.5 % with the delay as the Pade keelson's
// time domain uses, within 10 % with it as a delay line (the Pade's modelling error, tabled in
// docs/tune-pid.md). No case may exit "no gains found", and the tuned IAE is at most that of the
// SIMC and AMIGO gains whenever those meet the bound. The table in docs/tune-pid.md is this
// test's output: build/tests/synthesis_tests --gtest_filter='PidBenchmark*'.
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/pid.hpp"

namespace keelson::synthesis {
namespace {

using Complex = std::complex<double>;
using Poly = std::vector<double>;  // descending powers of s

Poly times(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

Complex horner(const Poly& c, Complex s) {
  Complex v = 0.0;
  for (double x : c) v = v * s + x;
  return v;
}

// A benchmark plant: num/den e^{-s delay}, and its description for the rules.
struct Plant {
  std::string name;
  Poly num, den;
  double delay;
  ProcessModel description;  // without the delay (given as PidTuningOptions::delay)
};

// prod (tau_i s + 1) [* s if integrating] and the numerator prod (-T_j s + 1).
Plant plant(const std::string& name, const ProcessModel& p, double delay) {
  Poly num{p.gain}, den{1.0};
  for (double tau : p.time_constants) den = times(den, {tau, 1.0});
  for (double T : p.inverse_response_time_constants) num = times(num, {-T, 1.0});
  if (p.integrating) den = times(den, {1.0, 0.0});
  return {name, num, den, delay, p};
}

Complex controller(const Pid& k, Complex s) {
  return k.Kp + k.Ki / s + (k.Kd != 0.0 ? k.Kd * s / (k.Tf * s + 1.0) : 0.0);
}

// max |1/(1 + G(jw) e^{-jw theta} C(jw))| over 40000 log points on [1e-4, 1e4]/T, the largest
// refined by golden-section search between its neighbours.
double exact_peak_sensitivity(const Plant& P, const Pid& k, double T) {
  auto S = [&](double w) {
    const Complex s(0.0, w);
    const Complex L = horner(P.num, s) / horner(P.den, s) * std::polar(1.0, -w * P.delay);
    return std::abs(1.0 / (1.0 + L * controller(k, s)));
  };
  const int n = 40000;
  double best = 0.0, w_best = 1.0;
  for (int i = 0; i < n; ++i) {
    const double w = 1e-4 / T * std::pow(1e8, double(i) / (n - 1));
    if (S(w) > best) best = S(w), w_best = w;
  }
  double a = std::log(w_best) - 8.0 * std::log(10.0) / n, b = a + 16.0 * std::log(10.0) / n;
  for (int it = 0; it < 100; ++it) {
    const double x1 = b - 0.618 * (b - a), x2 = a + 0.618 * (b - a);
    if (S(std::exp(x1)) < S(std::exp(x2)))
      a = x1;
    else
      b = x2;
  }
  return std::max(best, S(std::exp(0.5 * (a + b))));
}

// A proper SISO block num/den in controllable canonical form: x_0' = (in - sum a_{i+1} x_i),
// x_i' = x_{i-1}, out = sum (b_{i+1} - b_0 a_{i+1}) x_i + b_0 in (den made monic, num padded).
struct Block {
  std::vector<double> a, c;  // a_1..a_n, output row
  double d = 0.0;
  Block(const Poly& num, const Poly& den) {
    const size_t n = den.size() - 1;
    std::vector<double> b(n + 1, 0.0);
    for (size_t i = 0; i < num.size(); ++i) b[n + 1 - num.size() + i] = num[i] / den[0];
    for (size_t i = 1; i <= n; ++i) a.push_back(den[i] / den[0]);
    d = b[0];
    for (size_t i = 0; i < n; ++i) c.push_back(b[i + 1] - d * a[i]);
  }
  double out(const double* x, double in) const {
    double y = d * in;
    for (size_t i = 0; i < c.size(); ++i) y += c[i] * x[i];
    return y;
  }
  void rhs(const double* x, double in, double* dx) const {
    double top = in;
    for (size_t i = 0; i < a.size(); ++i) top -= a[i] * x[i];
    dx[0] = top;
    for (size_t i = 1; i < a.size(); ++i) dx[i] = x[i - 1];
  }
};

// The diagonal Pade approximant of e^{-theta s} of order n from its closed form (Baker &
// Graves-Morris 1996, Pade Approximants): P(-theta s)/P(theta s), P(x) = sum_k
// (2n - k)! n! / ((2n)! k! (n - k)!) x^k, each coefficient by factorials.
std::pair<Poly, Poly> pade_polynomials(double theta, int n) {
  Poly num(size_t(n) + 1), den(size_t(n) + 1);
  for (int k = 0; k <= n; ++k) {
    const double a = std::tgamma(2 * n - k + 1) * std::tgamma(n + 1) /
                     (std::tgamma(2 * n + 1) * std::tgamma(k + 1) * std::tgamma(n - k + 1)) *
                     std::pow(theta, k);
    den[size_t(n - k)] = a;
    num[size_t(n - k)] = k % 2 == 0 ? a : -a;
  }
  return {num, den};
}

// Load-step IAE: a unit step d at the plant input at t = 0 (r = 0), the integral of |y| over
// [0, t_final] by the trapezoid rule on a fixed RK4 step. The loop: v = u + d through the delay
// (pade_order > 0: the Pade block of that order, the time-domain model keelson tunes on; 0: a
// delay line, the step a whole fraction of the delay, linear interpolation between its samples)
// into the plant block; the PID's integral state z' = -y and its derivative-filter state
// f' = (-y - f)/Tf (derivative on the measurement).
double simulated_load_iae(const Plant& P, const Pid& k, double t_final, double h0, int pade_order) {
  std::vector<Block> blocks;
  if (P.delay > 0.0 && pade_order > 0) {
    const auto [num, den] = pade_polynomials(P.delay, pade_order);
    blocks.emplace_back(num, den);
  }
  blocks.emplace_back(P.num, P.den);
  const bool line = P.delay > 0.0 && pade_order == 0, derivative = k.Kd != 0.0;
  const int m = line ? std::max(1, int(std::lround(P.delay / h0))) : 0;
  const double h = line ? P.delay / m : h0;
  size_t n = 0;
  for (const Block& b : blocks) n += b.a.size();
  // x: the blocks' states, then the integral, then the derivative filter.
  // y of the chain (the plant is strictly proper: y does not depend on the chain's input).
  auto plant_output = [&](const std::vector<double>& xs) {
    double in = 0.0;
    size_t at = 0;
    for (const Block& b : blocks) {
      in = b.out(&xs[at], in);
      at += b.a.size();
    }
    return in;
  };
  auto control = [&](const std::vector<double>& xs, double y) {
    return -k.Kp * y + k.Ki * xs[n] + (derivative ? k.Kd / k.Tf * (-y - xs[n + 1]) : 0.0);
  };
  std::vector<double> v_past;  // v = u + d at the steps (delay line)
  auto delayed = [&](long index) { return index < 0 ? 0.0 : v_past[size_t(index)]; };
  auto rhs = [&](const std::vector<double>& xs, long j, double fraction) {
    std::vector<double> dx(xs.size(), 0.0);
    const double y = plant_output(xs);
    const double v = line ? (1.0 - fraction) * delayed(j - m) + fraction * delayed(j - m + 1)
                          : control(xs, y) + 1.0;
    size_t at = 0;
    double in = v;
    for (const Block& b : blocks) {
      b.rhs(&xs[at], in, &dx[at]);
      in = b.out(&xs[at], in);
      at += b.a.size();
    }
    dx[n] = -y;
    if (derivative) dx[n + 1] = (-y - xs[n + 1]) / k.Tf;
    return dx;
  };
  std::vector<double> x(n + (derivative ? 2 : 1), 0.0);
  const long steps = std::lround(t_final / h);
  double iae = 0.0, y_prev = 0.0;
  auto axpy = [&](const std::vector<double>& dx, double s) {
    std::vector<double> r = x;
    for (size_t i = 0; i < x.size(); ++i) r[i] += s * dx[i];
    return r;
  };
  for (long j = 0; j < steps; ++j) {
    v_past.push_back(control(x, plant_output(x)) + 1.0);
    const auto k1 = rhs(x, j, 0.0);
    const auto k2 = rhs(axpy(k1, h / 2), j, 0.5);
    const auto k3 = rhs(axpy(k2, h / 2), j, 0.5);
    const auto k4 = rhs(axpy(k3, h), j, 1.0);
    for (size_t i = 0; i < x.size(); ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    const double y = plant_output(x);
    iae += 0.5 * h * (std::abs(y_prev) + std::abs(y));
    y_prev = y;
  }
  return iae;
}

struct Row {
  std::string plant;
  PidStructure structure;
  double ms_max, tuned_iae, simc_iae, amigo_iae;  // NaN: the rule violates the bound
};

std::vector<Plant> plants() {
  return {
      plant("1/(s+1)^2", {.time_constants = {1, 1}}, 0.0),
      plant("1/(s+1)^4", {.time_constants = {1, 1, 1, 1}}, 0.0),
      plant("e^-s/(1+0.1s)", {.time_constants = {0.1}}, 1.0),
      plant("e^-s/(1+s)", {.time_constants = {1.0}}, 1.0),
      plant("e^-s/(1+10s)", {.time_constants = {10.0}}, 1.0),
      plant("e^-s/(1+s)^2", {.time_constants = {1, 1}}, 1.0),
      plant("e^-s/(1+10s)^2", {.time_constants = {10, 10}}, 1.0),
      plant("1/((1+s)(1+0.2s)(1+0.04s)(1+0.008s))", {.time_constants = {1, 0.2, 0.04, 0.008}}, 0.0),
      plant("(1-s)/(1+s)^3",
            {.time_constants = {1, 1, 1}, .inverse_response_time_constants = {1.0}}, 0.0),
      plant("e^-s/s", {.time_constants = {}, .integrating = true}, 1.0),
  };
}

// One row of the batch: tunes, checks against the oracles above, and prints the row.
Row run_case(const Plant& P, PidStructure structure, double ms_max) {
  PidTuningOptions o;
  o.structure = structure;
  o.max_peak_sensitivity = ms_max;
  o.delay = P.delay;
  // Local searches only (from the rules and, for a PID, the PI), to keep the batch's CI cost down.
  o.global_evaluations = 0;
  o.local_evaluations = 100;
  const lti::StateSpace G = realize(P.description);
  ProcessModel whole = P.description;
  whole.delay += P.delay;
  const PidTuningOptions resolved = resolved_options(o, whole);
  const char* kind = structure == PidStructure::PI ? "PI" : "PID";
  Row row{P.name, structure, ms_max, NAN, NAN, NAN};
  PidTuningResult r;
  try {
    r = tune_pid(G, P.description, o);
  } catch (const NumericalError& e) {
    ADD_FAILURE() << P.name << " " << kind << " M_S <= " << ms_max << ": " << e.what();
    return row;
  }
  double T = 0.0;  // the plant's time scale, for the grid and the step
  for (double tau : whole.time_constants) T += tau;
  T += whole.delay;
  const double ms = exact_peak_sensitivity(P, r.pid, T);
  EXPECT_NEAR(r.evaluation.peak_sensitivity / ms, 1.0, 5e-3) << P.name << " " << kind;
  EXPECT_LE(ms, ms_max * (1.0 + 5e-3)) << P.name << " " << kind;
  double fastest = structure == PidStructure::PID ? resolved.Tf : T;
  for (double tau : whole.time_constants) fastest = std::min(fastest, tau);
  const double h = std::min(fastest / 40.0, P.delay > 0.0 ? P.delay / 200.0 : 1.0);
  const double iae = simulated_load_iae(P, r.pid, resolved.t_final, h, resolved.delay_pade_order);
  EXPECT_NEAR(r.evaluation.load_iae / iae, 1.0, 5e-3) << P.name << " " << kind;
  // With the delay exact (a delay line): the Pade's modelling error, reported in the table.
  const double exact_iae =
      P.delay > 0.0 ? simulated_load_iae(P, r.pid, resolved.t_final, h, 0) : iae;
  EXPECT_NEAR(r.evaluation.load_iae / exact_iae, 1.0, 0.1) << P.name << " " << kind;
  row.tuned_iae = r.evaluation.load_iae;
  for (const auto& b : r.baselines) {
    if (!b.evaluation.feasible || (b.rule != "SIMC" && b.rule != "AMIGO")) continue;
    (b.rule == "SIMC" ? row.simc_iae : row.amigo_iae) = b.evaluation.load_iae;
    EXPECT_LE(r.evaluation.load_iae, b.evaluation.load_iae * (1.0 + 1e-9)) << P.name << b.rule;
  }
  std::printf("| %s | %s | %.1f | %.4f | %.4f | %.4g | %.4g | %.4g | %.4g | %.4g |\n",
              P.name.c_str(), kind, ms_max, r.evaluation.peak_sensitivity, ms, row.tuned_iae, iae,
              exact_iae, row.simc_iae, row.amigo_iae);
  return row;
}

void run_batch(double ms_max) {
  std::printf(
      "| plant | | M_S,max | M_S | M_S exact delay | IAE | IAE RK4 (Pade) | IAE RK4 (delay line) "
      "| SIMC IAE | AMIGO IAE |\n");
  for (const Plant& P : plants())
    for (PidStructure s : {PidStructure::PI, PidStructure::PID}) run_case(P, s, ms_max);
}

}  // namespace

TEST(PidBenchmark, BatchAtPeakSensitivity14) {
  run_batch(1.4);
}
TEST(PidBenchmark, BatchAtPeakSensitivity20) {
  run_batch(2.0);
}

}  // namespace keelson::synthesis
