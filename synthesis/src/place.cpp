// Pole placement by state feedback (place.hpp): Kautsky-Nichols-Van Dooren and Ackermann.
#include "keelson/synthesis/place.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "internal.hpp"
#include "keelson/common/error.hpp"

namespace keelson::synthesis {

namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cplx = std::complex<double>;

// Two requested poles are the same pole when they agree to this relative distance (a repeated
// pole, or a conjugate partner given by the user to its printed digits).
constexpr double kSamePole = 1e-10;
// A mode whose PBH margin (smallest singular value of [A - l I, B] relative to its norm) is below
// this is uncontrollable, as hinf.cpp judges stabilisability.
constexpr double kUncontrollable = 1e-10;

bool same_pole(cplx a, cplx b) {
  return std::abs(a - b) <= kSamePole * std::max(1.0, std::abs(a));
}

// The poles in the order place works on them: a real pole alone, a complex one (Im > 0) followed
// by its conjugate. InputError for a count other than n, a non-finite pole, a complex pole whose
// conjugate is missing (the gain would be complex), or with `max_repeat` > 0 a pole asked for
// more often than that.
std::vector<cplx> ordered_poles(const std::vector<cplx>& poles, int n, int max_repeat,
                                const std::string& what) {
  if (static_cast<int>(poles.size()) != n)
    throw InputError(what + ": " + std::to_string(poles.size()) +
                     " poles requested for a plant of " + std::to_string(n) +
                     " states: give exactly one per state");
  std::vector<cplx> out;
  for (cplx p : poles) {
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag()))
      throw InputError(what + ": the requested poles must be finite");
    const auto count = [&](cplx q) {
      return std::count_if(poles.begin(), poles.end(), [&](cplx r) { return same_pole(q, r); });
    };
    const bool real = std::abs(p.imag()) <= kSamePole * std::max(1.0, std::abs(p));
    if (!real && count(p) != count(std::conj(p)))
      throw InputError(what + ": the complex pole " + internal::format_complex(p) +
                       " is requested without its conjugate " +
                       internal::format_complex(std::conj(p)) +
                       " (as often): a real gain places complex poles in conjugate pairs");
    if (max_repeat > 0 && count(p) > max_repeat)
      throw InputError(what + ": the pole " + internal::format_complex(p) + " is requested " +
                       std::to_string(count(p)) + " times but B has rank " +
                       std::to_string(max_repeat) +
                       ": state feedback places a pole at most rank(B) times (acker places "
                       "repeated poles of a single-input plant)");
    if (real) out.push_back({p.real(), 0.0});
    if (!real && p.imag() > 0.0) out.insert(out.end(), {p, std::conj(p)});
  }
  return out;
}

// InputError naming the first mode of A that no input reaches (Popov-Belevitch-Hautus test).
void require_controllable(const MatrixXd& A, const MatrixXd& B, const std::string& what) {
  const Eigen::VectorXcd modes = Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues();
  for (cplx l : modes) {
    const double margin = internal::pbh_margin(A, B, l, false);
    if (margin < kUncontrollable)
      throw InputError(what + ": the pair (A, B) is not controllable: the mode " +
                       internal::format_complex(l) + " is not moved by any input (PBH margin " +
                       std::to_string(margin) + "); remove it (keelson ss) or actuate it");
  }
}

// A basis of S = {x : U1' (A - l I) x = 0}, the directions an eigenvector of A - B K for the
// eigenvalue l can take (KNV 1985, eq. 2.4); real for a real l. Its dimension is m for a
// controllable pair.
MatrixXcd eigenvector_subspace(const MatrixXd& A, const MatrixXd& U1, cplx l, Eigen::Index m) {
  const Eigen::Index n = A.rows();
  if (U1.cols() == 0) return MatrixXcd::Identity(n, n);
  if (l.imag() == 0.0) {
    const MatrixXd M = U1.transpose() * (A - l.real() * MatrixXd::Identity(n, n));
    return Eigen::JacobiSVD<MatrixXd>(M, Eigen::ComputeFullV).matrixV().rightCols(m).cast<cplx>();
  }
  const MatrixXcd M = U1.cast<cplx>().adjoint() * (A.cast<cplx>() - l * MatrixXcd::Identity(n, n));
  return Eigen::JacobiSVD<MatrixXcd>(M, Eigen::ComputeFullV).matrixV().rightCols(m);
}

// The vector of S (columns orthonormal) closest in angle to y: for a complex pole the
// projection S S' y; for a real one the real combination S c maximising |y' S c| (the leading
// right singular vector of [Re(S' y)'; Im(S' y)']), so that its eigenvector stays real.
Eigen::VectorXcd closest_in(const MatrixXcd& S, const Eigen::VectorXcd& y, bool real) {
  const Eigen::VectorXcd c = S.adjoint() * y;
  if (!real) return S * c;
  MatrixXd parts(2, c.size());
  parts << c.real().transpose(), c.imag().transpose();
  const Eigen::VectorXd r = Eigen::JacobiSVD<MatrixXd>(parts, Eigen::ComputeFullV).matrixV().col(0);
  return S * r.cast<cplx>();
}

// KNV method 0: sweeps replacing each eigenvector by the unit vector of its subspace closest to
// the normal of the others' span. For a real pole each step raises |det X| (unit columns); a
// complex pair's step, which moves x and its conjugate together, need not, so the sweeps run on
// while any of the last few raised it and the best X met is kept.
int knv_sweeps(MatrixXcd& X, const std::vector<MatrixXcd>& S, const std::vector<cplx>& p) {
  const Eigen::Index n = X.cols();
  MatrixXcd best = X;
  double volume = std::abs(X.determinant());
  int sweep = 0, stalled = 0;
  while (sweep < 200 && stalled < 5) {
    ++sweep;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (p[j].imag() < 0.0) continue;  // set with its partner j - 1
      MatrixXcd others(n, n - 1);
      others << X.leftCols(j), X.rightCols(n - 1 - j);
      const Eigen::VectorXcd y =
          Eigen::HouseholderQR<MatrixXcd>(others).householderQ() * Eigen::VectorXcd::Unit(n, n - 1);
      const Eigen::VectorXcd x = closest_in(S[j], y, p[j].imag() == 0.0);
      if (x.norm() < 1e-12) continue;  // S_j normal to y: keep the vector it has
      X.col(j) = x.normalized();
      if (p[j].imag() > 0.0) X.col(j + 1) = X.col(j).conjugate();
    }
    const double grown = std::abs(X.determinant());
    stalled = grown > volume * (1.0 + 1e-9) ? 0 : stalled + 1;
    if (grown > volume) volume = grown, best = X;
  }
  X = best;
  return sweep;
}

// The gain with the poles and the eigenvector condition of A - B K, computed afresh from it.
PolePlacement finish(const MatrixXd& A, const MatrixXd& B, MatrixXd K, int sweeps) {
  PolePlacement out;
  out.iterations = sweeps;
  out.eigenvector_condition = 1.0;
  out.K = std::move(K);
  if (A.rows() == 0) return out;  // a static plant: no poles (and no 0 x 0 eigenproblem)
  const Eigen::EigenSolver<MatrixXd> eig(A - B * out.K);
  const Eigen::VectorXd sv = Eigen::JacobiSVD<MatrixXcd>(eig.eigenvectors()).singularValues();
  out.closed_loop_poles = eig.eigenvalues();
  out.eigenvector_condition = sv(0) / sv(sv.size() - 1);
  return out;
}

}  // namespace

PolePlacement place(const lti::StateSpace& plant, const std::vector<cplx>& poles) {
  plant.validate("place: plant");
  const MatrixXd &A = plant.A, &B = plant.B;
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n == 0) {  // a static plant: nothing to place, and any pole is one too many
    ordered_poles(poles, 0, 0, "place");
    return finish(A, B, MatrixXd::Zero(m, 0), 0);
  }
  const Eigen::JacobiSVD<MatrixXd> svd_b(B);
  const Eigen::Index rank =
      (svd_b.singularValues().array() > 1e-12 * std::max(1.0, svd_b.singularValues().maxCoeff()))
          .count();
  if (m == 0 || rank < m)
    throw InputError("place: B (" + std::to_string(n) + "x" + std::to_string(m) + ") has rank " +
                     std::to_string(rank) + " < " + std::to_string(m) +
                     " inputs: remove the dependent inputs");
  const std::vector<cplx> p =
      ordered_poles(poles, static_cast<int>(n), static_cast<int>(m), "place");
  require_controllable(A, B, "place");
  const Eigen::HouseholderQR<MatrixXd> qr(B);  // B = [U0 U1] [Z; 0]
  const MatrixXd U = qr.householderQ();
  const MatrixXd U0 = U.leftCols(m), U1 = U.rightCols(n - m);
  const MatrixXd Z = qr.matrixQR().topRows(m).triangularView<Eigen::Upper>();
  std::vector<MatrixXcd> S;
  MatrixXcd X(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    S.push_back(p[j].imag() < 0.0 ? MatrixXcd(S.back().conjugate())
                                  : eigenvector_subspace(A, U1, p[j], m));
    const auto repeat = std::count_if(p.begin(), p.begin() + j, [&](cplx q) {
      return same_pole(q, p[j]);
    });  // distinct columns of one subspace for a repeated pole
    X.col(j) = S.back().col(repeat % m);
  }
  const int sweeps = m > 1 ? knv_sweeps(X, S, p) : 0;
  const Eigen::VectorXcd lambda = Eigen::Map<const Eigen::VectorXcd>(p.data(), n);
  const MatrixXcd XL = X * lambda.asDiagonal();
  // A - B K = X diag(p) X^-1: solved as X' M' = (X diag(p))', real up to rounding.
  const MatrixXd M = X.transpose().partialPivLu().solve(XL.transpose()).transpose().real();
  MatrixXd K = Z.triangularView<Eigen::Upper>().solve(U0.transpose() * (A - M));
  return finish(A, B, std::move(K), sweeps);
}

PolePlacement acker(const lti::StateSpace& plant, const std::vector<cplx>& poles) {
  plant.validate("acker: plant");
  const MatrixXd &A = plant.A, &B = plant.B;
  const Eigen::Index n = A.rows();
  if (B.cols() != 1)
    throw InputError("acker: Ackermann's formula is for a single-input plant, this one has " +
                     std::to_string(B.cols()) + " inputs: use place");
  const std::vector<cplx> p = ordered_poles(poles, static_cast<int>(n), 0, "acker");
  if (n == 0) return finish(A, B, MatrixXd::Zero(1, 0), 0);  // a static plant: nothing to place
  require_controllable(A, B, "acker");
  // phi(s) = prod (s - p_i) = s^n + c_1 s^(n-1) + .. + c_n (real: conjugate pairs).
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(n + 1);
  c(0) = 1.0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = i + 1; k >= 1; --k) c(k) -= p[static_cast<size_t>(i)] * c(k - 1);
  MatrixXd phi = MatrixXd::Identity(n, n);  // Horner: phi(A) = (..(A + c_1 I) A + ..) + c_n I
  for (Eigen::Index k = 1; k <= n; ++k) phi = phi * A + c(k).real() * MatrixXd::Identity(n, n);
  MatrixXd ctrb(n, n);
  ctrb.col(0) = B;
  for (Eigen::Index k = 1; k < n; ++k) ctrb.col(k) = A * ctrb.col(k - 1);
  // K = e_n' ctrb^-1 phi(A): the last row of ctrb^-1, from ctrb' w = e_n.
  const Eigen::VectorXd w =
      ctrb.transpose().colPivHouseholderQr().solve(Eigen::VectorXd::Unit(n, n - 1));
  return finish(A, B, w.transpose() * phi, 0);
}

}  // namespace keelson::synthesis
