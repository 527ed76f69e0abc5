// H-infinity and H2 norms and balanced truncation: closed forms, Octave values, dense sweeps.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/matrix_equations.hpp"
#include "keelson/lti/norms.hpp"
#include "test_systems.hpp"

namespace keelson::lti {
namespace {

using Eigen::MatrixXd;
using testing::expect_error_containing;

// max over a log-spaced sweep of sigma_max: a lower bound on the H-infinity norm.
double sweep_peak(const lti::StateSpace& s, double w_lo, double w_hi, int points) {
  double peak = sigma(s, 0.0)[0];
  for (int k = 0; k < points; ++k) {
    const double w = w_lo * std::pow(w_hi / w_lo, k / (points - 1.0));
    peak = std::max(peak, sigma(s, w)[0]);
  }
  return peak;
}

TEST(LtiNorms, FirstOrderClosedForms) {
  const double a = 4.0;
  const HinfNorm n = hinf_norm(testing::first_order(a));
  EXPECT_NEAR(n.value, 1.0 / a, 1e-12);
  EXPECT_EQ(n.peak_frequency, 0.0);
  EXPECT_NEAR(h2_norm(testing::first_order(a)), 1.0 / std::sqrt(2 * a), 1e-15);
}

TEST(LtiNorms, LightlyDampedResonancePeak) {
  // |G| peaks at w = wn sqrt(1 - 2 zeta^2) with value 1/(2 zeta sqrt(1 - zeta^2)).
  for (double zeta : {0.3, 0.05, 0.005}) {
    const double wn = 1.7;
    const HinfNorm n = hinf_norm(testing::second_order(wn, zeta));
    const double expected = 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta));
    EXPECT_NEAR(n.value, expected, 3e-9 * expected) << zeta;
    // The peak is flat: its location is known to about sqrt(rel_tol).
    EXPECT_NEAR(n.peak_frequency, wn * std::sqrt(1 - 2 * zeta * zeta), 1e-4 * wn) << zeta;
    // H2: ||1/(s^2 + a1 s + a0)||_2^2 = 1/(2 a1 a0), so ||G||_2^2 = wn^4/(4 zeta wn^3) = wn/(4
    // zeta).
    EXPECT_NEAR(h2_norm(testing::second_order(wn, zeta)), std::sqrt(wn / (4 * zeta)),
                1e-12 * std::sqrt(wn / (4 * zeta)));
  }
}

TEST(LtiNorms, MimoMatchesOctaveAndSweep) {
  const lti::StateSpace s = testing::mimo4();
  const HinfNorm n = hinf_norm(s);
  // Octave [n, f] = norm(sys, inf, 1e-12) (its default tolerance is coarser, ~3e-7 low here).
  EXPECT_NEAR(n.value, 1.3887308503751505, 1e-9 * n.value);
  EXPECT_NEAR(n.peak_frequency, 1.0907831531291814, 1e-4);
  const double peak = sweep_peak(s, 1e-3, 1e3, 4000);
  EXPECT_LE(peak, n.value * (1 + 1e-9));
  EXPECT_GE(peak, n.value * (1 - 1e-4));
  EXPECT_NEAR(h2_norm(s), 1.136867862629009, 1e-12);  // Octave norm(sys, 2)
  // Peak at w = 0 and a D term (Octave: 1.6132052192921398 at 0).
  EXPECT_NEAR(hinf_norm(testing::mimo3()).value, 1.6132052192921398, 1e-8);
}

TEST(LtiNorms, RandomSystemsAgreeWithSweep) {
  // The value is attained (a singular value at the reported frequency) and no sweep point of a
  // fine grid exceeds it.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 6;
    MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
    const double abscissa = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
    A -= (abscissa + 0.05) * MatrixXd::Identity(n, n);  // lightly damped: a sharp peak
    const lti::StateSpace s =
        testing::make(A, MatrixXd::NullaryExpr(n, 2, [&] { return normal(rng); }),
                      MatrixXd::NullaryExpr(3, n, [&] { return normal(rng); }),
                      MatrixXd::NullaryExpr(3, 2, [&] { return 0.1 * normal(rng); }));
    const HinfNorm h = hinf_norm(s);
    EXPECT_NEAR(sigma(s, h.peak_frequency)[0], h.value, 1e-12 * h.value) << trial;
    const double peak = sweep_peak(s, 1e-3, 1e3, 3000);
    EXPECT_LE(peak, h.value * (1 + 1e-9)) << trial;
    EXPECT_GE(peak, h.value * 0.9) << trial;  // the grid can miss a sharp peak, not exceed it
  }
}

TEST(LtiNorms, DiscreteNormAgreesWithSweep) {
  const double Ts = 0.1;
  const lti::StateSpace d = c2d(testing::second_order(5.0, 0.02), Ts, Discretization::Zoh);
  const HinfNorm n = hinf_norm(d);
  const double peak = sweep_peak(d, 1e-2, std::numbers::pi / Ts, 20000);
  EXPECT_LE(peak, n.value * (1 + 1e-9));
  EXPECT_GE(peak, n.value * (1 - 1e-3));
  EXPECT_NEAR(sigma(d, n.peak_frequency)[0], n.value, 1e-9 * n.value);
  // Discrete H2 of y[k+1] = p y[k] + b u[k]: sum_k (b p^k)^2 = b^2 / (1 - p^2).
  const double p = 0.6, b = 2.0;
  const lti::StateSpace lag =
      testing::make(MatrixXd::Constant(1, 1, p), MatrixXd::Constant(1, 1, b), MatrixXd::Ones(1, 1),
                    MatrixXd::Zero(1, 1), 0.5);
  EXPECT_NEAR(h2_norm(lag), b / std::sqrt(1 - p * p), 1e-14);
}

TEST(LtiNorms, UndefinedNormsAreNumericalErrors) {
  const lti::StateSpace unstable = testing::first_order(-1.0);
  expect_error_containing<NumericalError>([&] { hinf_norm(unstable); },
                                          {"not stable", "pole 1", "left half-plane"});
  expect_error_containing<NumericalError>([&] { h2_norm(testing::mimo3()); },
                                          {"infinite", "D != 0"});
  expect_error_containing<InputError>([&] { hinf_norm(testing::first_order(1), 0.0); },
                                      {"rel_tol"});
}

TEST(LtiNorms, LinfOfUnstableModelsClosedForms) {
  // 1/(s - 1): |G(jw)| = 1/sqrt(1 + w^2), largest at w = 0.
  const HinfNorm first = linf_norm(testing::first_order(-1.0));
  EXPECT_NEAR(first.value, 1.0, 1e-12);
  EXPECT_EQ(first.peak_frequency, 0.0);
  // wn^2/(s^2 - 2 zeta wn s + wn^2), the mirror of a resonance in the right half-plane: the same
  // |G(jw)|, peak 1/(2 zeta sqrt(1 - zeta^2)) at wn sqrt(1 - 2 zeta^2).
  for (double zeta : {0.3, 0.05}) {
    const double wn = 2.0;
    const HinfNorm n = linf_norm(testing::second_order(wn, -zeta));
    const double expected = 1.0 / (2 * zeta * std::sqrt(1 - zeta * zeta));
    EXPECT_NEAR(n.value, expected, 3e-9 * expected) << zeta;
    EXPECT_NEAR(n.peak_frequency, wn * std::sqrt(1 - 2 * zeta * zeta), 1e-4 * wn) << zeta;
  }
  // Discrete 1/(z - 2): |G(e^{j theta})| = 1/|e^{j theta} - 2|, largest (1) at theta = 0.
  const lti::StateSpace d = testing::make(MatrixXd::Constant(1, 1, 2.0), MatrixXd::Ones(1, 1),
                                          MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1), 0.5);
  EXPECT_NEAR(linf_norm(d).value, 1.0, 1e-12);
  // A stable model: the H-infinity norm (Octave's value in MimoMatchesOctaveAndSweep).
  EXPECT_NEAR(linf_norm(testing::mimo4()).value, 1.3887308503751505, 1e-9 * 1.3887308503751505);
}

TEST(LtiNorms, LinfOfUnstableMimoAgreesWithDenseSweep) {
  // mimo4 with A replaced by -A' (poles mirrored into the right half-plane) and one entry
  // shifted: no point of a dense sweep exceeds the norm, and the sweep comes within 1e-4.
  lti::StateSpace s = testing::mimo4();
  s.A = (-s.A.transpose()).eval();  // not in place: A = -A' aliases
  s.A(2, 2) -= 5.0;  // not a mere mirror: poles 0.5 +- 1j, 10 and -3 (numpy.linalg.eigvals)
  ASSERT_FALSE(is_stable(s));
  const HinfNorm n = linf_norm(s);
  const double peak = sweep_peak(s, 1e-3, 1e3, 20000);
  EXPECT_LE(peak, n.value * (1 + 1e-9));
  EXPECT_GE(peak, n.value * (1 - 1e-4));
  EXPECT_NEAR(sigma(s, n.peak_frequency)[0], n.value, 1e-9 * n.value);
}

TEST(LtiNorms, LinfWithAPoleOnTheAxisIsInfinite) {
  // 4/(s^2 + 4): unbounded at w = 2. An uncontrollable integrator beside 1/(s + 2) is not a
  // pole of G = 1/(s + 2): finite, 1/2 at w = 0.
  const HinfNorm n = linf_norm(testing::second_order(2.0, 0.0));
  EXPECT_TRUE(std::isinf(n.value));
  EXPECT_NEAR(n.peak_frequency, 2.0, 1e-12);
  const lti::StateSpace cancelled =
      testing::make((MatrixXd(2, 2) << 0, 0, 0, -2).finished(), (MatrixXd(2, 1) << 0, 1).finished(),
                    (MatrixXd(1, 2) << 1, 1).finished(), MatrixXd::Zero(1, 1));
  EXPECT_NEAR(linf_norm(cancelled).value, 0.5, 1e-12);
}

TEST(LtiNorms, BalancedTruncationMatchesOctaveAndMeetsBound) {
  const lti::StateSpace s = testing::mimo4();
  const std::vector<double> octave_hsv{0.92483200794278275, 0.65772622903575495,
                                       0.24087345485723444, 0.032116719438514761};  // hsvd
  for (int order = 1; order <= 4; ++order) {
    const BalancedReduction r = balred(s, order);
    ASSERT_EQ(r.hankel_singular_values.size(), 4);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.hankel_singular_values(i), octave_hsv[i], 1e-12) << i;
    EXPECT_EQ(r.reduced.num_states(), order);
    double discarded = 0;
    for (int i = order; i < 4; ++i) discarded += octave_hsv[i];
    EXPECT_NEAR(r.error_bound, 2 * discarded, 1e-12);
    // The error system G - Gr, by its own H-infinity norm, within the bound (Glover 1984).
    lti::StateSpace minus_r = r.reduced;
    minus_r.C = -minus_r.C;
    minus_r.D = -minus_r.D;
    const lti::StateSpace error = parallel(s, minus_r);
    const double e = order == 4 ? sweep_peak(error, 1e-2, 1e2, 200) : hinf_norm(error).value;
    EXPECT_LE(e, r.error_bound + 1e-10) << "order " << order;
    // The reduced model is balanced: both gramians equal diag(hsv(0:order)).
    const MatrixXd& Ar = r.reduced.A;
    const MatrixXd hsv = r.hankel_singular_values.head(order).asDiagonal();
    testing::expect_matrix_near(lyap(Ar, r.reduced.B * r.reduced.B.transpose()), hsv, 1e-10,
                                "controllability gramian");
    testing::expect_matrix_near(lyap(Ar.transpose(), r.reduced.C.transpose() * r.reduced.C), hsv,
                                1e-10, "observability gramian");
  }
}

TEST(LtiNorms, BalancedTruncationBadRequests) {
  expect_error_containing<InputError>([] { balred(testing::mimo4(), 5); }, {"order 5", "[0, 4]"});
  expect_error_containing<NumericalError>([] { balred(testing::first_order(-2.0), 1); },
                                          {"balred", "not stable"});
  // Order above the minimal order: the extra Hankel singular values are zero.
  MatrixXd A(2, 2);
  A << -1, 0, 0, -2;
  const lti::StateSpace hidden = testing::make(
      A, MatrixXd::Ones(2, 1), (MatrixXd(1, 2) << 1, 0).finished(), MatrixXd::Zero(1, 1));
  expect_error_containing<InputError>([&] { balred(hidden, 2); },
                                      {"minimal order is 1", "minreal"});
}

}  // namespace
}  // namespace keelson::lti
