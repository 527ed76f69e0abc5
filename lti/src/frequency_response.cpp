// Frequency responses of one model at many points (lti.hpp: FrequencyResponse, freqresp).
//
// The model is checked and balanced once and its A reduced to upper Hessenberg form
// H = Q' A Q by orthogonal similarity; then C (x I - A)^-1 B = (C Q) (x I - H)^-1 (Q' B), and
// x I - H is factored in O(n^2) by Gaussian elimination with partial pivoting, which on a
// Hessenberg matrix only ever compares two rows (Laub 1981, "Efficient multivariable frequency
// response computations", IEEE Trans. Automatic Control 26(2), 407-408). A point costs O(n^2 m)
// instead of the O(n^3) of a dense LU, and the balancing is no longer repeated per point.
// Eigen has no Hessenberg solver and LAPACK none for a complex shift of a real Hessenberg matrix
// (SLICOT's TB05AD, which does this, is not in Debian), so the elimination is written here.
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "internal.hpp"
#include "keelson/lti/frequency_response.hpp"
#include "keelson/lti/lti.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;
using RowMatrixXcd = Eigen::Matrix<cd, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kSingular = 10 * std::numeric_limits<double>::epsilon();

std::string point_text(cd x) {
  return std::to_string(x.real()) + (x.imag() < 0 ? " - " : " + ") +
         std::to_string(std::abs(x.imag())) + "i";
}

// P L U of x I - H for an upper Hessenberg H: step k eliminates the one subdiagonal entry of
// column k against row k or, if larger, row k + 1 (swapped first), so L is unit lower
// bidiagonal up to the swaps and U upper triangular. Plain loops on a row-major U: at the sizes
// of a loop or a weighted plant (n ~ 10-100) Eigen's blocked triangular solves and the hypot in
// |z| cost several times the arithmetic.
class HessenbergLu {
 public:
  // `column_norms(j)` = sum over i != j of |H(i, j)|: ||x I - H||_1 without touching H again.
  HessenbergLu(const MatrixXd& H, const Eigen::VectorXd& column_norms, cd x)
      : n_(H.rows()), U_(-H.cast<cd>()), l_(static_cast<size_t>(n_)), swapped_(l_.size()) {
    for (Eigen::Index j = 0; j < n_; ++j) {
      U_(j, j) += x;
      norm1_ = std::max(norm1_, column_norms(j) + std::abs(U_(j, j)));
    }
    for (Eigen::Index k = 0; k + 1 < n_; ++k) {
      cd* pivot_row = &U_(k, 0);
      cd* next_row = &U_(k + 1, 0);
      const auto i = static_cast<size_t>(k);
      swapped_[i] = std::norm(next_row[k]) > std::norm(pivot_row[k]);
      if (swapped_[i]) std::swap_ranges(pivot_row + k, pivot_row + n_, next_row + k);
      // A zero pivot means a zero column below it as well: nothing to eliminate.
      const cd l = pivot_row[k] == cd(0.0) ? cd(0.0) : next_row[k] / pivot_row[k];
      l_[i] = l;
      for (Eigen::Index j = k + 1; j < n_; ++j)  // next_row[j] -= l pivot_row[j], written out
        next_row[j] -= cd(l.real() * pivot_row[j].real() - l.imag() * pivot_row[j].imag(),
                          l.real() * pivot_row[j].imag() + l.imag() * pivot_row[j].real());
      next_row[k] = 0.0;
    }
    inverse_pivot_.resize(n_);
    for (Eigen::Index j = 0; j < n_; ++j) {
      singular_ = singular_ || U_(j, j) == cd(0.0);
      inverse_pivot_(j) = singular_ ? cd(0.0) : 1.0 / U_(j, j);
    }
  }

  // (x I - H)^-1 b, column by column.
  MatrixXcd solve(MatrixXcd b) const {
    for (Eigen::Index c = 0; c < b.cols(); ++c) solve_in_place(b.col(c).data());
    return b;
  }

  // 1 / (||M||_1 est||M^-1||_1), the quantity Eigen's PartialPivLU::rcond returns, judged by the
  // dense path's threshold. (||x I - H||_1 is not ||x I - A||_1: Q preserves the 2-norm only, so
  // near the threshold a point may take the other path; the dense one answers it the same way.)
  double rcond() const {
    if (singular_) return 0.0;
    const double inverse_norm = inverse_norm1_estimate();
    return norm1_ > 0.0 && inverse_norm > 0.0 ? 1.0 / (norm1_ * inverse_norm) : 0.0;
  }

 private:
  void solve_in_place(cd* b) const {
    for (Eigen::Index k = 0; k + 1 < n_; ++k) {
      const auto i = static_cast<size_t>(k);
      if (swapped_[i]) std::swap(b[k], b[k + 1]);
      b[k + 1] -= l_[i] * b[k];
    }
    for (Eigen::Index i = n_ - 1; i >= 0; --i) {  // U back substitution
      const cd* row = &U_(i, 0);
      double re = b[i].real(), im = b[i].imag();
      for (Eigen::Index j = i + 1; j < n_; ++j) {
        // The product written out: std::complex's operator* guards against inf * 0 with a
        // branch per term (C99 Annex G), which costs more than the arithmetic here; the
        // operands are finite (a non-finite result is refused by the caller).
        re -= row[j].real() * b[j].real() - row[j].imag() * b[j].imag();
        im -= row[j].real() * b[j].imag() + row[j].imag() * b[j].real();
      }
      b[i] = cd(re, im) * inverse_pivot_(i);
    }
  }

  // (x I - H)^-H b: U^H first (column-oriented, along U's rows), then the eliminations'
  // adjoints in reverse order.
  void solve_adjoint_in_place(cd* b) const {
    for (Eigen::Index j = 0; j < n_; ++j) {
      b[j] *= std::conj(inverse_pivot_(j));
      const cd* row = &U_(j, 0);
      const double re = b[j].real(), im = b[j].imag();
      for (Eigen::Index i = j + 1; i < n_; ++i)  // b[i] -= conj(row[i]) b[j], written out
        b[i] -=
            cd(row[i].real() * re + row[i].imag() * im, row[i].real() * im - row[i].imag() * re);
    }
    for (Eigen::Index k = n_ - 2; k >= 0; --k) {
      const auto i = static_cast<size_t>(k);
      b[k] -= std::conj(l_[i]) * b[k + 1];
      if (swapped_[i]) std::swap(b[k], b[k + 1]);
    }
  }

  // Hager's estimate of ||M^-1||_1 with Higham's safeguards: at most five pairs of solves with
  // M and M^H, then the alternating-sign vector (Higham 1988, "FORTRAN codes for estimating the
  // one-norm of a real or complex matrix, with applications to condition estimation", ACM TOMS
  // 14(4), Algorithm 4.1; LAPACK's ZLACON).
  double inverse_norm1_estimate() const {
    const auto n = static_cast<double>(n_);
    Eigen::VectorXcd x = Eigen::VectorXcd::Constant(n_, 1.0 / n), y, z;
    double estimate = 0.0;
    Eigen::Index last = -1;
    for (int iteration = 0; iteration < 5; ++iteration) {
      y = x;
      solve_in_place(y.data());
      const double norm = y.cwiseAbs().sum();
      if (iteration > 0 && norm <= estimate) break;
      estimate = norm;
      z = y.unaryExpr([](cd v) { return v == cd(0.0) ? cd(1.0) : v / std::abs(v); });
      solve_adjoint_in_place(z.data());
      Eigen::Index j = 0;
      const double largest = z.cwiseAbs().maxCoeff(&j);
      if (iteration > 0 && (j == last || largest <= std::real(z.dot(x)))) break;
      last = j;
      x = Eigen::VectorXcd::Unit(n_, j);
    }
    for (Eigen::Index i = 0; i < n_; ++i)
      x(i) = (i % 2 == 0 ? 1.0 : -1.0) * (1.0 + static_cast<double>(i) / std::max(n - 1.0, 1.0));
    solve_in_place(x.data());
    return std::max(estimate, 2.0 * x.cwiseAbs().sum() / (3.0 * n));
  }

  Eigen::Index n_;
  RowMatrixXcd U_;
  std::vector<cd> l_;
  std::vector<bool> swapped_;
  Eigen::VectorXcd inverse_pivot_;
  double norm1_ = 0.0;
  bool singular_ = false;
};

// (x I - A)^-1 B with the rows and columns of (x I - A) scaled to unit max-norm (LAPACK xGEEQU's
// equilibration), or nullopt if even that is singular to working precision.
std::optional<MatrixXcd> equilibrated_solve(MatrixXcd M, const MatrixXcd& B) {
  auto inverse_or_one = [](double v) { return v > 0.0 && std::isfinite(v) ? 1.0 / v : 1.0; };
  const Eigen::VectorXd row = M.cwiseAbs().rowwise().maxCoeff().unaryExpr(inverse_or_one);
  M = row.asDiagonal() * M;
  const Eigen::VectorXd col =
      M.cwiseAbs().colwise().maxCoeff().transpose().unaryExpr(inverse_or_one);
  M = M * col.asDiagonal();
  const Eigen::PartialPivLU<MatrixXcd> lu(M);
  if (!(lu.rcond() > kSingular)) return std::nullopt;
  return col.asDiagonal() * lu.solve(row.asDiagonal() * B);
}

// (x I - A)^-1 B on the dense balanced A, for the points the Hessenberg factors call singular:
// LU with partial pivoting, and if that too is singular to working precision, the equilibrated
// solve (a pole at -1e-8 beside one at -1e8 has rcond 1e-16, yet is exact on the diagonal).
std::optional<MatrixXcd> dense_solve(const MatrixXd& A, const MatrixXd& B, cd x) {
  MatrixXcd M = -A.cast<cd>();
  M.diagonal().array() += x;
  const Eigen::PartialPivLU<MatrixXcd> lu(M);
  if (lu.rcond() > kSingular) return lu.solve(B.cast<cd>());
  return equilibrated_solve(std::move(M), B.cast<cd>());
}

}  // namespace

FrequencyResponse::FrequencyResponse(const StateSpace& sys, std::string context)
    : context_(std::move(context)) {
  const StateSpace bal = detail::balanced(detail::checked(sys, context_));
  Ts_ = bal.Ts;
  A_ = bal.A;
  B_ = bal.B;
  C_ = bal.C;
  D_ = bal.D;
  if (bal.num_states() == 0) return;
  const Eigen::HessenbergDecomposition<MatrixXd> hess(bal.A);
  H_ = hess.matrixH();
  H_column_norms_ = H_.cwiseAbs().colwise().sum().transpose() - H_.diagonal().cwiseAbs();
  const MatrixXd Q = hess.matrixQ();
  QtB_ = (Q.transpose() * bal.B).cast<cd>();
  CQ_ = (bal.C * Q).cast<cd>();
}

MatrixXcd FrequencyResponse::at(cd x) const {
  // No states, or no channel to respond in (Eigen's triangular solve is undefined on no columns).
  if (H_.size() == 0 || D_.size() == 0) return D_.cast<cd>();
  // LU with partial pivoting is backward stable: the response is that of a model perturbed in the
  // last digits of the balanced (x I - A), the best any method can give. Only a matrix singular
  // to working precision (x on a pole) is refused; ill-conditioned points (an integrator beside a
  // 1e7 rad/s weight pole, rcond ~ 1e-14) are answered.
  const HessenbergLu lu(H_, H_column_norms_, x);
  MatrixXcd G;
  if (lu.rcond() > kSingular) {
    G = CQ_ * lu.solve(QtB_) + D_.cast<cd>();
  } else {
    const std::optional<MatrixXcd> X = dense_solve(A_, B_, x);
    if (!X)
      throw NumericalError(context_ + ": the model has a pole at (or numerically at) " +
                           point_text(x) + ", so the response there is infinite");
    G = C_.cast<cd>() * *X + D_.cast<cd>();
  }
  if (!G.allFinite())
    throw NumericalError(context_ + ": the response at " + point_text(x) +
                         " overflows double precision");
  return G;
}

MatrixXcd FrequencyResponse::operator()(double w) const {
  if (!std::isfinite(w)) throw InputError(context_ + ": the frequency must be finite");
  const cd jw(0.0, w);
  return at(Ts_ > 0.0 ? std::exp(jw * Ts_) : jw);
}

Eigen::MatrixXcd freqresp(const StateSpace& sys, double w) {
  return FrequencyResponse(sys, "freqresp")(w);
}

}  // namespace keelson::lti
