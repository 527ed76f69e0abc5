// keelson/synthesis/pid_decoupling.hpp: static decouplers for multi-loop PID control of a square
// MIMO plant, the interaction measure they are judged by, and multi-loop tuning of the PIDs
// (with the decoupler fixed, or jointly with its entries: the systune structure of the
// AUV-disturbance slides).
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

#include "keelson/lti/state_space.hpp"
#include "keelson/synthesis/pid.hpp"

namespace keelson::synthesis {

// Lambda = G .* (G^-1)^T of a square complex matrix; NumericalError if G is singular.
Eigen::MatrixXcd relative_gain_array(const Eigen::MatrixXcd& G);
// sum_ij |Lambda_ij - delta_ij|.
double rga_number(const Eigen::MatrixXcd& G);

// W = G(0)^-1 for a square continuous plant without poles at 0; NumericalError if G(0) is
// singular (condition number above 1e12) or does not exist (an integrating channel).
Eigen::MatrixXd static_decoupler(const lti::StateSpace& G);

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
Eigen::MatrixXd crossover_decoupler(const lti::StateSpace& G, double w_c);

// ---- dynamic decouplers (Gagnon, Pomerleau & Desbiens 1998, "Simplified, ideal or inverted
// decoupling?", ISA Transactions 37; Wade 1997 for inverted decoupling) ----------------------
//
// A square plant whose elements carry input-output delays, G_ij(s) e^{-theta_ij s}: the rational
// part `G` (delay-free, continuous) and the delay of each element (empty: none). Delays must stay
// explicit here: a Pade approximation puts right-half-plane zeros into every element, and a
// decoupler built from it would cancel them (unstable); with the delays explicit, a ratio of
// elements keeps only the delay difference, realised by Pade in the decoupler itself.
struct DelayedPlant {
  lti::StateSpace G;       // square, continuous, delay-free
  Eigen::MatrixXd delays;  // theta_ij >= 0 [s], G's size; empty: no delays
};
// G with each delayed element's delay replaced by pade(theta_ij, pade_order), element by element
// (each element minimal; the whole is not reduced further, since minreal's rank decisions fail
// on the badly scaled companion forms of long, high-order Pade delays). G itself if no delays.
lti::StateSpace realize(const DelayedPlant& P, int pade_order = 4);

// For a 2x2 plant (the closed forms of Gagnon et al.; n x n would need the cofactors of G, sums
// of differently delayed products that are no single element times a delay):
//   simplified: D = [[1, d12], [d21, 1]], d12 = -G12/G11, d21 = -G21/G22, u = D v;
//               G D = diag(G11 - G12 G21/G22, G22 - G12 G21/G11).
//   ideal:      D = m [[1, d12], [d21, 1]], m = 1/(1 - d12 d21) = 1/(1 - G12 G21/(G11 G22));
//               G D = diag(G11, G22).
//   inverted:   u = v + D_o u with D_o = [[0, d12], [d21, 0]] in a feedback path: the transfer
//               v -> u is (I - D_o)^-1 = the ideal D, so G D = diag(G11, G22) too, but the
//               elements are the simplified ones, and the runtime feeds the SATURATED actuator
//               commands back through D_o, so the decoupler stays consistent when an actuator
//               saturates (pid_controller.hpp, "dynamic_decoupler").
// Realisable only if (each refused with an InputError naming the element and the reason):
//   d_ij = -G_ij/G_ii is proper: relative degree of G_ij >= that of G_ii;
//   d_ij needs no prediction: theta_ij >= theta_ii;
//   d_ij is stable: G_ii has no zero with Re >= 0 that G_ij does not share (the decoupler would
//     cancel it), and G_ij no unstable pole that G_ii does not share;
// and for ideal / inverted, m is stable (1 - G12 G21/(G11 G22) has no zero with Re >= 0,
// NumericalError) and proper (d12 d21 -> 1 at high frequency makes I - D_o singular).
enum class DynamicDecoupling { simplified, ideal, inverted };

struct DynamicDecoupler {
  DynamicDecoupling kind = DynamicDecoupling::simplified;
  // simplified / ideal: D(s), inputs the loop outputs v, outputs the actuator commands u.
  // inverted: the feedback path D_o(s), inputs u, outputs what is added to v. Minimal by
  // construction (order: that of d12 plus d21, each with its Pade delay).
  lti::StateSpace D;
};

DynamicDecoupler dynamic_decoupler(const DelayedPlant& P, DynamicDecoupling kind,
                                   int pade_order = 4);
// The transfer v -> u: D, or (I - D_o)^-1 for inverted (D_o's states).
lti::StateSpace decoupler_transfer(const DynamicDecoupler& d);
std::string name_of(DynamicDecoupling kind);  // "simplified", "ideal", "inverted"

// ---- multi-loop PID tuning: u = W v, v_i = PID_i(r_i, y_i), plant G square (loop i measures
// output i; W's column i is loop i's direction in the actuators) -------------------------------
//
// The objective is the sum over the loops of their PidObjective (IAE, ITAE or ISE of the errors
// of ALL outputs) over unit steps of each setpoint (setpoint_weight) and of a load at each plant
// input (load_weight), on the linear MIMO closed loop, each loop's term times its loop_weight.
// IAE and ITAE by simulation; ISE exactly, by one Lyapunov equation per loop (as tune_pid).
// Constraints are the MIMO peaks, the largest singular value over frequency of the output
// sensitivity S = (I + G W C)^-1 and of T = I - S (Skogestad & Postlethwaite 2005, sec. 4.10: they
// bound the worst direction, not just each loop's), optionally each loop's own peaks max_w |S_ii|
// and |T_ii| (the loop's sensitivities with the other loops closed, see effective_loop_gain;
// bounded per loop, as M_S and M_T of a SISO loop), optionally the control effort
// sigma_max(K S), K = W C (output noise to plant inputs), and closed-loop poles left of
// -decay_margin.
//
// The decision variables are the PID gains (scaled by the starting gains, bounded to [0, 3x])
// and, with tune_decoupler, the OFF-DIAGONAL entries of W, its diagonal fixed at 1: column k of
// W scaled by d > 0 is the same controller as loop k's PID gains scaled by d, so a free
// diagonal adds only a flat direction. (A W with a zero diagonal entry, i.e. another pairing,
// is out of reach: the pairing is chosen by the RGA before tuning.)
struct MultiloopPidOptions {
  PidStructure structure = PidStructure::PID;
  PidObjective objective = PidObjective::IAE;
  std::vector<double> loop_weights = {};  // >= 0 per loop, not all 0; empty: 1 each
  std::vector<double> Tf = {};            // [s] per loop; empty / <= 0: 0.05 T_sum of loop
  double max_peak_sensitivity = 1.6;      // bound on max_w sigma_max(S(jw)), > 1
  double max_peak_complementary_sensitivity = 0.0;  // bound on sigma_max(T); <= 0: none
  double max_control_effort = 0.0;  // bound on max_w sigma_max(W C S) [u/y]; <= 0: none
  // Per loop, bounds on max_w |S_ii(jw)| (> 1) and |T_ii(jw)| (>= 1); empty, or an entry <= 0:
  // none for that loop.
  std::vector<double> max_loop_peak_sensitivity = {};
  std::vector<double> max_loop_peak_complementary_sensitivity = {};
  double decay_margin = 0.0;  // [1/s]; <= 0: 5/t_final
  double load_weight = 1.0, setpoint_weight = 0.0;
  double t_final = 0.0;  // [s]; <= 0: 25 max T_sum over the loops
  int samples = 1500;
  int frequencies = 400;  // optimiser's log grid for the peaks
  int local_evaluations = 600;
  bool tune_decoupler = false;   // joint: the off-diagonal entries of W are free too
  double decoupler_bound = 0.0;  // |W_ij| <= this off the diagonal; <= 0: max(2, 2 max|W0_ij|)
  unsigned seed = 1;             // for the starting SISO tunings (tune_pid)
};

// One model's figures of a multi-loop result (as MultiloopPidResult's of the first model).
struct MultiloopModelResult {
  double objective = 0.0;
  std::vector<double> loop_objectives;
  double peak_sensitivity = 0.0, peak_complementary_sensitivity = 0.0, peak_control_effort = 0.0;
  std::vector<double> loop_peak_sensitivity, loop_peak_complementary_sensitivity;
  double slowest_pole_real = 0.0;
};

struct MultiloopPidResult {
  std::vector<Pid> pids;                // loop order
  Eigen::MatrixXd decoupler;            // W, diagonal 1 when tuned jointly
  double objective = 0.0;               // sum of loop_weights[i] * loop_objectives[i]
  std::vector<double> loop_objectives;  // per loop (its errors over all the steps), unweighted
  double peak_sensitivity = 0.0, peak_complementary_sensitivity = 0.0;  // dense grid
  double peak_control_effort = 0.0;                                     // sigma_max(W C S)
  std::vector<double> loop_peak_sensitivity, loop_peak_complementary_sensitivity;  // |S_ii|, |T_ii|
  double slowest_pole_real = 0.0;
  double t_final = 0.0;  // [s] the resolved horizon of the objective
  int evaluations = 0;
  std::string message;
  // Per model, in the order given (one entry for tune_multiloop_pid); the fields above are the
  // first model's, except `objective`, the models' combined cost.
  std::vector<MultiloopModelResult> models = {};
};

// The MIMO closed loop: inputs r_1..r_n, d_1..d_n (loads at the plant inputs), outputs y.
lti::StateSpace multiloop_closed_loop(const lti::StateSpace& G, const std::vector<Pid>& pids,
                                      const Eigen::MatrixXd& W);
// The peaks of S = (I + G W C)^-1, T = I - S and W C S over the log grid w: sigma_max of each,
// and per loop max |S_ii| and |T_ii|.
struct MultiloopPeaks {
  double S = 0.0, T = 0.0, KS = 0.0;
  std::vector<double> loop_S, loop_T;
};
MultiloopPeaks multiloop_peaks(const lti::StateSpace& G, const std::vector<Pid>& pids,
                               const Eigen::MatrixXd& W, const std::vector<double>& w);

// Loop i's gain with the other loops closed: L_i = C_i g_i, g_i the transfer v_i -> y_i while
// every loop j != i is closed (the "effective" plant of decentralised control, Skogestad &
// Postlethwaite 2005, ch. 10). Breaking loop i at its measurement or at its output gives the
// same L_i, and by the Schur complement of I + G W C, S_ii = 1/(1 + L_i), T_ii = L_i/(1 + L_i):
// L_i's margins are loop i's robustness inside the MIMO loop. Not minimal in general.
lti::StateSpace effective_loop_gain(const lti::StateSpace& G, const std::vector<Pid>& pids,
                                    const Eigen::MatrixXd& W, int i);

// Starts from each loop tuned alone by tune_pid on the diagonal (G W)_ii under the same bounds
// (M_S and M_T: the tighter of the MIMO and the loop's; the effort bound on |C_i S_i|), and
// from those gains detuned, for a start that meets the MIMO bounds despite interaction; then
// LN_COBYLA on the MIMO problem. With tune_decoupler, also from the fixed-W optima for W0
// and for I, so the joint result is never worse than either. The result's peaks are re-checked
// on a grid 10x denser, and the objective reported from a kPidReportRefinement finer step,
// re-verified at kPidVerificationRefinement (NumericalError beyond kPidVerificationTolerance).
// NumericalError if nothing meets the bounds.
MultiloopPidResult tune_multiloop_pid(const lti::StateSpace& G, const Eigen::MatrixXd& W0,
                                      const MultiloopPidOptions& o);

// The same for several models of the plant at once (operating points across the envelope): one
// set of PIDs and one W, the models' objectives combined by `cost` (worst case or mean), every
// bound on every model (pid.hpp, "one PID for several models"). Tf and the horizon are shared:
// Tf from the first model, the longest default horizon. Each start is every loop tuned by
// tune_pid_multi_model on that loop's diagonal element of every model.
MultiloopPidResult tune_multiloop_pid_multi_model(const std::vector<lti::StateSpace>& models,
                                                  const Eigen::MatrixXd& W0,
                                                  const MultiloopPidOptions& o,
                                                  MultiModelCost cost = MultiModelCost::worst_case);

}  // namespace keelson::synthesis
