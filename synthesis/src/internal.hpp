// Helpers shared by the synthesis sources (not installed): mode tests, number formatting, the
// trapezoid error integrals of the PID tuning and NLopt's callback into a problem object.
#pragma once

#include <algorithm>
#include <complex>
#include <exception>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>
#include <nlopt.hpp>

#include "keelson/common/error.hpp"
#include "keelson/synthesis/pid.hpp"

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

// An exception a callback raised inside NLopt. NLopt's C++ wrapper catches it and throws its own
// "nlopt failure" in its place, losing the cause (a NumericalError from a c2d, an InputError);
// nlopt_member keeps it here and optimize() rethrows it.
inline std::exception_ptr& nlopt_callback_error() {
  thread_local std::exception_ptr error;
  return error;
}

// NLopt's C callback (nlopt_func) for a member function of the object passed as `data`, which
// takes the decision vector; the gradient argument is unused (derivative-free algorithms only).
template <class Problem, auto Member>
double nlopt_member(unsigned n, const double* x, double* /*gradient*/, void* data) {
  try {
    return (static_cast<Problem*>(data)->*Member)(std::vector<double>(x, x + n));
  } catch (...) {
    nlopt_callback_error() = std::current_exception();
    throw nlopt::forced_stop();  // NLopt stops at once and optimize() sees why
  }
}

// opt.optimize(x, f): a stop on round-off keeps the best point found (x); an exception raised by
// a callback is rethrown as itself; any other NLopt failure (its "nlopt failure", invalid
// arguments, out of memory) is a NumericalError naming `what` and the algorithm.
inline void optimize(nlopt::opt& opt, std::vector<double>& x, double& f, const std::string& what) {
  nlopt_callback_error() = nullptr;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
  } catch (const std::exception& e) {
    if (const std::exception_ptr cause = std::exchange(nlopt_callback_error(), nullptr))
      std::rethrow_exception(cause);
    throw NumericalError(what + ": the optimiser (NLopt " + opt.get_algorithm_name() +
                         ") failed: " + e.what());
  }
}

// How the models' objectives of a multi-model tuning combine into the one minimised (pid.hpp).
inline double combined_cost(const std::vector<double>& objectives, MultiModelCost cost) {
  double worst = 0.0, sum = 0.0;
  for (double f : objectives) {
    worst = std::max(worst, f);
    sum += f;
  }
  return cost == MultiModelCost::worst_case ? worst : sum / static_cast<double>(objectives.size());
}

}  // namespace keelson::synthesis::internal
