// Lyapunov and Sylvester solvers: Octave reference values, residuals on random and badly scaled
// problems, and the singular cases.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "keelson/common/error.hpp"
#include "keelson/lti/matrix_equations.hpp"
#include "test_systems.hpp"

namespace keelson::lti {
namespace {

using Eigen::MatrixXd;
using testing::expect_error_containing;
using testing::expect_matrix_near;

MatrixXd fixture_A() {
  return testing::mimo3().A;
}

MatrixXd fixture_Q() {
  MatrixXd Q(3, 3);
  Q << 2, 0.5, 0, 0.5, 1, 0.2, 0, 0.2, 3;
  return Q;
}

TEST(LtiMatrixEquations, LyapMatchesOctave) {
  MatrixXd expected(3, 3);  // Octave lyap(A, Q)
  expected << 1.078750699629057, 0.1145288300085601, 0.10743142312387938, 0.1145288300085601,
      0.28721448928082072, 0.12024051056506554, 0.10743142312387938, 0.12024051056506554,
      0.44121527942676309;
  expect_matrix_near(lyap(fixture_A(), fixture_Q()), expected, 1e-13, "lyap");
}

TEST(LtiMatrixEquations, DlyapMatchesOctave) {
  MatrixXd Ad(3, 3), expected(3, 3);
  Ad << 0.5, 0.2, 0, -0.1, 0.8, 0.3, 0, 0.05, -0.6;
  expected << 3.1721811655270225, 1.301597226185101, 0.081576792125396716, 1.301597226185101,
      2.9704107227060477, -0.36504826567772963, 0.081576792125396716, -0.36504826567772963,
      4.7333264417928573;  // Octave dlyap(Ad, Q)
  expect_matrix_near(dlyap(Ad, fixture_Q()), expected, 1e-13, "dlyap");
}

TEST(LtiMatrixEquations, SylvesterMatchesOctave) {
  MatrixXd B(2, 2), C(3, 2), expected(3, 2);
  B << -1, 0.3, 0.2, -4;
  C << 1, 2, 3, 4, 5, 6;
  expected << -1.0169826447760144, -0.58061178761420118, -1.336519572084625, -0.84218022114949576,
      -1.2479157299343824, -0.88437017031726994;  // Octave lyap(A, B, -C)
  expect_matrix_near(sylvester(fixture_A(), B, C), expected, 1e-13, "sylvester");
}

// Normwise relative residuals: the backward-error measure Bartels-Stewart guarantees.
double lyap_residual(const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  return (A * X + X * A.transpose() + Q).norm() / (2 * A.norm() * X.norm() + Q.norm());
}
double dlyap_residual(const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  return (A * X * A.transpose() - X + Q).norm() /
         (A.squaredNorm() * X.norm() + X.norm() + Q.norm());
}
double sylvester_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C,
                          const MatrixXd& X) {
  return (A * X + X * B - C).norm() / ((A.norm() + B.norm()) * X.norm() + C.norm());
}

// A random matrix with eigenvalues in the open left half-plane (shifted by its spectral
// abscissa), optionally similarity-scaled by diag(10^-2 .. 10^2), so entries span 1e-4..1e4.
MatrixXd random_stable(int n, std::mt19937& rng, bool badly_scaled) {
  std::normal_distribution<double> normal;
  MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return normal(rng); });
  const double abscissa = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
  A -= (abscissa + 0.5) * MatrixXd::Identity(n, n);
  if (!badly_scaled) return A;
  const Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(n, -2.0, 2.0).unaryExpr([](double e) {
    return std::pow(10.0, e);
  });
  return s.asDiagonal() * A * s.cwiseInverse().asDiagonal();
}

TEST(LtiMatrixEquations, RandomAndBadlyScaledResiduals) {
  std::mt19937 rng(20240601);
  for (bool badly_scaled : {false, true}) {
    for (int trial = 0; trial < 5; ++trial) {
      const int n = 3 + 2 * trial;
      const MatrixXd A = random_stable(n, rng, badly_scaled);
      const MatrixXd R = MatrixXd::Random(n, n);
      const MatrixXd Q = R * R.transpose();
      EXPECT_LT(lyap_residual(A, Q, lyap(A, Q)), 1e-10) << "n " << n << " scaled " << badly_scaled;
      // A / (1.1 rho(A)) has spectral radius < 1: a valid Stein equation.
      const double rho = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
      const MatrixXd Ad = A / (1.1 * rho);
      EXPECT_LT(dlyap_residual(Ad, Q, dlyap(Ad, Q)), 1e-10) << "n " << n;
      const MatrixXd B = random_stable(n + 1, rng, badly_scaled);
      const MatrixXd C = MatrixXd::Random(n, n + 1) * 1e3;
      EXPECT_LT(sylvester_residual(A, B, C, sylvester(A, B, C)), 1e-10) << "n " << n;
    }
  }
}

// The real Schur form has 2x2 blocks for complex pairs: a matrix with two complex pairs and
// three real poles, checked against the Kronecker form of each equation solved by dense LU (a
// second method): vec(A X + X A') = (I kron A + A kron I) vec(X), vec(A X A') = (A kron A)
// vec(X), vec(A X + X B) = (I kron A + B' kron I) vec(X).
MatrixXd kron(const MatrixXd& P, const MatrixXd& Q) {
  MatrixXd K(P.rows() * Q.rows(), P.cols() * Q.cols());
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (Eigen::Index j = 0; j < P.cols(); ++j)
      K.block(i * Q.rows(), j * Q.cols(), Q.rows(), Q.cols()) = P(i, j) * Q;
  return K;
}

MatrixXd unvec(const Eigen::VectorXd& v, Eigen::Index rows) {
  return Eigen::Map<const MatrixXd>(v.data(), rows, v.size() / rows);
}

TEST(LtiMatrixEquations, ComplexPairsMatchTheKroneckerSolution) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  MatrixXd D = MatrixXd::Zero(7, 7);  // poles -0.3 +- 2j, -1 +- 0.5j, -0.2, -1.5, -4
  D.block(0, 0, 2, 2) << -0.3, 2, -2, -0.3;
  D.block(2, 2, 2, 2) << -1, 0.5, -0.5, -1;
  D.diagonal().tail(3) << -0.2, -1.5, -4;
  const MatrixXd V = MatrixXd::NullaryExpr(7, 7, [&] { return normal(rng); });
  const MatrixXd A = V * D * V.inverse();
  const MatrixXd R = MatrixXd::NullaryExpr(7, 7, [&] { return normal(rng); });
  const MatrixXd Q = R * R.transpose();
  const MatrixXd I = MatrixXd::Identity(7, 7);
  const Eigen::Map<const Eigen::VectorXd> q(Q.data(), Q.size());
  const MatrixXd X_lyap = unvec((kron(I, A) + kron(A, I)).fullPivLu().solve(-q), 7);
  EXPECT_LT((lyap(A, Q) - X_lyap).norm() / X_lyap.norm(), 1e-12);
  const MatrixXd Ad = A / 4.5;  // spectral radius 0.9
  const MatrixXd X_dlyap =
      unvec((MatrixXd::Identity(49, 49) - kron(Ad, Ad)).fullPivLu().solve(q), 7);
  EXPECT_LT((dlyap(Ad, Q) - X_dlyap).norm() / X_dlyap.norm(), 1e-12);
  const MatrixXd B = A.topLeftCorner(4, 4).transpose() + 3.0 * MatrixXd::Identity(4, 4);
  const MatrixXd C = R.leftCols(4);
  const Eigen::Map<const Eigen::VectorXd> c(C.data(), C.size());
  const MatrixXd X_syl =
      unvec((kron(MatrixXd::Identity(4, 4), A) + kron(B.transpose(), I)).fullPivLu().solve(c), 7);
  EXPECT_LT((sylvester(A, B, C) - X_syl).norm() / X_syl.norm(), 1e-12);
}

TEST(LtiMatrixEquations, SingularEquationsAreNumericalErrors) {
  // An integrator: lambda + lambda = 0.
  expect_error_containing<NumericalError>([] { lyap(MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1)); },
                                          {"lyap", "singular"});
  MatrixXd A(2, 2), B(1, 1);
  A << 1, 0, 0, -2;
  B << -1;  // lambda(A) = 1 and lambda(B) = -1 sum to zero
  expect_error_containing<NumericalError>([&] { sylvester(A, B, MatrixXd::Ones(2, 1)); },
                                          {"sylvester", "singular", "sum to"});
  expect_error_containing<NumericalError>(
      [] { dlyap(MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2)); },
      {"dlyap", "singular", "unit circle"});
}

TEST(LtiMatrixEquations, SizeMismatchIsInputError) {
  expect_error_containing<InputError>(
      [] { lyap(MatrixXd::Identity(2, 2), MatrixXd::Identity(3, 3)); }, {"lyap", "Q is 3x3"});
  expect_error_containing<InputError>(
      [] { sylvester(MatrixXd::Identity(2, 2), MatrixXd::Identity(3, 3), MatrixXd::Ones(3, 2)); },
      {"sylvester", "C is 3x2", "expected 2x3"});
  expect_error_containing<InputError>([] { dlyap(MatrixXd::Ones(2, 3), MatrixXd::Ones(2, 2)); },
                                      {"dlyap", "A must be square"});
}

}  // namespace
}  // namespace keelson::lti
