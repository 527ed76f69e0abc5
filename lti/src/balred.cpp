// Gramians, square-root balanced truncation and residualisation, frequency-weighted balanced
// truncation (Enns 1984) and state elimination (lti.hpp: gramians, balred; reduction.hpp).
//
// Tombs & Postlethwaite, "Truncated balanced realization of a stable non-minimal state-space
// system", Int. J. Control 46(4), 1987: with gramian factors Wc = Lc Lc^T, Wo = Lo Lo^T and the
// SVD Lo^T Lc = U S V^T, the projections T_l = S_r^-1/2 U_r^T Lo^T and T_r = Lc V_r S_r^-1/2 give
// the balanced truncation without forming the (ill-conditioned) balancing transformation.
// The H-infinity error is at most 2 * sum of the discarded Hankel singular values (Glover 1984,
// Int. J. Control 39(6); Al-Saggaf & Franklin 1987 for discrete time).
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "internal.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/matrix_equations.hpp"
#include "keelson/lti/reduction.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXd;

// L with L L^T = W for a symmetric positive semidefinite W (eigenvalues clipped at zero, so a
// rank-deficient gramian of a non-minimal model is accepted, where Cholesky would fail).
MatrixXd square_root_factor(const MatrixXd& W) {
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(W);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

MatrixXd gramian(const StateSpace& sys, const MatrixXd& A, const MatrixXd& Q) {
  return sys.is_discrete() ? dlyap(A, Q) : lyap(A, Q);
}

}  // namespace

Gramians gramians(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "gramians");
  detail::require_stable(sys, "gramians");
  Gramians g;
  g.controllability = gramian(sys, sys.A, sys.B * sys.B.transpose());
  g.observability = gramian(sys, sys.A.transpose(), sys.C.transpose() * sys.C);
  // sqrt(eig(Wc Wo)) as the singular values of Lo' Lc (the same factors as balred), which stay
  // accurate where the product's eigenvalues would lose the small ones.
  if (sys.num_states() == 0) return g;
  const Eigen::JacobiSVD<MatrixXd> svd(square_root_factor(g.observability).transpose() *
                                       square_root_factor(g.controllability));
  g.hankel_singular_values = svd.singularValues();
  return g;
}

// sys restricted to the states `keep` (in order), the others removed as `method` says: truncated,
// or residualised (their derivatives, discrete: their increments, set to zero).
StateSpace modred(const StateSpace& input, const std::vector<int>& eliminate, Reduction method) {
  const StateSpace sys = detail::checked(input, "modred");
  const int n = sys.num_states();
  std::vector<bool> gone(static_cast<size_t>(n), false);
  for (int i : eliminate) {
    if (i < 0 || i >= n)
      throw InputError("modred: state index " + std::to_string(i) + " is outside [0, " +
                       std::to_string(n - 1) + "]");
    if (gone[static_cast<size_t>(i)])
      throw InputError("modred: state " + sys.states[static_cast<size_t>(i)] + " is listed twice");
    gone[static_cast<size_t>(i)] = true;
  }
  std::vector<Eigen::Index> k1, k2;
  for (int i = 0; i < n; ++i) (gone[static_cast<size_t>(i)] ? k2 : k1).push_back(i);
  StateSpace r = sys;
  r.A = sys.A(k1, k1);
  r.B = sys.B(k1, Eigen::all);
  r.C = sys.C(Eigen::all, k1);
  r.states.clear();
  for (Eigen::Index i : k1) r.states.push_back(sys.states[static_cast<size_t>(i)]);
  if (method == Reduction::Truncate || k2.empty()) return r;
  // Continuous: 0 = A21 x1 + A22 x2 + B2 u; discrete: x2 = A21 x1 + A22 x2 + B2 u. Either way
  // x2 = -M^-1 (A21 x1 + B2 u) with M = A22 (continuous) or A22 - I (discrete), substituted
  // (Liu & Anderson 1989, "Singular perturbation approximation of balanced systems", Int. J.
  // Control 50(4), eq. 2): G_r(0) = G(0) (discrete G_r(1) = G(1)).
  MatrixXd M = sys.A(k2, k2);
  if (sys.is_discrete()) M -= MatrixXd::Identity(M.rows(), M.cols());
  const Eigen::FullPivLU<MatrixXd> lu(M);
  if (!lu.isInvertible() || lu.rcond() < 1e-14)
    throw NumericalError(std::string("modred: the eliminated states have a pole at ") +
                         (sys.is_discrete() ? "z = 1" : "s = 0") +
                         " (an integrator): they cannot be residualised; use truncation or "
                         "keep those states");
  const MatrixXd A21 = sys.A(k2, k1), B2 = sys.B(k2, Eigen::all);
  // Eigen's FullPivLU::solve binds a reference to the data of an empty right-hand side (UBSan:
  // null), so an empty block (no states kept) is solved as what it is.
  const auto solve = [&lu](const MatrixXd& X) {
    return X.size() == 0 ? MatrixXd(X.rows(), X.cols()) : MatrixXd(lu.solve(X));
  };
  const MatrixXd MiA21 = solve(A21), MiB2 = solve(B2);
  const MatrixXd A12 = sys.A(k1, k2), C2 = sys.C(Eigen::all, k2);
  r.A -= A12 * MiA21;
  r.B -= A12 * MiB2;
  r.C -= C2 * MiA21;
  r.D = sys.D - C2 * MiB2;
  return r;
}

namespace {

// Projection of sys (n > 0 states) onto its `order` leading states balanced for the Gramians
// Wc = Lc Lc' and Wo = Lo Lo' (Tombs & Postlethwaite 1987), truncated or, for MatchDc,
// residualised: all states with a nonzero singular value of Lo' Lc (the minimal balanced
// realisation, the same transfer function) are kept and the trailing ones residualised, which
// keeps the error bound (Liu & Anderson 1989, Thm 3.2) and G(0).
BalancedReduction balance_and_reduce(const StateSpace& sys, const MatrixXd& Lc, const MatrixXd& Lo,
                                     int order, Reduction method, const std::string& who) {
  const int n = sys.num_states();
  const Eigen::JacobiSVD<MatrixXd> svd(Lo.transpose() * Lc,
                                       Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& hsv = svd.singularValues();
  if (order > 0 && !(hsv(order - 1) > 1e-14 * hsv(0)))
    throw InputError(who + ": order " + std::to_string(order) +
                     " exceeds the number of nonzero Hankel singular values (the minimal order "
                     "is " +
                     std::to_string(detail::numerical_rank(hsv, 1e-14, hsv(0))) +
                     "); use a lower order or minreal");
  BalancedReduction out;
  out.hankel_singular_values = hsv;
  out.error_bound = 2.0 * hsv.tail(n - order).sum();
  const int kept = method == Reduction::Truncate
                       ? order
                       : static_cast<int>(detail::numerical_rank(hsv, 1e-14, hsv(0)));
  const Eigen::VectorXd scale = hsv.head(kept).cwiseSqrt().cwiseInverse();
  const MatrixXd Tl =
      scale.asDiagonal() * svd.matrixU().leftCols(kept).transpose() * Lo.transpose();
  const MatrixXd Tr = Lc * svd.matrixV().leftCols(kept) * scale.asDiagonal();
  StateSpace& r = out.reduced;
  r.A = Tl * sys.A * Tr;
  r.B = Tl * sys.B;
  r.C = sys.C * Tr;
  r.D = sys.D;
  r.Ts = sys.Ts;
  r.inputs = sys.inputs;
  r.outputs = sys.outputs;
  assign_default_names(r);
  if (kept > order) {
    std::vector<int> trailing;
    for (int i = order; i < kept; ++i) trailing.push_back(i);
    r = modred(r, trailing, Reduction::MatchDc);
  }
  return out;
}

// The checks both reductions share; true for a static gain (its own reduction).
bool trivial_reduction(const StateSpace& sys, int order, const std::string& who) {
  const int n = sys.num_states();
  if (order < 0 || order > n)
    throw InputError(who + ": order " + std::to_string(order) + " is outside [0, " +
                     std::to_string(n) + "] (the model has " + std::to_string(n) + " states)");
  detail::require_stable(sys, who);
  return n == 0;  // and Eigen's SVD is not called on 0 x 0
}

BalancedReduction unchanged(const StateSpace& sys) {
  BalancedReduction out;
  out.reduced = sys;
  out.hankel_singular_values = Eigen::VectorXd(0);
  out.error_bound = 0.0;
  return out;
}

// The (1, 1) block of the controllability Gramian of G V (V feeding G's input) and of the
// observability Gramian of W G (Enns 1984, eqs. 8-9).
MatrixXd input_weighted_gramian(const StateSpace& G, const StateSpace& V) {
  const Eigen::Index n = G.num_states(), nv = V.num_states();
  MatrixXd A = MatrixXd::Zero(n + nv, n + nv), B(n + nv, V.num_inputs());
  A << G.A, G.B * V.C, MatrixXd::Zero(nv, n), V.A;
  B << G.B * V.D, V.B;
  return gramian(G, A, B * B.transpose()).topLeftCorner(n, n);
}

MatrixXd output_weighted_gramian(const StateSpace& G, const StateSpace& W) {
  const Eigen::Index n = G.num_states(), nw = W.num_states();
  MatrixXd A = MatrixXd::Zero(n + nw, n + nw), C(W.num_outputs(), n + nw);
  A << G.A, MatrixXd::Zero(n, nw), W.B * G.C, W.A;
  C << W.D * G.C, W.C;
  return gramian(G, A.transpose(), C.transpose() * C).topLeftCorner(n, n);
}

StateSpace checked_weight(const StateSpace* w, int channels, double Ts, const std::string& what) {
  if (!w) return StateSpace::gain(MatrixXd::Identity(channels, channels), Ts);
  const StateSpace out = detail::checked(*w, "balred_weighted: " + what);
  if (out.num_inputs() != channels || out.num_outputs() != channels)
    throw InputError("balred_weighted: " + what + " must be " + std::to_string(channels) + "x" +
                     std::to_string(channels) + ", is " + std::to_string(out.num_outputs()) + "x" +
                     std::to_string(out.num_inputs()));
  if (out.Ts != Ts)
    throw InputError("balred_weighted: " + what + " has another sample time than the model");
  detail::require_stable(out, "balred_weighted: " + what);
  return out;
}

}  // namespace

BalancedReduction balred(const StateSpace& input, int order, Reduction method) {
  const StateSpace sys = detail::checked(input, "balred");
  if (trivial_reduction(sys, order, "balred")) return unchanged(sys);
  const MatrixXd Lc = square_root_factor(gramian(sys, sys.A, sys.B * sys.B.transpose()));
  const MatrixXd Lo =
      square_root_factor(gramian(sys, sys.A.transpose(), sys.C.transpose() * sys.C));
  return balance_and_reduce(sys, Lc, Lo, order, method, "balred");
}

BalancedReduction balred_weighted(const StateSpace& input, int order,
                                  const StateSpace* input_weight, const StateSpace* output_weight) {
  const StateSpace sys = detail::checked(input, "balred_weighted");
  const StateSpace V = checked_weight(input_weight, sys.num_inputs(), sys.Ts, "input weight");
  const StateSpace W = checked_weight(output_weight, sys.num_outputs(), sys.Ts, "output weight");
  if (trivial_reduction(sys, order, "balred_weighted")) return unchanged(sys);
  BalancedReduction out =
      balance_and_reduce(sys, square_root_factor(input_weighted_gramian(sys, V)),
                         square_root_factor(output_weighted_gramian(sys, W)), order,
                         Reduction::Truncate, "balred_weighted");
  out.error_bound = std::numeric_limits<double>::quiet_NaN();  // none for two-sided weights
  return out;
}

BalancedReduction balred(const StateSpace& sys, int order) {
  return balred(sys, order, Reduction::Truncate);
}

}  // namespace keelson::lti
