// keelson/synthesis/pid_decoupling.hpp: static decouplers for multi-loop PID control of a square
// MIMO plant, and the interaction measure they are judged by.
//
// A static decoupler W makes G W diagonal at one frequency: W = G(0)^-1 (inverse DC gain,
// steady-state decoupling, Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed.
// 2005, sec. 3.4.1). The loops are then tuned on the diagonal of G W, and the controller applies
// u = W v (pid_controller.hpp, "decoupler").
//
// Interaction is measured by the relative gain array Lambda(G) = G .* (G^-1)^T (Bristol 1966)
// and its "RGA number" ||Lambda - I||_sum (S&P sec. 3.4): 0 for a diagonal (decoupled) plant.
//
//   Eigen::MatrixXd W = keelson::synthesis::static_decoupler(G);
//   double before = rga_number(lti::freqresp(G, w));
//   double after  = rga_number(lti::freqresp(G, w) * W);
//
// WARNING: a decoupler inverts the plant's DC gain; an ill-conditioned G(0) (large RGA
// elements) gives a W that is very sensitive to model error (S&P sec. 3.4.2): check
// relative_gain_array(dc_gain(G)) before relying on it.
#pragma once

#include <Eigen/Dense>

#include "keelson/linearize/state_space.hpp"

namespace keelson::synthesis {

// Lambda = G .* (G^-1)^T of a square complex matrix; NumericalError if G is singular.
Eigen::MatrixXcd relative_gain_array(const Eigen::MatrixXcd& G);
// sum_ij |Lambda_ij - delta_ij|.
double rga_number(const Eigen::MatrixXcd& G);

// W = G(0)^-1 for a square continuous plant without poles at 0; NumericalError if G(0) is
// singular (condition number above 1e12) or does not exist (an integrating channel).
Eigen::MatrixXd static_decoupler(const StateSpace& G);

}  // namespace keelson::synthesis
