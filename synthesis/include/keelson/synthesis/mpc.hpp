// keelson/synthesis/mpc.hpp: constrained linear model predictive control (condensed form).
//
// An MpcController is designed once from an MpcSpec (discrete plant, horizon, weights, bounds)
// and then called every sample with the measured/estimated state:
//
//   keelson::synthesis::MpcSpec spec;
//   spec.plant = sys_d;                       // discrete lti::StateSpace (Ts > 0), D = 0
//   spec.horizon = 20;
//   spec.output_weight = Eigen::VectorXd::Constant(sys_d.num_outputs(), 100.0);
//   spec.input_weight = Eigen::VectorXd::Constant(sys_d.num_inputs(), 1.0);
//   spec.u_max = Eigen::VectorXd::Constant(1, 0.237);  spec.u_min = -spec.u_max;
//   auto mpc = keelson::synthesis::MpcController::design(spec);
//   MpcStep step = mpc.step(x, u_prev, reference);   // step.u is applied, step.status checked
//
// Cost over the prediction horizon N (SNAME names, SI units; Maciejowski, "Predictive Control
// with Constraints", 2002, ch. 2-3):
//   J = sum_{k=1}^{N'} |y_k - r_k|^2_Qy + sum_{k=0}^{N-1} |u_k - u_s|^2_R + |u_k - u_{k-1}|^2_S
//       + |x_N - x_s|^2_P + sum_i (rho1 eps_i + rho2 eps_i^2)
// with N' = N - 1 when there is a terminal weight P (its x_N term replaces y_N), else N' = N.
// With P the DARE solution for (A, B, C' Qy C, R) (the default), no active constraints and S = 0,
// the first move equals the infinite-horizon LQR u = -K x for any N (the test checks it).
// (x_s, u_s) is the target at the end of the horizon: with a constant reference the steady state
// of r and the disturbance estimate; with a preview whose last two values differ by dr, the
// steady RAMP x_k = x_s + (k - N) b (A b = b, C b = dr), so that a plant already on a ramp
// reference has zero cost and no tracking lag (integrating plants; see target()).
//
// Constraints: inputs u_min <= u_k <= u_max and rates du_min <= u_k - u_{k-1} <= du_max are hard;
// outputs y_min - eps <= y_k <= y_max + eps are soft, one slack eps_i >= 0 per output channel (an
// L-infinity exact penalty: with rho1 larger than the multipliers of the hard problem the soft
// solution equals the hard one whenever that is feasible; otherwise the violation is minimised),
// so a plant state outside the output bounds never makes the QP infeasible.
// Terminal constraint (`terminal_box`, hard): x_s - delta <= x_N <= x_s + delta, delta = 0 the
// terminal equality. With the DARE terminal cost it is the stabilising terminal ingredient of
// Rawlings, Mayne & Diehl, "Model Predictive Control: Theory, Computation and Design", 2nd ed.,
// 2017, ch. 2 (the stability section's terminal ingredients; equation numbers not checked against
// a copy): with the terminal set X_f = {x_s} the shifted plan is feasible one sample later, so
// the problem stays feasible and the optimal cost decreases along the nominal closed loop
// (tests/synthesis/mpc_terminal_test.cpp checks both); a box delta > 0 is a relaxation that keeps
// that only if the box is control invariant under the terminal LQR law, which design() does not
// check. Unlike the soft output bounds it can make the QP infeasible (a state not steerable to
// the box within N samples under the input bounds): status Infeasible, the command still within
// the hard input and rate bounds.
// Bounded worst case: a step does at most the work qp_kernel.inc counts for max_iterations (K)
// added rows (2 n^2 + (K + 1) m n + 15 K n^2 multiply-adds), and its command u always meets the
// hard input and rate bounds of the first move, whatever the status (MaxIterations, Infeasible);
// where they cannot both hold (u_prev outside the box by more than a rate step) the box does.
// Move blocking: `move_blocks` (lengths summing to N) holds u constant inside each block;
// `control_horizon` Nc is shorthand for blocks {1, ..., 1, N - Nc + 1}.
// Offset-free tracking: a constant disturbance d enters as x+ = A x + B u + Bd d,
// y = C x + Cd d (`disturbance` = Input: Bd = B, Cd = 0, which also suits integrating plants;
// Output: Bd = 0, Cd = I, the n-hat of the AUV-disturbance slides, stable plants only; State:
// Bd = I, Cd = 0, one disturbance per state, offset-free when the observer measures every state, as
// the design loops do). step() takes d-hat.
//
// Controller JSON (written by `keelson mpc --out`, read by export/):
//   {"type":"mpc", "Ts":.., "states":[..], "inputs":[..], "outputs":[..],
//    "A","B","C":[[..]], "horizon":N, "move_blocks":[..],
//    "output_weight","input_weight","input_rate_weight":[..], "terminal_weight":[[..]] | null,
//    "u_min","u_max","du_min","du_max","y_min","y_max":[..] (null entries = unbounded),
//    "terminal_box":[..] | null (null entries = state free),
//    "soft_penalty":[rho1, rho2], "disturbance":"none"|"input"|"output"|"state",
//    "max_iterations":K, "Bd","Cd":[[..]] (the disturbance model, nx x nd and ny x nd),
//    "target":"ramp" (x_s, u_s from the last preview value and the last preview increment, below),
//    "form":"condensed"|"sparse", "qp":{"n":n, "m":m, "H":[[..]], "A":[[..]], "row_kind":[..],
//    "row_stage":[..],
//          "row_channel":[..]}}
// The QP rows are listed so that the exported code builds b exactly as MpcController does.
//
// WARNING: the plant must be discrete (use keelson::lti::c2d first) with D = 0. Give every input a
// weight R > 0 or S > 0, otherwise the QP Hessian is singular and design() throws.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "keelson/lti/state_space.hpp"
#include "keelson/synthesis/qp.hpp"

namespace keelson::synthesis {

enum class DisturbanceModel { None, Input, Output, State };

// Which QP step() solves: the condensed one with the embedded DualActiveSetQp (short horizons,
// the exported controller), or the sparse one with the CHOLMOD interior point (long horizons,
// see mpc_sparse.hpp).
enum class QpForm { Condensed, Sparse };

// Terminal weight P: none, the DARE solution for (A, B, C' Qy C, R) (needs R > 0), or given.
enum class TerminalCost { None, Dare, Given };

struct MpcSpec {
  lti::StateSpace plant;  // discrete, D = 0
  int horizon = 20;
  int control_horizon = 0;       // 0: equal to horizon (ignored if move_blocks is given)
  std::vector<int> move_blocks;  // block lengths, sum = horizon
  Eigen::VectorXd output_weight, input_weight, input_rate_weight;  // diagonals Qy, R, S
  TerminalCost terminal = TerminalCost::Dare;
  Eigen::MatrixXd terminal_weight;  // P (nx x nx) for TerminalCost::Given; set by design() for Dare
  // Terminal constraint (hard): |x_N,i - x_s,i| <= terminal_box_i for every state i, around the
  // target; 0 = the terminal equality x_N = x_s, +infinity = state i free, empty = none.
  Eigen::VectorXd terminal_box;
  // Bounds; empty = unbounded, +-infinity entries = that channel unbounded.
  Eigen::VectorXd u_min, u_max, du_min, du_max, y_min, y_max;
  double soft_penalty_linear = 1e5;     // rho1 [cost per unit of output-bound violation]
  double soft_penalty_quadratic = 1e3;  // rho2, keeps the Hessian positive definite
  DisturbanceModel disturbance = DisturbanceModel::None;
  int max_iterations = 200;  // QP active-set changes per sample
  QpForm form = QpForm::Condensed;
};

// The condensed QP at one sample: minimise 1/2 z'Hz + g'z subject to A z >= b, z = [U; eps]
// (U: one value per move block and input; eps: one slack per output, only if y bounds exist).
struct CondensedQp {
  Eigen::MatrixXd H;                                                         // n x n
  Eigen::VectorXd g;                                                         // n
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A;  // m x n
  Eigen::VectorXd b;                                                         // m
};

struct MpcStep {
  // First move to apply: the plan's, within the HARD bounds u_min/u_max and du_min/du_max around
  // u_prev whatever the status (a capped or infeasible QP included; first_move_within_hard_bounds
  // in qp_kernel.inc: the box wins where the two cannot both hold).
  Eigen::VectorXd u;
  Eigen::VectorXd z;  // full QP solution [U; eps]
  QpStatus status = QpStatus::Optimal;
  int iterations = 0;
  double max_slack = 0.0;  // largest output-bound violation the plan accepts [output unit]
};

// Kinds of QP rows (row_kind in the JSON).
enum class RowKind {
  InputMin = 0,
  InputMax,
  RateMin,
  RateMax,
  OutputMin,
  OutputMax,
  SlackMin,
  TerminalMin,  // x_N,i >= x_s,i - terminal_box_i (stage N, channel = state i)
  TerminalMax
};

class MpcController {
 public:
  // Validates the spec (InputError naming the field) and builds H, A and the maps for g and b.
  static MpcController design(const MpcSpec& spec);

  // Solves one sample. x: state estimate; u_prev: input applied at the previous sample;
  // reference: ny (constant over the horizon) or ny*N values (preview r_1..r_N, stacked);
  // d_hat: disturbance estimate (size by the disturbance model; empty = zero).
  // A NaN or infinity in any of them (a sensor dropout): nothing is solved, the last output (at
  // first zero clipped into the box) is returned with status NonFiniteInput and the warm start
  // kept, as the generated code does. Sizes are checked first (InputError). Finite data whose QP
  // overflows (a state near the double range): the last output held, status NonFiniteOutput.
  MpcStep step(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
               const Eigen::VectorXd& reference, const Eigen::VectorXd& d_hat = {});

  // The condensed QP of this sample, for tests and the reference solvers (Condensed form only).
  CondensedQp condensed_qp(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                           const Eigen::VectorXd& reference,
                           const Eigen::VectorXd& d_hat = {}) const;

  // Target (x_s, u_s) for the reference r (ny) and disturbance d: the steady state of
  // x+ = A x + B u_s + Bd d with C x_s + Cd d = r (least squares), or with `rate` dr (ny, the
  // reference increment per sample) the point x_s of the steady ramp x_k = x_s + k b, b the
  // least-squares solution of [A - I; C] b = [0; dr], (I - A) x_s - B u_s = Bd d - b.
  void target(const Eigen::VectorXd& r, const Eigen::VectorXd& d, Eigen::VectorXd& x_s,
              Eigen::VectorXd& u_s, const Eigen::VectorXd& rate = {}) const;
  // The target step() uses for a reference trajectory Rref (N ny): r = r_N, dr = r_N - r_{N-1}.
  void horizon_target(const Eigen::VectorXd& Rref, const Eigen::VectorXd& d, Eigen::VectorXd& x_s,
                      Eigen::VectorXd& u_s) const;

  // The reference over the horizon (N ny, stacked) and the disturbance estimate (nd), sized and
  // checked as step() does: InputError naming the expected sizes.
  Eigen::VectorXd reference_trajectory(const Eigen::VectorXd& reference) const;
  Eigen::VectorXd disturbance_estimate(const Eigen::VectorXd& d_hat) const;

  // The spec with defaults filled in (weights, infinite bounds, terminal weight from the DARE).
  const MpcSpec& spec() const { return spec_; }
  const Eigen::MatrixXd& disturbance_state_matrix() const { return Bd_; }   // Bd
  const Eigen::MatrixXd& disturbance_output_matrix() const { return Cd_; }  // Cd
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  int num_variables() const { return static_cast<int>(H_.rows()); }
  int num_rows() const { return static_cast<int>(A_.rows()); }
  int num_slacks() const { return ns_; }
  const std::vector<int>& block_of_step() const { return block_of_step_; }
  // The warm-start shift rule: row r active at this sample is tried first, as row
  // warm_start_map()[r] (-1: none), at the next (the plan moves one sample; see build_rows).
  const std::vector<int>& warm_start_map() const { return shifted_row_; }
  nlohmann::json to_json() const;

 private:
  struct Row {
    RowKind kind;
    int stage;    // block index (inputs, rates) or prediction step k = 1..N (outputs)
    int channel;  // input or output index
    double bound;
  };
  MpcStep held_step(QpStatus status) const;
  MpcStep sparse_step(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                      const Eigen::VectorXd& reference, const Eigen::VectorXd& d_hat) const;
  void check_step_sizes(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                        const Eigen::VectorXd& reference, const Eigen::VectorXd& d_hat) const;
  Eigen::VectorXd first_move(const Eigen::VectorXd& z, const Eigen::VectorXd& u_prev) const;
  void build_prediction();
  void build_rows();
  void build_constraint_matrix();
  void build_warm_start_map();
  Eigen::VectorXd rhs(const Eigen::VectorXd& free_y, const Eigen::VectorXd& free_xN,
                      const Eigen::VectorXd& x_s, const Eigen::VectorXd& u_prev) const;
  void fill_gradient_and_rhs(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                             const Eigen::VectorXd& reference, const Eigen::VectorXd& d_hat,
                             Eigen::VectorXd& g, Eigen::VectorXd& b) const;

  MpcSpec spec_;
  std::vector<int> blocks_, block_of_step_;
  int nx_ = 0, nu_ = 0, ny_ = 0, nd_ = 0, ns_ = 0, n_cost_steps_ = 0;
  Eigen::MatrixXd Bd_, Cd_;
  Eigen::MatrixXd Phi_, PhiD_;         // free response of Y (N ny) to x0 and d
  Eigen::MatrixXd G_;                  // Y = Phi x0 + PhiD d + G U   (N ny x nb nu)
  Eigen::MatrixXd PhiN_, PhiND_, GN_;  // x_N = PhiN x0 + PhiND d + GN U
  Eigen::MatrixXd T_;                  // per-step inputs = T U
  Eigen::MatrixXd H_;
  Eigen::MatrixXd grad_y_, grad_xN_, grad_u_, grad_du_;  // g = grad_y (Y0 - Rref) + ...
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A_;
  std::vector<Row> rows_;
  std::vector<int> shifted_row_, hint_;
  Eigen::MatrixXd target_matrix_;  // [I - A, -B; C, 0]
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> target_solver_, ramp_solver_;
  DualActiveSetQp<double> qp_;
  Eigen::VectorXd z_, b_, g_;
  Eigen::VectorXd held_u_;  // the last output, returned on a non-finite sample
};

// Offset-free estimation for MpcController (Pannocchia & Rawlings, AIChE J. 49, 2003): a
// steady-state Kalman filter on the model augmented with the controller's constant disturbance,
//   [x; d]+ = [A Bd; 0 I] [x; d] + [B; 0] u,   y = [C Cd] [x; d],
// with the filter gain from the dual DARE. Call update() with each measurement, then pass
// state() and disturbance() to MpcController::step, then predict() with the applied input.
class MpcObserver {
 public:
  // process_noise: nx + nd diagonal (states, then disturbances), measurement_noise: one per
  // measurement. `measured` (nm x nx): what is measured, y_m = measured x; empty: the MPC's
  // outputs y = C x + Cd d (an Output disturbance model needs those). InputError if the
  // augmented model is not detectable (e.g. an output disturbance on a plant with an integrator:
  // use Input, or State with every state measured).
  static MpcObserver design(const MpcController& mpc, const Eigen::VectorXd& process_noise,
                            const Eigen::VectorXd& measurement_noise,
                            const Eigen::MatrixXd& measured = {});
  // Starts the filter at the state that explains the first measurement (least squares, d = 0):
  // a loop that starts away from the trim must not read its initial offset as a disturbance.
  void initialise(const Eigen::VectorXd& y_measured);
  void update(const Eigen::VectorXd& y_measured);  // measurement update x(k|k)
  void predict(const Eigen::VectorXd& u_applied);  // time update x(k+1|k)
  Eigen::VectorXd state() const { return estimate_.head(nx_); }
  Eigen::VectorXd disturbance() const { return estimate_.tail(estimate_.size() - nx_); }
  const Eigen::MatrixXd& gain() const { return L_; }
  nlohmann::json to_json() const;  // {"A","B","C","L"}: the augmented model and the gain
  // The filter to_json() describes, rebuilt (export/ reads it back; it checks the matrices):
  // nx plant states, A, B, C the augmented model, L the measurement-update gain.
  static MpcObserver from_matrices(int nx, Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C,
                                   Eigen::MatrixXd L);

 private:
  int nx_ = 0;
  Eigen::MatrixXd A_, B_, C_, L_;
  Eigen::VectorXd estimate_;
};

}  // namespace keelson::synthesis
