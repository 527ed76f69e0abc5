// Deterministic Riccati test data shared by tests/synthesis/riccati_test.cpp and
// benchmarks/synthesis_bench.cpp, reproduced bit for bit by benchmarks/riccati_octave.m (glibc's
// sin in both), so that Octave's care/dare can be timed and checked on the same matrices.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace keelson::testing {

// Entry k (column-major, counted from `offset`) is sqrt(3) (2 frac(43758.5453 sin(k + 1)) - 1):
// mean 0, variance 1.
inline Eigen::MatrixXd pseudo_random(int rows, int cols, int offset) {
  Eigen::MatrixXd M(rows, cols);
  for (int k = 0; k < rows * cols; ++k) {
    const double x = 43758.5453 * std::sin(static_cast<double>(offset + k + 1));
    M(k % rows, k / rows) = std::sqrt(3.0) * (2.0 * (x - std::floor(x)) - 1.0);
  }
  return M;
}

struct RiccatiProblem {
  Eigen::MatrixXd A, B, Q, R;
};

// A = a_scale W / sqrt(n) (spectral radius about a_scale), B n x m (m = n / 4 unless given),
// Q = I, R = I.
inline RiccatiProblem riccati_problem(int n, double a_scale, int m = 0) {
  if (m == 0) m = std::max(1, n / 4);
  return {a_scale * pseudo_random(n, n, 0) / std::sqrt(static_cast<double>(n)),
          pseudo_random(n, m, n * n), Eigen::MatrixXd::Identity(n, n),
          Eigen::MatrixXd::Identity(m, m)};
}

}  // namespace keelson::testing
