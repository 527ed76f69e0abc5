// Pole placement (place.hpp). Oracles: hand-computed gains of a double integrator and of a
// companion form, scipy.signal.place_poles (scipy 1.10) for a single-input gain (unique) and the
// eigenvector condition number of a two-input design, and eig(A - B K) recomputed here.
#include "keelson/synthesis/place.hpp"

#include <complex>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "keelson/common/error.hpp"

namespace {

using keelson::InputError;
using keelson::lti::StateSpace;
using keelson::synthesis::acker;
using keelson::synthesis::place;
using cplx = std::complex<double>;

StateSpace plant(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double Ts = 0.0) {
  StateSpace p;
  p.A = A;
  p.B = B;
  p.C = Eigen::MatrixXd::Identity(A.rows(), A.rows());
  p.D = Eigen::MatrixXd::Zero(A.rows(), B.cols());
  p.Ts = Ts;
  return p;
}

// The largest distance from a requested pole to the nearest eigenvalue of A - B K (each
// eigenvalue used once), relative to max(1, |pole|): a second computation of the poles.
double pole_error(const StateSpace& p, const Eigen::MatrixXd& K, std::vector<cplx> requested) {
  const Eigen::VectorXcd eig = Eigen::EigenSolver<Eigen::MatrixXd>(p.A - p.B * K).eigenvalues();
  std::vector<bool> used(static_cast<size_t>(eig.size()), false);
  double worst = 0.0;
  for (cplx r : requested) {
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < eig.size(); ++i)
      if (!used[static_cast<size_t>(i)] &&
          (best < 0 || std::abs(eig(i) - r) < std::abs(eig(best) - r)))
        best = i;
    used[static_cast<size_t>(best)] = true;
    worst = std::max(worst, std::abs(eig(best) - r) / std::max(1.0, std::abs(r)));
  }
  return worst;
}

// scipy.signal.place_poles' documentation example (Kautsky, Nichols & Van Dooren 1985, 4x4).
Eigen::MatrixXd knv_A() {
  return (Eigen::MatrixXd(4, 4) << 1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0, 0.6750, 1.067,
          4.273, -6.654, 5.893, 0.0480, 4.273, 1.343, -2.104)
      .finished();
}
Eigen::MatrixXd knv_B() {
  return (Eigen::MatrixXd(4, 2) << 0, 5.679, 1.136, 1.136, 0, 0, -3.146, 0).finished();
}

TEST(Place, DoubleIntegratorByHand) {
  // s^2 + k2 s + k1 = (s + 1)(s + 2): K = [2, 3].
  const StateSpace p = plant((Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(),
                             (Eigen::MatrixXd(2, 1) << 0, 1).finished());
  for (const auto& d : {place(p, {-1.0, -2.0}), acker(p, {-1.0, -2.0})}) {
    EXPECT_NEAR(d.K(0, 0), 2.0, 1e-12);
    EXPECT_NEAR(d.K(0, 1), 3.0, 1e-12);
  }
}

TEST(Place, CompanionFormComplexPolesByHand) {
  // A - B K keeps the companion form: its last row is -(a + K); (s^2 + 2 s + 5)(s + 3) =
  // s^3 + 5 s^2 + 11 s + 15 against s^3 + 2 s^2 + 3 s + 4 gives K = [11, 8, 3].
  const StateSpace p = plant((Eigen::MatrixXd(3, 3) << 0, 1, 0, 0, 0, 1, -4, -3, -2).finished(),
                             (Eigen::MatrixXd(3, 1) << 0, 0, 1).finished());
  const std::vector<cplx> poles = {{-1, 2}, {-3, 0}, {-1, -2}};
  for (const auto& d : {place(p, poles), acker(p, poles)}) {
    EXPECT_NEAR(d.K(0, 0), 11.0, 1e-11);
    EXPECT_NEAR(d.K(0, 1), 8.0, 1e-11);
    EXPECT_NEAR(d.K(0, 2), 3.0, 1e-11);
    EXPECT_LT(pole_error(p, d.K, poles), 1e-12);
  }
}

TEST(Place, SingleInputGainMatchesScipy) {
  // scipy.signal.place_poles(knv_A, knv_B[:, :1], [-1+2j, -1-2j, -3, -4]).gain_matrix
  const StateSpace p = plant(knv_A(), knv_B().leftCols(1));
  const std::vector<cplx> poles = {{-1, 2}, {-1, -2}, {-3, 0}, {-4, 0}};
  const double scipy[4] = {2.4920222858143113, 1.4557294225490232, 0.22726833667860505,
                           1.373715392249111};
  for (const auto& d : {place(p, poles), acker(p, poles)}) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(d.K(0, k), scipy[k], 1e-10) << k;
    EXPECT_LT(pole_error(p, d.K, poles), 1e-10);
  }
}

TEST(Place, TwoInputsPlacesThePolesAsRobustlyAsScipy) {
  // scipy.signal.place_poles(knv_A, knv_B, P, method="YT"): cond(X) = 2.527468194428384; "KNV0"
  // with rtol 1e-12, maxiter 200: 2.5267341808985644 (K is not unique with two inputs: the
  // robust choice is the one whose eigenvectors are best conditioned).
  const StateSpace p = plant(knv_A(), knv_B());
  const std::vector<cplx> poles = {-0.2, -0.5, -5.0566, -8.6659};
  const auto d = place(p, poles);
  EXPECT_LT(pole_error(p, d.K, poles), 1e-10);
  EXPECT_LT(d.eigenvector_condition, 2.5275);
  EXPECT_GT(d.eigenvector_condition, 2.52);  // scipy KNV0 converges to 2.52673 from above
  // Complex poles with two inputs: scipy's YT (Tits & Yang 1996, "Globally convergent
  // algorithms for robust pole assignment by state feedback", IEEE TAC 41(10)) reaches cond(X) =
  // 5.675791801216618; the conjugate-pair step of method 0 here comes within 20 % (6.58).
  const std::vector<cplx> mixed = {{-1, 2}, {-1, -2}, {-3, 0}, {-4, 0}};
  const auto c = place(p, mixed);
  EXPECT_LT(pole_error(p, c.K, mixed), 1e-10);
  EXPECT_LT(c.eigenvector_condition, 5.676 * 1.2);
}

TEST(Place, RepeatedPoleUpToTheInputCountAndDiscrete) {
  // A double pole with two inputs, in a discrete plant (poles are z values).
  const StateSpace p = plant(knv_A(), knv_B(), 0.1);
  const std::vector<cplx> poles = {0.5, 0.5, 0.2, 0.1};
  const auto d = place(p, poles);
  EXPECT_LT(pole_error(p, d.K, poles), 1e-7);  // a double eigenvalue moves as sqrt(eps)
  // acker places a repeated pole of a single input: (s + 1)^2 on the double integrator.
  const StateSpace di = plant((Eigen::MatrixXd(2, 2) << 0, 1, 0, 0).finished(),
                              (Eigen::MatrixXd(2, 1) << 0, 1).finished());
  const auto a = acker(di, {-1.0, -1.0});
  EXPECT_NEAR(a.K(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(a.K(0, 1), 2.0, 1e-12);
}

void expect_input_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputError (expected '" << needle << "')";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Place, UncontrollablePairIsRefusedNamingTheMode) {
  const StateSpace p = plant((Eigen::MatrixXd(2, 2) << -1, 0, 0, -2).finished(),
                             (Eigen::MatrixXd(2, 1) << 1, 0).finished());
  expect_input_error([&] { place(p, {-3.0, -4.0}); }, "mode -2 is not moved");
  expect_input_error([&] { acker(p, {-3.0, -4.0}); }, "not controllable");
}

TEST(Place, PoleRepeatedBeyondTheInputCountIsRefused) {
  const StateSpace p = plant(knv_A(), knv_B());
  expect_input_error(
      [&] {
        place(p, {-1.0, -1.0, -1.0, -2.0});
      },
      "requested 3 times but B has rank 2");
}

TEST(Place, ComplexPoleWithoutItsConjugateIsRefused) {
  const StateSpace p = plant(knv_A(), knv_B());
  expect_input_error(
      [&] {
        place(p, {cplx(-1, 2), cplx(-1, 1), -3.0, -4.0});
      },
      "without its conjugate");
  expect_input_error(
      [&] {
        acker(plant(knv_A(), knv_B().leftCols(1)), {cplx(-1, 2), -2.0, -3.0, -4.0});
      },
      "without its conjugate");
}

TEST(Place, AStaticPlantHasNothingToPlace) {
  // No states: the empty gain (inputs x 0), no poles; any requested pole is one too many.
  const StateSpace gain = StateSpace::gain(Eigen::MatrixXd::Ones(1, 1));
  EXPECT_EQ(place(gain, {}).K.cols(), 0);
  EXPECT_EQ(acker(gain, {}).closed_loop_poles.size(), 0);
  expect_input_error([&] { place(gain, {-1.0}); }, "1 poles requested for a plant of 0 states");
}

TEST(Place, WrongCountAndAckerOnSeveralInputsAreRefused) {
  const StateSpace p = plant(knv_A(), knv_B());
  expect_input_error([&] { place(p, {-1.0, -2.0}); }, "2 poles requested for a plant of 4 states");
  expect_input_error([&] { acker(p, {-1.0, -2.0, -3.0, -4.0}); }, "use place");
}

}  // namespace
