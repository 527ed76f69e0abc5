// keelson/synthesis/pid_decoupling.hpp: static decouplers for multi-loop PID control of a square
// MIMO plant, the interaction measure they are judged by, and multi-loop tuning of the PIDs
// (with the decoupler fixed, or jointly with its entries: the systune structure of seed 004).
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

#include <string>
#include <vector>

#include "keelson/linearize/state_space.hpp"
#include "keelson/synthesis/pid.hpp"

namespace keelson::synthesis {

// Lambda = G .* (G^-1)^T of a square complex matrix; NumericalError if G is singular.
Eigen::MatrixXcd relative_gain_array(const Eigen::MatrixXcd& G);
// sum_ij |Lambda_ij - delta_ij|.
double rga_number(const Eigen::MatrixXcd& G);

// W = G(0)^-1 for a square continuous plant without poles at 0; NumericalError if G(0) is
// singular (condition number above 1e12) or does not exist (an integrating channel).
Eigen::MatrixXd static_decoupler(const StateSpace& G);

// ALIGN (MacFarlane & Kouvaritakis 1977; Maciejowski, Multivariable Feedback Design 1989,
// sec. 4.6): the real W that makes the complex G W as nearly as possible a diagonal of unit
// phasors. Column k solves min over real w and real theta of ||G w - e^{j theta} e_k||^2 (the
// off-diagonal energy of column k of G W plus (|(G W)_kk| - 1)^2): for fixed theta a real least
// squares problem [Re G; Im G] w = [cos theta e_k; sin theta e_k], and the residual is a
// quadratic form in (cos theta, sin theta), minimised by the eigenvector of its smallest
// eigenvalue. Real G: W = G^-1. G = e^{j phi} G0 with G0 real: W = +-G0^-1, exactly. The sign
// of each column is free (w and -w align equally well): the one nearest the same column of
// `reference` (dot product), or without a reference the one with cos theta >= 0.
Eigen::MatrixXd align(const Eigen::MatrixXcd& G, const Eigen::MatrixXd& reference = {});

// The real approximation of G(j w_c)^-1 at the crossover w_c > 0 by ALIGN, column signs followed
// continuously from w -> 0 (where ALIGN gives G(0)^-1 with cos theta >= 0) up to w_c, so that
// each decoupled loop keeps the sign of its steady-state gain. InputError for a non-square or
// discrete plant or w_c <= 0; NumericalError if G(j w) is singular on the way.
Eigen::MatrixXd crossover_decoupler(const StateSpace& G, double w_c);

// ---- multi-loop PID tuning: u = W v, v_i = PID_i(r_i, y_i), plant G square (loop i measures
// output i; W's column i is loop i's direction in the actuators) -------------------------------
//
// The objective is the sum over the loops of their PidObjective (IAE or ITAE of the errors of
// ALL outputs) over unit steps of each setpoint (setpoint_weight) and of a load at each plant
// input (load_weight), on the linear MIMO closed loop. Constraints are the MIMO peaks, the
// largest singular value over frequency of the output sensitivity S = (I + G W C)^-1 and of
// T = I - S (Skogestad & Postlethwaite 2005, sec. 4.10: they bound the worst direction, not
// just each loop's), and closed-loop poles left of -decay_margin.
//
// The decision variables are the PID gains (scaled by the starting gains, bounded to [0, 3x])
// and, with tune_decoupler, the OFF-DIAGONAL entries of W, its diagonal fixed at 1: column k of
// W scaled by d > 0 is the same controller as loop k's PID gains scaled by d, so a free
// diagonal adds only a flat direction. (A W with a zero diagonal entry, i.e. another pairing,
// is out of reach: the pairing is chosen by the RGA before tuning.)
struct MultiloopPidOptions {
  PidStructure structure = PidStructure::PID;
  PidObjective objective = PidObjective::IAE;  // IAE or ITAE
  std::vector<double> Tf = {};                 // [s] per loop; empty / <= 0: 0.05 T_sum of loop
  double max_peak_sensitivity = 1.6;           // bound on max_w sigma_max(S(jw)), > 1
  double max_peak_complementary_sensitivity = 0.0;  // bound on sigma_max(T); <= 0: none
  double decay_margin = 0.0;                        // [1/s]; <= 0: 5/t_final
  double load_weight = 1.0, setpoint_weight = 0.0;
  double t_final = 0.0;  // [s]; <= 0: 25 max T_sum over the loops
  int samples = 1500;
  int frequencies = 400;  // optimiser's log grid for the peaks
  int local_evaluations = 600;
  bool tune_decoupler = false;   // joint: the off-diagonal entries of W are free too
  double decoupler_bound = 0.0;  // |W_ij| <= this off the diagonal; <= 0: max(2, 2 max|W0_ij|)
  unsigned seed = 1;             // for the starting SISO tunings (tune_pid)
};

struct MultiloopPidResult {
  std::vector<Pid> pids;                // loop order
  Eigen::MatrixXd decoupler;            // W, diagonal 1 when tuned jointly
  double objective = 0.0;               // the weighted sum
  std::vector<double> loop_objectives;  // per loop (its errors over all the steps)
  double peak_sensitivity = 0.0, peak_complementary_sensitivity = 0.0;  // dense grid
  double slowest_pole_real = 0.0;
  double t_final = 0.0;  // [s] the resolved horizon of the objective
  int evaluations = 0;
  std::string message;
};

// The MIMO closed loop: inputs r_1..r_n, d_1..d_n (loads at the plant inputs), outputs y.
StateSpace multiloop_closed_loop(const StateSpace& G, const std::vector<Pid>& pids,
                                 const Eigen::MatrixXd& W);
// sigma_max(S) and sigma_max(T) peaks on the log grid w.
std::pair<double, double> multiloop_peaks(const StateSpace& G, const std::vector<Pid>& pids,
                                          const Eigen::MatrixXd& W, const std::vector<double>& w);

// Starts from each loop tuned alone by tune_pid on the diagonal (G W)_ii under the same M_S
// bound (and those gains detuned, for a start that meets the MIMO bound despite interaction),
// then LN_COBYLA on the MIMO problem. With tune_decoupler, also from the fixed-W optima for W0
// and for I, so the joint result is never worse than either. The result's peaks are re-checked
// on a grid 10x denser. NumericalError if nothing meets the bounds.
MultiloopPidResult tune_multiloop_pid(const StateSpace& G, const Eigen::MatrixXd& W0,
                                      const MultiloopPidOptions& o);

}  // namespace keelson::synthesis
