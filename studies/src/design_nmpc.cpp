// `keelson design` kind "nmpc": nonlinear MPC (synthesis/nmpc.hpp: multiple shooting, RK4, AD
// Jacobians, Ipopt) on the NONLINEAR vehicle model restricted to the loop: it predicts the loop's
// states (e.g. w q theta z) and moves the loop's inputs; the other states are held at their trim
// values over the horizon and the other inputs at trim, so each loop is the nonlinear
// counterpart of the decoupled linear design the other kinds use (the loop split of the
// AUV-disturbance slides). Loop settings (defaults shown; Q, R, S are diagonals over the loop's
// states / inputs):
//   nmpc: {sample_time: 0.5, horizon: 12, Q: [1, ..], terminal: 10, R: [1/range^2, ..],
//          S: [R], iterations: 3}
// sample_time: the shooting interval and the rate at which the NLP is solved; it must be a
// multiple of the study's sample_time, which stays the loop's rate (the part is called every
// study sample and holds its move in between, so all kinds share one harness rate and the runs
// CSV holds what the metrics see). terminal: P = terminal * Q. R defaults to Bryson's rule on the
// actuator range (1 / (distance from the trim to the nearer limit)^2); S per sample, default R.
// iterations: Ipopt iterations per solve from the shifted previous plan (Diehl's real-time
// iteration, bounded time; 0: solve to tolerance). The tracked state's reference is previewed
// (stage k weighs r(t + k sample_time)); the other loop states' references and the R term's
// input reference are the trim.
#include <cmath>

#include "design_kinds.hpp"
#include "keelson/common/error.hpp"
#include "keelson/synthesis/nmpc.hpp"

namespace keelson::studies {
namespace {

// The NMPC part of one loop: called at the study rate, solving every `every`-th call.
class NmpcLoop : public verification::SampledController {
 public:
  NmpcLoop(const modeling::Model& model, const synthesis::NmpcSpec& spec, double Ts, int every,
           const Eigen::VectorXd& x_trim, const Eigen::VectorXd& u_trim,
           const std::vector<int>& states, const std::vector<int>& inputs, int tracked)
      : nmpc_(model, spec),
        Ts_(Ts),
        every_(every),
        x_trim_(x_trim),
        u_trim_(u_trim),
        states_(states),
        inputs_(inputs),
        tracked_(tracked),
        c_(static_cast<Eigen::Index>(inputs.size())) {
    for (size_t i = 0; i < inputs_.size(); ++i)
      c_[static_cast<Eigen::Index>(i)] = u_trim_[inputs_[i]];
  }
  double sample_time() const override { return Ts_; }
  int preview() const override { return every_ * nmpc_.spec().horizon; }
  Eigen::VectorXd step(const Eigen::VectorXd& r, const Eigen::VectorXd& y) override {
    return step_with_preview({r}, y);
  }
  Eigen::VectorXd step_with_preview(const std::vector<Eigen::VectorXd>& r_future,
                                    const Eigen::VectorXd& y) override {
    if (calls_++ % every_ == 0) {
      // Stage k of the NLP is at t + k every_ Ts: its reference is that preview sample (the
      // last one held if the loop previews less).
      const int N = nmpc_.spec().horizon;
      Eigen::VectorXd x = x_trim_;
      for (size_t i = 0; i < states_.size(); ++i) x[states_[i]] += y[static_cast<Eigen::Index>(i)];
      Eigen::MatrixXd x_ref = x_trim_.transpose().replicate(N + 1, 1);
      const size_t last = r_future.size() - 1;
      for (int k = 0; k <= N; ++k)
        x_ref(k, states_[static_cast<size_t>(tracked_)]) +=
            r_future[std::min(last, static_cast<size_t>(k * every_))][0];
      c_ = nmpc_.step_preview(x, x_ref, c_).controls;
    }
    Eigen::VectorXd du(c_.size());
    for (size_t i = 0; i < inputs_.size(); ++i)
      du[static_cast<Eigen::Index>(i)] = c_[static_cast<Eigen::Index>(i)] - u_trim_[inputs_[i]];
    return du;
  }

 private:
  synthesis::NmpcController nmpc_;
  double Ts_;
  int every_;
  Eigen::VectorXd x_trim_, u_trim_;
  std::vector<int> states_, inputs_;  // model indices of the loop's states and inputs
  int tracked_;                       // position of the tracked state in states_
  Eigen::VectorXd c_;                 // the move being held (absolute)
  long calls_ = 0;
};

// The NLP's timing: the shooting interval, the horizon (within the spec's memory limit) and the
// real-time iterations, and the terminal factor of Q.
struct NmpcTiming {
  synthesis::NmpcSpec spec;
  int iterations = 3;
  double terminal = 10.0;
};

NmpcTiming read_timing(const DesignLoop& l, const DesignContext& c, const YAML::Node& node,
                       const std::string& field) {
  NmpcTiming t;
  synthesis::NmpcSpec& spec = t.spec;
  spec.Ts = node["sample_time"] ? c.spec.number(node["sample_time"], field + ".sample_time") : 0.5;
  const double ratio = spec.Ts / c.Ts;
  if (!(spec.Ts > 0.0) || std::fabs(ratio - std::round(ratio)) > 1e-9 * ratio ||
      std::round(ratio) < 1.0)
    throw c.spec.error(
        node["sample_time"], field + ".sample_time",
        "must be a positive multiple of the study's sample_time " + std::to_string(c.Ts) + " s");
  spec.horizon = node["horizon"] ? c.spec.integer(node["horizon"], field + ".horizon", 1) : 12;
  // The NLP has N (n + m) unknowns; its dense KKT system is the square of that, in doubles.
  const double unknowns =
      spec.horizon * static_cast<double>(l.plant.num_states() + l.plant.num_inputs());
  check_resource(c.spec, node["horizon"], field + ".horizon",
                 8.0 * unknowns * unknowns / (1024.0 * 1024.0), read_limits(c.spec).memory_mb,
                 "memory_mb", "MB for the optimisation problem");
  if (node["iterations"])
    t.iterations = c.spec.integer(node["iterations"], field + ".iterations", 0, 1000);
  spec.real_time_iteration = t.iterations > 0;
  spec.rti_iterations = t.iterations;
  if (node["terminal"]) t.terminal = c.spec.number(node["terminal"], field + ".terminal");
  if (t.terminal < 0.0) throw c.spec.error(node["terminal"], field + ".terminal", "must be >= 0");
  return t;
}

// Q on the loop's states (the model's other states weigh 0), R by default Bryson's rule on the
// actuator range, S by default R; the model indices of the loop's states and inputs.
void set_weights(const DesignLoop& l, const DesignContext& c, const YAML::Node& node,
                 const std::string& field, double terminal, synthesis::NmpcSpec& spec,
                 std::vector<int>& states, std::vector<int>& inputs) {
  const lti::StateSpace& G = l.plant;
  const int n = G.num_states(), m = G.num_inputs();
  const auto [lower, upper] = input_limits(l, c);
  Eigen::VectorXd bryson(m);
  for (int j = 0; j < m; ++j) {
    const double range = std::min(std::fabs(lower[j]), std::fabs(upper[j]));
    bryson[j] = range > 0.0 && std::isfinite(range) ? 1.0 / (range * range) : 1.0;
  }
  const Eigen::VectorXd Q = diagonal_weight(c.spec, node, "Q", field, n, Eigen::VectorXd::Ones(n));
  spec.input_weight = diagonal_weight(c.spec, node, "R", field, m, bryson);
  spec.input_rate_weight = diagonal_weight(c.spec, node, "S", field, m, spec.input_weight);
  spec.controls = G.inputs;
  spec.states = G.states;
  spec.held_inputs = c.trim.u;
  spec.input_reference.resize(m);
  spec.state_weight = Eigen::VectorXd::Zero(c.model.num_states());
  for (int i = 0; i < n; ++i) {
    states.push_back(c.model.state_index(G.states[i]));
    spec.state_weight[states.back()] = Q[i];
  }
  for (int j = 0; j < m; ++j) {
    inputs.push_back(c.model.input_index(G.inputs[j]));
    spec.input_reference[j] = c.trim.u[inputs.back()];
  }
  spec.terminal_weight = terminal * spec.state_weight;
}

nlohmann::json nmpc_record(const DesignLoop& l, const NmpcTiming& t,
                           const std::vector<int>& states) {
  const synthesis::NmpcSpec& spec = t.spec;
  auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  Eigen::VectorXd q_loop(static_cast<Eigen::Index>(states.size()));
  for (size_t i = 0; i < states.size(); ++i)
    q_loop[static_cast<Eigen::Index>(i)] = spec.state_weight[states[i]];
  return {{"type", "nmpc"},
          {"Ts", spec.Ts},
          {"horizon", spec.horizon},
          {"rk4_substeps", spec.rk4_substeps},
          {"states", l.plant.states},
          {"controls", l.plant.inputs},
          {"tracked", l.track},
          {"state_weight", vec(q_loop)},
          {"terminal_weight", vec(t.terminal * q_loop)},
          {"input_weight", vec(spec.input_weight)},
          {"input_rate_weight", vec(spec.input_rate_weight)},
          {"rti_iterations", t.iterations},
          {"held_states_at", "trim"},
          {"note", "nonlinear model required: not exported as a linear controller"}};
}

DesignedPart design_nmpc(const DesignLoop& l, const DesignContext& c) {
  const std::string field = l.field + ".nmpc";
  const YAML::Node node = l.node["nmpc"] ? l.node["nmpc"] : YAML::Node(YAML::NodeType::Map);
  c.spec.check_keys(node, {"sample_time", "horizon", "Q", "terminal", "R", "S", "iterations"},
                    field);
  NmpcTiming t = read_timing(l, c, node, field);
  std::vector<int> states, inputs;
  set_weights(l, c, node, field, t.terminal, t.spec, states, inputs);
  const modeling::Model& model = c.model;
  // Validated here, so a bad setting fails at design time with its field.
  c.spec.with_context(node, field, [&] { return synthesis::NmpcController(model, t.spec); });

  DesignedPart out;
  out.record = nmpc_record(l, t, states);
  const int every = static_cast<int>(std::lround(t.spec.Ts / c.Ts));
  out.make = [&model, spec = t.spec, Ts = c.Ts, every, x = c.trim.x, u = c.trim.u, states, inputs,
              tracked = l.track_index] {
    return std::make_unique<NmpcLoop>(model, spec, Ts, every, x, u, states, inputs, tracked);
  };
  return out;
}

}  // namespace

DesignKind nmpc_kind() {
  return {"nmpc",
          "nonlinear MPC (multiple shooting on the vehicle model, Ipopt, real-time iterations) per "
          "loop",
          design_nmpc};
}
}  // namespace keelson::studies
