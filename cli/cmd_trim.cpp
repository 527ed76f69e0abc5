// keelson trim VEHICLE --speed U ... | keelson linearize VEHICLE --speed U [--subsystem NAME |
// --states S,.. --inputs I,..] [--outputs Y,..] [--out P.json]
#include <iomanip>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/format.hpp"
#include "keelson/linearize/linearization.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/lti_mat.hpp"

namespace keelson::cli {
namespace {

using namespace keelson::linearize;

struct TrimCliOptions {
  std::string vehicle, fixed, current, subsystem, states, inputs, outputs, out;
  std::string mat_version = "7.3";
  double speed = NAN, depth = NAN, depth_rate = 0.0, heading_deg = 0.0, turn_rate_deg = 0.0;
  double gamma_deg = NAN;
  bool json = false;
};

void add_trim_options(CLI::App& app, TrimCliOptions& o) {
  app.add_option("vehicle", o.vehicle, "built-in name or YAML path")->required();
  app.add_option("--speed", o.speed, "speed through the water U [m/s]")->required();
  app.add_option("--depth", o.depth, "depth z [m]");
  app.add_option("--depth-rate", o.depth_rate, "z_dot [m/s], positive descending");
  app.add_option("--flight-path-deg", o.gamma_deg, "flight-path angle [deg] (climb positive)");
  app.add_option("--heading-deg", o.heading_deg, "heading psi [deg]");
  app.add_option("--turn-rate-deg", o.turn_rate_deg, "steady turn rate [deg/s]");
  app.add_option("--fix", o.fixed, "inputs held at given values, e.g. delta_r=0");
  app.add_option("--current", o.current, "current velocity in NED [m/s]: N,E,D");
  add_json_flag(app, o.json);
}

OperatingPoint operating_point(const TrimCliOptions& o) {
  OperatingPoint op;
  op.speed = o.speed;
  if (std::isfinite(o.depth)) op.depth = o.depth;
  op.depth_rate = o.depth_rate;
  if (std::isfinite(o.gamma_deg)) op.flight_path_angle = o.gamma_deg * M_PI / 180;
  op.heading = o.heading_deg * M_PI / 180;
  op.turn_rate = o.turn_rate_deg * M_PI / 180;
  op.fixed_inputs = named_values(o.fixed, "--fix");
  op.environment.current_n = parse_vector3(o.current, "--current");
  return op;
}

nlohmann::json trim_json(const modeling::Model& model, const TrimResult& t,
                         std::ostringstream& human) {
  nlohmann::json state, input, conditions = nlohmann::json::array();
  human << "trim (" << t.method << "), residual norm " << format_double(t.residual_norm)
        << "\n  state:";
  for (int i = 0; i < model.num_states(); ++i) {
    state[model.state_names()[static_cast<size_t>(i)]] = t.x[i];
    human << " " << model.state_names()[static_cast<size_t>(i)] << "=" << std::setprecision(6)
          << t.x[i];
  }
  human << "\n  input:";
  for (int j = 0; j < model.num_inputs(); ++j) {
    input[model.input_names()[static_cast<size_t>(j)]] = t.u[j];
    human << " " << model.input_names()[static_cast<size_t>(j)] << "=" << std::setprecision(6)
          << t.u[j];
  }
  human << "\n";
  for (size_t k = 0; k < t.condition_names.size(); ++k)
    conditions.push_back({{"condition", t.condition_names[k]},
                          {"residual", t.residuals[static_cast<Eigen::Index>(k)]}});
  if (!t.active_limits.empty()) {
    human << "  active limits:";
    for (const auto& a : t.active_limits) human << " " << a << ";";
    human << "\n";
  }
  return {{"state", state},
          {"input", input},
          {"residual_norm", t.residual_norm},
          {"conditions", conditions},
          {"active_limits", t.active_limits},
          {"method", t.method}};
}

void run_trim(const TrimCliOptions& o) {
  const modeling::Model model = modeling::load_model(o.vehicle);
  const TrimResult t = trim(model, operating_point(o));
  std::ostringstream human;
  human << model.vehicle().name << " at " << o.speed << " m/s: ";
  nlohmann::json out = trim_json(model, t, human);
  out["vehicle"] = model.vehicle().name;
  print_result(out, human.str(), o.json);
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string item; std::getline(s, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

void run_linearize(const TrimCliOptions& o) {
  const modeling::Model model = modeling::load_model(o.vehicle);
  const TrimResult t = trim(model, operating_point(o));
  std::ostringstream human;
  human << model.vehicle().name << " at " << o.speed << " m/s: ";
  nlohmann::json out{{"vehicle", model.vehicle().name}, {"trim", trim_json(model, t, human)}};
  const lti::StateSpace full = keelson::linearize::linearize(model, t);
  lti::StateSpace sys = full;
  if (!o.subsystem.empty() || !o.states.empty()) {
    sys = o.subsystem.empty() ? subsystem(full, split(o.states), split(o.inputs))
                              : subsystem(full, o.subsystem);
    const Coupling c = neglected_coupling(full, sys);
    out["subsystem"] = o.subsystem.empty() ? o.states + "; " + o.inputs : o.subsystem;
    out["coupling"] = {
        {"relative_error", c.relative_error},
        {"peak_frequency", c.peak_frequency},
        {"band", {c.w_min, c.w_max}},
        {"definition", "max over w of sigma_max(G_full(jw) - G_sub(jw)) / sigma_max(G_sub(jw))"}};
    human << "subsystem " << out["subsystem"].get<std::string>() << ": neglected coupling "
          << std::setprecision(3) << 100 * c.relative_error << " % (peak at " << c.peak_frequency
          << " rad/s)\n";
  }
  sys = select_outputs(sys, split(o.outputs));
  const Eigen::VectorXcd ev = lti::poles(sys);
  nlohmann::json eig = nlohmann::json::array();
  human << "eigenvalues:";
  for (Eigen::Index i = 0; i < ev.size(); ++i) {
    eig.push_back({ev[i].real(), ev[i].imag()});
    human << " " << std::setprecision(5) << ev[i].real() << (ev[i].imag() >= 0 ? "+" : "")
          << ev[i].imag() << "j";
  }
  human << "\n";
  out["state_space"] = lti::to_json(sys);
  out["eigenvalues"] = eig;
  // --out: the bare state-space JSON, the plant file every design command reads.
  if (!o.out.empty()) lti::write_lti_file(o.out, sys, mat_version(o.mat_version));
  if (!o.json) human << lti::to_json(sys).dump(1) << "\n";
  print_result(out, human.str(), o.json);
}

const bool registered_trim = register_command(
    {"trim", "equilibrium state and inputs at an operating point", [](CLI::App& app) {
       auto o = std::make_shared<TrimCliOptions>();
       add_trim_options(app, *o);
       app.callback([o] { run_trim(*o); });
     }});

const bool registered_linearize = register_command(
    {"linearize", "exact linear model at the trim (state-space JSON)", [](CLI::App& app) {
       auto o = std::make_shared<TrimCliOptions>();
       add_trim_options(app, *o);
       auto* named = app.add_option("--subsystem", o->subsystem, "speed | steering | diving");
       auto* states = app.add_option("--states", o->states,
                                     "a subsystem of any states, e.g. v,r,psi (with --inputs)");
       auto* inputs = app.add_option("--inputs", o->inputs,
                                     "the subsystem's inputs, e.g. n1,n2 (with --states)");
       states->excludes(named)->needs(inputs);
       inputs->excludes(named)->needs(states);
       app.add_option("--outputs", o->outputs,
                      "outputs kept, of the (sub)system's states, e.g. z,theta (default: all)");
       app.add_option("--out", o->out,
                      "write the state-space JSON (the plant file) here; F.mat: a .mat file");
       add_mat_version_option(app, o->mat_version);
       app.callback([o] { run_linearize(*o); });
     }});

}  // namespace
}  // namespace keelson::cli
