// Gain- and phase-margin constraints of the PID tuner against a brute-force crossover search on
// a dense grid (independent of the optimiser's grid and of loop_margins' bisection), and the
// PID cascade against its transfer functions written out by hand: the outer plant T_inner/s and
// the controller u = C_i,r (C_o,r r - C_o,y y_o) - C_i,y y_i.
#include <cmath>
#include <complex>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/pid.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace keelson::synthesis {
namespace {

using Complex = std::complex<double>;

// C_r(s), C_y(s) of the 2-DOF parallel form u = C_r r - C_y y (pid.hpp).
Complex reference_channel(const Pid& p, Complex s) {
  return p.Kp * p.b + p.Ki / s + p.Kd * p.c * s / (p.Tf * s + 1.0);
}
Complex feedback_channel(const Pid& p, Complex s) {
  return p.Kp + p.Ki / s + p.Kd * s / (p.Tf * s + 1.0);
}

struct BruteMargins {
  double log_gm = INFINITY, pm = INFINITY;
};

// Crossovers of L = G C on 200 000 log-spaced points, each located to the nearer grid point.
BruteMargins brute_margins(const lti::StateSpace& G, const Pid& pid) {
  BruteMargins m;
  const std::vector<double> w = log_frequencies(1e-4, 1e3, 200000);
  Complex prev;
  for (size_t k = 0; k < w.size(); ++k) {
    const Complex L = lti::freqresp(G, w[k])(0, 0) * feedback_channel(pid, Complex(0.0, w[k]));
    if (k > 0) {
      if ((prev.imag() < 0) != (L.imag() < 0) && L.real() < 0)
        m.log_gm = std::min(m.log_gm, std::abs(std::log(-L.real())));
      if ((std::abs(prev) < 1) != (std::abs(L) < 1)) m.pm = std::min(m.pm, std::abs(std::arg(-L)));
    }
    prev = L;
  }
  return m;
}

TEST(PidMarginConstraints, GainAndPhaseMarginBoundsHoldAndBind) {
  const ProcessModel p{.time_constants = {1.0, 1.0, 1.0, 1.0}};
  const lti::StateSpace G = realize(p);
  PidTuningOptions o;
  o.max_peak_sensitivity = 2.0;  // loose: alone it allows GM < 3 and PM < 50 deg
  o.global_evaluations = 300;
  const PidTuningResult loose = tune_pid(G, p, o);
  const BruteMargins bl = brute_margins(G, loose.pid);
  // The bounds below must cut the loose optimum off, else the test proves nothing.
  ASSERT_TRUE(bl.log_gm < std::log(3.0) || bl.pm < 50.0 * M_PI / 180.0)
      << "GM " << std::exp(bl.log_gm) << " PM " << bl.pm * 180 / M_PI;

  o.min_gain_margin = 3.0;
  o.min_phase_margin = 50.0 * M_PI / 180.0;
  const PidTuningResult r = tune_pid(G, p, o);
  const BruteMargins b = brute_margins(G, r.pid);
  EXPECT_GE(b.log_gm, std::log(3.0) * (1.0 - 1e-3));
  EXPECT_GE(b.pm, 50.0 * M_PI / 180.0 * (1.0 - 1e-3));
  const LoopMargins m = loop_margins(lti::series(pid_loop_controller(r.pid), G));
  EXPECT_NEAR(std::abs(std::log(m.gain_margin)), b.log_gm, 1e-3);
  EXPECT_NEAR(m.phase_margin, b.pm, 1e-3);
  // At least one margin bound is active (within 2%) and reported as such; the price is IAE.
  EXPECT_TRUE(b.log_gm < std::log(3.0) * 1.02 || b.pm < 50.0 * M_PI / 180.0 * 1.02);
  bool reported = false;
  for (const auto& a : r.active_constraints)
    reported |= a.rfind("GM", 0) == 0 || a.rfind("PM", 0) == 0;
  EXPECT_TRUE(reported);
  EXPECT_GT(r.evaluation.iae, loose.evaluation.iae);
}

TEST(PidMarginConstraints, BadBoundsAreRejected) {
  const ProcessModel p{.time_constants = {1.0}};
  PidTuningOptions o;
  o.min_gain_margin = 0.8;
  EXPECT_THROW(tune_pid(realize(p), p, o), InputError);
  o.min_gain_margin = 0.0;
  o.min_phase_margin = 4.0;  // > pi rad
  EXPECT_THROW(tune_pid(realize(p), p, o), NumericalError);
}

// u -> y_inner = 1/(s - 0.5) (a directionally unstable yaw rate), y_outer = y_inner / s.
lti::StateSpace unstable_rate_and_angle() {
  lti::StateSpace G;
  G.A = (Eigen::Matrix2d() << 0.5, 0.0, 1.0, 0.0).finished();
  G.B = Eigen::Vector2d(1.0, 0.0);
  G.C = Eigen::Matrix2d::Identity();
  G.D = Eigen::Vector2d::Zero();
  G.states = {"r", "psi"};
  G.inputs = {"delta_r"};
  G.outputs = {"r", "psi"};
  return G;
}

TEST(PidCascade, OuterPlantIsTheClosedInnerLoopThenTheIntegrator) {
  const lti::StateSpace G = unstable_rate_and_angle();
  const Pid inner{.Kp = 2.0, .Ki = 0.7, .Kd = 0.1, .Tf = 0.05, .b = 0.6};
  const lti::StateSpace outer = cascade_outer_plant(G, inner);
  for (double w : {0.01, 0.3, 1.0, 7.0, 50.0}) {
    const Complex s(0.0, w), g = 1.0 / (s - 0.5);
    const Complex t = g * reference_channel(inner, s) / (1.0 + g * feedback_channel(inner, s));
    const Complex got = lti::freqresp(outer, w)(0, 0);
    EXPECT_LT(std::abs(got - t / s), 1e-9 * std::abs(t / s)) << w;
  }
}

TEST(PidCascade, ControllerIsInnerOfOuterMinusInnerFeedback) {
  const PidCascade c{.outer = {.Kp = 0.8, .Ki = 0.05, .Kd = 0.3, .Tf = 0.2, .b = 0.9, .c = 0.1},
                     .inner = {.Kp = 2.0, .Ki = 0.7, .Kd = 0.1, .Tf = 0.05, .b = 0.6}};
  const lti::StateSpace k = pid_cascade_state_space(c);
  for (double w : {0.02, 0.5, 3.0, 40.0}) {
    const Complex s(0.0, w);
    const Complex ci_r = reference_channel(c.inner, s);
    const Eigen::MatrixXcd got = lti::freqresp(k, w);
    const Complex want[3] = {ci_r * reference_channel(c.outer, s),
                             -ci_r * feedback_channel(c.outer, s), -feedback_channel(c.inner, s)};
    for (int j = 0; j < 3; ++j)
      EXPECT_LT(std::abs(got(0, j) - want[j]), 1e-9 * std::abs(want[j])) << w << " " << j;
  }
}

// Inner then outer on the unstable plant: both loops meet their M_S bound (Hamiltonian-free
// check: the closed loops' poles and a dense grid), and the whole cascade around G is stable.
TEST(PidCascade, TunesAnUnstableRatePlantInnerThenOuter) {
  const lti::StateSpace G = unstable_rate_and_angle();
  PidTuningOptions inner, outer;
  inner.structure = outer.structure = PidStructure::PI;
  inner.max_peak_sensitivity = outer.max_peak_sensitivity = 1.7;
  inner.global_evaluations = outer.global_evaluations = 300;
  const PidCascadeTuning t = tune_pid_cascade(G, inner, outer, 0.025);
  auto peak_s = [](const lti::StateSpace& plant, const Pid& pid) {
    double peak = 0.0;
    for (double w : log_frequencies(1e-4, 1e3, 20000)) {
      const Complex L = lti::freqresp(plant, w)(0, 0) * feedback_channel(pid, Complex(0.0, w));
      peak = std::max(peak, 1.0 / std::abs(1.0 + L));
    }
    return peak;
  };
  const lti::StateSpace G_delayed = lti::series(pade(0.025, 2), G);
  lti::StateSpace g_inner = G_delayed;
  g_inner.C = G_delayed.C.row(0);
  g_inner.D = G_delayed.D.row(0);
  g_inner.outputs = {"r"};
  EXPECT_LE(peak_s(g_inner, t.inner.pid), 1.7 * (1.0 + 1e-6));
  EXPECT_LE(peak_s(t.outer_plant, t.outer.pid), 1.7 * (1.0 + 1e-6));
  // The whole loop: G (two outputs) closed with the cascade on (0 reference, psi, r).
  lti::StateSpace k = pid_cascade_state_space({t.outer.pid, t.inner.pid});
  lti::StateSpace fb = k;  // y = [r, psi] -> u = -(K_y_outer psi + K_y_inner r), negative feedback
  fb.B = Eigen::MatrixXd(k.num_states(), 2);
  fb.B << k.B.col(2), k.B.col(1);
  fb.D = Eigen::MatrixXd(1, 2);
  fb.D << -k.D(0, 2), -k.D(0, 1);
  fb.C = -k.C;
  fb.inputs = {"r", "psi"};
  EXPECT_LT(closed_loop_poles(G_delayed, fb).real().maxCoeff(), 0.0);
}

// A plant input delay in a cascade (inner.delay): u -> q = e^{-0.3 s}/(s + 1), theta' = q. The
// inner loop's M_S with the EXACT delay, and the outer loop's with the exact delay inside the
// inner loop, P_o = e^{-0.3 s} G_i C_r/(1 + e^{-0.3 s} G_i C_y)/s, both by a closed-form sweep
// here; the inner PI tuned without the delay breaks its bound with it (else the test proves
// nothing). The hold Ts/2 = 0.025 s is in both, as tuned (its 2nd-order Pade). The outer plant
// holds the input delay's 6th-order Pade: its M_S agrees with the exact one
// to 1 %.
TEST(PidCascade, AnInputDelayIsExactInTheInnerLoopAndInsideTheOuterPlant) {
  lti::StateSpace G;
  G.A = (Eigen::MatrixXd(2, 2) << -1, 0, 1, 0).finished();
  G.B = (Eigen::MatrixXd(2, 1) << 1, 0).finished();
  G.C = Eigen::MatrixXd::Identity(2, 2);
  G.D = Eigen::MatrixXd::Zero(2, 1);
  G.inputs = {"u"};
  G.outputs = {"q", "theta"};
  G.states = {"q", "theta"};
  PidTuningOptions inner, outer;
  inner.structure = outer.structure = PidStructure::PI;
  inner.max_peak_sensitivity = outer.max_peak_sensitivity = 1.5;
  inner.global_evaluations = outer.global_evaluations = 300;
  const double hold = 0.025;  // the sample-and-hold, by its 2nd-order Pade as tuned
  const PidCascadeTuning blind = tune_pid_cascade(G, inner, outer, hold);
  inner.delay = 0.3;
  const PidCascadeTuning t = tune_pid_cascade(G, inner, outer, hold);
  auto peaks = [](const PidCascadeTuning& c) {
    double inner_peak = 0.0, outer_peak = 0.0;
    for (double w : log_frequencies(1e-4, 1e3, 40000)) {
      const Complex s(0.0, w), x = s * 0.025;
      const Complex Gi = std::exp(-0.3 * s) / (s + 1.0) * (1.0 - x / 2.0 + x * x / 12.0) /
                         (1.0 + x / 2.0 + x * x / 12.0);
      const Complex Cy = feedback_channel(c.inner.pid, s), Cr = reference_channel(c.inner.pid, s);
      const Complex Po = Gi * Cr / (1.0 + Gi * Cy) / s;
      inner_peak = std::max(inner_peak, 1.0 / std::abs(1.0 + Gi * Cy));
      outer_peak =
          std::max(outer_peak, 1.0 / std::abs(1.0 + Po * feedback_channel(c.outer.pid, s)));
    }
    return std::pair{inner_peak, outer_peak};
  };
  const auto [inner_peak, outer_peak] = peaks(t);
  EXPECT_LE(inner_peak, 1.5 * (1.0 + 1e-3));
  EXPECT_NEAR(outer_peak, t.outer.evaluation.peak_sensitivity, 1e-2 * outer_peak);
  EXPECT_LE(outer_peak, 1.5 * 1.01);
  EXPECT_GT(peaks(blind).first, 1.6);
  outer.delay = 0.3;  // the delay is the inner loop's
  EXPECT_THROW(tune_pid_cascade(G, inner, outer, hold), InputError);
}

}  // namespace
}  // namespace keelson::synthesis
