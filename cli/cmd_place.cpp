// keelson place and acker: state-feedback pole placement from a plant model (issue 27).
//
//   keelson place --plant P.json --poles=-1,-2,-3 [--out K.json] --json
//   keelson acker --plant P.json --poles '[[-1,2],[-1,-2],-3]' [--out K.json] --json
//     -> {"K":[[..]],"closed_loop_poles":[[re, im],..],"eigenvector_condition":..,
//         "iterations":..,"discrete":..}   (u = -K x; synthesis/place.hpp)
// --poles: one pole per state, a number (real) or [re, im]; z values for a discrete plant.
// --out writes the controller u = -K x as state-space JSON (or .mat), as `keelson lqr --out` does.
#include <cmath>
#include <complex>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/error.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/synthesis/place.hpp"

namespace {

using nlohmann::json;

struct Options {
  std::string plant, poles, out, mat_version = "7.3";
  bool json = false;
};

// A list of poles: each a number or a [re, im] pair.
std::vector<std::complex<double>> read_poles(const std::string& text) {
  const json j = keelson::cli::read_json_argument(text);
  const std::string usage = "--poles: expected a list of poles, each a number or [re, im]";
  if (!j.is_array()) throw keelson::InputError(usage);
  std::vector<std::complex<double>> out;
  for (const json& p : j) {
    if (p.is_number())
      out.emplace_back(p.get<double>(), 0.0);
    else if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number())
      out.emplace_back(p[0].get<double>(), p[1].get<double>());
    else
      throw keelson::InputError(usage + ", got " + p.dump());
  }
  return out;
}

void run(const Options& o, bool ackermann) {
  keelson::lti::StateSpace plant = keelson::lti::load_lti_file(o.plant);
  keelson::lti::assign_default_names(plant);
  const std::vector<std::complex<double>> poles = read_poles(o.poles);
  const keelson::synthesis::PolePlacement d =
      ackermann ? keelson::synthesis::acker(plant, poles) : keelson::synthesis::place(plant, poles);
  json computed = json::array();
  for (auto p : d.closed_loop_poles) computed.push_back({p.real(), p.imag()});
  const json result = {
      {"K", keelson::lti::matrix_to_json(d.K)},
      {"closed_loop_poles", computed},
      {"eigenvector_condition",
       std::isfinite(d.eigenvector_condition) ? json(d.eigenvector_condition) : json(nullptr)},
      {"iterations", d.iterations},
      {"discrete", plant.is_discrete()}};
  if (!o.out.empty()) keelson::cli::write_state_feedback(o.out, d.K, plant, o.mat_version);
  std::ostringstream text;
  text << (ackermann ? "Ackermann" : "robust (Kautsky-Nichols-Van Dooren)")
       << " pole placement, u = -K x:\n"
       << d.K << "\nclosed-loop poles eig(A - B K):\n"
       << d.closed_loop_poles.transpose() << "\neigenvector condition number "
       << d.eigenvector_condition << "\n";
  keelson::cli::print_result(result, text.str(), o.json);
}

void add_options(CLI::App& app, const std::shared_ptr<Options>& opts, bool ackermann) {
  app.add_option("--plant", opts->plant, "plant model (SS or TF JSON)")->required();
  app.add_option("--poles", opts->poles,
                 "one closed-loop pole per state: a list of numbers or [re, im] (file or inline)")
      ->required();
  app.add_option("--out", opts->out,
                 "write the controller u = -K x as SS JSON (or .mat: docs/matlab.md)");
  keelson::cli::add_mat_version_option(app, opts->mat_version);
  keelson::cli::add_json_flag(app, opts->json);
  app.callback([opts, ackermann] { run(*opts, ackermann); });
}

const bool registered_place = keelson::cli::register_command(
    {"place", "state feedback placing the closed-loop poles (robust, any inputs)",
     [](CLI::App& app) { add_options(app, std::make_shared<Options>(), false); }});

const bool registered_acker = keelson::cli::register_command(
    {"acker", "state feedback placing the poles by Ackermann's formula (one input)",
     [](CLI::App& app) { add_options(app, std::make_shared<Options>(), true); }});

}  // namespace
