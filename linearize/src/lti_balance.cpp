// Diagonal state scaling of a model (lti_internal.hpp: balanced).
#include <cmath>

#include "lti_internal.hpp"

namespace keelson::lti::detail {

// Osborne's iteration with the radix-2 steps of Parlett & Reinsch (1969, Numer. Math. 13), as in
// LAPACK's xGEBAL, applied to the system matrix [A B; C 0] with state scaling only (MATLAB's
// ssbal does the same): state i is scaled by a power of 2 until the off-diagonal norm of column i
// of [A; C] and row i of [A B] agree within a factor of 2. Powers of 2 are exact, so the
// transfer function is unchanged to the last bit of every entry; what changes is the rounding of
// (s I - A)^-1 and of the Hamiltonian eigenvalues when the model spans many decades (a weight
// pole at 1e7 rad/s beside an integrator at 1e-4, C entries of 1e11).
namespace {

// The scaling x = diag(f) z, every f_i a power of 2. A state whose norms are not finite (entries
// near the double range) is left alone: the radix steps below would never end on it.
Eigen::VectorXd balancing_scaling(const StateSpace& sys) {
  StateSpace out = sys;
  const Eigen::Index n = sys.num_states();
  const double radix = 2.0;
  Eigen::VectorXd scaling = Eigen::VectorXd::Ones(n);
  for (int sweep = 0; sweep < 100; ++sweep) {  // bounded; converges in a few sweeps in practice
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double c = std::sqrt(out.A.col(i).squaredNorm() - out.A(i, i) * out.A(i, i) +
                                 out.C.col(i).squaredNorm());
      const double r = std::sqrt(out.A.row(i).squaredNorm() - out.A(i, i) * out.A(i, i) +
                                 out.B.row(i).squaredNorm());
      // Decoupled state (nothing to balance against) or a norm beyond the double range.
      if (!(c > 0.0 && r > 0.0 && std::isfinite(c) && std::isfinite(r))) continue;
      double f = 1.0, cf = c, rf = r;
      while (cf < rf / radix) cf *= radix, rf /= radix, f *= radix;
      while (cf >= rf * radix) cf /= radix, rf *= radix, f /= radix;
      if (cf * cf + rf * rf >= 0.95 * (c * c + r * r)) continue;
      // x_i = f z_i: column i of [A; C] times f, row i of [A B] divided by f.
      out.A.col(i) *= f;
      out.C.col(i) *= f;
      out.A.row(i) /= f;
      out.B.row(i) /= f;
      scaling(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return scaling;
}

}  // namespace

StateSpace balanced(const StateSpace& sys) {
  const Eigen::VectorXd f = balancing_scaling(sys);
  StateSpace out = sys;
  out.A = f.cwiseInverse().asDiagonal() * sys.A * f.asDiagonal();
  out.B = f.cwiseInverse().asDiagonal() * sys.B;
  out.C = sys.C * f.asDiagonal();
  return out;
}

}  // namespace keelson::lti::detail
