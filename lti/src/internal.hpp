// Helpers shared by the lti_*.cpp sources (not installed; not part of the public API).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/common/error.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/state_space.hpp"

namespace keelson::lti::detail {

// `sys` as a weight of `channels` channels (lti_from_json): a SISO model repeated on the
// diagonal, a square one of that size as it is; InputError naming `context` otherwise.
StateSpace with_channels(const StateSpace& sys, const std::string& context, int channels);

// A rows x cols matrix of zeros that no input spelled out (an omitted D, a diagonal of k
// blocks): refused beyond 2^24 entries, as the .mat reader caps a variable, so that a small file
// cannot ask for gigabytes (a 1.5 kB .mat with B 1 x 2^14 and C 2^14 x 1 asked for 2 GB).
inline Eigen::MatrixXd implied_zeros(Eigen::Index rows, Eigen::Index cols,
                                     const std::string& where) {
  constexpr Eigen::Index kMaxEntries = Eigen::Index{1} << 24;
  if (rows > 0 && cols > kMaxEntries / rows)
    throw InputError(where + ": " + std::to_string(rows) + " x " + std::to_string(cols) +
                     " implied zero entries, more than the " + std::to_string(kMaxEntries) +
                     " keelson builds from a model file");
  return Eigen::MatrixXd::Zero(rows, cols);
}

// [[A, 0], [0, B]].
inline Eigen::MatrixXd block_diagonal(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(A.rows() + B.rows(), A.cols() + B.cols());
  M.topLeftCorner(A.rows(), A.cols()) = A;
  M.bottomRightCorner(B.rows(), B.cols()) = B;
  return M;
}

inline std::vector<std::string> concat(std::vector<std::string> a,
                                       const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Validates the model and fills default names, so that every function can rely on both.
inline StateSpace checked(const StateSpace& sys, const std::string& context) {
  sys.validate(context);
  StateSpace out = sys;
  assign_default_names(out);
  return out;
}

inline void require_same_sample_time(const StateSpace& a, const StateSpace& b,
                                     const std::string& function) {
  if (a.Ts != b.Ts)
    throw InputError(function + ": the models have different sample times (" +
                     std::to_string(a.Ts) + " s and " + std::to_string(b.Ts) +
                     " s); discretise both with c2d at one Ts first");
}

// Number of singular values of M above tol * scale.
inline Eigen::Index numerical_rank(const Eigen::VectorXd& singular_values, double tol,
                                   double scale) {
  Eigen::Index r = 0;
  while (r < singular_values.size() && singular_values(r) > tol * scale) ++r;
  return r;
}

// Throws NumericalError naming the first pole outside the stability region: norms, gramians
// and balanced truncation exist for stable models only.
inline void require_stable(const StateSpace& sys, const std::string& function) {
  const Eigen::VectorXcd p = poles(sys);
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const bool inside = sys.is_discrete() ? std::abs(p(i)) < 1.0 : p(i).real() < 0.0;
    if (!inside)
      throw NumericalError(function + ": the model is not stable (pole " +
                           std::to_string(p(i).real()) + (p(i).imag() < 0 ? " - " : " + ") +
                           std::to_string(std::abs(p(i).imag())) + "i " +
                           (sys.is_discrete() ? "is not inside the unit circle"
                                              : "is not in the open left half-plane") +
                           "); " + function + " is defined for stable models only");
  }
}

// The model with its states scaled by powers of 2 so that [A B; C 0] is balanced (lti_balance.cpp):
// the same transfer function, better conditioned frequency responses and Hamiltonians.
StateSpace balanced(const StateSpace& sys);

}  // namespace keelson::lti::detail
