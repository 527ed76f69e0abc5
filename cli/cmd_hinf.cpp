// keelson hinf: H-infinity mixed-sensitivity design (issue 5), from a spec or from model files.
//
//   keelson hinf SPEC.yaml [--out K.json] [--json]          (spec format: docs/design-specs.md)
//   keelson hinf --plant P.json --ws WS.json [--wu WU.json] [--wt WT.json] [--out K.json] --json
//     -> {"gamma":..,"gamma_design":..,"gamma_lower":..,"iterations":..,"controller":{SS JSON},
//         "norms":{"closed_loop":..,"WS_S":..,"WU_KS":..,"WT_T":..},"closed_loop_poles":[..],
//         "margins":{..} (SISO loops), "plant":{..}, "weight_selection":{..}, "reduction":{..},
//         "notes":[..] (what mixsyn changed to solve it, e.g. a W_T with far poles)}
// Weights are SS/TF JSON or a bare number; a SISO weight applies to every channel. The
// controller is u = K e with e = r - y (negative feedback of y).
#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/mat_file.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/lti_mat.hpp"
#include "keelson/lti/norms.hpp"
#include "keelson/studies/hinf_spec.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/synthesis/hinf.hpp"
#include "keelson/synthesis/robustness.hpp"

namespace {

using keelson::lti::StateSpace;
using keelson::studies::SpecFile;
using nlohmann::json;
namespace syn = keelson::synthesis;

struct Options {
  std::string spec, plant, ws, wu, wt, out, mat_version = "7.3";
  double tol = 1e-3;
  bool json = false;
};

// Everything a design needs, from either form of the command.
struct Problem {
  keelson::studies::Plant plant;
  keelson::studies::HinfSettings settings;
};

// ---- the spec form (the settings reader is shared with `keelson design`, hinf_spec.hpp) -----

Problem from_spec(const SpecFile& spec) {
  const YAML::Node& root = spec.root();
  std::set<std::string> keys = keelson::studies::hinf_setting_keys();
  keys.insert("plant");
  spec.check_keys(root, keys, "");
  Problem pr;
  pr.plant = keelson::studies::read_plant(spec, root["plant"]);
  pr.settings = keelson::studies::read_hinf_settings(spec, root, "", pr.plant.model.num_outputs(),
                                                     pr.plant.model.num_inputs(), true);
  return pr;
}

// ---- the flag form -------------------------------------------------------------------------

std::optional<StateSpace> weight_file(const std::string& path, int channels) {
  if (path.empty()) return std::nullopt;
  return keelson::lti::load_lti_file(path, channels);
}

Problem from_flags(const Options& o) {
  if (o.ws.empty()) throw keelson::InputError("hinf: --ws is required with --plant");
  Problem pr;
  pr.plant.model = keelson::lti::load_lti_file(o.plant);
  keelson::lti::assign_default_names(pr.plant.model);
  pr.plant.description = o.plant;
  const int p = pr.plant.model.num_outputs(), m = pr.plant.model.num_inputs();
  pr.settings.Ws = weight_file(o.ws, p);
  pr.settings.Wu = weight_file(o.wu, m);
  pr.settings.Wt = weight_file(o.wt, p);
  pr.settings.options.relative_tolerance = o.tol;
  return pr;
}

// ---- design and report ---------------------------------------------------------------------

// ||rows [first, first + count) of the closed loop||_inf: one weighted channel group.
double block_norm(const StateSpace& cl, int first, int count) {
  StateSpace part = cl;
  part.C = cl.C.middleRows(first, count);
  part.D = cl.D.middleRows(first, count);
  part.outputs.clear();
  return keelson::lti::hinf_norm(part).value;
}

json norms_json(const Problem& pr, const syn::HinfDesign& d) {
  const int p = pr.plant.model.num_outputs(), m = pr.plant.model.num_inputs();
  json norms = {{"closed_loop", d.gamma}};
  int row = 0;
  norms["WS_S"] = block_norm(d.closed_loop, row, p);
  row += p;
  if (pr.settings.Wu) {
    norms["WU_KS"] = block_norm(d.closed_loop, row, m);
    row += m;
  }
  if (pr.settings.Wt) norms["WT_T"] = block_norm(d.closed_loop, row, p);
  return norms;
}

// The controller with the plant's signal names: inputs e_<output>, outputs the plant inputs.
StateSpace named_controller(const StateSpace& G, StateSpace K) {
  K.inputs.clear();
  K.states.clear();
  K.outputs = G.inputs;
  for (const auto& y : G.outputs) K.inputs.push_back("e_" + y);
  keelson::lti::assign_default_names(K);
  return K;
}

// --out: the controller JSON (with the vehicle's trim, which keelson export reads), or for F.mat
// the controller's state space as the struct sys (the trim stays in the JSON form only).
void write_controller(const Options& o, const StateSpace& K, const json& controller, json& result,
                      std::ostringstream& text) {
  if (!keelson::is_mat_path(o.out))
    return keelson::write_file_atomically(o.out, controller.dump(2) + "\n");
  keelson::lti::write_lti_file(o.out, K, keelson::cli::mat_version(o.mat_version));
  if (controller.contains("operating_point")) {
    const std::string note = o.out +
                             " holds the controller's state space only; its operating point (the "
                             "trim keelson export needs) is in the JSON form (--out K.json)";
    result["notes"].push_back(note);
    text << "note: " << note << "\n";
  }
}

void run(const Options& o) {
  if (o.spec.empty() == o.plant.empty())
    throw keelson::InputError("hinf: give either a spec file (keelson hinf SPEC.yaml) or --plant");
  std::optional<SpecFile> spec;
  if (!o.spec.empty()) spec.emplace(o.spec);
  Problem pr = spec ? from_spec(*spec) : from_flags(o);
  const StateSpace& G = pr.plant.model;
  auto context = [&](auto&& f) { return spec ? spec->with_context(YAML::Node(), "", f) : f(); };
  json result;
  const syn::HinfDesign d =
      context([&] { return keelson::studies::design_from_settings(G, pr.settings, result); });
  const StateSpace K = named_controller(G, d.controller);
  // A vehicle plant's trim goes with the controller (docs/export.md, "Signals").
  const json controller = keelson::studies::with_operating_point(
      pr.plant, keelson::lti::to_json(K), o.out.empty() ? "the controller" : o.out);
  result.update({{"gamma", d.gamma},
                 {"gamma_design", d.gamma_design},
                 {"gamma_lower", d.gamma_lower},
                 {"iterations", d.iterations},
                 {"notes", d.notes},
                 {"controller", controller},
                 {"norms", norms_json(pr, d)},
                 {"closed_loop_poles", keelson::studies::poles_json(d.closed_loop_poles)},
                 {"plant", keelson::studies::plant_json(pr.plant)}});
  result["plant"]["state_space"] = keelson::lti::to_json(G);
  if (spec) result["weights"] = pr.settings.weights;
  std::ostringstream text;
  text << "gamma = " << d.gamma << " (designed for " << d.gamma_design << ", optimum above "
       << d.gamma_lower << "), controller order " << K.num_states() << "\n";
  for (const auto& note : d.notes) text << "note: " << note << "\n";
  if (G.num_inputs() == 1 && G.num_outputs() == 1) {
    // The loop L = G K broken at the plant input, negative feedback (robustness.hpp).
    const syn::LoopMargins m = syn::loop_margins(keelson::lti::series(K, G));
    result["margins"] = keelson::studies::margins_json(m);
    text << keelson::studies::margins_text(m);
  }
  if (!o.out.empty()) write_controller(o, K, controller, result, text);
  keelson::cli::print_result(result, text.str(), o.json);
}

const bool registered = keelson::cli::register_command(
    {"hinf", "H-infinity mixed-sensitivity design (S / KS / T)", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("spec", opts->spec, "design spec (YAML, docs/design-specs.md)");
       app.add_option("--plant", opts->plant, "plant G (SS or TF JSON), instead of a spec");
       app.add_option("--ws", opts->ws, "performance weight W_S on S (with --plant)");
       app.add_option("--wu", opts->wu, "control-effort weight W_U on K S");
       app.add_option("--wt", opts->wt, "robustness weight W_T on T");
       app.add_option("--tol", opts->tol, "relative tolerance of the gamma bisection");
       app.add_option("--out", opts->out, "write the controller as SS JSON (or .mat)");
       keelson::cli::add_mat_version_option(app, opts->mat_version);
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run(*opts); });
     }});

}  // namespace
