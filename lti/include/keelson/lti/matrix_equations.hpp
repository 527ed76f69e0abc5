// keelson/lti/matrix_equations.hpp: the linear matrix equations of control design.
//
// Gramians, balanced truncation, H2 norms and Riccati-based synthesis all reduce to one of
//
//   lyap(A, Q)         A X + X A^T + Q = 0        (continuous Lyapunov)
//   dlyap(A, Q)        A X A^T - X + Q = 0        (discrete Lyapunov / Stein)
//   sylvester(A, B, C) A X + X B = C              (Sylvester)
//
// solved by the Bartels-Stewart method (Bartels & Stewart 1972, CACM 15(9)) on the real Schur
// form (LAPACK DGEES and DTRSYL; the Stein equation by Kitagawa's 1977 block back-substitution,
// which LAPACK lacks, see matrix_equations.cpp).
//
// Example (controllability gramian of a stable system):
//   Eigen::MatrixXd Wc = keelson::lti::lyap(sys.A, sys.B * sys.B.transpose());
//
// WARNING: the equations are singular when lambda_i(A) + lambda_j(B) = 0 (Sylvester; lyap:
// an eigenvalue pair of A symmetric about the imaginary axis, e.g. an integrator) or
// lambda_i(A) * lambda_j(A) = 1 (dlyap). These throw NumericalError naming the eigenvalues; a
// gramian of an unstable or marginally stable system does not exist.
#pragma once

#include <string>

#include <Eigen/Dense>

namespace keelson::lti {

// The complex Schur form M = U T U^H (U unitary, T upper triangular), the one entry to Eigen's
// ComplexSchur in keelson, with its backward error ||M - U T U^H||_F measured (0 for a triangular
// M, which is its own form). Eigen squares entries when it forms its shifts: beyond about 1e150
// they overflow and the iteration indexes out of bounds (libFuzzer findings on lyap and c2d), so
// a non-finite matrix, or one that needs the iteration (is not triangular) with an entry beyond
// 1e150, is refused with a NumericalError naming `what` (e.g. "c2d: A"), as is an iteration that
// does not converge.
struct SchurForm {
  Eigen::MatrixXcd U, T;
  double backward_error = 0.0;
};
SchurForm complex_schur(const Eigen::MatrixXcd& M, const std::string& what);

// X with A X + X A^T + Q = 0. Q symmetric gives a symmetric X (symmetrised on return).
Eigen::MatrixXd lyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

// X with A X A^T - X + Q = 0. Q symmetric gives a symmetric X (symmetrised on return).
Eigen::MatrixXd dlyap(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

// X with A X + X B = C; A is n x n, B is m x m, C is n x m.
Eigen::MatrixXd sylvester(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& C);

}  // namespace keelson::lti
