// The LTI toolbox on the command line: c2d, tf, ss, zeros, reduce, norm (issue 3).
//
//   keelson c2d P.json --ts 0.1 --method zoh|foh|tustin [--prewarp W] --json  -> state-space JSON
//   keelson tf P.json --json                   -> {"tf":[[{"num","den"},..],..],"Ts",..}
//   keelson ss TF.json --json                  -> state-space JSON (minimal realisation)
//   keelson zeros P.json [--minimal] --json    -> {"zeros":[[re, im],..],"poles":[[re, im],..],
//                                                  "realisation":"given"|"minimal"}
//   keelson reduce P.json --order K --json     -> {"model":{..},"hankel_singular_values":[..],
//                                                  "error_bound":..}
//   keelson norm P.json --json                 -> {"hinf":..,"h2":..,"peak_frequency":..}
// Every model argument accepts the state-space or transfer-function JSON forms (lti_json.hpp).
#include <cmath>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/norms.hpp"
#include "keelson/lti/transfer_function.hpp"

namespace {

using nlohmann::json;
namespace lti = keelson::lti;

struct Options {
  std::string model;
  double Ts = 0.0;
  std::string method = "zoh";
  double prewarp = 0.0;
  int order = -1;
  bool minimal = false;  // zeros: of the minimal realisation rather than the given one
  bool json = false;
};

void add_model_argument(CLI::App& app, Options& opts, const char* what) {
  app.add_option("model", opts.model, what)->required();
}

std::string text_of(const json& j) {
  return j.dump(2);
}

// JSON has no infinity: an infinite value (e.g. a peak at w -> infinity) is written as null.
json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json complex_list(const Eigen::VectorXcd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back({v(i).real(), v(i).imag()});
  return out;
}

lti::Discretization parse_method(const std::string& name) {
  if (name == "zoh") return lti::Discretization::Zoh;
  if (name == "foh") return lti::Discretization::Foh;
  if (name == "tustin") return lti::Discretization::Tustin;
  throw keelson::InputError("--method: unknown method '" + name + "'; use zoh, foh or tustin");
}

void run_c2d(const Options& o) {
  const auto method = parse_method(o.method);
  const json out = lti::to_json(lti::c2d(lti::load_lti_file(o.model), o.Ts, method, o.prewarp));
  keelson::cli::print_result(out, text_of(out), o.json);
}

void run_tf(const Options& o) {
  const json out = lti::to_json(lti::tf(lti::load_lti_file(o.model)));
  keelson::cli::print_result(out, text_of(out), o.json);
}

void run_ss(const Options& o) {
  const keelson::lti::StateSpace sys = lti::load_lti_file(o.model);
  const json out = lti::to_json(lti::minimal_realisation(sys));
  keelson::cli::print_result(out, text_of(out), o.json);
}

// The zeros of the pencil [[A - s I, B], [C, D]] of the realisation as given are its invariant
// zeros: the transmission zeros plus any input- or output-decoupling zeros (an uncontrollable or
// unobservable mode). --minimal removes those modes first (minreal), leaving the transmission
// zeros of the transfer function, with the poles of the same realisation.
void run_zeros(const Options& o) {
  const keelson::lti::StateSpace given = lti::load_lti_file(o.model);
  const keelson::lti::StateSpace sys = o.minimal ? lti::minimal_realisation(given) : given;
  const json out{{"zeros", complex_list(lti::transmission_zeros(sys))},
                 {"poles", complex_list(lti::poles(sys))},
                 {"realisation", o.minimal ? "minimal" : "given"}};
  std::ostringstream human;
  human << (o.minimal ? "transmission zeros of the minimal realisation (re, im): "
                      : "invariant zeros of the given realisation (re, im): ")
        << out["zeros"].dump() << "\n"
        << "poles (re, im): " << out["poles"].dump();
  keelson::cli::print_result(out, human.str(), o.json);
}

void run_reduce(const Options& o) {
  const lti::BalancedReduction r = lti::balred(lti::load_lti_file(o.model), o.order);
  const Eigen::VectorXd& hsv = r.hankel_singular_values;
  const json out{
      {"model", lti::to_json(r.reduced)},
      {"hankel_singular_values", std::vector<double>(hsv.data(), hsv.data() + hsv.size())},
      {"error_bound", r.error_bound}};
  keelson::cli::print_result(out, text_of(out), o.json);
}

void run_norm(const Options& o) {
  const keelson::lti::StateSpace sys = lti::load_lti_file(o.model);
  const lti::HinfNorm hinf = lti::hinf_norm(sys);
  json out{{"hinf", hinf.value}, {"peak_frequency", finite_or_null(hinf.peak_frequency)}};
  // A continuous model with D != 0 has an infinite H2 norm: reported as null with the reason.
  const bool h2_infinite = !sys.is_discrete() && sys.D.norm() != 0.0;
  out["h2"] = h2_infinite ? json(nullptr) : json(lti::h2_norm(sys));
  if (h2_infinite) out["h2_note"] = "infinite: D != 0 in a continuous model";
  std::string human = "H-infinity norm " + keelson::format_double(hinf.value) + " at " +
                      keelson::format_double(hinf.peak_frequency) + " rad/s\nH2 norm " +
                      (h2_infinite ? std::string("infinite (D != 0)")
                                   : keelson::format_double(out["h2"].get<double>()));
  keelson::cli::print_result(out, human, o.json);
}

// Registers one command that reads a model file and runs `run`; `extra` adds its options.
bool register_lti_command(const char* name, const char* summary, const char* model_help,
                          void (*run)(const Options&), void (*extra)(CLI::App&, Options&)) {
  return keelson::cli::register_command({name, summary, [=](CLI::App& app) {
                                           auto opts = std::make_shared<Options>();
                                           add_model_argument(app, *opts, model_help);
                                           if (extra) extra(app, *opts);
                                           keelson::cli::add_json_flag(app, opts->json);
                                           app.callback([opts, run] { run(*opts); });
                                         }});
}

const bool registered_c2d = register_lti_command(
    "c2d", "discretise a continuous LTI model (zoh, foh, tustin)",
    "continuous model (SS or TF JSON)", run_c2d, [](CLI::App& app, Options& o) {
      app.add_option("--ts", o.Ts, "sample time [s]")->required();
      app.add_option("--method", o.method, "zoh, foh or tustin (default zoh)");
      app.add_option("--prewarp", o.prewarp, "tustin prewarp frequency [rad/s]");
    });
const bool registered_tf = register_lti_command("tf", "transfer functions of a state-space model",
                                                "model (SS JSON)", run_tf, nullptr);
const bool registered_ss =
    register_lti_command("ss", "minimal state-space realisation of a transfer function",
                         "model (TF or SS JSON)", run_ss, nullptr);
const bool registered_zeros =
    register_lti_command("zeros",
                         "invariant zeros and poles of the given realisation (--minimal: "
                         "transmission zeros and poles of its minimal realisation)",
                         "model (SS or TF JSON)", run_zeros, [](CLI::App& app, Options& o) {
                           app.add_flag("--minimal", o.minimal,
                                        "remove uncontrollable and unobservable modes first "
                                        "(minreal): the transmission zeros of the transfer "
                                        "function, without decoupling zeros");
                         });
const bool registered_reduce = register_lti_command(
    "reduce", "balanced truncation with Hankel singular values and error bound",
    "stable model (SS or TF JSON)", run_reduce, [](CLI::App& app, Options& o) {
      app.add_option("--order", o.order, "order of the reduced model")->required();
    });
const bool registered_norm =
    register_lti_command("norm", "H-infinity and H2 norms of a stable LTI model",
                         "stable model (SS or TF JSON)", run_norm, nullptr);

}  // namespace
