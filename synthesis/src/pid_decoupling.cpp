// Static decoupling (inverse DC gain, ALIGN at a crossover) and the relative gain array
// (pid_decoupling.hpp).
#include "keelson/synthesis/pid_decoupling.hpp"

#include <cmath>
#include <string>

#include "keelson/common/error.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace keelson::synthesis {

Eigen::MatrixXcd relative_gain_array(const Eigen::MatrixXcd& G) {
  if (G.rows() != G.cols() || G.rows() == 0)
    throw InputError("relative_gain_array: the plant must be square, is " +
                     std::to_string(G.rows()) + "x" + std::to_string(G.cols()));
  const Eigen::FullPivLU<Eigen::MatrixXcd> lu(G);
  if (!lu.isInvertible())
    throw NumericalError("relative_gain_array: G is singular, so its RGA does not exist");
  return G.cwiseProduct(lu.inverse().transpose());
}

double rga_number(const Eigen::MatrixXcd& G) {
  const Eigen::MatrixXcd L = relative_gain_array(G);
  return (L - Eigen::MatrixXcd::Identity(L.rows(), L.cols())).cwiseAbs().sum();
}

Eigen::MatrixXd static_decoupler(const lti::StateSpace& G) {
  G.validate("static_decoupler: plant");
  if (G.num_inputs() != G.num_outputs() || G.is_discrete())
    throw InputError("static_decoupler: the plant must be square and continuous, is " +
                     std::to_string(G.num_outputs()) + "x" + std::to_string(G.num_inputs()));
  const Eigen::MatrixXd G0 = lti::dc_gain(G);  // NumericalError with a pole at 0
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(G0);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv(sv.size() - 1) > 1e-12 * sv(0)))
    throw NumericalError(
        "static_decoupler: G(0) is singular (condition number " +
        std::to_string(sv(0) / sv(sv.size() - 1)) +
        "): some output combination cannot be held at steady state; decouple at another "
        "frequency or pair fewer loops");
  return G0.inverse();
}

namespace {

void require_square_continuous(const lti::StateSpace& G, const std::string& what) {
  G.validate(what + ": plant");
  if (G.num_inputs() != G.num_outputs() || G.is_discrete())
    throw InputError(what + ": the plant must be square and continuous, is " +
                     std::to_string(G.num_outputs()) + "x" + std::to_string(G.num_inputs()));
}

}  // namespace

Eigen::MatrixXd align(const Eigen::MatrixXcd& G, const Eigen::MatrixXd& reference) {
  const Eigen::Index n = G.rows();
  if (G.cols() != n || n == 0)
    throw InputError("align: the matrix must be square, is " + std::to_string(G.rows()) + "x" +
                     std::to_string(G.cols()));
  if (reference.size() > 0 && (reference.rows() != n || reference.cols() != n))
    throw InputError("align: the reference must have G's size");
  Eigen::MatrixXd M(2 * n, n);
  M << G.real(), G.imag();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(M);
  if (qr.rank() < n)
    throw NumericalError(
        "align: [Re G; Im G] is rank deficient, G has no real approximate inverse");
  Eigen::MatrixXd W(n, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    // Target e^{j theta} e_k = cos theta E.col(0) + sin theta E.col(1) in real coordinates.
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(2 * n, 2);
    E(k, 0) = 1.0;
    E(n + k, 1) = 1.0;
    const Eigen::MatrixXd X = qr.solve(E);  // least squares w for each of the two targets
    const Eigen::MatrixXd R = E - M * X;    // residuals, linear in (cos theta, sin theta)
    const Eigen::Matrix2d Q = R.transpose() * R;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(Q);
    Eigen::Vector2d v = eig.eigenvectors().col(0);  // smallest eigenvalue: best unit phasor
    Eigen::VectorXd w = X * v;
    const bool flip = reference.size() > 0 ? w.dot(reference.col(k)) < 0.0 : v(0) < 0.0;
    W.col(k) = flip ? Eigen::VectorXd(-w) : w;
  }
  return W;
}

Eigen::MatrixXd crossover_decoupler(const lti::StateSpace& G, double w_c) {
  require_square_continuous(G, "crossover_decoupler");
  if (!(w_c > 0.0) || !std::isfinite(w_c))
    throw InputError("crossover_decoupler: the crossover frequency w_c must be > 0 [rad/s]");
  // ALIGN's columns change continuously with w; following them from four decades below w_c
  // (nearly the DC inverse) fixes the sign of each the way the steady state does.
  const std::vector<double> w = log_frequencies(1e-4 * w_c, w_c, 200);
  const lti::FrequencyResponse Gw(G, "crossover_decoupler");
  Eigen::MatrixXd W = align(Gw(w.front()));
  for (double x : w) W = align(Gw(x), W);
  return W;
}

}  // namespace keelson::synthesis
