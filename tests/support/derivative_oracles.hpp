// Test and benchmark oracles for the exact (automatic-differentiation) Jacobians of
// Model::derivative: central differences and the complex step. DESIGN.md principle 1 allows
// finite differences only as an oracle, so they live here and nowhere in the library.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "keelson/modeling/model.hpp"

namespace keelson::testing {

// The step for variable k of (x, u): 1e-6 relative to the input's size (inputs like n = 1500 rpm
// need a larger absolute step than angles), 1e-6 absolute for states. Truncation error O(h^2),
// rounding O(eps/h): about 1e-9 relative at this step.
inline double central_difference_step(const Eigen::VectorXd& u, int k, int num_states) {
  return 1e-6 * (k < num_states ? 1.0 : std::max(1.0, std::fabs(u[k - num_states])));
}

// d xdot / d(x, u) by central differences: n x (n + m), states first, then inputs.
inline Eigen::MatrixXd central_difference_jacobian(const modeling::Model& model,
                                                   const Eigen::VectorXd& x,
                                                   const Eigen::VectorXd& u) {
  const int n = model.num_states(), m = model.num_inputs();
  Eigen::MatrixXd J(n, n + m);
  for (int k = 0; k < n + m; ++k) {
    const double h = central_difference_step(u, k, n);
    Eigen::VectorXd xp = x, xm = x, up = u, um = u;
    if (k < n) {
      xp[k] += h;
      xm[k] -= h;
    } else {
      up[k - n] += h;
      um[k - n] -= h;
    }
    J.col(k) = (model.derivative(xp, up) - model.derivative(xm, um)) / (2 * h);
  }
  return J;
}

// d xdot / d(x, u) by the complex step Im f(v + i h e_k) / h (Squire & Trapp, SIAM Review 40,
// 1998): no subtractive cancellation, so exact to rounding for any tiny h. Same layout as above.
inline Eigen::MatrixXd complex_step_jacobian(const modeling::Model& model, const Eigen::VectorXd& x,
                                             const Eigen::VectorXd& u,
                                             const modeling::Environment& env = {},
                                             double h = 1e-30) {
  const int n = model.num_states(), m = model.num_inputs();
  Eigen::MatrixXd J(n, n + m);
  std::vector<std::complex<double>> f(static_cast<size_t>(n));
  for (int k = 0; k < n + m; ++k) {
    std::vector<std::complex<double>> xc(x.data(), x.data() + n), uc(u.data(), u.data() + m);
    (k < n ? xc[static_cast<size_t>(k)] : uc[static_cast<size_t>(k - n)]) +=
        std::complex<double>(0.0, h);
    model.derivative<std::complex<double>>(xc.data(), uc.data(), env, f.data());
    for (int i = 0; i < n; ++i) J(i, k) = f[static_cast<size_t>(i)].imag() / h;
  }
  return J;
}

}  // namespace keelson::testing
