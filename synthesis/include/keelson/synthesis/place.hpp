// keelson/synthesis/place.hpp: state-feedback pole placement.
//
//   std::vector<std::complex<double>> p = {{-1, 2}, {-1, -2}, {-3, 0}};
//   auto d = keelson::synthesis::place(plant, p);   // u = -K x, eig(A - B K) = p, any inputs
//   auto a = keelson::synthesis::acker(plant, p);   // single input only, Ackermann's formula
//
// Continuous or discrete alike: the requested poles are s (Ts == 0) or z (Ts > 0) values of the
// closed loop A - B K, with the sign of lqr (u = -K x).
//
// place: the robust assignment of Kautsky, Nichols & Van Dooren (1985), "Robust pole assignment
// in linear state feedback", Int. J. Control 41(5), method 0: each closed-loop eigenvector x_j is
// chosen in the subspace S_j = ker(U1' (A - p_j I)) it must lie in (B = [U0 U1] [Z; 0]), one at a
// time as orthogonal as S_j allows to the other eigenvectors, which minimises the sensitivity of
// the placed poles (the condition number of X, reported). Then K = Z^-1 U0' (A - X P X^-1).
// A pole may be requested at most rank(B) times (a diagonalisable closed loop).
//
// acker: K = e_n' [B, A B, .., A^(n-1) B]^-1 phi(A), phi the requested characteristic polynomial
// (Ackermann 1972, "Der Entwurf linearer Regelungssysteme im Zustandsraum", Regelungstechnik
// 20(7)); repeated poles allowed.
//
// WARNING: acker inverts the controllability matrix, whose condition number grows
// exponentially with the order: beyond ~10 states its poles are inaccurate (compare
// closed_loop_poles); prefer place. Both refuse (InputError, naming the mode) an uncontrollable
// pair, a complex pole without its conjugate, and a pole count other than the number of states.
#pragma once

#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "keelson/lti/state_space.hpp"

namespace keelson::synthesis {

struct PolePlacement {
  Eigen::MatrixXd K;                   // u = -K x
  Eigen::VectorXcd closed_loop_poles;  // eig(A - B K), computed afresh from K
  double eigenvector_condition = 0.0;  // cond_2 of the unit eigenvectors of A - B K: the
                                       // sensitivity of the poles to perturbations of A - B K
                                       // (large for a repeated pole, infinite if defective)
  int iterations = 0;                  // sweeps of the eigenvector update (place)
};

PolePlacement place(const lti::StateSpace& plant, const std::vector<std::complex<double>>& poles);

PolePlacement acker(const lti::StateSpace& plant, const std::vector<std::complex<double>>& poles);

}  // namespace keelson::synthesis
