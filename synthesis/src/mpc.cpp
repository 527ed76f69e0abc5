// Condensed linear MPC: prediction matrices, cost, constraint rows (see mpc.hpp for the problem).
// Condensing follows Maciejowski, "Predictive Control with Constraints" (2002), sec. 3.1-3.3:
// Y = Phi x0 + G U with G block lower-triangular of Markov parameters C A^(k-1-j) B.
#include "keelson/synthesis/mpc.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include "keelson/common/error.hpp"
#include "keelson/common/unbounded.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/synthesis/mpc_sparse.hpp"
#include "keelson/synthesis/riccati.hpp"

namespace keelson::synthesis {

namespace {

std::string sz(Eigen::Index n) {
  return std::to_string(n);
}

// An empty bound vector means "unbounded"; otherwise it must have one entry per channel.
Eigen::VectorXd bound_or(const Eigen::VectorXd& v, Eigen::Index n, double unbounded,
                         const char* field) {
  if (v.size() == 0) return Eigen::VectorXd::Constant(n, unbounded);
  if (v.size() != n)
    throw InputError(std::string("mpc: ") + field + " has " + sz(v.size()) +
                     " entries, the plant has " + sz(n) +
                     " channels; give one bound per channel (or none for unbounded)");
  for (Eigen::Index i = 0; i < n; ++i)
    if (std::isnan(v[i])) throw InputError(std::string("mpc: ") + field + "[" + sz(i) + "] is NaN");
  return v;
}

Eigen::VectorXd weight_or(const Eigen::VectorXd& v, Eigen::Index n, double fallback,
                          const char* field) {
  if (v.size() == 0) return Eigen::VectorXd::Constant(n, fallback);
  if (v.size() != n)
    throw InputError(std::string("mpc: ") + field + " has " + sz(v.size()) + " entries, expected " +
                     sz(n) + " (one diagonal weight per channel)");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(v[i] >= 0.0) || !std::isfinite(v[i]))
      throw InputError(std::string("mpc: ") + field + "[" + sz(i) +
                       "] must be a finite weight >= 0, got " + std::to_string(v[i]));
  return v;
}

void check_ordered(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const char* lo_name,
                   const char* hi_name) {
  for (Eigen::Index i = 0; i < lo.size(); ++i)
    if (!(lo[i] <= hi[i]))
      throw InputError(std::string("mpc: ") + lo_name + "[" + sz(i) +
                       "] = " + std::to_string(lo[i]) + " exceeds " + hi_name + "[" + sz(i) +
                       "] = " + std::to_string(hi[i]) + "; swap them or widen the bounds");
}

std::vector<int> make_blocks(const MpcSpec& s) {
  const int N = s.horizon;
  if (!s.move_blocks.empty()) {
    int total = 0;
    for (int b : s.move_blocks) {
      if (b < 1) throw InputError("mpc: move_blocks entries must be >= 1 sample, got " + sz(b));
      total += b;
    }
    if (total != N)
      throw InputError("mpc: move_blocks sum to " + sz(total) + " samples but the horizon is " +
                       sz(N) + "; make the block lengths add up to the horizon");
    return s.move_blocks;
  }
  const int Nc = s.control_horizon == 0 ? N : s.control_horizon;
  if (Nc < 1 || Nc > N)
    throw InputError("mpc: control_horizon " + sz(Nc) + " must be between 1 and the horizon " +
                     sz(N));
  std::vector<int> blocks(Nc, 1);
  blocks.back() = N - Nc + 1;
  return blocks;
}

Eigen::MatrixXd block_diag(const Eigen::VectorXd& diag, int copies, int active_copies) {
  const Eigen::Index n = diag.size();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n * copies, n * copies);
  for (int k = 0; k < active_copies; ++k) M.block(k * n, k * n, n, n) = diag.asDiagonal();
  return M;
}

// P of the infinite-horizon LQR with the MPC stage weights (Rawlings, Mayne & Diehl, "Model
// Predictive Control", 2nd ed., sec. 2.5.3): the terminal cost that makes the finite horizon exact.
Eigen::MatrixXd dare_terminal_weight(const MpcSpec& s) {
  if ((s.input_weight.array() <= 0.0).any())
    throw InputError(
        "mpc: the DARE terminal cost needs input_weight > 0 for every input (R must be "
        "nonsingular); give input weights, or terminal: none, or a terminal_weight");
  const Eigen::MatrixXd& C = s.plant.C;
  const Eigen::MatrixXd Q = C.transpose() * s.output_weight.asDiagonal() * C;
  const Eigen::MatrixXd R = s.input_weight.asDiagonal();
  return dare(s.plant.A, s.plant.B, Q, R).X;
}

// The spec's defaults filled in and its settings checked for a plant of nx states, nu inputs and
// ny outputs: weights, bounds (infinite where not given, ordered), terminal box and weight (from
// the DARE when asked), soft penalties and the iteration cap.
void complete_spec(MpcSpec& s, Eigen::Index nx, Eigen::Index nu, Eigen::Index ny) {
  s.output_weight = weight_or(s.output_weight, ny, 1.0, "output_weight");
  s.input_weight = weight_or(s.input_weight, nu, 0.0, "input_weight");
  s.input_rate_weight = weight_or(s.input_rate_weight, nu, 0.0, "input_rate_weight");
  s.u_min = bound_or(s.u_min, nu, -kInf, "u_min");
  s.u_max = bound_or(s.u_max, nu, kInf, "u_max");
  s.du_min = bound_or(s.du_min, nu, -kInf, "du_min");
  s.du_max = bound_or(s.du_max, nu, kInf, "du_max");
  s.y_min = bound_or(s.y_min, ny, -kInf, "y_min");
  s.y_max = bound_or(s.y_max, ny, kInf, "y_max");
  check_ordered(s.u_min, s.u_max, "u_min", "u_max");
  check_ordered(s.du_min, s.du_max, "du_min", "du_max");
  check_ordered(s.y_min, s.y_max, "y_min", "y_max");
  if (s.terminal_box.size() > 0) {
    s.terminal_box = bound_or(s.terminal_box, nx, kInf, "terminal_box");
    for (Eigen::Index i = 0; i < nx; ++i)
      if (!(s.terminal_box[i] >= 0.0))
        throw InputError("mpc: terminal_box[" + sz(i) + "] must be >= 0 (a half-width around the " +
                         "target; 0 = terminal equality), got " +
                         std::to_string(s.terminal_box[i]));
  }
  if (s.terminal == TerminalCost::None) s.terminal_weight.resize(0, 0);
  if (s.terminal == TerminalCost::Dare) s.terminal_weight = dare_terminal_weight(s);
  if (s.terminal == TerminalCost::Given &&
      (s.terminal_weight.rows() != nx || s.terminal_weight.cols() != nx))
    throw InputError("mpc: terminal_weight is " + sz(s.terminal_weight.rows()) + "x" +
                     sz(s.terminal_weight.cols()) + ", expected " + sz(nx) + "x" + sz(nx) +
                     " (states x states)");
  if (!(s.soft_penalty_linear > 0.0) || !(s.soft_penalty_quadratic > 0.0))
    throw InputError("mpc: soft_penalty must be [rho1 > 0, rho2 > 0] (exact penalty on slacks)");
  if (s.max_iterations < 1) throw InputError("mpc: max_iterations must be >= 1");
}

// Bd and Cd of the disturbance model (x+ = A x + B u + Bd d, y = C x + Cd d).
void disturbance_matrices(const MpcSpec& s, Eigen::MatrixXd& Bd, Eigen::MatrixXd& Cd) {
  const Eigen::Index nx = s.plant.num_states(), nu = s.plant.num_inputs(),
                     ny = s.plant.num_outputs();
  switch (s.disturbance) {
    case DisturbanceModel::None:
      Bd = Eigen::MatrixXd::Zero(nx, 0);
      Cd = Eigen::MatrixXd::Zero(ny, 0);
      break;
    case DisturbanceModel::Input:
      Bd = s.plant.B;
      Cd = Eigen::MatrixXd::Zero(ny, nu);
      break;
    case DisturbanceModel::Output:
      Bd = Eigen::MatrixXd::Zero(nx, ny);
      Cd = Eigen::MatrixXd::Identity(ny, ny);
      break;
    case DisturbanceModel::State:
      Bd = Eigen::MatrixXd::Identity(nx, nx);
      Cd = Eigen::MatrixXd::Zero(ny, nx);
      break;
  }
}

}  // namespace

MpcController MpcController::design(const MpcSpec& spec) {
  MpcController c;
  c.spec_ = spec;
  MpcSpec& s = c.spec_;
  s.plant.validate("mpc plant");
  if (!s.plant.is_discrete())
    throw InputError(
        "mpc: the plant is continuous (Ts = 0); discretise it first (keelson::lti::c2d, or give "
        "Ts in the spec so that `keelson mpc` does it)");
  if (s.plant.D.size() > 0 && s.plant.D.cwiseAbs().maxCoeff() != 0.0)
    throw InputError("mpc: the plant has a direct feedthrough D != 0; MPC here assumes y = C x");
  if (s.horizon < 1) throw InputError("mpc: horizon must be >= 1 sample, got " + sz(s.horizon));
  c.nx_ = s.plant.num_states();
  c.nu_ = s.plant.num_inputs();
  c.ny_ = s.plant.num_outputs();
  if (c.nu_ < 1) throw InputError("mpc: the plant has no inputs");
  c.blocks_ = make_blocks(s);
  for (int b = 0; b < static_cast<int>(c.blocks_.size()); ++b)
    for (int k = 0; k < c.blocks_[b]; ++k) c.block_of_step_.push_back(b);
  complete_spec(s, c.nx_, c.nu_, c.ny_);
  disturbance_matrices(s, c.Bd_, c.Cd_);
  c.nd_ = static_cast<int>(c.Bd_.cols());
  // One slack per output channel, only when some output bound exists.
  c.ns_ = (s.y_min.array().isFinite() || s.y_max.array().isFinite()).any() ? c.ny_ : 0;
  c.target_matrix_.setZero(c.nx_ + c.ny_, c.nx_ + c.nu_);
  c.target_matrix_.topLeftCorner(c.nx_, c.nx_) =
      Eigen::MatrixXd::Identity(c.nx_, c.nx_) - s.plant.A;
  c.target_matrix_.topRightCorner(c.nx_, c.nu_) = -s.plant.B;
  c.target_matrix_.bottomLeftCorner(c.ny_, c.nx_) = s.plant.C;
  c.target_solver_.compute(c.target_matrix_);
  Eigen::MatrixXd ramp(c.nx_ + c.ny_, c.nx_);
  ramp << s.plant.A - Eigen::MatrixXd::Identity(c.nx_, c.nx_), s.plant.C;
  c.ramp_solver_.compute(ramp);
  // The output held on a non-finite sample before any was computed: zero, clipped into the box
  // (the generated code's reset()).
  c.held_u_ = Eigen::VectorXd::Zero(c.nu_).cwiseMax(s.u_min).cwiseMin(s.u_max);
  if (s.form == QpForm::Sparse) return c;
  c.build_prediction();
  c.build_rows();
  if (!c.qp_.setup(static_cast<int>(c.H_.rows()), static_cast<int>(c.A_.rows()), c.H_.data()))
    throw InputError(
        "mpc: the QP Hessian is not positive definite: some input has neither input_weight > 0 "
        "nor input_rate_weight > 0 nor an effect on a weighted output; give it a small weight");
  c.z_.setZero(c.H_.rows());
  return c;
}

void MpcController::build_prediction() {
  const int N = spec_.horizon, nb = num_blocks();
  const Eigen::MatrixXd &A = spec_.plant.A, &B = spec_.plant.B, &C = spec_.plant.C;
  std::vector<Eigen::MatrixXd> Apow(N + 1);
  Apow[0] = Eigen::MatrixXd::Identity(nx_, nx_);
  for (int k = 1; k <= N; ++k) Apow[k] = A * Apow[k - 1];
  Phi_.setZero(N * ny_, nx_);
  PhiD_.setZero(N * ny_, nd_);
  G_.setZero(N * ny_, nb * nu_);
  Eigen::MatrixXd dist_state = Eigen::MatrixXd::Zero(nx_, nd_);  // sum_{j<k} A^j Bd
  for (int k = 1; k <= N; ++k) {
    dist_state += Apow[k - 1] * Bd_;
    Phi_.middleRows((k - 1) * ny_, ny_) = C * Apow[k];
    PhiD_.middleRows((k - 1) * ny_, ny_) = C * dist_state + Cd_;
    for (int j = 0; j < k; ++j)
      G_.block((k - 1) * ny_, block_of_step_[j] * nu_, ny_, nu_) += C * Apow[k - 1 - j] * B;
  }
  PhiN_ = Apow[N];
  PhiND_ = dist_state;
  GN_.setZero(nx_, nb * nu_);
  for (int j = 0; j < N; ++j) GN_.middleCols(block_of_step_[j] * nu_, nu_) += Apow[N - 1 - j] * B;
  T_.setZero(N * nu_, nb * nu_);
  for (int j = 0; j < N; ++j) T_.block(j * nu_, block_of_step_[j] * nu_, nu_, nu_).setIdentity();
  // Input differences: du_j = u_j - u_{j-1}; du_0 = u_0 - u_prev (u_prev enters the gradient).
  Eigen::MatrixXd Dm = Eigen::MatrixXd::Identity(N * nu_, N * nu_);
  for (int j = 1; j < N; ++j)
    Dm.block(j * nu_, (j - 1) * nu_, nu_, nu_) = -Eigen::MatrixXd::Identity(nu_, nu_);
  const bool terminal = spec_.terminal_weight.size() > 0;
  n_cost_steps_ = terminal ? N - 1 : N;
  const Eigen::MatrixXd Qbar = block_diag(spec_.output_weight, N, n_cost_steps_);
  const Eigen::MatrixXd Rbar = block_diag(spec_.input_weight, N, N);
  const Eigen::MatrixXd Sbar = block_diag(spec_.input_rate_weight, N, N);
  const Eigen::MatrixXd DT = Dm * T_;
  // J = |Y - Rref|_Q + |T U - Us|_R + |DT U - E u_prev|_S + |x_N - x_s|_P: H = 2 (sum of Gram
  // matrices), g = 2 (cross terms) -- with 1/2 z'Hz + g'z as the QP form.
  Eigen::MatrixXd H_uu =
      G_.transpose() * Qbar * G_ + T_.transpose() * Rbar * T_ + DT.transpose() * Sbar * DT;
  grad_y_ = 2.0 * G_.transpose() * Qbar;
  grad_u_ = 2.0 * T_.transpose() * Rbar;
  grad_du_ = 2.0 * DT.transpose() * Sbar.leftCols(nu_);
  if (terminal) {
    const Eigen::MatrixXd P = 0.5 * (spec_.terminal_weight + spec_.terminal_weight.transpose());
    H_uu += GN_.transpose() * P * GN_;
    grad_xN_ = 2.0 * GN_.transpose() * P;
  } else {
    grad_xN_.setZero(nb * nu_, nx_);
  }
  const int nU = nb * nu_;
  H_.setZero(nU + ns_, nU + ns_);
  H_.topLeftCorner(nU, nU) = 2.0 * H_uu;
  H_.bottomRightCorner(ns_, ns_).diagonal().setConstant(2.0 * spec_.soft_penalty_quadratic);
}

void MpcController::build_rows() {
  const int nb = num_blocks(), N = spec_.horizon, nU = nb * nu_, n = nU + ns_;
  for (int b = 0; b < nb; ++b)
    for (int i = 0; i < nu_; ++i) {
      if (std::isfinite(spec_.u_min[i])) rows_.push_back({RowKind::InputMin, b, i, spec_.u_min[i]});
      if (std::isfinite(spec_.u_max[i])) rows_.push_back({RowKind::InputMax, b, i, spec_.u_max[i]});
      if (std::isfinite(spec_.du_min[i]))
        rows_.push_back({RowKind::RateMin, b, i, spec_.du_min[i]});
      if (std::isfinite(spec_.du_max[i]))
        rows_.push_back({RowKind::RateMax, b, i, spec_.du_max[i]});
    }
  for (int k = 1; k <= N; ++k)
    for (int i = 0; i < ny_; ++i) {
      if (std::isfinite(spec_.y_min[i]))
        rows_.push_back({RowKind::OutputMin, k, i, spec_.y_min[i]});
      if (std::isfinite(spec_.y_max[i]))
        rows_.push_back({RowKind::OutputMax, k, i, spec_.y_max[i]});
    }
  for (int i = 0; i < ns_; ++i) rows_.push_back({RowKind::SlackMin, 0, i, 0.0});
  for (Eigen::Index i = 0; i < spec_.terminal_box.size(); ++i) {
    if (!std::isfinite(spec_.terminal_box[i])) continue;
    const int state = static_cast<int>(i);
    rows_.push_back({RowKind::TerminalMin, N, state, spec_.terminal_box[i]});
    rows_.push_back({RowKind::TerminalMax, N, state, spec_.terminal_box[i]});
  }
  build_constraint_matrix();
  b_.setZero(A_.rows());
  g_.setZero(n);
  build_warm_start_map();
}

// The rows of A z >= b, one per entry of rows_ (the constant part b comes with each sample).
void MpcController::build_constraint_matrix() {
  const int nU = num_blocks() * nu_;
  A_.setZero(static_cast<Eigen::Index>(rows_.size()), nU + ns_);
  for (Eigen::Index r = 0; r < A_.rows(); ++r) {
    const Row& row = rows_[r];
    const int col = row.stage * nu_ + row.channel;
    switch (row.kind) {
      case RowKind::InputMin:
      case RowKind::InputMax: {
        const double sign = row.kind == RowKind::InputMin ? 1.0 : -1.0;
        A_(r, col) = sign;
        break;
      }
      case RowKind::RateMin:
      case RowKind::RateMax: {
        const double sign = row.kind == RowKind::RateMin ? 1.0 : -1.0;
        A_(r, col) = sign;
        if (row.stage > 0) A_(r, col - nu_) = -sign;
        break;
      }
      case RowKind::OutputMin:
      case RowKind::OutputMax: {
        const double sign = row.kind == RowKind::OutputMin ? 1.0 : -1.0;
        A_.row(r).head(nU) = sign * G_.row((row.stage - 1) * ny_ + row.channel);
        A_(r, nU + row.channel) = 1.0;
        break;
      }
      case RowKind::SlackMin:
        A_(r, nU + row.channel) = 1.0;
        break;
      case RowKind::TerminalMin:
      case RowKind::TerminalMax: {  // x_N = PhiN x0 + PhiND d + GN U
        const double sign = row.kind == RowKind::TerminalMin ? 1.0 : -1.0;
        A_.row(r).head(nU) = sign * GN_.row(row.channel);
        break;
      }
    }
  }
}

void MpcController::build_warm_start_map() {
  const int nb = num_blocks(), N = spec_.horizon;
  // Warm-start map: a row active at stage k is expected active at stage k-1 one sample later;
  // rows of the last stage (and slack rows) are expected to stay where they are.
  shifted_row_.assign(rows_.size(), -1);
  for (size_t r = 0; r < rows_.size(); ++r) {
    const Row& row = rows_[r];
    const bool by_step = row.kind == RowKind::OutputMin || row.kind == RowKind::OutputMax ||
                         row.kind == RowKind::TerminalMin || row.kind == RowKind::TerminalMax;
    const int last = by_step ? N : nb - 1;
    const int wanted =
        row.kind == RowKind::SlackMin || row.stage == last ? row.stage : row.stage - 1;
    for (size_t c = 0; c < rows_.size(); ++c)
      if (rows_[c].kind == row.kind && rows_[c].channel == row.channel && rows_[c].stage == wanted)
        shifted_row_[r] = static_cast<int>(c);
  }
}

Eigen::VectorXd MpcController::reference_trajectory(const Eigen::VectorXd& reference) const {
  const int N = spec_.horizon;
  if (reference.size() == ny_) return reference.replicate(N, 1);
  if (reference.size() == N * ny_) return reference;
  throw InputError("mpc: the reference has " + sz(reference.size()) + " values; give " + sz(ny_) +
                   " (constant) or " + sz(N * ny_) + " (preview r_1..r_N, stacked per step)");
}

Eigen::VectorXd MpcController::disturbance_estimate(const Eigen::VectorXd& d_hat) const {
  if (d_hat.size() == 0) return Eigen::VectorXd::Zero(nd_);
  if (d_hat.size() != nd_)
    throw InputError("mpc: the disturbance estimate has " + sz(d_hat.size()) +
                     " entries, the disturbance model has " + sz(nd_));
  return d_hat;
}

void MpcController::target(const Eigen::VectorXd& r, const Eigen::VectorXd& d, Eigen::VectorXd& x_s,
                           Eigen::VectorXd& u_s, const Eigen::VectorXd& rate) const {
  // Steady state of x+ = A x + B u + Bd d with C x + Cd d = r (Muske & Badgwell 2002, eq. 13),
  // minimum-norm least squares when the system is not square. A ramp x_k = x_s + k b with
  // A b = b moves by b per sample under the constant u_s: substituting it into the model gives
  // the same equations with Bd d - b on the right (b = 0 for a constant reference).
  Eigen::VectorXd rhs(nx_ + ny_);
  rhs << Bd_ * d, r - Cd_ * d;
  if (rate.size() > 0 && rate.cwiseAbs().maxCoeff() > 0.0) {
    Eigen::VectorXd ramp_rhs = Eigen::VectorXd::Zero(nx_ + ny_);
    ramp_rhs.tail(ny_) = rate;
    rhs.head(nx_) -= ramp_solver_.solve(ramp_rhs);
  }
  const Eigen::VectorXd sol = target_solver_.solve(rhs);
  x_s = sol.head(nx_);
  u_s = sol.tail(nu_);
}

void MpcController::horizon_target(const Eigen::VectorXd& Rref, const Eigen::VectorXd& d,
                                   Eigen::VectorXd& x_s, Eigen::VectorXd& u_s) const {
  const Eigen::Index n = Rref.size();
  const Eigen::VectorXd rate =
      n >= 2 * ny_ ? Eigen::VectorXd(Rref.tail(ny_) - Rref.segment(n - 2 * ny_, ny_))
                   : Eigen::VectorXd::Zero(ny_);
  target(Rref.tail(ny_), d, x_s, u_s, rate);
}

Eigen::VectorXd MpcController::rhs(const Eigen::VectorXd& free_y, const Eigen::VectorXd& free_xN,
                                   const Eigen::VectorXd& x_s,
                                   const Eigen::VectorXd& u_prev) const {
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows_.size()));
  for (Eigen::Index r = 0; r < b.size(); ++r) {
    const Row& row = rows_[r];
    const bool first_rate = row.stage == 0;
    switch (row.kind) {
      case RowKind::InputMin:
        b[r] = row.bound;
        break;
      case RowKind::InputMax:
        b[r] = -row.bound;
        break;
      case RowKind::RateMin:
        b[r] = row.bound + (first_rate ? u_prev[row.channel] : 0.0);
        break;
      case RowKind::RateMax:
        b[r] = -row.bound - (first_rate ? u_prev[row.channel] : 0.0);
        break;
      case RowKind::OutputMin:
        b[r] = row.bound - free_y[(row.stage - 1) * ny_ + row.channel];
        break;
      case RowKind::OutputMax:
        b[r] = free_y[(row.stage - 1) * ny_ + row.channel] - row.bound;
        break;
      case RowKind::SlackMin:
        b[r] = 0.0;
        break;
      case RowKind::TerminalMin:
        b[r] = x_s[row.channel] - row.bound - free_xN[row.channel];
        break;
      case RowKind::TerminalMax:
        b[r] = free_xN[row.channel] - x_s[row.channel] - row.bound;
        break;
    }
  }
  return b;
}

void MpcController::check_step_sizes(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                                     const Eigen::VectorXd& reference,
                                     const Eigen::VectorXd& d_hat) const {
  if (x.size() != nx_)
    throw InputError("mpc: the state has " + sz(x.size()) + " entries, the plant has " + sz(nx_));
  if (u_prev.size() != nu_)
    throw InputError("mpc: u_prev has " + sz(u_prev.size()) + " entries, the plant has " + sz(nu_) +
                     " inputs");
  reference_trajectory(reference);
  disturbance_estimate(d_hat);
}

void MpcController::fill_gradient_and_rhs(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                                          const Eigen::VectorXd& reference,
                                          const Eigen::VectorXd& d_hat, Eigen::VectorXd& g,
                                          Eigen::VectorXd& b) const {
  check_step_sizes(x, u_prev, reference, d_hat);
  const Eigen::VectorXd d = disturbance_estimate(d_hat);
  const Eigen::VectorXd Rref = reference_trajectory(reference);
  Eigen::VectorXd x_s, u_s;
  horizon_target(Rref, d, x_s, u_s);
  const Eigen::VectorXd free_y = Phi_ * x + PhiD_ * d;
  const Eigen::VectorXd free_xN = PhiN_ * x + PhiND_ * d;
  const int nU = num_blocks() * nu_;
  g.resize(nU + ns_);
  g.head(nU) = grad_y_ * (free_y - Rref) - grad_u_ * u_s.replicate(spec_.horizon, 1) -
               grad_du_ * u_prev + grad_xN_ * (free_xN - x_s);
  g.tail(ns_).setConstant(spec_.soft_penalty_linear);
  b = rhs(free_y, free_xN, x_s, u_prev);
}

CondensedQp MpcController::condensed_qp(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                                        const Eigen::VectorXd& reference,
                                        const Eigen::VectorXd& d_hat) const {
  if (spec_.form != QpForm::Condensed)
    throw InputError("mpc: condensed_qp() needs a controller designed with form = condensed");
  CondensedQp qp;
  fill_gradient_and_rhs(x, u_prev, reference, d_hat, qp.g, qp.b);
  qp.H = H_;
  qp.A = A_;
  return qp;
}

MpcStep MpcController::held_step(QpStatus status) const {
  MpcStep held;
  held.u = held_u_;
  held.z = z_;
  held.status = status;
  return held;
}

MpcStep MpcController::step(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                            const Eigen::VectorXd& reference, const Eigen::VectorXd& d_hat) {
  // A NaN or infinite sample (a sensor dropout) solves nothing: the last output is held, the warm
  // start kept, and the status says so, as in the generated code (kStatusNonFiniteInput).
  if (!x.allFinite() || !u_prev.allFinite() || !reference.allFinite() || !d_hat.allFinite()) {
    check_step_sizes(x, u_prev, reference, d_hat);
    return held_step(QpStatus::NonFiniteInput);
  }
  // Finite data that overflow in the QP (x = 1e308 makes the gradient infinite) give a
  // solution that is not finite: the last output is held, the plan and the warm start kept, as
  // the generated code does (kStatusNonFiniteOutput).
  if (spec_.form == QpForm::Sparse) {
    MpcStep out = sparse_step(x, u_prev, reference, d_hat);
    if (!out.z.allFinite() || !out.u.allFinite()) return held_step(QpStatus::NonFiniteOutput);
    held_u_ = out.u;
    z_ = out.z;
    return out;
  }
  fill_gradient_and_rhs(x, u_prev, reference, d_hat, g_, b_);
  MpcStep out;
  out.z.resize(z_.size());
  out.status = qp_.solve(g_.data(), A_.data(), b_.data(), hint_.data(),
                         static_cast<int>(hint_.size()), spec_.max_iterations, out.z.data());
  out.iterations = qp_.iterations();
  if (!out.z.allFinite()) {
    MpcStep held = held_step(QpStatus::NonFiniteOutput);
    held.iterations = out.iterations;
    return held;
  }
  z_ = out.z;
  out.u = first_move(z_, u_prev);
  out.max_slack = ns_ > 0 ? z_.tail(ns_).maxCoeff() : 0.0;
  // Warm start for the next sample: the active rows, shifted one stage earlier (the plan moves
  // one sample forward; see build_rows for the map).
  hint_.clear();
  for (int k = 0; k < qp_.num_active(); ++k) {
    const int shifted = shifted_row_[qp_.active_set()[k]];
    if (shifted >= 0) hint_.push_back(shifted);
  }
  held_u_ = out.u;
  return out;
}

Eigen::VectorXd MpcController::first_move(const Eigen::VectorXd& z,
                                          const Eigen::VectorXd& u_prev) const {
  Eigen::VectorXd u(nu_);
  first_move_within_hard_bounds(nu_, z.data(), u_prev.data(), spec_.u_min.data(),
                                spec_.u_max.data(), spec_.du_min.data(), spec_.du_max.data(),
                                u.data());
  return u;
}

MpcStep MpcController::sparse_step(const Eigen::VectorXd& x, const Eigen::VectorXd& u_prev,
                                   const Eigen::VectorXd& reference,
                                   const Eigen::VectorXd& d_hat) const {
  const SparseQpSolution sol = solve_qp_cholmod(sparse_mpc_qp(*this, x, u_prev, reference, d_hat));
  MpcStep out;
  out.status = sol.converged ? QpStatus::Optimal : QpStatus::MaxIterations;
  out.iterations = sol.iterations;
  out.z = condensed_variables(*this, sol.w);
  out.u = first_move(out.z, u_prev);
  out.max_slack = ns_ > 0 ? out.z.tail(ns_).maxCoeff() : 0.0;
  return out;
}

nlohmann::json MpcController::to_json() const {
  auto vec = [](const Eigen::VectorXd& v) {
    nlohmann::json out = nlohmann::json::array();
    for (Eigen::Index i = 0; i < v.size(); ++i)
      out.push_back(std::isfinite(v[i]) ? nlohmann::json(v[i]) : nlohmann::json(nullptr));
    return out;
  };
  const char* dist[] = {"none", "input", "output", "state"};
  nlohmann::json j;
  j["type"] = "mpc";
  j["Ts"] = spec_.plant.Ts;
  j["states"] = spec_.plant.states;
  j["inputs"] = spec_.plant.inputs;
  j["outputs"] = spec_.plant.outputs;
  j["A"] = lti::matrix_to_json(spec_.plant.A);
  j["B"] = lti::matrix_to_json(spec_.plant.B);
  j["C"] = lti::matrix_to_json(spec_.plant.C);
  j["horizon"] = spec_.horizon;
  j["move_blocks"] = blocks_;
  j["output_weight"] = vec(spec_.output_weight);
  j["input_weight"] = vec(spec_.input_weight);
  j["input_rate_weight"] = vec(spec_.input_rate_weight);
  j["terminal_weight"] = spec_.terminal_weight.size() > 0
                             ? lti::matrix_to_json(spec_.terminal_weight)
                             : nlohmann::json(nullptr);
  j["u_min"] = vec(spec_.u_min);
  j["u_max"] = vec(spec_.u_max);
  j["du_min"] = vec(spec_.du_min);
  j["du_max"] = vec(spec_.du_max);
  j["y_min"] = vec(spec_.y_min);
  j["y_max"] = vec(spec_.y_max);
  j["terminal_box"] =
      spec_.terminal_box.size() > 0 ? vec(spec_.terminal_box) : nlohmann::json(nullptr);
  j["soft_penalty"] = {spec_.soft_penalty_linear, spec_.soft_penalty_quadratic};
  j["disturbance"] = dist[static_cast<int>(spec_.disturbance)];
  j["Bd"] = lti::matrix_to_json(Bd_);
  j["Cd"] = lti::matrix_to_json(Cd_);
  j["target"] = "ramp";
  j["max_iterations"] = spec_.max_iterations;
  j["form"] = spec_.form == QpForm::Condensed ? "condensed" : "sparse";
  if (spec_.form == QpForm::Sparse) return j;  // no condensed QP to export
  nlohmann::json qp;
  qp["n"] = H_.rows();
  qp["m"] = A_.rows();
  qp["H"] = lti::matrix_to_json(H_);
  qp["A"] = lti::matrix_to_json(A_);
  std::vector<int> kind, stage, channel;
  for (const Row& r : rows_) {
    kind.push_back(static_cast<int>(r.kind));
    stage.push_back(r.stage);
    channel.push_back(r.channel);
  }
  qp["row_kind"] = kind;
  qp["row_stage"] = stage;
  qp["row_channel"] = channel;
  j["qp"] = qp;
  return j;
}

MpcObserver MpcObserver::design(const MpcController& mpc, const Eigen::VectorXd& process_noise,
                                const Eigen::VectorXd& measurement_noise,
                                const Eigen::MatrixXd& measured) {
  const lti::StateSpace& p = mpc.spec().plant;
  const Eigen::MatrixXd& Bd = mpc.disturbance_state_matrix();
  const bool outputs = measured.size() == 0;
  const int nx = p.num_states(), nd = static_cast<int>(Bd.cols());
  const int ny = outputs ? p.num_outputs() : static_cast<int>(measured.rows());
  if (!outputs && measured.cols() != nx)
    throw InputError("mpc observer: the measurement matrix has " + sz(measured.cols()) +
                     " columns, the plant " + sz(nx) + " states");
  if (!outputs && mpc.spec().disturbance == DisturbanceModel::Output)
    throw InputError(
        "mpc observer: an output disturbance is seen only through the MPC's outputs; measure "
        "those, or use the input or state disturbance model");
  const Eigen::VectorXd Qn = weight_or(process_noise, nx + nd, 0.0, "observer process_noise");
  const Eigen::VectorXd Rn = weight_or(measurement_noise, ny, 0.0, "observer measurement_noise");
  if ((Rn.array() <= 0.0).any())
    throw InputError("mpc observer: measurement_noise must be > 0 for every output");
  MpcObserver o;
  o.nx_ = nx;
  o.A_.setIdentity(nx + nd, nx + nd);
  o.A_.topLeftCorner(nx, nx) = p.A;
  o.A_.topRightCorner(nx, nd) = Bd;
  o.B_.setZero(nx + nd, p.num_inputs());
  o.B_.topRows(nx) = p.B;
  o.C_.resize(ny, nx + nd);
  if (outputs)
    o.C_ << p.C, mpc.disturbance_output_matrix();
  else
    o.C_ << measured, Eigen::MatrixXd::Zero(ny, nd);
  // Filter Riccati equation = the control DARE of the dual system (A', C') (Anderson & Moore,
  // "Optimal Filtering", 1979, ch. 4); L = P C' (C P C' + Rn)^-1 is the measurement-update gain.
  const RiccatiSolution ric =
      solve_dare(o.A_.transpose(), o.C_.transpose(), Eigen::MatrixXd(Qn.asDiagonal()),
                 Eigen::MatrixXd(Rn.asDiagonal()));
  if (!ric.ok())
    throw InputError(
        "mpc observer: no steady-state filter for the plant augmented with the disturbance "
        "model (" +
        ric.message +
        "); the disturbance must be observable from the outputs: an "
        "output disturbance on an integrating plant is not, use the input disturbance model");
  const Eigen::MatrixXd S = o.C_ * ric.X * o.C_.transpose() + Eigen::MatrixXd(Rn.asDiagonal());
  o.L_ = ric.X * o.C_.transpose() * S.inverse();
  o.estimate_.setZero(nx + nd);
  return o;
}

void MpcObserver::initialise(const Eigen::VectorXd& y_measured) {
  if (y_measured.size() != C_.rows())
    throw InputError("mpc observer: " + sz(y_measured.size()) + " measurements for " +
                     sz(C_.rows()) + " outputs");
  estimate_.setZero();
  estimate_.head(nx_) = C_.leftCols(nx_).completeOrthogonalDecomposition().solve(y_measured);
}

void MpcObserver::update(const Eigen::VectorXd& y_measured) {
  if (y_measured.size() != C_.rows())
    throw InputError("mpc observer: " + sz(y_measured.size()) + " measurements for " +
                     sz(C_.rows()) + " outputs");
  estimate_ += L_ * (y_measured - C_ * estimate_);
}

void MpcObserver::predict(const Eigen::VectorXd& u_applied) {
  estimate_ = A_ * estimate_ + B_ * u_applied;
}

nlohmann::json MpcObserver::to_json() const {
  return {{"A", lti::matrix_to_json(A_)},
          {"B", lti::matrix_to_json(B_)},
          {"C", lti::matrix_to_json(C_)},
          {"L", lti::matrix_to_json(L_)}};
}

MpcObserver MpcObserver::from_matrices(int nx, Eigen::MatrixXd A, Eigen::MatrixXd B,
                                       Eigen::MatrixXd C, Eigen::MatrixXd L) {
  const Eigen::Index n = A.rows();
  if (nx < 0 || nx > n || A.cols() != n || B.rows() != n || C.cols() != n || L.rows() != n ||
      L.cols() != C.rows())
    throw InputError("mpc observer: inconsistent sizes of A, B, C, L");
  MpcObserver o;
  o.nx_ = nx;
  o.A_ = std::move(A);
  o.B_ = std::move(B);
  o.C_ = std::move(C);
  o.L_ = std::move(L);
  o.estimate_.setZero(n);
  return o;
}

}  // namespace keelson::synthesis
