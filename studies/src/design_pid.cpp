// `keelson design` kind "pid": a PID loop or a PID cascade per loop, tuned by NLopt on the loop's
// linear subsystem (synthesis/pid.hpp: minimum load-disturbance IAE subject to M_S and optional
// gain and phase margins), run as the discrete PidController (pid_controller.hpp) with
// back-calculation anti-windup on the actuator limits. Loop settings, all optional:
//   pid: {structure: auto | single | cascade,  # auto: cascade if u -> track is unstable or
//                                             #   integrating and an inner state exists
//         inner: theta,         # inner-loop state; default: the state that drives d(track)/dt
//                               #   most (largest |A(track, j)|: r for psi, theta for z)
//         inner_limit: 0.5,     # |inner reference| limit; default 0.5 rad for an angle,
//                               #   0.8 |G_inner(0)| u_max for a rate (the rate the actuator holds)
//         type: PI | PID,       # the single or outer loop; default: PI for the outer loop,
//         inner_type: PI | PID, #   PID for a plant of relative degree >= 2, else PI
//         max_peak_sensitivity: 1.3,  # default: 1.3 if feasible, else 1.6
//         min_gain_margin: 2.5, min_phase_margin: 35,  # [deg]
//         evaluations: 1500}    # NLopt global (GN_ISRES) budget per loop; 0: local only
// Each loop is tuned with the sample-and-hold delay Ts/2 in series (as `keelson tune-pid`); the
// inner loop first, then the outer on the closed inner loop (Astrom & Hagglund 2006, sec. 9.2).
#include <cmath>
#include <iterator>

#include "design_kinds.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/unbounded.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/synthesis/pid.hpp"
#include "keelson/synthesis/pid_cascade_controller.hpp"
#include "keelson/synthesis/pid_controller.hpp"
#include "keelson/verification/pid_feedback.hpp"

namespace keelson::studies {
namespace {

namespace syn = synthesis;

struct Settings {
  bool cascade = false;
  int inner = -1;  // index in plant.states
  double inner_limit = kInf;
  syn::PidStructure outer_type = syn::PidStructure::PI, inner_type = syn::PidStructure::PI;
  syn::PidTuningOptions options;  // robustness bounds and budget, both loops
  bool default_peak = true;       // M_S,max not given: 1.3 if feasible, else 1.6
};

// M_S,max tried in turn when the spec gives none: 1.3 first (a 2 deg heading step on REMUS at
// 1.6 ends in a rudder-saturation limit cycle, at 1.3 it settles), 1.6 where 1.3 cannot be met
// (the pitch-unstable diving loop).
constexpr double kDefaultPeaks[] = {1.3, 1.6};

lti::StateSpace rows(const lti::StateSpace& G, const std::vector<int>& r) {
  lti::StateSpace s = G;
  s.C.resize(static_cast<Eigen::Index>(r.size()), G.num_states());
  s.D.resize(static_cast<Eigen::Index>(r.size()), G.num_inputs());
  s.outputs.clear();
  for (size_t k = 0; k < r.size(); ++k) {
    s.C.row(static_cast<Eigen::Index>(k)) = G.C.row(r[k]);
    s.D.row(static_cast<Eigen::Index>(k)) = G.D.row(r[k]);
    s.outputs.push_back(G.outputs[static_cast<size_t>(r[k])]);
  }
  return s;
}

// Relative degree of the SISO channel: the first k with C A^(k-1) B != 0 (relative to the
// channel's own scale), capped at the order.
int relative_degree(const lti::StateSpace& g) {
  if (g.D.norm() > 0.0) return 0;
  Eigen::MatrixXd CA = g.C;
  const double scale = g.C.norm() * g.B.norm() + 1e-300;
  double a_scale = std::max(g.A.norm(), 1e-12);
  for (int k = 1; k <= g.num_states(); ++k) {
    if ((CA * g.B).norm() > 1e-9 * scale * std::pow(a_scale, k - 1)) return k;
    CA = CA * g.A;
  }
  return g.num_states();
}

syn::PidStructure type_of(const SpecFile& spec, const YAML::Node& n, const std::string& f) {
  const std::string s = spec.text(n, f);
  if (s == "PI") return syn::PidStructure::PI;
  if (s == "PID") return syn::PidStructure::PID;
  throw spec.error(n, f, "'" + s + "' is not PI or PID");
}

syn::PidStructure default_type(const lti::StateSpace& g) {
  return relative_degree(lti::minreal(g)) >= 2 ? syn::PidStructure::PID : syn::PidStructure::PI;
}

bool is_angle(const std::string& s) {
  return s == "phi" || s == "theta" || s == "psi";
}

// The inner state: named, or the one that drives the tracked state's rate the most (-1: none).
int inner_state(const DesignLoop& l, const DesignContext& c, const YAML::Node& node,
                const std::string& field) {
  const lti::StateSpace& G = l.plant;
  if (node["inner"]) {
    const std::string name = c.spec.text(node["inner"], field + ".inner");
    const auto it = std::find(G.states.begin(), G.states.end(), name);
    if (it == G.states.end() || name == l.track)
      throw c.spec.error(node["inner"], field + ".inner",
                         "'" + name + "' is not a state of subsystem " + l.subsystem +
                             " other than the tracked " + l.track);
    return static_cast<int>(it - G.states.begin());
  }
  const int t = l.track_index;
  int inner = -1;
  double best = 0.0;
  for (int j = 0; j < G.num_states(); ++j)
    if (j != t && std::abs(G.A(t, j)) > best) {
      best = std::abs(G.A(t, j));
      inner = j;
    }
  return inner;
}

// `structure`: single or cascade; auto is a cascade where u -> track is unstable or integrating
// (a pole at Re >= 0 that the channel sees): one PID on the tracked state alone would have to
// stabilise it through all the plant's lag.
bool is_cascade(const DesignLoop& l, const DesignContext& c, const YAML::Node& node,
                const std::string& field, int inner) {
  std::string structure = "auto";
  if (node["structure"]) structure = c.spec.text(node["structure"], field + ".structure");
  if (structure != "auto" && structure != "single" && structure != "cascade")
    throw c.spec.error(node["structure"], field + ".structure",
                       "'" + structure + "' is not auto, single or cascade");
  if (structure == "cascade" && inner < 0)
    throw c.spec.error(
        node["structure"], field + ".structure",
        "subsystem " + l.subsystem + " has no state besides " + l.track + " for an inner loop");
  if (structure != "auto") return structure == "cascade";
  const lti::StateSpace g = lti::minreal(rows(l.plant, {l.track_index}));
  const Eigen::VectorXcd p = lti::poles(g);
  const bool hard = p.size() > 0 && p.real().maxCoeff() > -1e-9;
  return hard && inner >= 0;
}

// A cascade's inner-reference limit and inner type. Without a limit on the inner reference the
// outer integrator winds up whenever the actuator saturates (a 2 deg heading step on REMUS then
// grows into a limit cycle). A rate (r, q): 80% of the steady value full actuator deflection
// holds on the linear plant, |G(0)| u_max, so the inner loop keeps control authority; an angle
// (theta): 0.5 rad.
void read_cascade(const DesignLoop& l, const DesignContext& c, const YAML::Node& node,
                  const std::string& field, Settings& s) {
  const lti::StateSpace& G = l.plant;
  const auto [lo, hi] = input_limits(l, c);
  const double authority = std::min(std::abs(lo[0]), std::abs(hi[0]));
  const double g0 = std::abs(lti::dc_gain(lti::minreal(rows(G, {s.inner})))(0, 0));
  s.inner_limit = is_angle(G.states[static_cast<size_t>(s.inner)]) ? 0.5
                  : std::isfinite(g0 * authority) && g0 > 0.0      ? 0.8 * g0 * authority
                                                                   : kInf;
  if (node["inner_limit"]) {
    s.inner_limit = c.spec.number(node["inner_limit"], field + ".inner_limit");
    if (!(s.inner_limit > 0.0))
      throw c.spec.error(node["inner_limit"], field + ".inner_limit", "must be > 0");
  }
  s.inner_type = node["inner_type"] ? type_of(c.spec, node["inner_type"], field + ".inner_type")
                                    : default_type(rows(G, {s.inner}));
  s.outer_type = syn::PidStructure::PI;
}

// The robustness bounds and the budget. A bound that is given is a bound (> 0), never the
// "<= 0: none" of the library.
void read_tuning_options(const DesignContext& c, const YAML::Node& node, const std::string& field,
                         Settings& s) {
  syn::PidTuningOptions& o = s.options;
  auto number = [&](const char* key, double& target) {
    if (node[key])
      target =
          c.spec.number(node[key], field + "." + key,
                        std::string(key) == "min_phase_margin" ? modeling::Range::non_negative()
                                                               : modeling::Range::positive());
  };
  s.default_peak = !node["max_peak_sensitivity"];
  number("max_peak_sensitivity", o.max_peak_sensitivity);
  number("min_gain_margin", o.min_gain_margin);
  double pm_deg = 0.0;
  number("min_phase_margin", pm_deg);
  if (pm_deg < 0.0 || pm_deg >= 180.0)
    throw c.spec.error(node["min_phase_margin"], field + ".min_phase_margin",
                       "must be in [0, 180) deg");
  o.min_phase_margin = pm_deg * M_PI / 180.0;
  if (node["evaluations"]) {
    o.global_evaluations =
        c.spec.integer(node["evaluations"], field + ".evaluations", 0, 1'000'000);
  }
}

Settings read_settings(const DesignLoop& l, const DesignContext& c) {
  const std::string field = l.field + ".pid";
  const YAML::Node node = l.node["pid"] ? l.node["pid"] : YAML::Node(YAML::NodeType::Map);
  c.spec.check_keys(node,
                    {"structure", "inner", "inner_limit", "type", "inner_type",
                     "max_peak_sensitivity", "min_gain_margin", "min_phase_margin", "evaluations"},
                    field);
  const lti::StateSpace& G = l.plant;
  if (G.num_inputs() != 1)
    throw c.spec.error(l.node, field,
                       "the pid kind needs a loop with one input (subsystem " + l.subsystem +
                           " has " + std::to_string(G.num_inputs()) + ")");
  Settings s;
  s.inner = inner_state(l, c, node, field);
  s.cascade = is_cascade(l, c, node, field, s.inner);
  if (s.cascade) {
    read_cascade(l, c, node, field, s);
  } else {
    for (const char* key : {"inner_limit", "inner_type"})
      if (node[key]) throw c.spec.error(node[key], field + "." + key, "applies to a cascade only");
    s.outer_type = default_type(rows(G, {l.track_index}));
  }
  if (node["type"]) s.outer_type = type_of(c.spec, node["type"], field + ".type");
  read_tuning_options(c, node, field, s);
  return s;
}

syn::PidControllerConfig stage(const DesignContext& c, const std::string& name,
                               const std::string& measurement, const std::string& output,
                               const syn::Pid& pid, double u_min, double u_max) {
  syn::PidLoop loop{.name = name,
                    .measurement = measurement,
                    .reference = measurement + "_ref",
                    .output = output,
                    .pid = pid,
                    .u_min = u_min,
                    .u_max = u_max,
                    .anti_windup = syn::AntiWindup::back_calculation,
                    .Tt = syn::tracking_time(pid, c.Ts)};
  return {.Ts = c.Ts, .loops = {loop}, .actuators = {output}};
}

// u = -K(y) on all the loop's states: the controller's y channels placed at their states.
lti::StateSpace feedback_on_states(const lti::StateSpace& k, const std::vector<int>& y_states,
                                   const lti::StateSpace& G) {
  lti::StateSpace fb = k;
  const int n = G.num_states();
  fb.B = Eigen::MatrixXd::Zero(k.num_states(), n);
  fb.D = Eigen::MatrixXd::Zero(1, n);
  for (size_t j = 0; j < y_states.size(); ++j) {
    fb.B.col(y_states[j]) += k.B.col(static_cast<Eigen::Index>(j) + 1);
    fb.D.col(y_states[j]) += k.D.col(static_cast<Eigen::Index>(j) + 1);
  }
  fb.C = -k.C;
  fb.D = -fb.D;
  fb.inputs = G.states;
  fb.outputs = G.inputs;
  return fb;
}

DesignedPart design_with(const DesignLoop& l, const DesignContext& c, const Settings& s);

DesignedPart design_pid(const DesignLoop& l, const DesignContext& c) {
  Settings s = read_settings(l, c);
  if (!s.default_peak) return design_with(l, c, s);
  for (double peak : kDefaultPeaks) {
    s.options.max_peak_sensitivity = peak;
    try {
      return design_with(l, c, s);
    } catch (const NumericalError&) {
      if (peak == kDefaultPeaks[std::size(kDefaultPeaks) - 1]) throw;
    }
  }
  throw NumericalError("unreachable");
}

DesignedPart design_with(const DesignLoop& l, const DesignContext& c, const Settings& s) {
  const lti::StateSpace& G = l.plant;
  const std::string field = l.field + ".pid";
  const YAML::Node node = l.node["pid"];
  const auto [lower, upper] = input_limits(l, c);
  const std::string& actuator = G.inputs[0];
  DesignedPart out;
  if (s.cascade) {
    syn::PidTuningOptions inner = s.options, outer = s.options;
    inner.structure = s.inner_type;
    outer.structure = s.outer_type;
    const syn::PidCascadeTuning t = c.spec.with_context(node, field, [&] {
      return syn::tune_pid_cascade(rows(G, {s.inner, l.track_index}), inner, outer, c.Ts / 2.0);
    });
    const std::string inner_state = G.states[static_cast<size_t>(s.inner)];
    synthesis::PidCascadeConfig cfg{
        stage(c, l.name + "_outer", l.track, inner_state + "_ref", t.outer.pid, -s.inner_limit,
              s.inner_limit),
        stage(c, l.name + "_inner", inner_state, actuator, t.inner.pid, lower[0], upper[0])};
    out.record = synthesis::to_json(cfg);
    out.make = [cfg, part = c.part] {
      return std::make_unique<verification::SampledPidCascade>(cfg, part);
    };
    out.feedback = feedback_on_states(syn::pid_cascade_state_space({t.outer.pid, t.inner.pid}),
                                      {l.track_index, s.inner}, G);
  } else {
    syn::PidTuningOptions o = s.options;
    o.structure = s.outer_type;
    const lti::StateSpace g = rows(G, {l.track_index});
    const syn::PidTuningResult r = c.spec.with_context(node, field, [&] {
      const double delay = c.Ts / 2.0;
      return syn::tune_pid(lti::series(syn::pade(delay, 2), g),
                           syn::process_model_from_state_space(g, delay), o);
    });
    const syn::PidControllerConfig cfg =
        stage(c, l.name, l.track, actuator, r.pid, lower[0], upper[0]);
    out.record = syn::to_json(cfg);
    out.make = [cfg, part = c.part] {
      return std::make_unique<verification::SampledPid>(cfg, part);
    };
    out.feedback = feedback_on_states(syn::pid_state_space(r.pid), {l.track_index}, G);
  }
  return out;
}

}  // namespace

DesignKind pid_kind() {
  return {"pid", "PID or PID cascade per loop, tuned by NLopt (IAE s.t. M_S, margins)", design_pid};
}
}  // namespace keelson::studies
