// keelson/lti/internal/staircase.hpp: the controllability staircase of minreal (not installed),
// shared with the Riccati existence test (synthesis/src/riccati.cpp).
#pragma once

#include <Eigen/Dense>

namespace keelson::lti::internal {

// Orthonormal basis of the controllable subspace span[B, A B, A^2 B, ...], one Krylov block at a
// time with an SVD rank decision (Van Dooren 1981): the first block's rank relative to ||B||,
// the later blocks' relative to ||A|| (Varga 1981; lti/src/minreal.cpp).
Eigen::MatrixXd controllable_basis(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double tol);

}  // namespace keelson::lti::internal
