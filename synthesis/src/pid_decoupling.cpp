// Static decoupling and the relative gain array (pid_decoupling.hpp).
#include "keelson/synthesis/pid_decoupling.hpp"

#include <cmath>
#include <string>

#include "keelson/common/error.hpp"
#include "keelson/linearize/lti.hpp"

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

Eigen::MatrixXd static_decoupler(const StateSpace& G) {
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

}  // namespace keelson::synthesis
