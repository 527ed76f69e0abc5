// `keelson design` kind "mpc": the linear MPC of synthesis/mpc.hpp on the loop's ZOH-discretised
// subsystem, the tracked state its one output, the actuator limits as hard input bounds, the
// scenario's reference previewed over the horizon, and offset-free tracking (Pannocchia &
// Rawlings 2003) by a Kalman filter on the loop's measured states augmented with a constant
// disturbance. Loop settings (defaults shown):
//   mpc: {horizon: 20, output_weight: 1, input_weight: 1, input_rate_weight: 0, preview: true,
//         disturbance: state, state_noise: 1e-6, disturbance_noise: 1e-8,
//         measurement_noise: 1e-8, terminal_box: none}
// terminal_box: [..] per loop state (null: free; 0: terminal equality) is the hard terminal
// constraint |x_N - x_s| <= box of MpcSpec (Rawlings, Mayne & Diehl 2017, ch. 2), for open-loop
// unstable loops; a QP it makes infeasible still commands within the input bounds (status
// Infeasible). On the REMUS depth loop [0.05, 0.05, 0.05, null] (w, q, theta held near the
// target, depth free) keeps the +-2.5 m swings that diverge without it bounded, where the full
// equality is infeasible within the 2 s horizon (tests/verification/mpc_divergence_test.cpp).
// disturbance: state (one per state, Bd = I; with every loop state measured this is the model
// that is offset-free: as many disturbances as measurements), input (Bd = B; one per input:
// fewer disturbances than measurements, so not offset-free here) or none. The REMUS loops are
// integrating, so the output model (stable plants only) is not offered. The noises are the
// filter's variances per sample: state_noise the model's white error, disturbance_noise the
// random walk of d, measurement_noise the measured states (small: the loop measures its states
// exactly, so x-hat follows y and d-hat is a low-pass of the one-step prediction error whose
// bandwidth grows with disturbance_noise / state_noise).
#include <limits>
#include <map>

#include "design_kinds.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/mpc.hpp"
#include "keelson/verification/controllers.hpp"

namespace keelson::studies {
namespace {

synthesis::DisturbanceModel disturbance_model(const DesignContext& c, const YAML::Node& node,
                                              const std::string& field) {
  const std::map<std::string, synthesis::DisturbanceModel> models = {
      {"state", synthesis::DisturbanceModel::State},
      {"input", synthesis::DisturbanceModel::Input},
      {"none", synthesis::DisturbanceModel::None}};
  if (!node) return synthesis::DisturbanceModel::State;
  const std::string name = c.spec.text(node, field);
  const auto it = models.find(name);
  if (it == models.end())
    throw c.spec.error(node, field, "'" + name + "' is not one of: state, input, none");
  return it->second;
}

bool flag(const DesignContext& c, const YAML::Node& node, const std::string& field, bool fallback) {
  if (!node) return fallback;
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw c.spec.error(node, field, "expected true or false");
  }
}

// The loop's terminal_box (one half-width per state, null = free); empty when not given.
Eigen::VectorXd terminal_box(const DesignContext& c, const YAML::Node& t, const std::string& at,
                             int n) {
  if (!t) return {};
  if (!t.IsSequence() || static_cast<int>(t.size()) != n)
    throw c.spec.error(t, at,
                       "expected a list of " + std::to_string(n) +
                           " half-widths, one per loop state (null: free), e.g. [0.05, null]");
  Eigen::VectorXd box(n);
  for (int i = 0; i < n; ++i) {
    const YAML::Node v = t[static_cast<size_t>(i)];
    box[i] = v.IsNull() ? std::numeric_limits<double>::infinity()
                        : c.spec.number(v, at + "[" + std::to_string(i) + "]");
  }
  return box;
}

// A positive setting of the loop's mpc block, or `fallback` when not given.
double positive_setting(const DesignContext& c, const YAML::Node& node, const std::string& field,
                        const char* key, double fallback) {
  const double v = node[key] ? c.spec.number(node[key], field + "." + key) : fallback;
  if (!(v > 0.0)) throw c.spec.error(node[key], field + "." + key, "must be > 0");
  return v;
}

// The MPC of the loop: its ZOH plant with the tracked state as the one output, horizon (within
// the spec's memory limit), weights, disturbance model, input bounds and terminal box.
synthesis::MpcSpec read_mpc_spec(const DesignLoop& l, const DesignContext& c,
                                 const YAML::Node& node, const std::string& field) {
  const lti::StateSpace& G = l.plant;
  auto number = [&](const char* key, double fallback) {
    return node[key] ? c.spec.number(node[key], field + "." + key) : fallback;
  };
  const int n = G.num_states(), m = G.num_inputs();
  synthesis::MpcSpec spec;
  spec.plant = lti::c2d(G, c.Ts, lti::Discretization::Zoh);
  spec.plant.C = G.C.row(l.track_index);
  spec.plant.D = Eigen::MatrixXd::Zero(1, m);
  spec.plant.outputs = {l.track};
  spec.horizon = node["horizon"] ? c.spec.integer(node["horizon"], field + ".horizon", 1) : 20;
  check_resource(c.spec, node["horizon"], field + ".horizon",
                 mpc_memory_mb(n, m, 1, spec.horizon, spec.horizon), read_limits(c.spec).memory_mb,
                 "memory_mb", "MB for the prediction matrices");
  spec.output_weight = Eigen::VectorXd::Constant(1, number("output_weight", 1.0));
  spec.input_weight = Eigen::VectorXd::Constant(m, number("input_weight", 1.0));
  spec.input_rate_weight = Eigen::VectorXd::Constant(m, number("input_rate_weight", 0.0));
  spec.disturbance = disturbance_model(c, node["disturbance"], field + ".disturbance");
  std::tie(spec.u_min, spec.u_max) = input_limits(l, c);
  spec.terminal_box = terminal_box(c, node["terminal_box"], field + ".terminal_box", n);
  return spec;
}

// The observer's noises, read before the MPC is designed (so their field errors come first).
struct ObserverNoises {
  double q_x, q_d, r_y;
};

ObserverNoises read_noises(const DesignContext& c, const YAML::Node& node,
                           const std::string& field) {
  return {positive_setting(c, node, field, "state_noise", 1e-6),
          positive_setting(c, node, field, "disturbance_noise", 1e-8),
          positive_setting(c, node, field, "measurement_noise", 1e-8)};
}

// The offset-free observer on the loop's measured states (none without a disturbance model).
std::optional<synthesis::MpcObserver> design_observer(const DesignContext& c,
                                                      const YAML::Node& node,
                                                      const std::string& field,
                                                      const synthesis::MpcController& mpc,
                                                      const ObserverNoises& noise, int n) {
  if (mpc.spec().disturbance == synthesis::DisturbanceModel::None) return std::nullopt;
  const int nd = static_cast<int>(mpc.disturbance_state_matrix().cols());
  Eigen::VectorXd process(n + nd);
  process << Eigen::VectorXd::Constant(n, noise.q_x), Eigen::VectorXd::Constant(nd, noise.q_d);
  return c.spec.with_context(node, field, [&] {
    return synthesis::MpcObserver::design(mpc, process, Eigen::VectorXd::Constant(n, noise.r_y),
                                          Eigen::MatrixXd::Identity(n, n));
  });
}

DesignedPart design_mpc(const DesignLoop& l, const DesignContext& c) {
  const std::string field = l.field + ".mpc";
  const YAML::Node node = l.node["mpc"] ? l.node["mpc"] : YAML::Node(YAML::NodeType::Map);
  c.spec.check_keys(
      node,
      {"horizon", "output_weight", "input_weight", "input_rate_weight", "preview", "disturbance",
       "state_noise", "disturbance_noise", "measurement_noise", "terminal_box"},
      field);
  const synthesis::MpcSpec spec = read_mpc_spec(l, c, node, field);
  const bool preview = flag(c, node["preview"], field + ".preview", true);
  const ObserverNoises noise = read_noises(c, node, field);
  const synthesis::MpcController mpc =
      c.spec.with_context(node, field, [&] { return synthesis::MpcController::design(spec); });
  const std::optional<synthesis::MpcObserver> observer =
      design_observer(c, node, field, mpc, noise, l.plant.num_states());

  DesignedPart out;
  out.record = mpc.to_json();
  // The closed-loop extras the MPC's own record does not hold (for export/): the preview
  // length (0: r_k held over the horizon) and the observer x(k|k) = x(k|k-1) + L (y - C x(k|k-1)),
  // x(k+1|k) = A x(k|k) + B u on [x; d], measuring every loop state.
  out.record["preview"] = preview ? spec.horizon : 0;
  out.record["observer"] = observer ? observer->to_json() : nlohmann::json(nullptr);
  out.make = [mpc, part = c.part, preview, observer] {
    return std::make_unique<verification::ModelPredictive>(mpc, part, preview, observer);
  };
  return out;
}

}  // namespace

DesignKind mpc_kind() {
  return {"mpc",
          "linear MPC with input bounds, reference preview and an offset-free observer (condensed "
          "QP, DARE terminal cost)",
          design_mpc};
}
}  // namespace keelson::studies
