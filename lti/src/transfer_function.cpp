// Transfer function <-> state-space conversion (transfer_function.hpp).
#include "keelson/lti/transfer_function.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "internal.hpp"
#include "keelson/lti/lti.hpp"

namespace keelson::lti {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

VectorXd strip_leading_zeros(const VectorXd& p) {
  Eigen::Index first = 0;
  while (first < p.size() && p(first) == 0.0) ++first;
  return p.tail(p.size() - first);
}

// Coefficients (descending) of prod_i (s - r_i), real for conjugate-closed roots.
VectorXd poly_from_roots(const Eigen::VectorXcd& roots) {
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(roots.size() + 1);
  c(0) = 1.0;
  for (Eigen::Index k = 0; k < roots.size(); ++k)
    for (Eigen::Index i = k + 1; i >= 1; --i) c(i) -= roots(k) * c(i - 1);
  return c.real();
}

// Characteristic polynomial det(s I - A).
VectorXd characteristic_polynomial(const MatrixXd& A) {
  if (A.rows() == 0) return VectorXd::Ones(1);
  return poly_from_roots(Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues());
}

// The SISO channel from input j to output i.
StateSpace channel(const StateSpace& sys, int i, int j) {
  StateSpace c;
  c.A = sys.A;
  c.B = sys.B.col(j);
  c.C = sys.C.row(i);
  c.D = sys.D.block(i, j, 1, 1);
  c.Ts = sys.Ts;
  c.states = sys.states;
  return c;
}

// Of a SISO (A, b, c, d): num = det(sI - A + b c) - det(sI - A) + d det(sI - A), by the matrix
// determinant lemma det(sI - A + b c) = det(sI - A) (1 + c (sI - A)^-1 b).
TransferFunction siso_tf(const StateSpace& s) {
  TransferFunction tf;
  tf.Ts = s.Ts;
  tf.den = characteristic_polynomial(s.A);
  const double d = s.D(0, 0);
  tf.num = characteristic_polynomial(s.A - s.B * s.C) + (d - 1.0) * tf.den;
  tf.num(0) = d;  // both polynomials are monic: the leading coefficient is d exactly
  return tf;
}

void check_tf(const TransferFunction& tf, const std::string& context) {
  if (tf.den.size() == 0 || strip_leading_zeros(tf.den).size() == 0)
    throw InputError(context +
                     ": the denominator is zero; give den as coefficients in "
                     "descending powers of s, e.g. [1, 2] for s + 2");
  if (!tf.num.allFinite() || !tf.den.allFinite())
    throw InputError(context + ": num or den has a NaN or infinite coefficient");
  if (!(tf.Ts >= 0.0)) throw InputError(context + ": Ts must be 0 or positive");
  if (strip_leading_zeros(tf.num).size() > strip_leading_zeros(tf.den).size())
    throw InputError(context + ": the transfer function is improper (degree of num " +
                     std::to_string(strip_leading_zeros(tf.num).size() - 1) + " > degree of den " +
                     std::to_string(strip_leading_zeros(tf.den).size() - 1) +
                     "); a realisable model needs deg num <= deg den");
}

}  // namespace

StateSpace ss(const TransferFunction& tf) {
  check_tf(tf, "ss");
  const VectorXd den = strip_leading_zeros(tf.den);
  const Eigen::Index n = den.size() - 1;
  const VectorXd a = den / den(0);
  VectorXd b = VectorXd::Zero(n + 1);
  const VectorXd num = strip_leading_zeros(tf.num);
  b.tail(num.size()) = num / den(0);
  // Controllable canonical form (Kailath, Linear Systems, 1980): first row -a_1..-a_n,
  // ones on the subdiagonal, B = e_1, C_k = b_k - b_0 a_k, D = b_0; then balanced (below).
  StateSpace sys;
  sys.A = MatrixXd::Zero(n, n);
  if (n > 0) {
    sys.A.row(0) = -a.tail(n).transpose();
    sys.A.bottomLeftCorner(n - 1, n - 1).setIdentity();
  }
  sys.B = MatrixXd::Zero(n, 1);
  if (n > 0) sys.B(0, 0) = 1.0;
  sys.C = (b.tail(n) - b(0) * a.tail(n)).transpose();
  sys.D = MatrixXd::Constant(1, 1, b(0));
  sys.Ts = tf.Ts;
  assign_default_names(sys);
  // The companion form of a badly scaled polynomial spans the ratio of its coefficients
  // (1e-10 s^2 + s + 1: entries 1e10 beside ones); every later rank decision, eigenvalue,
  // frequency response and matrix exponential loses those digits. The power-of-2 state scaling
  // of lti_balance.cpp brings the entries to the geometric mean (1e5 here) without changing
  // the transfer function by one rounding.
  return detail::balanced(sys);
}

StateSpace ss(const TransferMatrix& tm) {
  const int p = tm.num_outputs(), m = tm.num_inputs();
  if (p == 0 || m == 0) throw InputError("ss: the transfer matrix is empty");
  StateSpace sys = StateSpace::gain(MatrixXd::Zero(p, m), tm.Ts);
  for (int i = 0; i < p; ++i) {
    if (static_cast<int>(tm.g[static_cast<size_t>(i)].size()) != m)
      throw InputError("ss: row " + std::to_string(i + 1) + " of the transfer matrix has " +
                       std::to_string(tm.g[static_cast<size_t>(i)].size()) + " entries, expected " +
                       std::to_string(m) + " (one per input)");
    for (int j = 0; j < m; ++j) {
      TransferFunction entry = tm.g[static_cast<size_t>(i)][static_cast<size_t>(j)];
      entry.Ts = tm.Ts;
      check_tf(entry, "ss: transfer matrix entry (output " + std::to_string(i + 1) + ", input " +
                          std::to_string(j + 1) + ")");
      const StateSpace e = ss(entry);
      const Eigen::Index n0 = sys.A.rows(), ne = e.A.rows();
      sys.A = detail::block_diagonal(sys.A, e.A);
      MatrixXd B = MatrixXd::Zero(n0 + ne, m);
      B.topRows(n0) = sys.B;
      B.block(n0, j, ne, 1) = e.B;
      MatrixXd C = MatrixXd::Zero(p, n0 + ne);
      C.leftCols(n0) = sys.C;
      C.block(i, n0, 1, ne) = e.C;
      sys.B = B;
      sys.C = C;
      sys.D(i, j) = e.D(0, 0);
    }
  }
  sys.states.clear();
  sys.inputs = tm.inputs;
  sys.outputs = tm.outputs;
  assign_default_names(sys);
  sys.validate("ss (transfer matrix names)");
  // Only the modes the entries share are to go (each entry's companion form is minimal unless
  // its num and den have a common root): the structural tolerance, not minreal's default 1e-9,
  // which would merge a mode at -3 into a stiff entry's -1e10 (its Krylov weight 3e-10).
  return minimal_realisation(sys);
}

double structural_tolerance(int num_states) {
  const double n = std::max(1, num_states);
  return n * n * std::numeric_limits<double>::epsilon();
}

StateSpace minimal_realisation(const StateSpace& sys) {
  return minreal(sys, structural_tolerance(sys.num_states()));
}

TransferMatrix tf(const StateSpace& input) {
  const StateSpace sys = detail::checked(input, "tf");
  TransferMatrix tm;
  tm.Ts = sys.Ts;
  tm.inputs = sys.inputs;
  tm.outputs = sys.outputs;
  tm.g.resize(static_cast<size_t>(sys.num_outputs()));
  for (int i = 0; i < sys.num_outputs(); ++i)
    for (int j = 0; j < sys.num_inputs(); ++j)
      tm.g[static_cast<size_t>(i)].push_back(siso_tf(minreal(channel(sys, i, j))));
  return tm;
}

}  // namespace keelson::lti
