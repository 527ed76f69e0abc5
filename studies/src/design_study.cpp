// The design study (keelson/studies/design_study.hpp): trim -> exact linearisation -> the
// decoupled depth, heading and speed loops (linearize/subsystem) -> every controller kind of the
// spec for every loop -> each design closed around the NONLINEAR model in every scenario (wave
// loads, current) -> the comparison table, margins, small steps against the linear model, exported
// code and the report. With no spec, `keelson design` runs kDefaultSpec below, which users copy
// from its output's spec.yaml.
//
// Spec keys (unknown keys are an error naming the key and line; docs/design-specs.md):
//   vehicle: remus100                  # built-in name or vehicle file (relative to the spec)
//   operating_point: {speed: 1.5, depth: 10}
//   sample_time: 0.05                  # controller Ts [s]; dt: 0.01 is the RK4 step
//   controllers: [lqr, mpc]            # designed and compared (default: lqr, mpc); planned kinds
//                                      # not built in are listed as missing
//   loops:                             # one per decoupled subsystem (linearize/subsystem)
//     - name: depth
//       subsystem: diving              # speed | steering | diving; or states: [..], inputs: [..]
//       track: z                       # the state whose reference the scenario gives
//       lqr: {Q: [..], R: [..], integral: 0.01}   # diagonals; integral: weight of int(e)
//       mpc: {horizon: 20, output_weight: 10, input_weight: 1, input_rate_weight: 0}
//   scenarios: [descent, poseidon]     # built-in names (keelson scenarios) or files
//   scenario_speed: scenario           # or operating_point: the trim's surge speed as reference
//   waves: {significant_height: 3, seed: 1, a: .., b: .., c: .., d: ..}   # omit: calm
//   current: [0.1, 0, 0]               # NED [m/s]; the trim is solved in it
//   wind: {speed: 10, from_deg: 45}    # [m/s] FROM a compass direction [deg]; trim and runs in it
//   export: {scalar: double, controllers: [lqr, pid]}   # omit: every exportable design, double;
//                                      # export: none writes no code
//
// The files (DesignStudyResult::files): spec.yaml, trim.json, linear/<loop>.json (SS JSON),
// controllers/<kind>-<loop>.json, runs/<kind>-<scenario>.csv (trajectory at the controller
// samples, with the references), runs/step-<kind>-<loop>.csv (small steps, nonlinear vs linear),
// code/<kind>-<loop>/ (the dependency-free C++ of keelson export, with its self-test),
// code/allocation.hpp (loops on virtual or force inputs: their commands to the actuators'),
// table.md and summary.json (the comparison), report.ipynb (design_report.hpp), timings.json (wall
// time by stage, controller step times: the only file that differs between two runs of one spec).
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "keelson/studies/design_study.hpp"

#include "design_kinds.hpp"
#include "design_report.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/input_file.hpp"
#include "keelson/common/path_name.hpp"
#include "keelson/export/export.hpp"
#include "keelson/linearize/linearization.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/modeling/guidance.hpp"
#include "keelson/modeling/simulation.hpp"
#include "keelson/studies/force_allocation.hpp"
#include "keelson/studies/operating_point.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/synthesis/robustness.hpp"
#include "keelson/verification/controllers.hpp"
#include "progress_meter.hpp"
#include "virtual_inputs.hpp"

namespace keelson::studies {
namespace {

namespace fs = std::filesystem;
using keelson::InputError;
using keelson::lti::StateSpace;
using keelson::studies::SpecFile;
using nlohmann::json;
namespace ver = keelson::verification;
namespace syn = keelson::synthesis;

// The built-in study. Weights by Bryson's rule (1 / max acceptable value^2): w, q 0.3, theta 0.3
// rad, z 1 m; v 0.3, r 0.3, psi 0.3 rad; fins 0.237 rad; u 0.3 m/s, n 500 rpm. PID, H-infinity
// and MPC choose their own settings (design_<kind>.cpp) except the heading H-infinity: its
// automatic bandwidth selection settles at w_BS = 0.02 rad/s on the integrating, yaw-unstable
// plant (27 deg of heading error in poseidon); w_BS = 1 rad/s with |K S| <= 4 keeps it within
// 5 deg at M_S 1.7 (measured).
// Wave loads: the G4 filter of the AUV-disturbance slides at h13 = 3 m with their heave channel
// a = 0.2, b = -0.5 N; their pitch channel (c = d = 2e3 N m) is 340 times REMUS 100's largest
// righting moment (W BG = 5.9 N m) and is not REMUS-scaled, so the default takes M = Z * 0.4 m (the
// heave load a quarter length from the centre: keelson's assumption, to be replaced by a RAO-based
// load).
constexpr const char* kDefaultSpec =
    R"yaml(# keelson design: REMUS 100 depth, heading and speed autopilots (built-in default)
vehicle: remus100
operating_point: {speed: 1.5, depth: 10}
sample_time: 0.05
dt: 0.01
controllers: [lqr, mpc, pid, hinf]   # nmpc: see examples/remus100-autopilots (minutes, not seconds)
loops:
  - name: depth
    subsystem: diving
    track: z
    lqr: {Q: [11, 11, 11, 1], R: [17.8], integral: 0.05}
    mpc: {horizon: 40, output_weight: 1, input_weight: 17.8, input_rate_weight: 10}
  - name: heading
    subsystem: steering
    track: psi
    lqr: {Q: [11, 11, 11], R: [17.8], integral: 0.5}
    hinf: {weights: {W_S: {M_S: 2, w_BS: 1, A_S: 1e-4}, W_U: {max_gain: 4}}, pole_shift: 1e-4}
    mpc: {horizon: 40, output_weight: 11, input_weight: 17.8, input_rate_weight: 10}
  - name: speed
    subsystem: speed
    track: u
    lqr: {Q: [11], R: [4e-6], integral: 5}
    mpc: {horizon: 20, output_weight: 11, input_weight: 4e-6, input_rate_weight: 1e-6}
scenarios: [descent, descent-obstacles, poseidon, mariana-trench]
waves: {significant_height: 3, seed: 1, a: 0.2, b: -0.5, c: 0.08, d: -0.2}
current: [0, 0, 0]
)yaml";

// Kinds the toolkit plans for design; those not registered (design_kinds.hpp) are reported
// under "Not in this run".
const std::vector<std::string> kPlannedKinds = {"lqr", "mpc", "pid", "hinf", "nmpc"};

using keelson::studies::DesignLoop;

struct Study {
  std::string vehicle = "remus100";
  keelson::linearize::OperatingPoint op;
  double Ts = 0.05, dt = 0.01;
  std::vector<std::string> controllers, missing;
  std::vector<DesignLoop> loops;
  std::vector<std::string> scenarios;  // as given: built-in names or files
  std::vector<std::string> labels;     // in file names and tables: the name, or the file's stem
  std::optional<keelson::modeling::waves::PiersonMoskowitzFilter> sea;
  std::uint64_t seed = 1;
  Eigen::Vector3d current = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();  // air velocity, NED [m/s]
  std::string export_scalar = "double";
  std::optional<std::vector<std::string>> export_kinds;  // empty optional: every kind
  std::vector<keelson::modeling::guidance::Scenario>
      scenario_defs;                               // loaded, in the order of `scenarios`
  bool speed_from_trim = false;                    // scenario_speed: operating_point
  keelson::studies::VirtualInputs virtual_inputs;  // virtual_inputs: (virtual_inputs.hpp)
  // Force virtual inputs and allocation: (force_allocation.hpp); their columns in
  // virtual_inputs are the allocation's linear map, filled in at the trim.
  std::optional<keelson::studies::ForceAllocationSpec> forces;
  std::optional<keelson::studies::ForceAllocation> allocation;
};

Eigen::VectorXd numbers(const SpecFile& s, const YAML::Node& node, const std::string& field,
                        int size) {
  if (!node.IsSequence() || static_cast<int>(node.size()) != size)
    throw s.error(node, field, "expected a list of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = s.number(node[i], field + "[" + std::to_string(i) + "]");
  return v;
}

// A name that becomes part of output file names ("runs/<kind>-<scenario>.csv") must be one safe
// path component (keelson/common/path_name.hpp): a loop named "../../victim" is refused here.
void check_file_name(const SpecFile& s, const YAML::Node& node, const std::string& field,
                     const std::string& name) {
  const std::string problem = keelson::path_component_problem(name);
  if (!problem.empty()) throw s.error(node, field, problem);
}

// Names that differ only in case write one file on a case-insensitive file system (macOS,
// Windows): refused like equal names, naming both entries.
struct NamedEntry {
  YAML::Node node;
  std::string field, name;
};
void check_unique_names(const SpecFile& s, const std::vector<NamedEntry>& entries,
                        const std::string& what) {
  std::map<std::string, size_t> seen;
  for (size_t i = 0; i < entries.size(); ++i) {
    std::string key = entries[i].name;
    for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const auto [it, inserted] = seen.emplace(key, i);
    if (inserted) continue;
    const NamedEntry& first = entries[it->second];
    throw s.error(entries[i].node, entries[i].field,
                  "'" + entries[i].name + "' is also the name of " + first.field + " ('" +
                      first.name + "', line " + std::to_string(first.node.Mark().line + 1) +
                      "): each " + what +
                      " writes files of its own, so the names must differ (ignoring case)");
  }
}

// A loop's `states:` or `inputs:`: names of the vehicle's (and the spec's virtual inputs), each
// once.
std::vector<std::string> loop_names(const SpecFile& s, const YAML::Node& node,
                                    const std::string& field, const char* key,
                                    const std::vector<std::string>& known,
                                    const std::string& what) {
  const std::string f = field + "." + key;
  const std::vector<std::string> names = s.names(node[key], f);
  for (size_t i = 0; i < names.size(); ++i) {
    if (std::find(known.begin(), known.end(), names[i]) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : " ") + k;
      throw s.error(node[key], f, "'" + names[i] + "' is not one of " + what + " (" + list + ")");
    }
    if (std::find(names.begin(), names.begin() + static_cast<long>(i), names[i]) !=
        names.begin() + static_cast<long>(i))
      throw s.error(node[key], f, "'" + names[i] + "' is listed twice");
  }
  return names;
}

// The loop's plant: a named subsystem (linearize/subsystem: speed, steering, diving, the
// decoupled REMUS-style loops) or any states and inputs of the vehicle (`states:`, `inputs:`),
// an input possibly virtual: then the plant's B and D are the linearisation's B T and D T.
StateSpace loop_plant(const SpecFile& s, const YAML::Node& node, const std::string& field,
                      const StateSpace& full, const keelson::modeling::Model& model,
                      const keelson::studies::VirtualInputs& virtual_inputs, DesignLoop& l) {
  std::string& description = l.subsystem;
  const bool custom = node["states"] || node["inputs"];
  if (custom == static_cast<bool>(node["subsystem"]))
    throw s.error(node, field,
                  "give either subsystem: (speed, steering or diving) or states: and inputs: "
                  "(any of the vehicle's)");
  if (!custom) {
    description = s.text(node["subsystem"], field + ".subsystem");
    StateSpace plant = s.with_context(node["subsystem"], field + ".subsystem", [&] {
      try {
        return keelson::linearize::subsystem(full, description);
      } catch (const InputError& e) {
        throw InputError(std::string(e.what()) +
                         "; the subsystems speed (u; n), steering (v r psi; "
                         "delta_r) and diving (w q theta z; delta_s) are REMUS-style: for this "
                         "vehicle give the loop states: and inputs: instead");
      }
    });
    l.allocation = keelson::studies::allocation_of(s, node["subsystem"], field + ".subsystem",
                                                   plant.inputs, virtual_inputs, model);
    return plant;
  }
  for (const char* key : {"states", "inputs"})
    if (!node[key]) throw s.error(node, field + "." + key, "missing (with states: or inputs:)");
  std::vector<std::string> known_inputs = full.inputs;
  for (const auto& v : virtual_inputs) known_inputs.push_back(v.name);
  const std::vector<std::string> states =
      loop_names(s, node, field, "states", full.states, "the vehicle's states");
  const std::vector<std::string> inputs = loop_names(
      s, node, field, "inputs", known_inputs,
      virtual_inputs.empty() ? "the vehicle's inputs" : "the vehicle's or the virtual inputs");
  auto joined = [](const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  };
  description = "(states " + joined(states) + "; inputs " + joined(inputs) + ")";
  l.allocation = keelson::studies::allocation_of(s, node["inputs"], field + ".inputs", inputs,
                                                 virtual_inputs, model);
  for (const std::string& u : inputs) l.virtual_inputs |= model.input_index(u) < 0;
  StateSpace plant = s.with_context(node["states"], field + ".states", [&] {
    return keelson::linearize::subsystem(full, states, full.inputs);
  });
  plant.B = (plant.B * l.allocation).eval();
  plant.D = (plant.D * l.allocation).eval();
  plant.inputs = inputs;
  return plant;
}

// A loop's own keys; each registered kind reads its settings under its name.
DesignLoop read_loop(const SpecFile& s, const YAML::Node& node, const std::string& field,
                     const StateSpace& full, const keelson::modeling::Model& model,
                     const keelson::studies::VirtualInputs& virtual_inputs) {
  std::set<std::string> keys = {"name", "subsystem", "states", "inputs", "track", "wave_filter"};
  for (const auto& k : kPlannedKinds) keys.insert(k);
  for (const auto& [k, kind] : keelson::studies::design_kinds()) keys.insert(k);
  s.check_keys(node, keys, field);
  for (const char* key : {"name", "track"})
    if (!node[key]) throw s.error(node, field + "." + key, "missing");
  DesignLoop l;
  l.node = node;
  l.field = field;
  l.name = s.text(node["name"], field + ".name");
  check_file_name(s, node["name"], field + ".name", l.name);
  l.track = s.text(node["track"], field + ".track");
  l.plant = loop_plant(s, node, field, full, model, virtual_inputs, l);
  const auto it = std::find(l.plant.states.begin(), l.plant.states.end(), l.track);
  if (it == l.plant.states.end())
    throw s.error(node["track"], field + ".track",
                  "'" + l.track + "' is not a state of subsystem " + l.subsystem);
  l.track_index = static_cast<int>(it - l.plant.states.begin());
  return l;
}

// `waves:` is the G4 design disturbance, a heave force and a pitch moment: refused for a vehicle
// that does not model both (a surface vessel in 3 or 4 DOF), where it would act on nothing. A
// surface vessel meets the sea of its scenarios (`waves:` in a scenario file) through its
// wave_loads section instead.
std::optional<keelson::modeling::waves::PiersonMoskowitzFilter> read_waves(
    const SpecFile& s, const YAML::Node& node, const keelson::modeling::Model& model,
    std::uint64_t& seed) {
  if (!node) return std::nullopt;
  const keelson::modeling::Vehicle& v = model.vehicle();
  if (!v.models(keelson::modeling::kHeave) || !v.models(keelson::modeling::kPitch))
    throw s.error(node, "waves",
                  "the G4 wave loads act in heave and pitch, which vehicle " + v.name +
                      " does not model: they would act on none of its degrees of freedom; give "
                      "the sea in the scenario (its waves:) to load surge, sway and yaw through "
                      "the vehicle's wave_loads section (docs/waves.md)");
  s.check_keys(node, {"significant_height", "gain", "a", "b", "c", "d", "seed"}, "waves");
  keelson::modeling::waves::PiersonMoskowitzFilter f;
  auto set = [&](const char* key, double& value) {
    if (node[key]) value = s.number(node[key], std::string("waves.") + key);
  };
  set("significant_height", f.significant_height);
  set("gain", f.gain);
  set("a", f.a);
  set("b", f.b);
  set("c", f.c);
  set("d", f.d);
  if (!(f.significant_height > 0.0))
    throw s.error(node["significant_height"], "waves.significant_height", "must be positive");
  if (node["seed"]) seed = static_cast<std::uint64_t>(s.integer(node["seed"], "waves.seed", 0));
  return f;
}

// `wind: {speed: 10, from_deg: 45}`: a steady wind of `speed` [m/s] blowing FROM the compass
// direction from_deg (Browning 1990's absolute wind direction, modeling::wind_from_direction),
// in the trim and in every run. Refused for a vehicle without windage (no `wind` section in its
// file): the wind would not act on it, and a study "in wind" would silently be in calm air.
Eigen::Vector3d read_wind(const SpecFile& s, const YAML::Node& node,
                          const keelson::modeling::Model& model) {
  if (!node) return Eigen::Vector3d::Zero();
  s.check_keys(node, {"speed", "from_deg"}, "wind");
  for (const char* key : {"speed", "from_deg"})
    if (!node[key]) throw s.error(node, std::string("wind.") + key, "missing");
  const double speed =
      s.number(node["speed"], "wind.speed", keelson::modeling::Range::non_negative());
  const double from = s.number(node["from_deg"], "wind.from_deg");
  if (!model.vehicle().wind)
    throw s.error(node, "wind",
                  model.vehicle().name +
                      " has no wind section (windage areas and coefficients, "
                      "docs/vehicle-format.md): the wind would not act on it");
  return keelson::modeling::wind_from_direction(speed, from * M_PI / 180.0);
}

void read_export(const SpecFile& s, const YAML::Node& node, Study& st) {
  if (!node) return;
  if (node.IsScalar() && node.Scalar() == "none") {
    st.export_kinds = std::vector<std::string>{};
    return;
  }
  s.check_keys(node, {"scalar", "controllers"}, "export");
  if (node["scalar"]) {
    st.export_scalar = s.text(node["scalar"], "export.scalar");
    if (st.export_scalar != "double" && st.export_scalar != "float")
      throw s.error(node["scalar"], "export.scalar", "must be float or double");
  }
  if (!node["controllers"]) return;
  st.export_kinds = s.names(node["controllers"], "export.controllers");
  for (const auto& k : *st.export_kinds)
    if (std::find(st.controllers.begin(), st.controllers.end(), k) == st.controllers.end())
      throw s.error(node["controllers"], "export.controllers",
                    "'" + k + "' is not designed in this run (controllers:)");
}

// The kinds to design (design_kinds.hpp); planned kinds not built in are listed as missing.
void read_controllers(const SpecFile& s, const YAML::Node& node, Study& st) {
  const auto& registered = keelson::studies::design_kinds();
  // Without `controllers:`, the two kinds that need no tuning of their own: LQR and MPC.
  const std::vector<std::string> kinds =
      node ? s.names(node, "controllers") : std::vector<std::string>{"lqr", "mpc"};
  std::string known;
  for (const auto& k : kPlannedKinds) known += (known.empty() ? "" : ", ") + k;
  for (const auto& k : kinds) {
    if (registered.count(k))
      st.controllers.push_back(k);
    else if (std::find(kPlannedKinds.begin(), kPlannedKinds.end(), k) != kPlannedKinds.end())
      st.missing.push_back(k + ": not available in keelson design yet");
    else
      throw s.error(node, "controllers",
                    "unknown controller kind '" + k + "' (known: " + known + ")");
  }
}

// The scenarios: names, labels (file names, tables), definitions, and their cost.
// A scenario's sea (its waves:) loads surge, sway and yaw through the vehicle's wave_loads
// section (modeling/wave_loads.hpp). A vehicle without one that models heave and pitch (a
// submerged vehicle) meets the sea only through the study's G4 waves: (read_waves); one with
// neither, a surface vessel without wave_loads, is refused: the sea would act on none of its
// degrees of freedom.
void check_scenario_sea(const SpecFile& s, const YAML::Node& root, size_t i,
                        const std::string& name, const keelson::modeling::Model& model,
                        const keelson::modeling::guidance::Scenario& sc) {
  const keelson::modeling::Vehicle& v = model.vehicle();
  if (!sc.sea || v.wave_loads ||
      (v.models(keelson::modeling::kHeave) && v.models(keelson::modeling::kPitch)))
    return;
  throw s.error(root["scenarios"][i], "scenarios[" + std::to_string(i) + "]",
                "scenario " + name + " has waves, but vehicle " + model.vehicle().name +
                    " has no wave_loads section (its wall-sided hull, docs/vehicle-format.md) "
                    "and does not model heave and pitch: the sea would act on none of its "
                    "degrees of freedom");
}

void read_scenarios(const SpecFile& s, const YAML::Node& root,
                    const keelson::modeling::Model& model, Study& st) {
  if (root["scenarios"]) st.scenarios = s.names(root["scenarios"], "scenarios");
  if (st.scenarios.empty()) throw s.error(root["scenarios"], "scenarios", "expected a list");
  std::vector<NamedEntry> labels;
  const double max_steps = keelson::studies::read_limits(s).steps;
  for (size_t i = 0; i < st.scenarios.size(); ++i) {
    const std::string& name = st.scenarios[i];
    const fs::path p(name);
    st.labels.push_back(p.has_extension() ? p.stem().string() : name);
    const std::string field = "scenarios[" + std::to_string(i) + "]";
    check_file_name(s, root["scenarios"][i], field, st.labels.back());
    labels.push_back({root["scenarios"][i], field, st.labels.back()});
  }
  check_unique_names(s, labels, "scenario");
  for (size_t i = 0; i < st.scenarios.size(); ++i) {
    const std::string& name = st.scenarios[i];
    // A scenario file is relative to the spec; otherwise a built-in name.
    st.scenario_defs.push_back(s.with_context(root["scenarios"], "scenarios", [&] {
      const fs::path file = s.resolve(name);
      return keelson::modeling::guidance::load_scenario(fs::exists(file) ? file.string() : name);
    }));
    // Depth bounds are checked against z: refused here, before any design work, on a vehicle
    // without heave.
    if (!st.scenario_defs.back().depth_bounds.empty() && model.state_index("z") < 0)
      throw s.error(root["scenarios"][i], "scenarios[" + std::to_string(i) + "]",
                    "scenario " + name + " has depth bounds, but vehicle " + model.vehicle().name +
                        " has no depth state z (it does not model heave)");
    check_scenario_sea(s, root, i, name, model, st.scenario_defs.back());
    // Every controller runs each scenario at dt and keeps each step's state: refused before any
    // design work if that is beyond the limit.
    keelson::studies::check_resource(s, root["dt"] ? root["dt"] : root, "dt",
                                     st.scenario_defs.back().duration / st.dt, max_steps, "steps",
                                     "integration steps for scenario " + name);
  }
}

// `vehicle_override` (the command line's --vehicle, relative to the working directory) replaces
// the spec's vehicle.
Study read_study(const SpecFile& s, const std::string& vehicle_override,
                 std::unique_ptr<keelson::modeling::Model>& model) {
  const YAML::Node& root = s.root();
  s.check_keys(root,
               {"vehicle", "operating_point", "sample_time", "dt", "controllers", "loops",
                "scenarios", "scenario_speed", "waves", "current", "wind", "export", "limits",
                "virtual_inputs", "allocation"},
               "");
  Study st;
  if (root["vehicle"]) {
    st.vehicle = s.text(root["vehicle"], "vehicle");
    const fs::path p = s.resolve(st.vehicle);
    if (fs::exists(p)) st.vehicle = p.string();
  }
  if (!vehicle_override.empty()) st.vehicle = vehicle_override;
  model = s.with_context(root["vehicle"], "vehicle", [&] {
    return std::make_unique<keelson::modeling::Model>(keelson::modeling::load_model(st.vehicle));
  });
  if (keelson::studies::has_force_inputs(root["virtual_inputs"]))
    st.forces = keelson::studies::read_force_allocation(s, root["virtual_inputs"],
                                                        root["allocation"], *model);
  else if (root["allocation"])
    throw s.error(root["allocation"], "allocation",
                  "an allocation maps force virtual inputs ({force: X}, ...) to the actuators, "
                  "and virtual_inputs: has none");
  else
    st.virtual_inputs = keelson::studies::read_virtual_inputs(s, root["virtual_inputs"], *model);
  const YAML::Node op = root["operating_point"];
  if (!op || !op["speed"]) throw s.error(op, "operating_point.speed", "missing");
  s.check_keys(op, {"speed", "depth"}, "operating_point");
  st.op.speed =
      s.number(op["speed"], "operating_point.speed", keelson::modeling::Range::positive());
  if (op["depth"]) st.op.depth = s.number(op["depth"], "operating_point.depth");
  if (root["sample_time"]) st.Ts = s.number(root["sample_time"], "sample_time");
  if (root["dt"]) st.dt = s.number(root["dt"], "dt");
  if (!(st.Ts > 0.0) || !(st.dt > 0.0))
    throw s.error(root["sample_time"], "sample_time", "sample_time and dt must be positive");
  if (st.dt > st.Ts)
    throw s.error(root["dt"], "dt",
                  "the integration step must not exceed sample_time (" +
                      keelson::format_double(st.Ts) + " s)");
  read_controllers(s, root["controllers"], st);
  if (!root["loops"] || !root["loops"].IsSequence() || root["loops"].size() == 0)
    throw s.error(root["loops"], "loops", "expected a list of loops");
  read_scenarios(s, root, *model, st);
  if (root["scenario_speed"]) {
    const std::string how = s.text(root["scenario_speed"], "scenario_speed");
    if (how != "scenario" && how != "operating_point")
      throw s.error(root["scenario_speed"], "scenario_speed",
                    "must be scenario (the scenario's own speed) or operating_point (the trim's)");
    st.speed_from_trim = how == "operating_point";
  }
  st.sea = read_waves(s, root["waves"], *model, st.seed);
  if (root["current"]) st.current = numbers(s, root["current"], "current", 3);
  st.wind = read_wind(s, root["wind"], *model);
  // The operating point is one object (linearize/trim.hpp): trimmed, linearised and verified in
  // the same current and wind.
  st.op.environment.current_n = st.current;
  st.op.environment.wind_n = st.wind;
  read_export(s, root["export"], st);
  return st;
}

// The files of DIR, published together by keelson::publish_output_folder (output_folder.hpp:
// DIR is replaced only when keelson's marker proves it wrote all of it).
struct Outputs {
  std::map<std::string, std::string> files;  // relative path -> content
  // Two outputs on one path would silently keep one: the names checked at reading make that
  // impossible, this keeps it so.
  void add(const std::string& path, const std::string& content) {
    if (!files.emplace(path, content).second)
      throw InputError("two outputs of this design would both be written to '" + path + "'");
  }
};

// The trajectory at the controller samples only (what the metrics are computed on).
keelson::modeling::Trajectory at_samples(const keelson::modeling::Trajectory& tr, double Ts,
                                         double dt) {
  const size_t hold = static_cast<size_t>(std::lround(Ts / dt));
  keelson::modeling::Trajectory out;
  out.state_names = tr.state_names;
  out.input_names = tr.input_names;
  for (size_t k = 0; k < tr.size(); k += hold) {
    out.t.push_back(tr.t[k]);
    out.x.push_back(tr.x[k]);
    out.u.push_back(tr.u[k]);
  }
  return out;
}

// Table cells: four significant digits (summary.json keeps every digit).
std::string cell(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  return s.str();
}

// Text in a Markdown table cell (keelson::markdown_cell).
std::string md(const std::string& text) {
  return keelson::markdown_cell(text);
}

// The controllers' step times (timings.json) as printed after the tables; not in table.md.
std::string timings_text(const json& step_times) {
  std::ostringstream text;
  text << "\nController step time (median / max [us], measured; timings.json):\n\n"
       << "| controller | scenario | median [us] | max [us] |\n|---|---|---|---|\n";
  for (const json& t : step_times)
    text << "| " << md(t["controller"].get<std::string>()) << " | "
         << md(t["scenario"].get<std::string>()) << " | "
         << cell(t["step_time_median"].get<double>() * 1e6) << " | "
         << cell(t["step_time_max"].get<double>() * 1e6) << " |\n";
  return text.str();
}

json tracking_json(const ver::TrackingMetrics& m) {
  return {{"signal", m.signal},
          {"iae", m.iae},
          {"max_abs_error", m.max_abs_error},
          {"overshoot", m.overshoot},
          {"settling_time", std::isfinite(m.settling_time) ? json(m.settling_time) : json()}};
}

// Depth below / above the scenario's obstacle bounds (AUV-disturbance slides, "descent avoiding
// obstacles").
std::pair<double, double> bound_violation(const keelson::modeling::guidance::Scenario& sc,
                                          const keelson::modeling::Trajectory& tr, int iz) {
  double time = 0.0, worst = 0.0;
  if (sc.depth_bounds.empty()) return {time, worst};  // e.g. a surface vessel, which has no z
  if (iz < 0)
    throw InputError("scenario " + sc.name +
                     " has depth bounds, but the vehicle has no depth state z (it does not model "
                     "heave)");
  for (size_t k = 0; k + 1 < tr.size(); ++k) {
    const double t = tr.t[k], z = tr.x[k][iz];
    double v = 0.0;
    for (const auto& b : sc.depth_bounds)
      if (t >= b.t_start && t <= b.t_end) v = std::max({v, z - b.max_depth, b.min_depth - z});
    if (v > 0.0) time += tr.t[k + 1] - t;
    worst = std::max(worst, v);
  }
  return {time, worst};
}

// keelson export of one design into code/<kind>-<loop>/ (header, self-test, report). A record
// the exporter does not take (e.g. a kind it has no generator for) is listed with the reason.
// The loop on virtual inputs that moves an actuator of `l`'s, a loop on the vehicle's own inputs
// (nullptr: none). Its absolute header would add the trim a second time to the allocation's sum.
const DesignLoop* sharing_virtual_loop(const DesignLoop& l, const Study& st) {
  if (l.virtual_inputs) return nullptr;
  const auto moved = [](const Eigen::MatrixXd& T) { return (T.array() != 0.0).rowwise().any(); };
  for (const DesignLoop& other : st.loops)
    if (other.virtual_inputs && (moved(l.allocation) && moved(other.allocation)).any())
      return &other;
  return nullptr;
}

json export_design(const std::string& kind, const DesignLoop& l, const json& record,
                   const Study& st, Outputs& out) {
  const std::string stem = kind + "-" + l.name;
  if (l.wave_filter)
    return {{"controller", kind},
            {"loop", l.name},
            {"not_exported",
             "the loop has a wave filter on its measurement, which the generated controller "
             "does not include: exported alone it would act on the unfiltered wave motion "
             "(docs/design-specs.md, \"Wave filter\")"}};
  if (const DesignLoop* other = sharing_virtual_loop(l, st))
    return {{"controller", kind},
            {"loop", l.name},
            {"not_exported",
             "the loop commands an actuator that loop '" + other->name +
                 "' moves through virtual inputs; its own absolute header would add the trim a "
                 "second time (name the input in a loop of virtual inputs to export both)"}};
  keelson::exporting::ExportOptions options;
  options.name_space = "keelson_" + kind + "_" + l.name;
  for (char& ch : options.name_space)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  options.scalar = st.export_scalar;
  options.discretisation.Ts = st.Ts;  // used only by continuous records
  // The study has no anti-windup option: a refusal points to the export of the record by hand.
  options.discretisation.anti_windup_option = "keelson export --anti-windup";
  try {
    const auto result =
        keelson::exporting::export_controller(record, "controllers/" + stem + ".json", options);
    json files = json::array();
    for (const auto& f : result.files) {
      out.add("code/" + stem + "/" + f.name, f.content);
      files.push_back("code/" + stem + "/" + f.name);
    }
    return {{"controller", kind}, {"loop", l.name}, {"files", files}};
  } catch (const InputError& e) {
    return {{"controller", kind}, {"loop", l.name}, {"not_exported", e.what()}};
  }
}

// The loop broken at the plant input of a SISO-input loop: L = K G with u = -K y (discrete
// controllers mapped back to continuous time by Tustin). Multi-input loops report the peak
// singular value of the input sensitivity only.
json loop_margins_json(const StateSpace& G, const StateSpace& feedback) {
  const StateSpace K = feedback.is_discrete()
                           ? keelson::lti::d2c(feedback, keelson::lti::Discretization::Tustin)
                           : feedback;
  const StateSpace L = keelson::lti::series(G, K);
  if (L.num_inputs() != 1) {
    const Eigen::VectorXcd p = syn::closed_loop_poles(G, K);
    return {{"closed_loop_stable", (p.real().array() < 0.0).all()}};
  }
  return keelson::studies::margins_json(syn::loop_margins(L));
}

constexpr const char* kMarginHeader =
    "| controller | loop | GM [dB] | PM [deg] | delay margin [s] | M_S | disk margin | "
    "stable |\n|---|---|---|---|---|---|---|---|\n";

// A loop that is stable only above some gain (an open-loop unstable plant, or an integrating
// one with a lag) has a lower gain margin: the factor, below 1, to which the loop gain may drop
// before the closed loop goes unstable (Skogestad & Postlethwaite, "Multivariable Feedback
// Control", 2nd ed., 2005, section 2.4.3). It is shown in dB, so it is negative.
constexpr const char* kLowerGainMarginNote =
    "\nA negative GM [dB] is a lower gain margin: the loop is stable only above a gain (an "
    "open-loop unstable or integrating plant), and the gain may fall by that many dB, not rise, "
    "before the closed loop goes unstable. The table shows the margin closest to instability; "
    "an upper margin, where the loop has one, is further away.\n";

std::string margins_cells(const json& m) {
  auto get = [&](const char* key) {
    return m.contains(key) && m[key].is_number() ? cell(m[key].get<double>()) : std::string("inf");
  };
  const std::string stable = m["closed_loop_stable"].get<bool>() ? "yes" : "NO";
  if (!m.contains("M_S")) return "| | | | | " + stable + " |";
  return get("gain_margin_db") + " | " + get("phase_margin_deg") + " | " + get("delay_margin") +
         " | " + get("M_S") + " | " + get("disk_margin") + " | " + stable + " |";
}

std::string steps_text(const json& steps) {
  std::string text =
      "\nSmall reference steps, all loops closed, no waves (runs/step-*.csv): the nonlinear "
      "model "
      "against the linear design model\n\n| controller | loop | step | max \\|linear - "
      "nonlinear\\| / step |\n|---|---|---|---|\n";
  for (const json& s : steps)
    text += "| " + md(s["controller"].get<std::string>()) + " | " +
            md(s["loop"].get<std::string>()) + " | " + cell(s["step"].get<double>()) + " " +
            md(s["signal"].get<std::string>()) + " | " +
            (s["linear_vs_nonlinear"].is_null() ? std::string("(not linear)")
                                                : cell(s["linear_vs_nonlinear"].get<double>())) +
            " |\n";
  return text;
}

std::string exports_text(const json& exports, const json& allocation) {
  if (exports.empty()) return "";
  std::string text = "\nGenerated code (keelson export; build and run each *_selftest.cpp):\n";
  for (const json& e : exports) {
    text += "- " + e["controller"].get<std::string>() + " " + e["loop"].get<std::string>() + ": ";
    if (e.contains("files"))
      text += e["files"][0].get<std::string>() + "\n";
    else
      text += "not exported (" + e["not_exported"].get<std::string>() + ")\n";
  }
  if (allocation.is_object())
    text +=
        "- allocation, the virtual commands of every kind to the actuators' absolute "
        "commands: " +
        (allocation.contains("file")
             ? allocation["file"].get<std::string>()
             : "not exported (" + allocation["not_exported"].get<std::string>() + ")") +
        "\n";
  return text;
}

using Designs =
    std::map<std::string,
             std::vector<std::pair<ver::ClosedLoopSetup, keelson::studies::DesignedPart>>>;

// A fresh instance of every loop's controller of one kind, closed at once.
ver::Decentralised instantiate(const Designs::mapped_type& loops,
                               const ver::ClosedLoopSetup& setup) {
  std::vector<ver::Decentralised::Part> parts;
  for (const auto& [loop, part] : loops)
    parts.push_back({part.make(), loop.measured, loop.tracked, loop.commanded});
  return ver::Decentralised(std::move(parts), setup);
}

// Reference steps for the step responses: small enough for the linear design model to hold
// (the nonlinear REMUS 100 follows its linearisation to 0.5 % for a 0.02 m depth step, 2.7 % at
// 0.2 m: the w|w|, q|q| drag has no linear part), large enough to read on a plot.
double step_size(const std::string& track) {
  if (track == "z") return 0.2;                 // [m]
  if (track == "psi") return 2.0 * M_PI / 180;  // [rad]
  if (track == "u") return 0.05;                // [m/s]
  return 0.01;
}
constexpr double kStepStart = 1.0, kStepLength = 60.0;  // [s]

// The linear closed loop from the tracked state's reference to the tracked state, with the
// reference entering as the error (u = -K (y - e r)): T = G (I + K G)^-1 K e.
StateSpace linear_step_loop(const DesignLoop& l, const StateSpace& feedback) {
  const StateSpace K = feedback.is_discrete()
                           ? keelson::lti::d2c(feedback, keelson::lti::Discretization::Tustin)
                           : feedback;
  const Eigen::MatrixXd e = Eigen::VectorXd::Unit(l.plant.num_states(), l.track_index);
  // A wave filter acts on the measurement, not on the reference: u = -K (h y - e r).
  const StateSpace K_y = l.wave_filter ? keelson::studies::with_wave_filter(K, *l.wave_filter) : K;
  StateSpace T = keelson::lti::series(keelson::lti::series(StateSpace::gain(e), K),
                                      keelson::lti::feedback(l.plant, K_y));
  T.C = T.C.row(l.track_index).eval();
  T.D = T.D.row(l.track_index).eval();
  T.outputs = {l.track};
  return T;
}

// One loop at a time stepped, every loop closed, no waves (the study's current), on the nonlinear
// model; beside it the linear design model's response where the design is linear. Writes
// runs/step-<kind>-<loop>.csv (t, nonlinear, linear: the tracked state's deviation from the trim)
// and returns, per design, the largest linear-vs-nonlinear difference relative to the step.
json step_responses(const Study& st, const Designs& designs, const ver::ClosedLoopSetup& whole,
                    Outputs& out) {
  json steps = json::array();
  for (const auto& [kind, loops] : designs) {
    for (size_t i = 0; i < loops.size(); ++i) {
      const DesignLoop& l = st.loops[i];
      const double size = step_size(l.track);
      ver::ClosedLoopSetup setup = whole;
      setup.x0 = whole.x_trim;
      setup.t_final = kStepStart + kStepLength;
      Eigen::VectorXd r0(setup.tracked.size());
      for (size_t j = 0; j < setup.tracked.size(); ++j)
        r0[static_cast<Eigen::Index>(j)] = whole.x_trim[whole.model->state_index(setup.tracked[j])];
      setup.reference = [r0, i, size](double t) {
        Eigen::VectorXd r = r0;
        if (t >= kStepStart) r[static_cast<Eigen::Index>(i)] += size;
        return r;
      };
      ver::Decentralised controller = instantiate(loops, setup);
      const auto tr = at_samples(ver::run_closed_loop(setup, controller).trajectory, st.Ts, st.dt);
      const std::vector<double> y = tr.column(l.track);
      const double y0 = r0[static_cast<Eigen::Index>(i)];
      std::ostringstream csv;
      csv << std::setprecision(17) << "t,nonlinear,linear\n";
      std::optional<keelson::lti::Response> linear;
      const auto& feedback = loops[i].second.feedback;
      if (feedback)
        linear = keelson::lti::step(linear_step_loop(l, *feedback), kStepLength,
                                    static_cast<int>(std::lround(kStepLength / st.Ts)) + 1);
      double worst = 0.0;
      for (size_t k = 0; k < tr.size(); ++k) {
        const double t = tr.t[k], nonlinear = y[k] - y0;
        csv << t << "," << nonlinear << ",";
        const long j = std::lround((t - kStepStart) / st.Ts);
        if (linear && t >= kStepStart - 1e-9 && j < static_cast<long>(linear->t.size())) {
          const double lin = size * linear->y[static_cast<size_t>(j)](0, 0);
          csv << lin;
          worst = std::max(worst, std::fabs(lin - nonlinear) / size);
        } else if (linear && t < kStepStart) {
          csv << 0.0;
        }
        csv << "\n";
      }
      out.add("runs/step-" + kind + "-" + l.name + ".csv", csv.str());
      json row = {{"controller", kind}, {"loop", l.name}, {"signal", l.track}, {"step", size}};
      row["linear_vs_nonlinear"] = linear ? json(worst) : json();
      steps.push_back(row);
    }
  }
  return steps;
}

// The notebook of design_report.hpp from this run's pieces (code: the exported headers).
std::string design_report(const Study& st, const std::string& title, const std::string& spec_text,
                          const keelson::linearize::TrimResult& trim,
                          const keelson::modeling::Model& model, const std::string& tables,
                          const json& exports, const Outputs& out,
                          const std::vector<std::string>& ran) {
  keelson::studies::DesignReport r;
  r.title = title;
  r.spec_text = spec_text;
  std::ostringstream t;
  t << "Found by " << trim.method << ", residual norm " << cell(trim.residual_norm)
    << ".\n\n| state | trim | | input | trim |\n|---|---|---|---|---|\n";
  const size_t rows = static_cast<size_t>(std::max(model.num_states(), model.num_inputs()));
  for (size_t k = 0; k < rows; ++k) {
    const int i = static_cast<int>(k);
    t << "| "
      << (i < model.num_states() ? md(model.state_names()[k]) + " | " + cell(trim.x[i]) : " | ")
      << " | | "
      << (i < model.num_inputs() ? md(model.input_names()[k]) + " | " + cell(trim.u[i]) : " | ")
      << " |\n";
  }
  r.trim_markdown = t.str();
  for (const DesignLoop& l : st.loops) r.loops.emplace_back(l.name, l.track);
  r.kinds = ran;
  r.scenarios = st.labels;
  r.tables_markdown = tables;
  for (const json& e : exports)
    if (e.contains("files")) {
      const std::string header = e["files"][0];
      r.code.emplace_back(header, out.files.at(header));
    }
  return keelson::studies::design_notebook(r);
}

// The loops are closed together: an input commanded by two of them is refused, naming both, and
// so is a virtual input whose column is a combination of those before it (loops that share
// actuators superpose, so their columns together must be independent for each loop's command to
// be its own).
void check_distinct_inputs(const SpecFile& spec, const std::vector<DesignLoop>& loops) {
  std::map<std::string, const DesignLoop*> owner;
  std::vector<std::pair<const DesignLoop*, std::string>> columns;
  Eigen::MatrixXd T(loops.empty() ? 0 : loops.front().allocation.rows(), 0);
  for (const DesignLoop& l : loops) {
    const YAML::Node node = l.node["inputs"] ? l.node["inputs"] : l.node["subsystem"];
    const std::string field = l.field + (l.node["inputs"] ? ".inputs" : ".subsystem");
    for (const std::string& u : l.plant.inputs) {
      const auto [it, fresh] = owner.emplace(u, &l);
      if (fresh) continue;
      throw spec.error(node, field,
                       "'" + u + "' is also commanded by " + it->second->field + " ('" +
                           it->second->name +
                           "'): the loops are closed together, so each "
                           "actuator belongs to one loop");
    }
    for (const std::string& u : l.plant.inputs) columns.emplace_back(&l, u);
    T.conservativeResize(Eigen::NoChange, T.cols() + l.allocation.cols());
    T.rightCols(l.allocation.cols()) = l.allocation;
    const int j = keelson::studies::first_dependent_column(T);
    if (j < 0) continue;
    std::string before;
    for (int k = 0; k < j; ++k) before += (before.empty() ? "" : ", ") + columns[k].second;
    throw spec.error(node, field,
                     "'" + columns[static_cast<size_t>(j)].second +
                         "' moves the actuators as a combination of " + before +
                         " (the loops' inputs superpose, u = u_trim + sum T v): give the loops "
                         "linearly independent virtual inputs");
  }
}

// A filtered state belongs to its loop alone: the closed loop filters a measured state for every
// loop that measures it, while another loop's margins and step model would assume it unfiltered.
void check_filtered_states(const SpecFile& spec, const std::vector<DesignLoop>& loops) {
  for (const DesignLoop& l : loops) {
    if (!l.wave_filter) continue;
    for (const DesignLoop& other : loops) {
      if (&other == &l) continue;
      for (const std::string& s : l.wave_filter->states)
        if (std::find(other.plant.states.begin(), other.plant.states.end(), s) !=
            other.plant.states.end())
          throw spec.error(l.node["wave_filter"], l.field + ".wave_filter.states",
                           "'" + s + "' is also a state of loop '" + other.name +
                               "', which would see it filtered too: filter a state that only "
                               "this loop measures");
    }
  }
}

// With force virtual inputs every actuator belongs to the allocation: a loop names forces only.
void check_force_loops(const SpecFile& spec, const Study& st) {
  if (!st.forces) return;
  for (const DesignLoop& l : st.loops)
    for (const std::string& u : l.plant.inputs)
      if (std::find(st.forces->names.begin(), st.forces->names.end(), u) == st.forces->names.end())
        throw spec.error(l.node["inputs"] ? l.node["inputs"] : l.node["subsystem"],
                         l.field + (l.node["inputs"] ? ".inputs" : ".subsystem"),
                         "'" + u +
                             "' is not a force virtual input: with allocation: the loops drive "
                             "the forces and the allocation moves every actuator");
}

// The operating point's environment: the steps and the scenarios run in the current and wind
// the trim was solved in (a scenario adds its waves). Empty: calm water.
keelson::modeling::EnvironmentLaw operating_environment(const Study& st) {
  if (st.current.squaredNorm() == 0.0 && st.wind.squaredNorm() == 0.0) return {};
  return [e = st.op.environment](double, const Eigen::VectorXd&) { return e; };
}

// The closed-loop setup of every loop at once, about the trim.
ver::ClosedLoopSetup whole_loop(const Study& st, const keelson::modeling::Model& model,
                                const keelson::linearize::TrimResult& trim) {
  ver::ClosedLoopSetup whole;
  whole.model = &model;
  whole.x_trim = trim.x;
  whole.u_trim = trim.u;
  whole.dt = st.dt;
  whole.environment = operating_environment(st);
  bool virtual_inputs = false;
  Eigen::MatrixXd T(model.num_inputs(), 0);
  for (const DesignLoop& l : st.loops) {
    whole.measured.insert(whole.measured.end(), l.plant.states.begin(), l.plant.states.end());
    whole.tracked.push_back(l.track);
    whole.commanded.insert(whole.commanded.end(), l.plant.inputs.begin(), l.plant.inputs.end());
    T.conservativeResize(Eigen::NoChange, T.cols() + l.allocation.cols());
    T.rightCols(l.allocation.cols()) = l.allocation;
    virtual_inputs |= l.virtual_inputs;
    if (l.wave_filter) keelson::studies::add_measurement_filters(*l.wave_filter, st.Ts, whole);
  }
  if (virtual_inputs) whole.allocation = T;  // else the commanded inputs themselves
  if (st.allocation) {
    // Each command is a force deviation; the loops' demands add up per force (tau* + sum).
    std::vector<Eigen::Index> force_of;
    for (const std::string& c : whole.commanded)
      force_of.push_back(std::find(st.forces->names.begin(), st.forces->names.end(), c) -
                         st.forces->names.begin());
    const auto nf = static_cast<Eigen::Index>(st.forces->names.size());
    whole.allocator = [fa = *st.allocation, force_of, nf](const Eigen::VectorXd& v,
                                                          const Eigen::VectorXd& u_prev,
                                                          bool& attained) mutable {
      Eigen::VectorXd dtau = Eigen::VectorXd::Zero(nf);
      for (size_t c = 0; c < force_of.size(); ++c)
        dtau[force_of[c]] += v[static_cast<Eigen::Index>(c)];
      return fa.allocate(dtau, u_prev, attained);
    };
  }
  return whole;
}

json trim_json(const keelson::linearize::TrimResult& trim, const keelson::modeling::Model& model) {
  json t = {{"method", trim.method}, {"residual_norm", trim.residual_norm}};
  for (int k = 0; k < model.num_states(); ++k) t["state"][model.state_names()[k]] = trim.x[k];
  for (int k = 0; k < model.num_inputs(); ++k) t["input"][model.input_names()[k]] = trim.u[k];
  return t;
}

// A scenario's speed is a reference for the surge state: far from the trim's, the loops are
// verified away from the point they were designed at. Refused beyond this fraction of the
// design speed, unless the spec asks for the operating point's speed (scenario_speed).
constexpr double kScenarioSpeedMargin = 0.05;

void check_scenario_speeds(const SpecFile& spec, const Study& st,
                           const ver::ClosedLoopSetup& whole) {
  if (st.speed_from_trim) return;
  if (std::find(whole.tracked.begin(), whole.tracked.end(), "u") == whole.tracked.end()) return;
  const double u_trim = whole.x_trim[whole.model->state_index("u")];
  for (size_t i = 0; i < st.scenario_defs.size(); ++i) {
    const double speed = st.scenario_defs[i].speed;
    if (std::fabs(speed - u_trim) <= kScenarioSpeedMargin * std::fabs(u_trim)) continue;
    throw spec.error(
        spec.root()["scenarios"][i], "scenarios[" + std::to_string(i) + "]",
        "scenario " + st.labels[i] + " commands u = " + keelson::format_double(speed) +
            " m/s, but the loops are designed at the trim's u = " + keelson::format_double(u_trim) +
            " m/s (more than " + keelson::format_double(100 * kScenarioSpeedMargin) +
            " % away); set scenario_speed: operating_point to command the trim's "
            "speed, or trim at the scenario's speed");
  }
}

// One scenario's closed-loop setup: initial depth and heading and the references from the
// scenario, the environment of the study.
ver::ClosedLoopSetup scenario_setup(const Study& st, const ver::ClosedLoopSetup& whole,
                                    const keelson::modeling::guidance::Scenario& sc) {
  ver::ClosedLoopSetup setup = whole;
  setup.t_final = sc.duration;
  setup.x0 = whole.x_trim;
  const keelson::modeling::Model& model = *whole.model;
  const int iz = model.state_index("z"), ipsi = model.state_index("psi"),
            iu = model.state_index("u");
  if (iz >= 0) setup.x0[iz] = sc.depth.value(0.0);
  if (ipsi >= 0) setup.x0[ipsi] = sc.heading.value(0.0);
  const double speed = st.speed_from_trim && iu >= 0 ? whole.x_trim[iu] : sc.speed;
  setup.reference = [&sc, speed, tracked = setup.tracked](double t) {
    Eigen::VectorXd r(tracked.size());
    for (size_t i = 0; i < tracked.size(); ++i) {
      const std::string& s = tracked[i];
      r[static_cast<Eigen::Index>(i)] = s == "z"     ? sc.depth.value(t)
                                        : s == "psi" ? sc.heading.value(t)
                                        : s == "u"   ? speed
                                                     : 0.0;
    }
    return r;
  };
  if (st.sea) {
    const keelson::modeling::EnvironmentLaw waves =
        ver::wave_load_environment(*st.sea, st.dt, sc.duration, st.seed, st.current);
    setup.environment = [waves, w = st.wind](double t, const Eigen::VectorXd& x) {
      keelson::modeling::Environment e = waves(t, x);
      e.wind_n = w;
      return e;
    };
  }
  // The scenario's sea on a surface vessel: first-order and slowly varying drift loads in surge,
  // sway and yaw, met at the vessel's position and heading (check_scenario_sea refused a vehicle
  // on which neither wave model acts).
  if (sc.sea && model.vehicle().wave_loads)
    setup.environment = keelson::modeling::with_sea_wave_loads(
        model, setup.environment,
        keelson::modeling::waves::LongCrestedSea(sc.sea->spectrum_model(), sc.sea->options));
  return setup;
}

// The references of `setup` at the times `t`, as columns "ref_<state>" of a run's CSV.
std::vector<keelson::modeling::Trajectory::Column> reference_columns(
    const ver::ClosedLoopSetup& setup, const std::vector<double>& t) {
  std::vector<keelson::modeling::Trajectory::Column> refs;
  for (size_t j = 0; j < setup.tracked.size(); ++j) {
    refs.push_back({"ref_" + setup.tracked[j], {}});
    for (double time : t)
      refs.back().values.push_back(setup.reference(time)[static_cast<Eigen::Index>(j)]);
  }
  return refs;
}

// The comparison table's header: per loop IAE and max |e|, per input the saturation time.
std::string runs_header(const Study& st, const ver::ClosedLoopSetup& whole) {
  std::ostringstream table;
  table << "| controller | scenario |";
  for (const DesignLoop& l : st.loops)
    table << " IAE " << md(l.track) << " | max \\|e\\| " << md(l.track) << " |";
  const std::vector<std::string> driven = ver::driven_inputs(whole);
  for (const auto& u : driven) table << " sat " << md(u) << " [s] |";
  table << " bound violation [s] |";
  if (whole.allocator) table << " unattainable [samples] |";
  table << "\n|---|---|";
  for (size_t i = 0; i < 2 * st.loops.size() + driven.size() + 1 + (whole.allocator ? 1 : 0); ++i)
    table << "---|";
  table << "\n";
  return table.str();
}

std::string run_row(const ScenarioRun& r) {
  std::ostringstream row;
  row << "| " << md(r.kind) << " | " << md(r.scenario) << " |";
  if (!r.divergence.empty()) {  // no figure of a run that blew up
    const size_t cells =
        2 * r.tracking.size() + r.inputs.size() + 1 + (r.unattainable_samples >= 0 ? 1 : 0);
    row << " **DIVERGED** (" << md(r.divergence) << ") |";
    for (size_t i = 1; i < cells; ++i) row << " - |";
    return row.str() + "\n";
  }
  for (const auto& m : r.tracking)
    row << " " << cell(m.iae) << " | " << cell(m.max_abs_error) << " |";
  for (const auto& m : r.inputs) row << " " << cell(m.saturation_time) << " |";
  row << " " << cell(r.bound_violation_time) << " |";
  if (r.unattainable_samples >= 0) row << " " << r.unattainable_samples << " |";
  return row.str() + "\n";
}

json run_json(const ScenarioRun& r) {
  if (!r.divergence.empty())
    return {{"controller", r.kind}, {"scenario", r.scenario}, {"diverged", r.divergence}};
  json row = {{"controller", r.kind},
              {"scenario", r.scenario},
              {"diverged", nullptr},
              {"tracking", json::array()},
              {"inputs", json::array()},
              {"bound_violation_time", r.bound_violation_time},
              {"bound_violation_max", r.bound_violation_max}};
  if (r.unattainable_samples >= 0) row["unattainable_samples"] = r.unattainable_samples;
  for (const auto& m : r.tracking) row["tracking"].push_back(tracking_json(m));
  for (const auto& m : r.inputs)
    row["inputs"].push_back({{"input", m.input},
                             {"rms", m.rms},
                             {"max_abs", m.max_abs},
                             {"saturation_time", m.saturation_time}});
  return row;
}

std::string failures_text(const std::vector<DesignFailure>& failures) {
  if (failures.empty()) return "";
  std::string text =
      "\nNot designed (these kinds are left out of the runs, which need every loop):\n";
  for (const DesignFailure& f : failures)
    text += "- " + f.kind + " " + f.loop + ": " + md(f.cause) + "\n";
  return text;
}

// One kind closed around the model of `setup` in scenario `si`: its row and the raw run.
std::pair<ScenarioRun, ver::ClosedLoopRun> close_kind(const Study& st, const Designs& designs,
                                                      const ver::ClosedLoopSetup& setup, size_t si,
                                                      const std::string& kind) {
  ver::Decentralised controller = instantiate(designs.at(kind), setup);
  ver::ClosedLoopRun run = ver::run_closed_loop(setup, controller);
  ScenarioRun r{kind,
                st.labels[si],
                run.tracking,
                run.inputs,
                0.0,
                0.0,
                at_samples(run.trajectory, st.Ts, st.dt),
                {}};
  std::tie(r.bound_violation_time, r.bound_violation_max) =
      bound_violation(st.scenario_defs[si], run.trajectory, setup.model->state_index("z"));
  if (setup.allocator) r.unattainable_samples = run.unattainable_samples;
  if (run.divergence.diverged)
    r.divergence = run.diverged_signal + " beyond " + cell(run.divergence.bound) +
                   " from its reference at t = " + cell(run.divergence.time) +
                   " s (|error| = " + cell(run.divergence.error) + ")";
  return {std::move(r), std::move(run)};
}

// One run of a study: the state shared by its stages.
class Runner {
 public:
  Runner(const SpecFile& spec, const std::string& spec_text, Study st,
         const keelson::modeling::Model& model, const Progress& progress)
      : spec_(spec),
        spec_text_(spec_text),
        st_(std::move(st)),
        model_(model),
        meter_(progress, units_of_work(spec, st_)) {}

  // The trim, the loops and the designs, without runs, steps or report (for StudyDesigns).
  void design_only(Study& st, Designs& designs, ver::ClosedLoopSetup& whole,
                   std::vector<std::string>& kinds) {
    meter_.set_total(units_of_work(spec_, st_, false));
    stage("trim at " + keelson::format_double(st_.op.speed) + " m/s");
    trim_and_cut();
    design();
    kinds = ran();
    st = std::move(st_);
    designs = std::move(designs_);
    whole = std::move(whole_);
  }

  DesignStudyResult run() {
    stage("trim at " + keelson::format_double(st_.op.speed) + " m/s");
    trim_and_cut();
    design();
    meter_.set_total(units_of_work(spec_, st_, true, ran().size()));
    stage("step responses");
    const json steps = step_responses(st_, designs_, whole_, out_);
    lap("step responses");
    ++done_;
    run_scenarios();
    return assemble(steps);
  }

 private:
  // The study's units of work, for the fraction of its progress reports: the trim, each kind's
  // design of each loop, the step responses, each kind's run in each scenario.
  // design_only() does the first two.
  // After the designs the runs are counted for the kinds that designed every loop (`ran`).
  static double units_of_work(const SpecFile& spec, const Study& st, bool runs = true,
                              std::optional<size_t> ran = std::nullopt) {
    const auto kinds = static_cast<double>(st.controllers.size());
    const auto loops = static_cast<double>(spec.root()["loops"].size());
    const auto run_kinds = static_cast<double>(ran.value_or(st.controllers.size()));
    return runs ? 2.0 + kinds * loops + run_kinds * static_cast<double>(st.scenarios.size())
                : 1.0 + kinds * loops;
  }
  void stage(const std::string& what) { meter_.stage(what, done_); }
  // Wall time by stage: measured, so it differs run to run and goes to timings.json only; every
  // other output is byte-identical for the same spec (tests/cli/design_determinism_test.cpp).
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    stage_seconds_[stage] =
        stage_seconds_.value(stage, 0.0) + std::chrono::duration<double>(now - t_lap_).count();
    t_lap_ = now;
  }

  void trim_and_cut() {
    r_.vehicle = model_.vehicle().name;
    r_.trim = keelson::linearize::trim(model_, st_.op);
    const StateSpace full = keelson::linearize::linearize(model_, r_.trim);
    if (st_.forces) {
      st_.allocation.emplace(spec_, *st_.forces, model_, r_.trim, st_.Ts);
      for (size_t f = 0; f < st_.forces->names.size(); ++f)
        st_.virtual_inputs.push_back(
            {st_.forces->names[f], st_.allocation->linear_map().col(static_cast<Eigen::Index>(f))});
    }
    const YAML::Node loops = spec_.root()["loops"];
    std::vector<NamedEntry> loop_names;
    for (size_t i = 0; i < loops.size(); ++i) {
      const std::string field = "loops[" + std::to_string(i) + "]";
      st_.loops.push_back(read_loop(spec_, loops[i], field, full, model_, st_.virtual_inputs));
      DesignLoop& added = st_.loops.back();
      added.wave_filter =
          keelson::studies::read_wave_filter(spec_, loops[i], field, added.plant.states,
                                             added.track, st_.Ts, st_.scenario_defs, st_.op.speed);
      loop_names.push_back({loops[i]["name"], field + ".name", st_.loops.back().name});
      const DesignLoop& l = st_.loops.back();
      r_.loops.push_back({l.name, l.track, l.plant, l.allocation});
    }
    check_unique_names(spec_, loop_names, "loop");
    check_filtered_states(spec_, st_.loops);
    check_force_loops(spec_, st_);
    check_distinct_inputs(spec_, st_.loops);
    for (const DesignLoop& l : st_.loops)
      if (l.virtual_inputs && std::find(st_.controllers.begin(), st_.controllers.end(), "nmpc") !=
                                  st_.controllers.end())
        throw spec_.error(l.node["inputs"], l.field + ".inputs",
                          "the nmpc kind commands the vehicle's own inputs, and this loop drives "
                          "virtual inputs: leave nmpc out of controllers:, or give the loop the "
                          "vehicle's inputs");
    whole_ = whole_loop(st_, model_, r_.trim);
    for (const auto& s : whole_.tracked)
      if (s != "z" && s != "psi" && s != "u")
        throw InputError(spec_.path() + ": a scenario gives references for z, psi and u; loop " +
                         "tracks '" + s + "'");
    check_scenario_speeds(spec_, st_, whole_);
    lap("trim and linearise");
    ++done_;
    out_.add("spec.yaml", spec_text_);
    out_.add("trim.json", trim_json(r_.trim, model_).dump(2) + "\n");
    for (const DesignLoop& l : st_.loops)
      out_.add("linear/" + l.name + ".json", keelson::lti::to_json(l.plant).dump(2) + "\n");
  }

  // Each kind designed once per loop (the design does not depend on the scenario). A kind that
  // fails in a loop is recorded and dropped from the runs; its other loops are still written.
  void design() {
    for (const std::string& kind : st_.controllers) {
      stage("design " + kind);
      bool complete = true;
      for (const DesignLoop& l : st_.loops) {
        complete &= design_loop(kind, l);
        ++done_;
      }
      if (!complete) designs_.erase(kind);
    }
    export_allocation();
  }

  // code/allocation.hpp: the virtual commands of every loop on virtual inputs to the absolute
  // actuator commands (keelson::exporting::export_allocation). The same for every kind (T, the
  // trim and the limits do not depend on the design): from the first kind whose loops on
  // virtual inputs all exported.
  void export_allocation() {
    bool virtual_loops = false;
    for (const std::string& kind : ran()) {
      std::vector<std::pair<json, std::string>> files;
      bool exported = true;
      for (size_t i = 0; i < st_.loops.size(); ++i) {
        if (!st_.loops[i].virtual_inputs) continue;
        exported &= std::any_of(exports_.begin(), exports_.end(), [&](const json& e) {
          return e["controller"] == kind && e["loop"] == st_.loops[i].name && e.contains("files");
        });
        files.emplace_back(designs_.at(kind)[i].second.record, "loop " + st_.loops[i].name);
      }
      virtual_loops |= !files.empty();
      if (files.empty() || !exported) continue;
      keelson::exporting::ExportOptions options;
      options.name_space = "keelson_allocation";
      options.scalar = st_.export_scalar;
      try {
        const auto header = keelson::exporting::export_allocation(files, options);
        out_.add("code/allocation.hpp", header.content);
        allocation_ = {{"file", "code/allocation.hpp"}, {"from", kind}};
      } catch (const InputError& e) {
        allocation_ = {{"not_exported", e.what()}};
      }
      return;
    }
    if (virtual_loops)  // listed, not silently absent
      allocation_ = {{"not_exported",
                      "no controller kind exported every loop on virtual inputs "
                      "(see the loops' entries)"}};
  }

  bool design_loop(const std::string& kind, const DesignLoop& l) {
    DesignContext context{spec_, model_, r_.trim, st_.Ts, whole_};
    context.part.measured = l.plant.states;
    context.part.tracked = {l.track};
    context.part.commanded = l.plant.inputs;
    DesignedPart part;
    try {
      part = design_kinds().at(kind).design(l, context);
    } catch (const keelson::NumericalError& e) {
      r_.failures.push_back({kind, l.name, e.what()});
      lap("design " + kind);
      return false;
    }
    const std::string file = "controllers/" + kind + "-" + l.name + ".json";
    // In the vehicle's signals: the trim goes with the controller (docs/export.md, "Signals").
    // A loop on virtual inputs returns v; the allocation header (code/allocation.hpp) adds the
    // trim once for all loops. A loop on forces returns its force deviations, and its file
    // carries the whole allocation (the QP's data, the thrust laws) for that header.
    if (exportable(part.record)) {
      const VehicleTrim vt = vehicle_trim(model_, r_.trim);
      part.record["operating_point"] =
          !l.virtual_inputs ? operating_point_json(vt, part.record, file)
          : st_.forces      ? force_operating_point_json(vt, part.record, file,
                                                         st_.allocation->operating_point_allocation())
                            : operating_point_json(vt, part.record, file, l.allocation);
    }
    out_.add(file, part.record.dump(2) + "\n");
    lap("design " + kind);
    if (!st_.export_kinds || std::find(st_.export_kinds->begin(), st_.export_kinds->end(), kind) !=
                                 st_.export_kinds->end())
      exports_.push_back(export_design(kind, l, part.record, st_, out_));
    lap("export");
    LoopDesign d{kind, l.name, part.record, part.feedback, std::nullopt};
    if (part.feedback) {
      json m = loop_margins_json(l.plant, l.wave_filter ? keelson::studies::with_wave_filter(
                                                              *part.feedback, *l.wave_filter)
                                                        : *part.feedback);
      if (l.wave_filter)
        m["wave_filter"] = keelson::studies::wave_filter_json(
            *l.wave_filter, loop_margins_json(l.plant, *part.feedback));
      margin_table_ << "| " << md(kind) << " | " << md(l.name) << " | " << margins_cells(m) << "\n";
      d.margins = m;
      m["controller"] = kind;
      m["loop"] = l.name;
      margins_.push_back(m);
    }
    lap("margins");
    r_.designs.push_back(std::move(d));
    designs_[kind].emplace_back(std::move(context.part), std::move(part));
    return true;
  }

  void run_scenarios() {
    for (size_t si = 0; si < st_.scenarios.size(); ++si) {
      const ver::ClosedLoopSetup setup = scenario_setup(st_, whole_, st_.scenario_defs[si]);
      for (const std::string& kind : st_.controllers) {
        if (!designs_.count(kind)) continue;
        stage(kind + " in " + st_.labels[si]);
        auto [r, run] = close_kind(st_, designs_, setup, si, kind);
        lap("scenarios " + kind);
        ++done_;
        out_.add("runs/" + kind + "-" + st_.labels[si] + ".csv",
                 r.trajectory.to_csv(reference_columns(setup, r.trajectory.t)));
        step_times_.push_back({{"controller", kind},
                               {"scenario", st_.labels[si]},
                               {"step_time_median", run.median_step_time},
                               {"step_time_max", run.max_step_time}});
        r_.runs.push_back(std::move(r));
      }
    }
  }

  std::string tables(const json& steps) const {
    std::string table = runs_header(st_, whole_);
    for (const ScenarioRun& r : r_.runs) table += run_row(r);
    std::string missing_text;
    for (const auto& m : st_.missing) missing_text += "- " + m + "\n";
    bool lower_gain_margin = false;
    for (const json& m : margins_)
      lower_gain_margin |= m.contains("gain_margin_db") && m["gain_margin_db"].is_number() &&
                           m["gain_margin_db"].get<double>() < 0.0;
    return table +
           (margin_table_.str().empty()
                ? ""
                : "\nLinear loop margins at the plant input (loop broken at the actuator command, "
                  "the design model):\n\n" +
                      std::string(kMarginHeader) + margin_table_.str() +
                      (lower_gain_margin ? kLowerGainMarginNote : "")) +
           steps_text(steps) + exports_text(exports_, allocation_) + failures_text(r_.failures) +
           (missing_text.empty() ? "" : "\nNot in this run:\n" + missing_text);
  }

  // The kinds that designed every loop and ran, in the spec's order.
  std::vector<std::string> ran() const {
    std::vector<std::string> kinds;
    for (const std::string& k : st_.controllers)
      if (designs_.count(k)) kinds.push_back(k);
    return kinds;
  }

  DesignStudyResult assemble(const json& steps) {
    const std::string title =
        "keelson design: " + r_.vehicle + " at " + keelson::format_double(st_.op.speed) + " m/s";
    const std::string body = tables(steps);
    r_.table = "# " + title + "\n\n" + body;
    out_.add("report.ipynb",
             design_report(st_, title, spec_text_, r_.trim, model_, body, exports_, out_, ran()));
    lap("report");
    json failures = json::array(), runs = json::array();
    for (const DesignFailure& f : r_.failures)
      failures.push_back({{"controller", f.kind}, {"loop", f.loop}, {"cause", f.cause}});
    for (const ScenarioRun& r : r_.runs) runs.push_back(run_json(r));
    r_.summary = {{"vehicle", r_.vehicle}, {"trim", trim_json(r_.trim, model_)},
                  {"runs", runs},          {"margins", margins_},
                  {"exports", exports_},   {"steps", steps},
                  {"failures", failures},  {"missing", st_.missing}};
    if (!allocation_.is_null()) r_.summary["allocation"] = allocation_;
    const json timings = {{"stage_seconds", stage_seconds_}, {"runs", step_times_}};
    r_.timings_table = timings_text(step_times_);
    out_.add("table.md", r_.table);
    out_.add("summary.json", r_.summary.dump(2) + "\n");
    out_.add("timings.json", timings.dump(2) + "\n");
    r_.summary["timings"] = timings;
    r_.files = std::move(out_.files);
    return std::move(r_);
  }

  const SpecFile& spec_;
  const std::string& spec_text_;
  Study st_;
  const keelson::modeling::Model& model_;
  detail::ProgressMeter meter_;
  double done_ = 0.0;  // units of work finished (units_of_work)
  DesignStudyResult r_;
  ver::ClosedLoopSetup whole_;
  Designs designs_;
  Outputs out_;
  json margins_ = json::array(), exports_ = json::array(), step_times_ = json::array();
  json stage_seconds_ = json::object();
  json allocation_;  // {file, from}: code/allocation.hpp, if written
  std::ostringstream margin_table_;
  std::chrono::steady_clock::time_point t_lap_ = std::chrono::steady_clock::now();
};

}  // namespace

struct DesignStudy::Impl {
  std::unique_ptr<const SpecFile> spec;
  std::string spec_text;
  Study study;
  std::unique_ptr<keelson::modeling::Model> model;
};

DesignStudy::DesignStudy(const std::string& spec_path, const std::string& vehicle)
    : impl_(std::make_unique<Impl>()) {
  impl_->spec = std::make_unique<const SpecFile>(spec_path);
  impl_->spec_text = keelson::read_input_file(spec_path);
  impl_->study = read_study(*impl_->spec, vehicle, impl_->model);
}

DesignStudy::~DesignStudy() = default;
DesignStudy::DesignStudy(DesignStudy&&) noexcept = default;
DesignStudy& DesignStudy::operator=(DesignStudy&&) noexcept = default;

DesignStudyResult DesignStudy::run(const Progress& progress) const {
  return Runner(*impl_->spec, impl_->spec_text, impl_->study, *impl_->model, progress).run();
}

struct StudyDesigns::Impl {
  Study st;
  Designs designs;
  ver::ClosedLoopSetup whole;  // its model: replaced by each run's
  std::vector<std::string> kinds;
};

StudyDesigns DesignStudy::design(const Progress& progress) const {
  StudyDesigns d;
  d.impl_ = std::make_unique<StudyDesigns::Impl>();
  Runner(*impl_->spec, impl_->spec_text, impl_->study, *impl_->model, progress)
      .design_only(d.impl_->st, d.impl_->designs, d.impl_->whole, d.impl_->kinds);
  return d;
}

StudyDesigns::StudyDesigns() = default;
StudyDesigns::~StudyDesigns() = default;
StudyDesigns::StudyDesigns(StudyDesigns&&) noexcept = default;
StudyDesigns& StudyDesigns::operator=(StudyDesigns&&) noexcept = default;

const std::vector<std::string>& StudyDesigns::kinds() const {
  return impl_->kinds;
}

const std::vector<std::string>& StudyDesigns::scenarios() const {
  return impl_->st.labels;
}

const std::vector<std::string>& StudyDesigns::tracked() const {
  return impl_->whole.tracked;
}

std::vector<ScenarioRun> StudyDesigns::run(const keelson::modeling::Vehicle& vehicle) const {
  return run(vehicle, RunConditions{}, false);
}

namespace {

// The study with a sweep case's world in place of its own (RunConditions).
Study with_conditions(const Study& study, const RunConditions& c) {
  Study st = study;
  if ((c.significant_height || c.wave_seed || c.wave_direction) && !st.sea)
    throw InputError(
        "a sweep over the waves (significant height, wave seed or direction) needs the design "
        "spec's waves: section, whose load constants a, b, c, d it scales");
  if (c.current) {
    st.current = *c.current;
    st.op.environment.current_n = *c.current;
  }
  if (c.significant_height) st.sea->significant_height = *c.significant_height;
  if (c.wave_seed) st.seed = *c.wave_seed;
  return st;
}

// The G4 pitch moment of `waves` scaled by -cos(beta), beta = chi - psi: the first-order pitch
// moment of a long-crested wave follows the surface slope along the length, k zeta cos(beta)
// (Browning 1990, sec. 6.15, the M row), and the G4 constants are read as a head sea's
// (beta = pi, factor 1): keelson's assumption, the G4 model itself has no direction. The heave
// force, the buoyancy of the elevation, does not depend on beta.
keelson::modeling::EnvironmentLaw directional(keelson::modeling::EnvironmentLaw waves, double chi,
                                              const keelson::modeling::Model& model) {
  const int ipsi = model.state_index("psi");
  if (ipsi < 0)
    throw InputError("a wave direction needs the heading psi, which vehicle " +
                     model.vehicle().name + " does not model");
  return [waves = std::move(waves), chi, ipsi](double t, const Eigen::VectorXd& x) {
    keelson::modeling::Environment e = waves(t, x);
    e.tau_external[4] *= -std::cos(chi - x[ipsi]);
    return e;
  };
}

}  // namespace

std::vector<ScenarioRun> StudyDesigns::run(const keelson::modeling::Vehicle& vehicle,
                                           const RunConditions& conditions,
                                           bool trajectories) const {
  const Study st = with_conditions(impl_->st, conditions);
  const keelson::modeling::Model model(vehicle);
  ver::ClosedLoopSetup whole = impl_->whole;
  whole.model = &model;
  whole.environment = operating_environment(st);
  std::vector<ScenarioRun> runs;
  for (size_t si = 0; si < st.scenario_defs.size(); ++si) {
    ver::ClosedLoopSetup setup = scenario_setup(st, whole, st.scenario_defs[si]);
    if (conditions.wave_direction)
      setup.environment = directional(setup.environment, *conditions.wave_direction, model);
    for (const std::string& kind : impl_->kinds) {
      ScenarioRun r = close_kind(st, impl_->designs, setup, si, kind).first;
      // A sweep keeps the metrics (a trajectory per case would be gigabytes).
      if (!trajectories) r.trajectory = {};
      runs.push_back(std::move(r));
    }
  }
  return runs;
}

std::vector<keelson::modeling::Trajectory::Column> StudyDesigns::references(
    const std::string& scenario, const std::vector<double>& t) const {
  const Study& st = impl_->st;
  const auto it = std::find(st.labels.begin(), st.labels.end(), scenario);
  if (it == st.labels.end()) throw InputError("no scenario '" + scenario + "' in the study");
  const ver::ClosedLoopSetup setup = scenario_setup(
      st, impl_->whole, st.scenario_defs[static_cast<size_t>(it - st.labels.begin())]);
  return reference_columns(setup, t);
}

ScenarioWorld DesignStudy::scenario_world(const std::string& label) const {
  const Study& st = impl_->study;
  std::size_t i = 0;
  if (!label.empty()) {
    const auto it = std::find(st.labels.begin(), st.labels.end(), label);
    if (it == st.labels.end()) {
      std::string known;
      for (const std::string& l : st.labels) known += (known.empty() ? "" : ", ") + l;
      throw InputError(impl_->spec->path() + ": no scenario '" + label + "' (the spec has " +
                       (known.empty() ? std::string("none") : known) + ")");
    }
    i = static_cast<std::size_t>(it - st.labels.begin());
  } else if (st.labels.empty()) {
    throw InputError(impl_->spec->path() + ": scenarios: the spec has none to run");
  }
  ScenarioWorld w;
  w.model = impl_->model.get();
  w.trim = keelson::linearize::trim(*impl_->model, st.op);
  const keelson::modeling::guidance::Scenario& sc = st.scenario_defs[i];
  // The same setup as the study's runs of this scenario (no loops: only the vehicle and world).
  const ver::ClosedLoopSetup setup = scenario_setup(st, whole_loop(st, *impl_->model, w.trim), sc);
  w.scenario = st.labels[i];
  w.x0 = setup.x0;
  w.environment = setup.environment;
  w.dt = st.dt;
  w.sample_time = st.Ts;
  w.duration = sc.duration;
  w.heading_reference = [&sc](double t) { return sc.heading.value(t); };
  return w;
}

const keelson::modeling::Vehicle& DesignStudy::vehicle() const {
  return impl_->model->vehicle();
}

const char* DesignStudy::default_spec() {
  return kDefaultSpec;
}

}  // namespace keelson::studies
