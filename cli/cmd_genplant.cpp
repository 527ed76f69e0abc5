// keelson hinfsyn, h2syn and augw: synthesis on a user-given generalised plant (issue 27).
//
//   keelson augw --plant G.json [--w1 W1.json] [--w2 W2.json] [--w3 W3.json] --json
//     -> the state-space JSON of P = [W1, -W1 G; 0, W2; 0, W3 G; I, -G] (MATLAB's augw), inputs
//        [w; u], outputs [z1; z2; z3; e]: give it to hinfsyn/h2syn with --nmeas = outputs of G,
//        --ncon = inputs of G
//   keelson hinfsyn P.json --nmeas NY --ncon NU [--tol 1e-3] [--out K.json] --json
//     -> {"gamma":..,"gamma_design":..,"gamma_lower":..,"iterations":..,"controller":{SS JSON},
//         "notes":[..],
//         "closed_loop_poles":[[re, im],..]}
//   keelson h2syn P.json --nmeas NY --ncon NU [--out K.json] --json
//     -> {"gamma":.. (the closed-loop H2 norm),"controller":{SS JSON},"closed_loop_poles":[..]}
// P partitioned as synthesis/hinf.hpp says: the last ncon inputs are the controls, the last
// nmeas outputs the measurements; the controller is u = K y (positive feedback, as MATLAB's).
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/lti_mat.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/synthesis/general_plant.hpp"
#include "keelson/synthesis/hinf.hpp"

namespace {

using keelson::lti::StateSpace;
using nlohmann::json;
namespace syn = keelson::synthesis;

struct Options {
  std::string plant, w1, w2, w3, out, mat_version = "7.3";
  int nmeas = 0, ncon = 0;
  double tol = 1e-3;
  bool json = false;
};

void write_controller(const Options& o, const StateSpace& K) {
  if (!o.out.empty())
    keelson::lti::write_lti_file(o.out, K, keelson::cli::mat_version(o.mat_version));
}

void run_hinfsyn(const Options& o) {
  syn::HinfOptions options;
  options.relative_tolerance = o.tol;
  const syn::HinfDesign d =
      syn::hinfsyn(keelson::lti::load_lti_file(o.plant), o.nmeas, o.ncon, options);
  write_controller(o, d.controller);
  const json result = {{"gamma", d.gamma},
                       {"gamma_design", d.gamma_design},
                       {"gamma_lower", d.gamma_lower},
                       {"iterations", d.iterations},
                       {"controller", keelson::lti::to_json(d.controller)},
                       {"closed_loop_poles", keelson::studies::poles_json(d.closed_loop_poles)},
                       {"notes", d.notes}};
  std::ostringstream text;
  text << "H-infinity controller (u = K y), " << d.controller.num_states()
       << " states: closed-loop norm gamma = " << d.gamma << " (designed for " << d.gamma_design
       << ", infeasible at " << d.gamma_lower << ")\n";
  for (const std::string& note : d.notes) text << "note: " << note << "\n";
  keelson::cli::print_result(result, text.str(), o.json);
}

void run_h2syn(const Options& o) {
  const syn::H2Design d = syn::h2syn(keelson::lti::load_lti_file(o.plant), o.nmeas, o.ncon);
  write_controller(o, d.controller);
  const json result = {{"gamma", d.gamma},
                       {"controller", keelson::lti::to_json(d.controller)},
                       {"closed_loop_poles", keelson::studies::poles_json(d.closed_loop_poles)}};
  std::ostringstream text;
  text << "H2-optimal controller (u = K y), " << d.controller.num_states()
       << " states: closed-loop H2 norm gamma = " << d.gamma << "\n";
  keelson::cli::print_result(result, text.str(), o.json);
}

void run_augw(const Options& o) {
  StateSpace G = keelson::lti::load_lti_file(o.plant);
  keelson::lti::assign_default_names(G);
  // A file or inline JSON (a number is a constant weight, as `--w2 0.1`).
  auto weight = [](const std::string& text, int channels) -> std::optional<StateSpace> {
    if (text.empty()) return std::nullopt;
    return keelson::lti::lti_from_json(keelson::cli::read_json_argument(text), text, channels);
  };
  const int p = G.num_outputs(), m = G.num_inputs();
  const auto W1 = weight(o.w1, p), W2 = weight(o.w2, m), W3 = weight(o.w3, p);
  if (!W1 && !W2 && !W3) throw keelson::InputError("augw: give at least one of --w1, --w2, --w3");
  const StateSpace P = syn::augw(G, W1 ? &*W1 : nullptr, W2 ? &*W2 : nullptr, W3 ? &*W3 : nullptr);
  const json result = keelson::lti::to_json(P);
  std::ostringstream text;
  text << result.dump(2) << "\n(use --nmeas " << p << " --ncon " << m << " with hinfsyn/h2syn)";
  keelson::cli::print_result(result, text.str(), o.json);
}

void add_partition(CLI::App& app, Options& o) {
  app.add_option("plant", o.plant, "generalised plant P (SS or TF JSON)")->required();
  app.add_option("--nmeas", o.nmeas, "measurements: the last NY outputs of P")->required();
  app.add_option("--ncon", o.ncon, "controls: the last NU inputs of P")->required();
  app.add_option("--out", o.out, "write the controller u = K y as SS JSON (or .mat)");
  keelson::cli::add_mat_version_option(app, o.mat_version);
}

const bool registered_hinfsyn = keelson::cli::register_command(
    {"hinfsyn", "H-infinity controller for a generalised plant P", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       add_partition(app, *opts);
       app.add_option("--tol", opts->tol, "relative gamma tolerance of the bisection (1e-3)");
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run_hinfsyn(*opts); });
     }});

const bool registered_h2syn = keelson::cli::register_command(
    {"h2syn", "H2-optimal (LQG) controller for a generalised plant P", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       add_partition(app, *opts);
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run_h2syn(*opts); });
     }});

const bool registered_augw = keelson::cli::register_command(
    {"augw", "generalised plant of weighted S / KS / T from G and W1, W2, W3", [](CLI::App& app) {
       auto opts = std::make_shared<Options>();
       app.add_option("--plant", opts->plant, "plant G (SS or TF JSON)")->required();
       app.add_option("--w1", opts->w1, "W1 on S (e = w - G u): SS/TF JSON file or a number");
       app.add_option("--w2", opts->w2, "W2 on K S (u): SS/TF JSON file or a number");
       app.add_option("--w3", opts->w3, "W3 on T (G u): SS/TF JSON file or a number");
       keelson::cli::add_json_flag(app, opts->json);
       app.callback([opts] { run_augw(*opts); });
     }});

}  // namespace
