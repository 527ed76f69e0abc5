// keelson hinf: H-infinity mixed-sensitivity design (issue 5), from a spec or from model files.
//
//   keelson hinf SPEC.yaml [--out K.json] [--json]          (spec format: docs/design-specs.md)
//   keelson hinf --plant P.json --ws WS.json [--wu WU.json] [--wt WT.json] [--out K.json] --json
//     -> {"gamma":..,"gamma_design":..,"gamma_lower":..,"iterations":..,"controller":{SS JSON},
//         "norms":{"closed_loop":..,"WS_S":..,"WU_KS":..,"WT_T":..},"closed_loop_poles":[..],
//         "margins":{..} (SISO loops), "plant":{..}, "weight_selection":{..}, "reduction":{..}}
// Weights are SS/TF JSON or a bare number; a SISO weight applies to every channel. The
// controller is u = K e with e = r - y (negative feedback of y).
#include <cmath>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/linearize/lti.hpp"
#include "keelson/linearize/lti_json.hpp"
#include "keelson/linearize/norms.hpp"
#include "keelson/synthesis/hinf.hpp"
#include "keelson/synthesis/robustness.hpp"
#include "plant_spec.hpp"

namespace {

using keelson::StateSpace;
using keelson::cli::SpecFile;
using nlohmann::json;
namespace syn = keelson::synthesis;

struct Options {
  std::string spec, plant, ws, wu, wt, out;
  double tol = 1e-3;
  bool json = false;
};

// Everything a design needs, from either form of the command.
struct Problem {
  keelson::cli::Plant plant;
  std::optional<StateSpace> Ws, Wu, Wt;
  syn::HinfOptions options;
  struct Selection {
    double M_S, A_S, w_min, w_max;
    int order;
  };
  std::optional<Selection> selection;  // select_bandwidth: search w_BS of W_S
  std::optional<int> reduced_order;
  json weights = json::object();  // as specified, for the report
};

const StateSpace* ptr(const std::optional<StateSpace>& w) {
  return w ? &*w : nullptr;
}

// ---- the spec form -------------------------------------------------------------------------

// A weight mapping with specification keys (W_S: M_S, w_BS, A_S, order; ...) rather than a model.
bool is_specification(const YAML::Node& node, const std::set<std::string>& keys) {
  if (!node.IsMap()) return false;
  for (const auto& kv : node)
    if (keys.count(kv.first.as<std::string>())) return true;
  return false;
}

int order_of(const SpecFile& spec, const YAML::Node& node, const std::string& field) {
  return node["order"] ? spec.integer(node["order"], field + ".order") : 1;
}

double required(const SpecFile& spec, const YAML::Node& map, const std::string& key,
                const std::string& field) {
  if (!map[key]) throw spec.error(map, field + "." + key, "missing");
  return spec.number(map[key], field + "." + key);
}

// W_S = ((s / M_S^(1/k) + w_BS) / (s + w_BS A_S^(1/k)))^k (seed 004, hinf.hpp); w_BS may be left
// out when select_bandwidth chooses it.
std::optional<StateSpace> performance(const SpecFile& spec, const YAML::Node& node, int p,
                                      bool selecting) {
  const std::string field = "weights.W_S";
  if (!is_specification(node, {"M_S", "w_BS", "A_S", "order"}))
    return keelson::cli::read_lti(spec, node, field, p);
  spec.check_keys(node, {"M_S", "w_BS", "A_S", "order"}, field);
  const double M_S = required(spec, node, "M_S", field), A_S = required(spec, node, "A_S", field);
  if (selecting && !node["w_BS"]) return std::nullopt;
  const double w_BS = required(spec, node, "w_BS", field);
  return spec.with_context(node, field, [&] {
    return syn::performance_weight(M_S, w_BS, A_S, order_of(spec, node, field));
  });
}

// W_T = ((s + w_BT / M_T^(1/k)) / (A_T^(1/k) s + w_BT))^k.
StateSpace complementary(const SpecFile& spec, const YAML::Node& node, int p) {
  const std::string field = "weights.W_T";
  if (!is_specification(node, {"M_T", "w_BT", "A_T", "order"}))
    return keelson::cli::read_lti(spec, node, field, p);
  spec.check_keys(node, {"M_T", "w_BT", "A_T", "order"}, field);
  const double M_T = required(spec, node, "M_T", field), w_BT = required(spec, node, "w_BT", field),
               A_T = required(spec, node, "A_T", field);
  return spec.with_context(node, field, [&] {
    return syn::complementary_weight(M_T, w_BT, A_T, order_of(spec, node, field));
  });
}

// W_U = 1 / max_gain, with the bound given as a gain or in dB (60 dB: W_U = 1e-3, seed 004).
StateSpace effort(const SpecFile& spec, const YAML::Node& node, int m) {
  const std::string field = "weights.W_U";
  if (!is_specification(node, {"max_gain", "effort_bound_dB"}))
    return keelson::cli::read_lti(spec, node, field, m);
  spec.check_keys(node, {"max_gain", "effort_bound_dB"}, field);
  if (node["max_gain"] && node["effort_bound_dB"])
    throw spec.error(node, field, "give max_gain or effort_bound_dB, not both");
  const double gain =
      node["max_gain"]
          ? spec.number(node["max_gain"], field + ".max_gain")
          : std::pow(10.0, spec.number(node["effort_bound_dB"], field + ".effort_bound_dB") / 20.0);
  return spec.with_context(node, field, [&] { return syn::effort_weight(gain); });
}

Problem from_spec(const SpecFile& spec) {
  const YAML::Node& root = spec.root();
  spec.check_keys(root,
                  {"plant", "weights", "select_bandwidth", "reduce_order", "pole_shift",
                   "tolerance", "max_iterations"},
                  "");
  Problem pr;
  pr.plant = keelson::cli::read_plant(spec, root["plant"]);
  const int p = pr.plant.model.num_outputs(), m = pr.plant.model.num_inputs();
  const YAML::Node w = root["weights"];
  if (!w)
    throw spec.error(w, "weights",
                     "missing; W_S is required (e.g. W_S: {M_S: 2, w_BS: 1, A_S: 1e-4})");
  spec.check_keys(w, {"W_S", "W_U", "W_T"}, "weights");
  if (!w["W_S"]) throw spec.error(w, "weights.W_S", "missing: the performance weight is required");
  const YAML::Node sel = root["select_bandwidth"];
  pr.Ws = performance(spec, w["W_S"], p, static_cast<bool>(sel));
  if (w["W_U"]) pr.Wu = effort(spec, w["W_U"], m);
  if (w["W_T"]) pr.Wt = complementary(spec, w["W_T"], p);
  pr.weights = keelson::cli::yaml_to_json(w);
  if (sel) {
    spec.check_keys(sel, {"w_min", "w_max"}, "select_bandwidth");
    const YAML::Node ws = w["W_S"];
    if (!is_specification(ws, {"M_S", "w_BS", "A_S", "order"}))
      throw spec.error(ws, "weights.W_S",
                       "select_bandwidth needs W_S as a specification {M_S, A_S[, order]}");
    pr.selection = Problem::Selection{
        spec.number(ws["M_S"], "weights.W_S.M_S"), spec.number(ws["A_S"], "weights.W_S.A_S"),
        required(spec, sel, "w_min", "select_bandwidth"),
        required(spec, sel, "w_max", "select_bandwidth"), order_of(spec, ws, "weights.W_S")};
  }
  if (root["reduce_order"]) pr.reduced_order = spec.integer(root["reduce_order"], "reduce_order");
  if (root["pole_shift"])
    pr.options.plant_pole_shift = spec.number(root["pole_shift"], "pole_shift");
  if (root["tolerance"])
    pr.options.relative_tolerance = spec.number(root["tolerance"], "tolerance");
  if (root["max_iterations"])
    pr.options.max_iterations = spec.integer(root["max_iterations"], "max_iterations");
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
  keelson::assign_default_names(pr.plant.model);
  pr.plant.description = o.plant;
  const int p = pr.plant.model.num_outputs(), m = pr.plant.model.num_inputs();
  pr.Ws = weight_file(o.ws, p);
  pr.Wu = weight_file(o.wu, m);
  pr.Wt = weight_file(o.wt, p);
  pr.options.relative_tolerance = o.tol;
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
  if (pr.Wu) {
    norms["WU_KS"] = block_norm(d.closed_loop, row, m);
    row += m;
  }
  if (pr.Wt) norms["WT_T"] = block_norm(d.closed_loop, row, p);
  return norms;
}

// The controller with the plant's signal names: inputs e_<output>, outputs the plant inputs.
StateSpace named_controller(const StateSpace& G, StateSpace K) {
  K.inputs.clear();
  K.states.clear();
  K.outputs = G.inputs;
  for (const auto& y : G.outputs) K.inputs.push_back("e_" + y);
  keelson::assign_default_names(K);
  return K;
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
  syn::HinfDesign d = context([&] {
    if (!pr.selection) return syn::mixsyn(G, ptr(pr.Ws), ptr(pr.Wu), ptr(pr.Wt), pr.options);
    const auto& s = *pr.selection;
    const syn::WeightSelection sel = syn::select_bandwidth(G, s.M_S, s.A_S, ptr(pr.Wu), ptr(pr.Wt),
                                                           s.w_min, s.w_max, s.order, pr.options);
    result["weight_selection"] = {{"w_BS", sel.w_BS}, {"evaluations", sel.evaluations}};
    pr.Ws = syn::performance_weight(s.M_S, sel.w_BS, s.A_S, s.order);  // the weight designed for
    return sel.design;
  });
  if (pr.reduced_order) {
    const double full_gamma = d.gamma;
    const int full_order = d.controller.num_states();
    d = context([&] {
      const StateSpace P = syn::mixed_sensitivity_plant(G, ptr(pr.Ws), ptr(pr.Wu), ptr(pr.Wt));
      return syn::reduce_controller(P, G.num_outputs(), G.num_inputs(), d, *pr.reduced_order);
    });
    result["reduction"] = {
        {"order", *pr.reduced_order}, {"full_order", full_order}, {"gamma_full_order", full_gamma}};
  }
  const StateSpace K = named_controller(G, d.controller);
  const json controller = keelson::lti::to_json(K);
  result.update({{"gamma", d.gamma},
                 {"gamma_design", d.gamma_design},
                 {"gamma_lower", d.gamma_lower},
                 {"iterations", d.iterations},
                 {"controller", controller},
                 {"norms", norms_json(pr, d)},
                 {"closed_loop_poles", keelson::cli::poles_json(d.closed_loop_poles)},
                 {"plant", keelson::cli::plant_json(pr.plant)}});
  result["plant"]["state_space"] = keelson::lti::to_json(G);
  if (spec) result["weights"] = pr.weights;
  std::ostringstream text;
  text << "gamma = " << d.gamma << " (designed for " << d.gamma_design << ", optimum above "
       << d.gamma_lower << "), controller order " << K.num_states() << "\n";
  if (G.num_inputs() == 1 && G.num_outputs() == 1) {
    // The loop L = G K broken at the plant input, negative feedback (robustness.hpp).
    const syn::LoopMargins m = syn::loop_margins(keelson::lti::series(K, G));
    result["margins"] = keelson::cli::margins_json(m);
    text << keelson::cli::margins_text(m);
  }
  if (!o.out.empty()) keelson::write_file_atomically(o.out, controller.dump(2) + "\n");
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
       app.add_option("--out", opts->out, "write the controller as SS JSON");
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run(*opts); });
     }});

}  // namespace
