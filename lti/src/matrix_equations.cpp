// Bartels-Stewart solvers for the Sylvester and Lyapunov equations (matrix_equations.hpp).
//
// On the real Schur form (LAPACK DGEES, lti/internal/lapack.hpp), by block back-substitution
// written here: the Sylvester and Lyapunov equations as Bartels & Stewart (1972, CACM 15(9)),
// the Stein equation as Kitagawa (1977). LAPACK's DTRSYL perturbs small pivots relative to the
// matrix norm (wrong for stiff models, see solve_quasi_triangular_sylvester) and LAPACK has no
// Stein solver (SLICOT SB03MX would add a Fortran library). Real arithmetic throughout: a complex
// Schur form costs about four times the flops. Singular equations are refused before the solve, by
// a pivot test over every pair of eigenvalues that names the pair.
#include "keelson/lti/matrix_equations.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "keelson/common/error.hpp"
#include "keelson/lti/internal/lapack.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

void require_square(const MatrixXd& M, const char* name, const char* function) {
  if (M.rows() != M.cols())
    throw InputError(std::string(function) + ": " + name + " must be square, is " +
                     std::to_string(M.rows()) + "x" + std::to_string(M.cols()));
}

void require_finite(const MatrixXd& M, const char* name, const char* function) {
  if (!M.allFinite())
    throw InputError(std::string(function) + ": " + name + " has a NaN or infinite entry");
}

// A solution that overflowed (data near the double range, or a nearly singular equation that
// passed the pivot test) is a numerical failure, never a result.
void require_finite_result(const MatrixXd& X, const char* function) {
  if (!X.allFinite())
    throw NumericalError(std::string(function) +
                         ": the solution is not finite (it overflows the double range; the "
                         "equation is nearly singular or its data too large)");
}

std::string format_complex(cd z) {
  std::ostringstream out;
  out.precision(6);
  out << z.real() << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i";
  return out.str();
}

// A tiny pivot relative to the eigenvalues that form it: the equation is (numerically) singular.
// Two sources of error decide "tiny": the rounding of the pivot itself, n eps |magnitude| with
// magnitude the size of its terms, and the perturbation of the eigenvalues by the backward error
// `delta` of the Schur forms (measured, so 0 for a triangular matrix, which is its own Schur
// form). A threshold relative to ||A|| alone called the pole at -1e-8 of a diagonal model that
// also has a pole at -1e8 "symmetric about the imaginary axis".
bool is_singular_pivot(cd pivot, double magnitude, double delta, Eigen::Index n) {
  const double k = static_cast<double>(n);
  return std::abs(pivot) <= k * std::numeric_limits<double>::epsilon() * magnitude + k * delta;
}

// For a pivot that is_singular_pivot refuses only through the backward error `delta`, not by
// the rounding of its own terms, the second explanation of the message: the eigenvalues may be
// apart, but the Schur form of a badly scaled matrix cannot tell (a PID hold's Pade poles at
// 7e8 rad/s beside a plant at 1 rad/s gave eigenvalues -4.95 and -4.95 "summing to zero").
std::string unresolved_note(cd pivot, double magnitude, double delta, Eigen::Index n) {
  const double k = static_cast<double>(n);
  if (std::abs(pivot) <= k * std::numeric_limits<double>::epsilon() * magnitude) return "";
  std::ostringstream out;
  out.precision(3);
  out << "; or A is too badly scaled for its eigenvalues to be resolved: the pivot "
      << std::abs(pivot) << " lies within the backward error " << delta
      << " of the Schur form (entries over many decades: rescale the model)";
  return out.str();
}

// The equation is singular when an eigenvalue of A and one of B sum to zero (lyap: B = A'):
// every pair is tested before the solve, so that the refusal names the two eigenvalues.
void require_regular_sylvester(const Eigen::VectorXcd& la, const Eigen::VectorXcd& lb, double delta,
                               const char* function) {
  const Eigen::Index n = la.size() + lb.size();
  for (Eigen::Index j = 0; j < lb.size(); ++j)
    for (Eigen::Index i = 0; i < la.size(); ++i) {
      const cd pivot = la(i) + lb(j);
      const double magnitude = std::abs(la(i)) + std::abs(lb(j));
      if (!is_singular_pivot(pivot, magnitude, delta, n)) continue;
      throw NumericalError(
          std::string(function) + ": the equation is singular: eigenvalues " +
          format_complex(la(i)) + " and " + format_complex(lb(j)) +
          (std::string(function) == "lyap"
               ? " of A sum to (nearly) zero (A has eigenvalues symmetric about the imaginary "
                 "axis, e.g. a pole at 0); a gramian needs a stable A"
               : " of A and B sum to (nearly) zero, so the solution is not unique") +
          unresolved_note(pivot, magnitude, delta, n));
    }
}

// The Stein equation is singular when two eigenvalues of A have a product of 1: the pivot
// conj(l_j) l_i - 1, with rounding relative to 1 + |l_i l_j| and the eigenvalue perturbation
// delta times |l_i| + |l_j|.
void require_regular_stein(const Eigen::VectorXcd& l, double delta) {
  const Eigen::Index n = l.size();
  for (Eigen::Index j = n - 1; j >= 0; --j)
    for (Eigen::Index i = 0; i < n; ++i) {
      const cd pivot = std::conj(l(j)) * l(i) - 1.0;
      const double li = std::abs(l(i)), lj = std::abs(l(j));
      if (!is_singular_pivot(pivot, 1.0 + li * lj, delta * (1.0 + li + lj), 2 * n)) continue;
      throw NumericalError("dlyap: the equation is singular: eigenvalues " + format_complex(l(i)) +
                           " and " + format_complex(l(j)) +
                           " of A have a product of 1 (an eigenvalue on or mirrored about the "
                           "unit circle, e.g. a pole at z = 1; a gramian needs |z| < 1)" +
                           unresolved_note(pivot, 1.0 + li * lj, delta * (1.0 + li + lj), 2 * n));
    }
}

// The first rows of the 1x1 and 2x2 diagonal blocks of a quasi-triangular T.
std::vector<Eigen::Index> block_starts(const MatrixXd& T) {
  std::vector<Eigen::Index> starts;
  for (Eigen::Index i = 0; i < T.rows();) {
    starts.push_back(i);
    i += (i + 1 < T.rows() && T(i + 1, i) != 0.0) ? 2 : 1;
  }
  return starts;
}

Eigen::Index block_size(const std::vector<Eigen::Index>& starts, size_t b, Eigen::Index n) {
  return (b + 1 < starts.size() ? starts[b + 1] : n) - starts[b];
}

// K vec(Y) = vec(C) for one block pair (Y is p x q, p, q <= 2, so K is at most 4 x 4).
using Kronecker = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
MatrixXd solve_block(const Kronecker& K, const MatrixXd& C) {
  const Eigen::Index p = C.rows(), q = C.cols();
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1> v(p * q);
  for (Eigen::Index b = 0; b < q; ++b) v.segment(p * b, p) = C.col(b);
  const auto y = K.fullPivLu().solve(v).eval();
  MatrixXd Y(p, q);
  for (Eigen::Index b = 0; b < q; ++b) Y.col(b) = y.segment(p * b, p);
  return Y;
}

// T_kk Y T_ll' - Y = C: (T_ll kron T_kk - I) vec(Y) = vec(C).
MatrixXd solve_stein_block(const MatrixXd& Tkk, const MatrixXd& Tll, const MatrixXd& C) {
  const Eigen::Index p = Tkk.rows(), q = Tll.rows();
  Kronecker K(p * q, p * q);
  for (Eigen::Index b = 0; b < q; ++b)
    for (Eigen::Index a = 0; a < p; ++a)
      for (Eigen::Index d = 0; d < q; ++d)
        for (Eigen::Index c = 0; c < p; ++c) K(a + p * b, c + p * d) = Tll(b, d) * Tkk(a, c);
  K.diagonal().array() -= 1.0;
  return solve_block(K, C);
}

// A_ii Y + Y B_ll = C: (I kron A_ii + B_ll' kron I) vec(Y) = vec(C).
MatrixXd solve_sylvester_block(const MatrixXd& Aii, const MatrixXd& Bll, const MatrixXd& C) {
  const Eigen::Index p = Aii.rows(), q = Bll.rows();
  Kronecker K = Kronecker::Zero(p * q, p * q);
  for (Eigen::Index b = 0; b < q; ++b)
    for (Eigen::Index a = 0; a < p; ++a) {
      for (Eigen::Index c = 0; c < p; ++c) K(a + p * b, c + p * b) += Aii(a, c);
      for (Eigen::Index d = 0; d < q; ++d) K(a + p * b, a + p * d) += Bll(d, b);
    }
  return solve_block(K, C);
}

// TA Y + Y TB = F for a quasi-upper-triangular TA and a quasi-upper (or, with `lower_b`,
// quasi-lower: a transposed Schur form) TB, block column by block column in the order TB's
// triangle dictates, each by block back-substitution on TA (Bartels & Stewart 1972, eq. 2.4, on
// the real Schur forms). LAPACK's DTRSYL does the same but perturbs every pivot below
// eps max(||TA||, ||TB||), which flipped the sign of the gramian entry of a pole at -1e-8 beside
// one at -1e8; here the pivot test is require_regular_sylvester's, relative to the eigenvalues.
MatrixXd solve_quasi_triangular_sylvester(const MatrixXd& TA, const MatrixXd& TB, bool lower_b,
                                          const MatrixXd& F) {
  const Eigen::Index m = TA.rows(), n = TB.rows();
  const std::vector<Eigen::Index> rows = block_starts(TA);
  const std::vector<Eigen::Index> cols = block_starts(lower_b ? MatrixXd(TB.transpose()) : TB);
  MatrixXd Y = MatrixXd::Zero(m, n);
  for (size_t step = 0; step < cols.size(); ++step) {
    const size_t bl = lower_b ? cols.size() - 1 - step : step;
    const Eigen::Index c = cols[bl], q = block_size(cols, bl, n);
    const MatrixXd Bll = TB.block(c, c, q, q);
    MatrixXd C = F.middleCols(c, q);
    // The columns already solved: before c (upper TB) or after it (lower TB).
    if (!lower_b && c > 0) C.noalias() -= Y.leftCols(c) * TB.block(0, c, c, q);
    if (lower_b && c + q < n)
      C.noalias() -= Y.rightCols(n - c - q) * TB.block(c + q, c, n - c - q, q);
    for (size_t bk = rows.size(); bk-- > 0;) {
      const Eigen::Index r = rows[bk], p = block_size(rows, bk, m), below = m - r - p;
      MatrixXd rhs = C.middleRows(r, p);
      if (below > 0) rhs.noalias() -= TA.block(r, r + p, p, below) * Y.block(r + p, c, below, q);
      Y.block(r, c, p, q) = solve_sylvester_block(TA.block(r, r, p, p), Bll, rhs);
    }
  }
  return Y;
}

// T Y T' - Y = -F for a quasi-upper-triangular T (the real Schur form): block column l from the
// last, within it block row k from the last (Kitagawa 1977, Int. J. Control 25(5); Barraud 1977,
// IEEE TAC 22(5)). (T Y T')_kl = sum_{i >= k} T_ki W_il with W_il = Y_il T_ll' + sum_{j > l}
// Y_ij T_lj', whose second part is known for every row once the later columns are: O(n^3).
MatrixXd solve_quasi_triangular_stein(const MatrixXd& T, const MatrixXd& F) {
  const Eigen::Index n = T.rows();
  const std::vector<Eigen::Index> starts = block_starts(T);
  MatrixXd Y = MatrixXd::Zero(n, n);
  for (size_t bl = starts.size(); bl-- > 0;) {
    const Eigen::Index c = starts[bl], q = block_size(starts, bl, n), later = n - c - q;
    const MatrixXd Tll = T.block(c, c, q, q);
    MatrixXd C = -F.middleCols(c, q);
    if (later > 0)
      C.noalias() -= T * (Y.rightCols(later) * T.block(c, c + q, q, later).transpose());
    MatrixXd Z(n, q);  // Y_il T_ll' for the block rows solved so far
    for (size_t bk = starts.size(); bk-- > 0;) {
      const Eigen::Index r = starts[bk], p = block_size(starts, bk, n), below = n - r - p;
      MatrixXd rhs = C.middleRows(r, p);
      if (below > 0) rhs.noalias() -= T.block(r, r + p, p, below) * Z.bottomRows(below);
      const MatrixXd Ykl = solve_stein_block(T.block(r, r, p, p), Tll, rhs);
      Y.block(r, c, p, q) = Ykl;
      Z.middleRows(r, p) = Ykl * Tll.transpose();
    }
  }
  return Y;
}

// A X + X B = C, with `function` naming the caller in error messages.
MatrixXd solve_sylvester(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C,
                         const char* function) {
  if (A.size() == 0 || B.size() == 0) return MatrixXd::Zero(A.rows(), B.rows());
  // A = U TA U', B = V TB V'; then TA Y + Y TB = U' C V with X = U Y V'.
  const internal::RealSchurForm sa = internal::real_schur(A, std::string(function) + ": A");
  const internal::RealSchurForm sb = internal::real_schur(B, std::string(function) + ": B");
  require_regular_sylvester(sa.eigenvalues, sb.eigenvalues, sa.backward_error + sb.backward_error,
                            function);
  const MatrixXd F = sa.U.transpose() * C * sb.U;
  const MatrixXd Y = solve_quasi_triangular_sylvester(sa.T, sb.T, false, F);
  const MatrixXd X = sa.U * Y * sb.U.transpose();
  require_finite_result(X, function);
  return X;
}

}  // namespace

SchurForm complex_schur(const MatrixXcd& M, const std::string& what) {
  const Eigen::Index n = M.rows();
  // Finite first: Eigen's isUpperTriangular(0) takes any matrix with an inf above the diagonal
  // (its threshold inf * 0 is NaN) for triangular.
  if (!M.allFinite()) throw NumericalError(what + " has a non-finite entry");
  if (M.isUpperTriangular(0.0)) return {MatrixXcd::Identity(n, n), M, 0.0};  // no iteration
  if (M.cwiseAbs().maxCoeff() > 1e150)
    throw NumericalError(what +
                         " has an entry beyond 1e150, where the Schur iteration overflows; "
                         "rescale the model");
  const Eigen::ComplexSchur<MatrixXcd> schur(M);
  if (schur.info() != Eigen::Success)
    throw NumericalError(what + ": the Schur decomposition did not converge");
  SchurForm form{schur.matrixU(), schur.matrixT(), 0.0};
  form.backward_error = (M - form.U * form.T * form.U.adjoint()).norm();
  return form;
}

MatrixXd sylvester(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C) {
  require_square(A, "A", "sylvester");
  require_square(B, "B", "sylvester");
  if (C.rows() != A.rows() || C.cols() != B.rows())
    throw InputError("sylvester: C is " + std::to_string(C.rows()) + "x" +
                     std::to_string(C.cols()) + ", expected " + std::to_string(A.rows()) + "x" +
                     std::to_string(B.rows()) + " (rows of A x rows of B)");
  require_finite(A, "A", "sylvester");
  require_finite(B, "B", "sylvester");
  require_finite(C, "C", "sylvester");
  return solve_sylvester(A, B, C, "sylvester");
}

MatrixXd lyap(const MatrixXd& A, const MatrixXd& Q) {
  require_square(A, "A", "lyap");
  require_square(Q, "Q", "lyap");
  if (Q.rows() != A.rows())
    throw InputError("lyap: Q is " + std::to_string(Q.rows()) + "x" + std::to_string(Q.cols()) +
                     ", A is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  require_finite(A, "A", "lyap");
  require_finite(Q, "Q", "lyap");
  if (A.size() == 0) return MatrixXd::Zero(0, 0);
  // One Schur form A = U T U' serves both sides: T Y + Y T' = -U' Q U with X = U Y U'. The
  // eigenvalues of A' are those of A, each perturbed by the backward error (hence twice it).
  const internal::RealSchurForm s = internal::real_schur(A, "lyap: A");
  require_regular_sylvester(s.eigenvalues, s.eigenvalues, 2.0 * s.backward_error, "lyap");
  const MatrixXd F = -(s.U.transpose() * Q * s.U);
  const MatrixXd Y = solve_quasi_triangular_sylvester(s.T, s.T.transpose(), true, F);
  const MatrixXd X = s.U * Y * s.U.transpose();
  require_finite_result(X, "lyap");
  return 0.5 * (X + X.transpose());
}

MatrixXd dlyap(const MatrixXd& A, const MatrixXd& Q) {
  require_square(A, "A", "dlyap");
  require_square(Q, "Q", "dlyap");
  if (Q.rows() != A.rows())
    throw InputError("dlyap: Q is " + std::to_string(Q.rows()) + "x" + std::to_string(Q.cols()) +
                     ", A is " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()));
  require_finite(A, "A", "dlyap");
  require_finite(Q, "Q", "dlyap");
  const Eigen::Index n = A.rows();
  if (n == 0) return MatrixXd::Zero(0, 0);
  // A = U T U', Y = U' X U: T Y T' - Y = -U' Q U on the real Schur form.
  const internal::RealSchurForm schur = internal::real_schur(A, "dlyap: A");
  require_regular_stein(schur.eigenvalues, schur.backward_error);
  const MatrixXd Y = solve_quasi_triangular_stein(schur.T, schur.U.transpose() * Q * schur.U);
  const MatrixXd X = schur.U * Y * schur.U.transpose();
  require_finite_result(X, "dlyap");
  return 0.5 * (X + X.transpose());
}

}  // namespace keelson::lti
