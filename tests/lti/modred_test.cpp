// State elimination (modred) and balanced residualisation (balred with Reduction::MatchDc):
// hand-residualised models, the DC gain kept exactly, the Liu & Anderson 1989 error bound
// against the recomputed error norm.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/norms.hpp"
#include "keelson/lti/reduction.hpp"
#include "test_systems.hpp"

namespace keelson::lti {
namespace {

using Eigen::MatrixXd;
using testing::expect_error_containing;

// 10/((s + 1)(s + 10)): x1' = -x1 + x2, x2' = -10 x2 + 10 u, y = x1.
StateSpace fast_and_slow() {
  return testing::make((MatrixXd(2, 2) << -1, 1, 0, -10).finished(),
                       (MatrixXd(2, 1) << 0, 10).finished(), (MatrixXd(1, 2) << 1, 0).finished(),
                       MatrixXd::Zero(1, 1));
}

TEST(Modred, ResidualisingTheFastStateByHand) {
  // x2' = 0 gives x2 = u: x1' = -x1 + u, the lag 1/(s + 1) with the same G(0) = 1.
  const StateSpace r = modred(fast_and_slow(), {1});
  ASSERT_EQ(r.num_states(), 1);
  EXPECT_EQ(r.A(0, 0), -1.0);
  EXPECT_EQ(r.B(0, 0), 1.0);
  EXPECT_EQ(r.C(0, 0), 1.0);
  EXPECT_EQ(r.D(0, 0), 0.0);
  EXPECT_EQ(r.states[0], "x1");
  // Truncation keeps (A11, B1, C1): B1 = 0, nothing reaches x1 any more.
  const StateSpace t = modred(fast_and_slow(), {1}, Reduction::Truncate);
  EXPECT_EQ(t.B(0, 0), 0.0);
  EXPECT_EQ(t.A(0, 0), -1.0);
}

TEST(Modred, DiscreteResidualisationKeepsGOfOne) {
  // x2[k+1] = x2[k] = 0.2 x2 + u gives x2 = 1.25 u: A_r = 0.5, B_r = 0.1 * 1.25, C_r = 1,
  // D_r = 1.25, and G_r(1) = 0.125/0.5 + 1.25 = 1.5 = G(1) (by hand: (I - A)^-1 B = [0.25; 1.25]).
  const StateSpace d = testing::make(
      (MatrixXd(2, 2) << 0.5, 0.1, 0, 0.2).finished(), (MatrixXd(2, 1) << 0, 1).finished(),
      (MatrixXd(1, 2) << 1, 1).finished(), MatrixXd::Zero(1, 1), 0.1);
  const StateSpace r = modred(d, {1});
  EXPECT_NEAR(r.A(0, 0), 0.5, 1e-15);
  EXPECT_NEAR(r.B(0, 0), 0.125, 1e-15);
  EXPECT_NEAR(r.D(0, 0), 1.25, 1e-15);
  EXPECT_NEAR(dc_gain(r)(0, 0), 1.5, 1e-14);
  EXPECT_NEAR(dc_gain(d)(0, 0), 1.5, 1e-14);
}

TEST(Modred, BalancedMatchDcKeepsTheDcGainAndTheErrorBound) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const int n = 6;
  MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  const double abscissa = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
  A -= (abscissa + 0.5) * MatrixXd::Identity(n, n);
  const StateSpace s =
      testing::make(A, MatrixXd::NullaryExpr(n, 2, [&] { return normal(rng); }),
                    MatrixXd::NullaryExpr(2, n, [&] { return normal(rng); }), MatrixXd::Zero(2, 2));
  const MatrixXd g0 = dc_gain(s);
  for (int order : {0, 1, 3}) {
    const BalancedReduction m = balred(s, order, Reduction::MatchDc);
    ASSERT_EQ(m.reduced.num_states(), order);
    EXPECT_LT((dc_gain(m.reduced) - g0).norm(), 1e-11 * g0.norm()) << order;
    StateSpace minus = m.reduced;
    minus.C = -minus.C;
    minus.D = -minus.D;
    EXPECT_LE(hinf_norm(parallel(s, minus)).value, m.error_bound + 1e-10) << order;
    // Truncation of the same order misses G(0) (so the check above can fail).
    const BalancedReduction t = balred(s, order);
    if (order > 0) {
      EXPECT_GT((dc_gain(t.reduced) - g0).norm(), 1e-6 * g0.norm()) << order;
    }
    EXPECT_EQ(t.error_bound, m.error_bound);
  }
}

TEST(Modred, BadRequestsAreNamed) {
  expect_error_containing<InputError>([] { modred(fast_and_slow(), {2}); },
                                      {"modred", "index 2", "[0, 1]"});
  expect_error_containing<InputError>(
      [] {
        modred(fast_and_slow(), {1, 1});
      },
      {"x2", "listed twice"});
  // An integrator among the eliminated states has no steady state to residualise to.
  const StateSpace integrating =
      testing::make((MatrixXd(2, 2) << -1, 1, 0, 0).finished(), MatrixXd::Ones(2, 1),
                    (MatrixXd(1, 2) << 1, 0).finished(), MatrixXd::Zero(1, 1));
  expect_error_containing<NumericalError>([&] { modred(integrating, {1}); },
                                          {"pole at s = 0", "truncation"});
  EXPECT_NO_THROW(modred(integrating, {1}, Reduction::Truncate));
}

// Four real modes, 0.1 .. 100 rad/s: sum_k c_k / (s + p_k).
StateSpace four_modes() {
  const Eigen::Vector4d p(0.1, 1.0, 10.0, 100.0), c(0.1, 1.0, 10.0, 100.0);
  return testing::make(MatrixXd((-p).asDiagonal()), MatrixXd::Ones(4, 1), c.transpose(),
                       MatrixXd::Zero(1, 1));
}

StateSpace negated(StateSpace s) {
  s.C = -s.C;
  s.D = -s.D;
  return s;
}

TEST(BalredWeighted, NoWeightsIsBalancedTruncation) {
  const BalancedReduction plain = balred(four_modes(), 2);
  const BalancedReduction weighted = balred_weighted(four_modes(), 2, nullptr, nullptr);
  EXPECT_LT((plain.hankel_singular_values - weighted.hankel_singular_values).norm(), 1e-12);
  for (double w : {0.0, 0.3, 3.0, 30.0})
    EXPECT_LT(std::abs(freqresp(plain.reduced, w)(0, 0) - freqresp(weighted.reduced, w)(0, 0)),
              1e-10)
        << w;
  EXPECT_TRUE(std::isnan(weighted.error_bound));
}

TEST(BalredWeighted, AnOutputWeightMovesTheErrorOutOfItsBand) {
  // W = 100 (s + 1)/(s + 100): 1 at low frequency, 100 above 100 rad/s. Weighted by W, the
  // error of the Enns reduction is smaller than that of plain balanced truncation (the
  // H-infinity norms of W (G - G_r), recomputed here).
  const StateSpace W =
      testing::make(MatrixXd::Constant(1, 1, -100.0), MatrixXd::Ones(1, 1),
                    MatrixXd::Constant(1, 1, -9900.0), MatrixXd::Constant(1, 1, 100.0));
  const StateSpace G = four_modes();
  for (int order : {1, 2}) {
    const StateSpace enns = balred_weighted(G, order, nullptr, &W).reduced;
    const StateSpace plain = balred(G, order).reduced;
    const double e_enns = hinf_norm(series(parallel(G, negated(enns)), W)).value;
    const double e_plain = hinf_norm(series(parallel(G, negated(plain)), W)).value;
    EXPECT_LT(e_enns, e_plain) << order;
  }
}

TEST(BalredWeighted, BadWeightsAreNamed) {
  expect_error_containing<InputError>(
      [] {
        const StateSpace W2 = StateSpace::gain(MatrixXd::Identity(2, 2));
        balred_weighted(four_modes(), 2, &W2, nullptr);
      },
      {"input weight must be 1x1, is 2x2"});
  expect_error_containing<NumericalError>(
      [] {
        const StateSpace U = testing::first_order(-1.0);
        balred_weighted(four_modes(), 2, nullptr, &U);
      },
      {"output weight", "not stable"});
}

}  // namespace
}  // namespace keelson::lti
