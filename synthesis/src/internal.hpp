// Helpers shared by the synthesis sources (not installed): mode tests, number formatting, the
// trapezoid error integrals of the PID tuning and NLopt's callback into a problem object.
#pragma once

#include <algorithm>
#include <complex>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace keelson::synthesis::internal {

inline std::string format_complex(std::complex<double> z) {
  std::ostringstream out;
  out.precision(6);
  out << z.real();
  if (z.imag() != 0.0) out << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "j";
  return out.str();
}

// Smallest singular value of [A - lambda I, B] (B has A's rows) or [A - lambda I; C] (C has
// A's columns), relative to the norm of the matrix: the Popov-Belevitch-Hautus test of
// controllability / observability of the mode lambda (zero: the mode is lost).
inline double pbh_margin(const Eigen::MatrixXd& A, const Eigen::MatrixXd& BC,
                         std::complex<double> lambda, bool stacked) {
  using Eigen::MatrixXcd;
  const Eigen::Index n = A.rows();
  const MatrixXcd shifted = A.cast<std::complex<double>>() - lambda * MatrixXcd::Identity(n, n);
  MatrixXcd M = stacked ? MatrixXcd(n + BC.rows(), n) : MatrixXcd(n, n + BC.cols());
  M << shifted, BC.cast<std::complex<double>>();  // the comma initialiser stacks by shape
  const double scale = std::max(1.0, M.norm());
  return Eigen::JacobiSVD<MatrixXcd>(M).singularValues().minCoeff() / scale;
}

// Trapezoid integral of t^power |e(t)| over the samples (power 0: IAE, 1: ITAE).
inline double trapezoid_abs(const std::vector<double>& t, const std::vector<double>& e, int power) {
  auto f = [&](size_t k) { return (power == 1 ? t[k] : 1.0) * std::abs(e[k]); };
  double s = 0.0;
  for (size_t k = 1; k < t.size(); ++k) s += 0.5 * (t[k] - t[k - 1]) * (f(k) + f(k - 1));
  return s;
}

// NLopt's C callback (nlopt_func) for a member function of the object passed as `data`, which
// takes the decision vector; the gradient argument is unused (derivative-free algorithms only).
template <class Problem, auto Member>
double nlopt_member(unsigned n, const double* x, double* /*gradient*/, void* data) {
  return (static_cast<Problem*>(data)->*Member)(std::vector<double>(x, x + n));
}

}  // namespace keelson::synthesis::internal
