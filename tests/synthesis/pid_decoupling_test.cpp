// Static decoupling against the Wood-Berry column (Wood & Berry 1973): its steady-state RGA
// element lambda_11 = 1/(1 - g12 g21/(g11 g22)) = 2.01 (the value quoted by Skogestad &
// Postlethwaite 2005, sec. 3.4), the inverse DC gain making G(0) W the identity, and the RGA
// number of G W below that of G over the loops' bandwidth.
#include "keelson/synthesis/pid_decoupling.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/linearize/lti.hpp"
#include "keelson/linearize/transfer_function.hpp"
#include "keelson/synthesis/pid.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace keelson::synthesis {
namespace {

// k e^{-theta s}/(tau s + 1), the delay by a 4th-order Pade approximation.
StateSpace channel(double k, double tau, double theta) {
  return realize(ProcessModel{.gain = k, .time_constants = {tau}, .delay = theta}, 4);
}

// [[G11, G12], [G21, G22]] as one 2x2 model: the inputs fan out, the outputs add.
StateSpace wood_berry() {
  const StateSpace g[2][2] = {{channel(12.8, 16.7, 1.0), channel(-18.9, 21.0, 3.0)},
                              {channel(6.6, 10.9, 7.0), channel(-19.4, 14.4, 3.0)}};
  int n = 0;
  for (const auto& row : g)
    for (const auto& c : row) n += c.num_states();
  StateSpace G;
  G.A = Eigen::MatrixXd::Zero(n, n);
  G.B = Eigen::MatrixXd::Zero(n, 2);
  G.C = Eigen::MatrixXd::Zero(2, n);
  G.D = Eigen::MatrixXd::Zero(2, 2);
  int offset = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      const StateSpace& c = g[i][j];
      const int m = c.num_states();
      G.A.block(offset, offset, m, m) = c.A;
      G.B.block(offset, j, m, 1) = c.B;
      G.C.block(i, offset, 1, m) = c.C;
      G.D(i, j) = c.D(0, 0);
      offset += m;
    }
  assign_default_names(G);
  return G;
}

TEST(StaticDecoupler, WoodBerrySteadyStateRga) {
  const StateSpace G = wood_berry();
  const Eigen::MatrixXcd L = relative_gain_array(lti::dc_gain(G).cast<std::complex<double>>());
  const double lambda = 1.0 / (1.0 - (-18.9 * 6.6) / (12.8 * -19.4));
  EXPECT_NEAR(L(0, 0).real(), lambda, 1e-9);
  EXPECT_NEAR(lambda, 2.01, 5e-3);                  // the published value
  EXPECT_NEAR(L(0, 1).real(), 1.0 - lambda, 1e-9);  // rows and columns sum to 1
  const Eigen::MatrixXd W = static_decoupler(G);
  EXPECT_LT((lti::dc_gain(G) * W - Eigen::Matrix2d::Identity()).norm(), 1e-12);
}

TEST(StaticDecoupler, ReducesTheInteractionOverTheLoopBandwidth) {
  // Loops of Wood-Berry close around 0.1-0.3 rad/s (delays 1-7 s); below that the decoupled
  // plant is nearly diagonal. At w = 0 the RGA number falls from 4 (lambda - 1) = 4.04 to 0.
  const StateSpace G = wood_berry();
  const Eigen::MatrixXd W = static_decoupler(G);
  const double lambda = 1.0 / (1.0 - (-18.9 * 6.6) / (12.8 * -19.4));
  EXPECT_NEAR(rga_number(lti::freqresp(G, 0.0)), 4.0 * (lambda - 1.0), 1e-9);
  for (double w : log_frequencies(1e-3, 0.1, 20)) {
    const Eigen::MatrixXcd Gw = lti::freqresp(G, w);
    EXPECT_LT(rga_number(Gw * W), rga_number(Gw)) << "w = " << w;
  }
  EXPECT_LT(rga_number(lti::freqresp(G, 1e-3) * W), 1e-2);
}

TEST(StaticDecoupler, IntegratingOrSingularPlantsAreNumericalErrors) {
  const StateSpace integrator =
      lti::ss(lti::TransferFunction{Eigen::VectorXd::Ones(1), Eigen::Vector2d(1.0, 0.0)});
  EXPECT_THROW(static_decoupler(integrator), NumericalError);
  Eigen::MatrixXd rank1(2, 2);
  rank1 << 1.0, 2.0, 2.0, 4.0;
  EXPECT_THROW(static_decoupler(StateSpace::gain(rank1)), NumericalError);
  EXPECT_THROW(static_decoupler(StateSpace::gain(Eigen::MatrixXd::Ones(2, 3))), InputError);
}

}  // namespace
}  // namespace keelson::synthesis
