// The LTI toolbox on the command line: c2d, d2c, tf, ss, zeros, reduce, norm, dcgain, bode,
// nyquist, step, gram (issues 3, 22 and 27).
//
//   keelson c2d P.json --ts 0.1 --method zoh|foh|tustin [--prewarp W] --json  -> state-space JSON
//   keelson tf P.json --json                   -> {"tf":[[{"num","den"},..],..],"Ts",..}
//   keelson ss TF.json --json                  -> state-space JSON (minimal realisation)
//   keelson zeros P.json [--minimal] --json    -> {"zeros":[[re, im],..],"poles":[[re, im],..],
//                                                  "realisation":"given"|"minimal"}
//   keelson reduce P.json --order K [--method truncate|matchdc]
//                  [--input-weight V.json] [--output-weight W.json] --json
//       -> {"model":{..},"hankel_singular_values":[..],"error_bound":..}
//   keelson modred P.json --eliminate x2,3 [--method matchdc|truncate] --json -> SS JSON
//   keelson norm P.json --json                 -> {"hinf":..,"peak_frequency":..,"h2":..,
//                                                  "linf":..,"linf_peak_frequency":..,"stable":..}
//   keelson d2c P.json --method zoh|foh|tustin [--prewarp W] --json  -> state-space JSON
//   keelson dcgain P.json --json               -> {"dc_gain":[[..]],"infinite":[[i, j],..]}
//   keelson bode P.json (--w W1,W2,.. | --w-min A --w-max B [--points N]) --json
//       -> {"w":[..],"outputs":[..],"inputs":[..],"magnitude":[[[..]]],"magnitude_db":..,
//           "phase_deg":..,"real":..,"imag":..}  (indexed [output][input][frequency])
//   keelson nyquist P.json (--w .. | --w-min A --w-max B [--points N]) [--out F.csv] --json
//       -> {"w":[..],"outputs":[..],"inputs":[..],"real":[[[..]]],"imag":..}
//   keelson step P.json --t-final T [--samples N] [--out F.csv] --json
//       -> {"t":[..],"outputs":[..],"inputs":[..],"y":[[[..]]]}  (indexed [output][input][sample])
//   (bode, nyquist and step --out F.csv: the same data as columns "w"/"t", then per channel
//   "NAME(output/input)" or, for step, "output/input")
//   keelson gram P.json --json                 -> {"controllability":[[..]],"observability":..,
//                                                  "hankel_singular_values":[..]}
// Every model argument accepts the state-space or transfer-function JSON forms (lti_json.hpp) and
// .mat files (lti_mat.hpp).
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "commands.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/lti/lti.hpp"
#include "keelson/lti/lti_json.hpp"
#include "keelson/lti/norms.hpp"
#include "keelson/lti/reduction.hpp"
#include "keelson/lti/transfer_function.hpp"

namespace {

using nlohmann::json;
namespace lti = keelson::lti;
using keelson::cli::finite_or_null;

struct Options {
  std::string model;
  double Ts = 0.0;
  std::string method = "zoh";
  double prewarp = 0.0;
  int order = -1;
  std::vector<double> w;            // bode: the frequencies [rad/s]
  double w_min = 0.0, w_max = 0.0;  // bode: a logarithmic grid instead
  int points = 200;
  bool minimal = false;   // zeros: of the minimal realisation rather than the given one
  std::string reduction;  // reduce: truncate (default) | matchdc; modred: matchdc (default)
  std::vector<std::string> eliminate;       // modred: state names or 1-based indices
  std::string input_weight, output_weight;  // reduce: frequency weights (SS/TF JSON files)
  std::string out;                          // bode, nyquist, step: a CSV of the response
  double t_final = 0.0;                     // step: the end of the response [s]
  int samples = 201;                        // step: points on [0, t_final]
  bool json = false;
};

// "output/input": the channel's name in a CSV header (a response of `output` to `input`).
std::string channel(const lti::StateSpace& sys, int i, int j) {
  std::string name = sys.outputs[static_cast<size_t>(i)];
  name += '/';
  name += sys.inputs[static_cast<size_t>(j)];
  return name;
}

// A CSV of named columns of one length, numbers in round-trip form, written atomically.
void write_columns(const std::string& path, const std::vector<std::string>& names,
                   const std::vector<std::vector<double>>& columns) {
  // Appended piece by piece: GCC 12 -O3 warns falsely on "lit" + std::string (bug 105329).
  std::string csv;
  for (size_t c = 0; c < names.size(); ++c) {
    if (c) csv += ',';
    csv += names[c];
  }
  csv += '\n';
  for (size_t k = 0; !columns.empty() && k < columns[0].size(); ++k) {
    for (size_t c = 0; c < columns.size(); ++c) {
      if (c) csv += ',';
      csv += keelson::format_double(columns[c][k]);
    }
    csv += '\n';
  }
  keelson::write_file_atomically(path, csv);
}

void add_model_argument(CLI::App& app, Options& opts, const char* what) {
  app.add_option("model", opts.model, what)->required();
}

std::string text_of(const json& j) {
  return j.dump(2);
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

lti::Reduction parse_reduction(const std::string& name, lti::Reduction fallback) {
  if (name.empty()) return fallback;
  if (name == "truncate") return lti::Reduction::Truncate;
  if (name == "matchdc") return lti::Reduction::MatchDc;
  throw keelson::InputError("--method: unknown reduction '" + name + "'; use truncate or matchdc");
}

// With --input-weight / --output-weight: frequency-weighted balanced truncation (Enns 1984),
// whose error_bound is null (none exists).
lti::BalancedReduction reduction(const Options& o) {
  const lti::StateSpace sys = lti::load_lti_file(o.model);
  const lti::Reduction method = parse_reduction(o.reduction, lti::Reduction::Truncate);
  if (o.input_weight.empty() && o.output_weight.empty()) return lti::balred(sys, o.order, method);
  if (method != lti::Reduction::Truncate)
    throw keelson::InputError("reduce: --method matchdc is not offered with frequency weights");
  auto weight = [](const std::string& path, int channels) {
    return path.empty() ? std::optional<lti::StateSpace>() : lti::load_lti_file(path, channels);
  };
  const auto V = weight(o.input_weight, sys.num_inputs());
  const auto W = weight(o.output_weight, sys.num_outputs());
  return lti::balred_weighted(sys, o.order, V ? &*V : nullptr, W ? &*W : nullptr);
}

void run_reduce(const Options& o) {
  const lti::BalancedReduction r = reduction(o);
  const Eigen::VectorXd& hsv = r.hankel_singular_values;
  const json out{
      {"model", lti::to_json(r.reduced)},
      {"hankel_singular_values", std::vector<double>(hsv.data(), hsv.data() + hsv.size())},
      {"error_bound", finite_or_null(r.error_bound)}};
  keelson::cli::print_result(out, text_of(out), o.json);
}

// Infinite norms are null in JSON with a "<name>_note" saying why: H-infinity and H2 of an
// unstable model, H2 of a continuous model with D != 0, L-infinity with a pole on the axis.
void run_norm(const Options& o) {
  const keelson::lti::StateSpace sys = lti::load_lti_file(o.model);
  const bool stable = lti::is_stable(sys);
  const lti::HinfNorm linf = lti::linf_norm(sys);
  json out{{"stable", stable},
           {"linf", finite_or_null(linf.value)},
           {"linf_peak_frequency", finite_or_null(linf.peak_frequency)}};
  if (!std::isfinite(linf.value))
    out["linf_note"] = "infinite: a pole on the " +
                       std::string(sys.is_discrete() ? "unit circle" : "imaginary axis") + " at " +
                       keelson::format_double(linf.peak_frequency) + " rad/s";
  // For a stable model the L-infinity norm is the H-infinity norm (the same computation).
  out["hinf"] = stable ? json(linf.value) : json(nullptr);
  out["peak_frequency"] = stable ? out["linf_peak_frequency"] : json(nullptr);
  if (!stable) out["hinf_note"] = "infinite: the model is unstable";
  const bool d_term = !sys.is_discrete() && sys.D.norm() != 0.0;
  out["h2"] = stable && !d_term ? json(lti::h2_norm(sys)) : json(nullptr);
  if (!stable) out["h2_note"] = "infinite: the model is unstable";
  if (stable && d_term) out["h2_note"] = "infinite: D != 0 in a continuous model";
  // "<value> at <w> rad/s", or why it is infinite.
  auto line = [&](const char* label, const char* name, const char* at) {
    std::string text = std::string(label) + " norm ";
    if (out[name].is_null()) return text + out[std::string(name) + "_note"].get<std::string>();
    text += keelson::format_double(out[name].get<double>());
    if (at)
      text += out[at].is_null() ? " as w -> infinity"
                                : " at " + keelson::format_double(out[at].get<double>()) + " rad/s";
    return text;
  };
  const std::string human = line("H-infinity", "hinf", "peak_frequency") + "\n" +
                            line("L-infinity", "linf", "linf_peak_frequency") + "\n" +
                            line("H2", "h2", nullptr);
  keelson::cli::print_result(out, human, o.json);
}

// --eliminate items: a state's name, or its 1-based position (as MATLAB's modred counts).
std::vector<int> state_indices(const lti::StateSpace& sys, const std::vector<std::string>& items) {
  std::vector<int> out;
  for (const std::string& item : items) {
    const auto named = std::find(sys.states.begin(), sys.states.end(), item);
    if (named != sys.states.end()) {
      out.push_back(static_cast<int>(named - sys.states.begin()));
      continue;
    }
    char* end = nullptr;
    const long k = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || k < 1 || k > sys.num_states())
      throw keelson::InputError("--eliminate: '" + item + "' is neither a state name nor a " +
                                "position in 1.." + std::to_string(sys.num_states()));
    out.push_back(static_cast<int>(k - 1));
  }
  return out;
}

void run_modred(const Options& o) {
  lti::StateSpace sys = lti::load_lti_file(o.model);
  lti::assign_default_names(sys);
  const json out = lti::to_json(lti::modred(sys, state_indices(sys, o.eliminate),
                                            parse_reduction(o.reduction, lti::Reduction::MatchDc)));
  keelson::cli::print_result(out, text_of(out), o.json);
}

void run_d2c(const Options& o) {
  const json out =
      lti::to_json(lti::d2c(lti::load_lti_file(o.model), parse_method(o.method), o.prewarp));
  keelson::cli::print_result(out, text_of(out), o.json);
}

json matrix_json(const Eigen::MatrixXd& M) {
  json out = json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(finite_or_null(M(i, j)));
    out.push_back(row);
  }
  return out;
}

// G(0) (discrete: G(1)). An entry whose channel has a pole at s = 0 (z = 1) after removing
// the modes that channel does not see is infinite: null in "dc_gain", listed in "infinite".
void run_dcgain(const Options& o) {
  const lti::StateSpace sys = lti::load_lti_file(o.model);
  const lti::DcGain g = lti::dc_gain_by_channel(sys);
  json infinite = json::array();
  for (const auto& [i, j] : g.infinite) infinite.push_back({i, j});
  const json out{{"dc_gain", matrix_json(g.gain)}, {"infinite", infinite}};
  keelson::cli::print_result(out, text_of(out), o.json);
}

std::vector<double> bode_frequencies(const Options& o) {
  if (!o.w.empty()) {
    if (o.w_min > 0.0 || o.w_max > 0.0)
      throw keelson::InputError("bode: give --w or --w-min/--w-max, not both");
    return o.w;
  }
  if (!(o.w_min > 0.0) || !(o.w_max > o.w_min) || !std::isfinite(o.w_max))
    throw keelson::InputError(
        "bode: give --w W1,W2,.. or 0 < --w-min < --w-max (finite) [rad/s], got --w-min " +
        keelson::format_double(o.w_min) + " --w-max " + keelson::format_double(o.w_max));
  if (o.points < 2 || o.points > 100000)
    throw keelson::InputError("bode: --points must be in [2, 100000], got " +
                              std::to_string(o.points));
  std::vector<double> w;
  for (int k = 0; k < o.points; ++k)
    w.push_back(o.w_min * std::pow(o.w_max / o.w_min, k / (o.points - 1.0)));
  return w;
}

// --out F.csv of bode and nyquist: w, then per channel `columns` (a name and G_ij(jw) -> value).
using ColumnOf = std::pair<std::string, double (*)(std::complex<double>, double)>;
void write_frequency_csv(const Options& o, const lti::StateSpace& sys, const lti::Bode& b,
                         const std::vector<ColumnOf>& columns) {
  std::vector<std::string> names{"w"};
  std::vector<std::vector<double>> values{b.w};
  for (int i = 0; i < sys.num_outputs(); ++i)
    for (int j = 0; j < sys.num_inputs(); ++j)
      for (const auto& [name, value] : columns) {
        std::string column = name;
        column += '(';
        column += channel(sys, i, j);
        column += ')';
        names.push_back(column);
        std::vector<double> v;
        for (size_t k = 0; k < b.w.size(); ++k)
          v.push_back(value(b.response[k](i, j), b.phase[k](i, j)));
        values.push_back(v);
      }
  write_columns(o.out, names, values);
}

double magnitude_of(std::complex<double> g, double) {
  return std::abs(g);
}
double db_of(std::complex<double> g, double) {
  return 20.0 * std::log10(std::abs(g));
}
double phase_deg_of(std::complex<double>, double phase) {
  return phase * 180.0 / M_PI;
}
double real_of(std::complex<double> g, double) {
  return g.real();
}
double imag_of(std::complex<double> g, double) {
  return g.imag();
}

void run_bode(const Options& o) {
  lti::StateSpace sys = lti::load_lti_file(o.model);
  lti::assign_default_names(sys);
  const lti::Bode b = lti::bode(sys, bode_frequencies(o));
  if (!o.out.empty())
    write_frequency_csv(o, sys, b,
                        {{"magnitude", magnitude_of},
                         {"magnitude_db", db_of},
                         {"phase_deg", phase_deg_of},
                         {"real", real_of},
                         {"imag", imag_of}});
  auto channels = [&](auto value) {  // [output][input][frequency]
    json out = json::array();
    for (int i = 0; i < sys.num_outputs(); ++i) {
      json row = json::array();
      for (int j = 0; j < sys.num_inputs(); ++j) {
        json series = json::array();
        for (size_t k = 0; k < b.w.size(); ++k) series.push_back(value(k, i, j));
        row.push_back(series);
      }
      out.push_back(row);
    }
    return out;
  };
  const json out{
      {"w", b.w},
      {"outputs", sys.outputs},
      {"inputs", sys.inputs},
      {"magnitude", channels([&](size_t k, int i, int j) { return b.magnitude[k](i, j); })},
      {"magnitude_db", channels([&](size_t k, int i, int j) {
         return finite_or_null(20.0 * std::log10(b.magnitude[k](i, j)));
       })},
      {"phase_deg",
       channels([&](size_t k, int i, int j) { return b.phase[k](i, j) * 180.0 / M_PI; })},
      {"real", channels([&](size_t k, int i, int j) { return b.response[k](i, j).real(); })},
      {"imag", channels([&](size_t k, int i, int j) { return b.response[k](i, j).imag(); })}};
  keelson::cli::print_result(out, text_of(out), o.json);
}

// G(jw) on the grid of bode, the Nyquist curve for w >= 0 (its mirror for w < 0 is the complex
// conjugate): {"w","outputs","inputs","real","imag"}, indexed [output][input][frequency].
void run_nyquist(const Options& o) {
  lti::StateSpace sys = lti::load_lti_file(o.model);
  lti::assign_default_names(sys);
  const lti::Bode b = lti::bode(sys, bode_frequencies(o));
  if (!o.out.empty()) write_frequency_csv(o, sys, b, {{"real", real_of}, {"imag", imag_of}});
  json re = json::array(), im = json::array();
  for (int i = 0; i < sys.num_outputs(); ++i) {
    json re_row = json::array(), im_row = json::array();
    for (int j = 0; j < sys.num_inputs(); ++j) {
      json r = json::array(), m = json::array();
      for (size_t k = 0; k < b.w.size(); ++k) {
        r.push_back(b.response[k](i, j).real());
        m.push_back(b.response[k](i, j).imag());
      }
      re_row.push_back(r);
      im_row.push_back(m);
    }
    re.push_back(re_row);
    im.push_back(im_row);
  }
  const json out{
      {"w", b.w}, {"outputs", sys.outputs}, {"inputs", sys.inputs}, {"real", re}, {"imag", im}};
  const std::string human = o.out.empty() ? text_of(out)
                                          : "Nyquist curve at " + std::to_string(b.w.size()) +
                                                " frequencies written to " + o.out;
  keelson::cli::print_result(out, human, o.json);
}

// The unit step on each input (lti::step: exact at the samples): {"t","outputs","inputs","y"},
// y indexed [output][input][sample]; --out F.csv: t, then one column "output/input" a channel.
void run_step(const Options& o) {
  if (!(o.t_final > 0.0) || !std::isfinite(o.t_final))
    throw keelson::InputError("step: --t-final must be a positive, finite time [s], got " +
                              keelson::format_double(o.t_final));
  if (o.samples < 2 || o.samples > 1000000)
    throw keelson::InputError("step: --samples must be in [2, 1000000], got " +
                              std::to_string(o.samples));
  lti::StateSpace sys = lti::load_lti_file(o.model);
  lti::assign_default_names(sys);
  const lti::Response r = lti::step(sys, o.t_final, o.samples);
  std::vector<std::string> names{"t"};
  std::vector<std::vector<double>> columns{r.t};
  json y = json::array();
  for (int i = 0; i < sys.num_outputs(); ++i) {
    json row = json::array();
    for (int j = 0; j < sys.num_inputs(); ++j) {
      std::vector<double> v;
      for (const Eigen::MatrixXd& yk : r.y) v.push_back(yk(i, j));
      row.push_back(v);
      names.push_back(channel(sys, i, j));
      columns.push_back(std::move(v));
    }
    y.push_back(row);
  }
  if (!o.out.empty()) write_columns(o.out, names, columns);
  const json out{{"t", r.t}, {"outputs", sys.outputs}, {"inputs", sys.inputs}, {"y", y}};
  const std::string human = o.out.empty() ? text_of(out)
                                          : "step response at " + std::to_string(r.t.size()) +
                                                " samples written to " + o.out;
  keelson::cli::print_result(out, human, o.json);
}

void run_gram(const Options& o) {
  const lti::Gramians g = lti::gramians(lti::load_lti_file(o.model));
  const Eigen::VectorXd& hsv = g.hankel_singular_values;
  const json out{
      {"controllability", matrix_json(g.controllability)},
      {"observability", matrix_json(g.observability)},
      {"hankel_singular_values", std::vector<double>(hsv.data(), hsv.data() + hsv.size())}};
  keelson::cli::print_result(out, text_of(out), o.json);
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
      app.add_option("--method", o.reduction,
                     "truncate (default) or matchdc (residualise: keeps the DC gain)");
      app.add_option("--input-weight", o.input_weight,
                     "frequency weight V on the inputs (Enns: W (G - G_r) V small), SS/TF JSON");
      app.add_option("--output-weight", o.output_weight,
                     "frequency weight W on the outputs, SS/TF JSON");
    });
const bool registered_modred = register_lti_command(
    "modred", "remove given states, residualised (matchdc, keeps the DC gain) or truncated",
    "model (SS or TF JSON)", run_modred, [](CLI::App& app, Options& o) {
      app.add_option("--eliminate", o.eliminate, "states to remove: names or 1-based positions")
          ->required()
          ->delimiter(',');
      app.add_option("--method", o.reduction, "matchdc (default) or truncate");
    });
const bool registered_d2c = register_lti_command(
    "d2c", "continuous model of a discrete one (zoh, foh, tustin: the inverse of c2d)",
    "discrete model (SS or TF JSON)", run_d2c, [](CLI::App& app, Options& o) {
      app.add_option("--method", o.method, "zoh, foh or tustin (default zoh)");
      app.add_option("--prewarp", o.prewarp, "tustin prewarp frequency [rad/s], as in c2d");
    });
const bool registered_dcgain =
    register_lti_command("dcgain", "steady-state gain G(0) (discrete G(1)); null where infinite",
                         "model (SS or TF JSON)", run_dcgain, nullptr);
// The frequencies of bode and nyquist: a list, or a logarithmic grid (bode_frequencies).
void add_frequency_options(CLI::App& app, Options& o) {
  app.add_option("--w", o.w, "frequencies [rad/s], comma-separated")->delimiter(',');
  app.add_option("--w-min", o.w_min, "lowest frequency of a logarithmic grid [rad/s]");
  app.add_option("--w-max", o.w_max, "highest frequency of the grid [rad/s]");
  app.add_option("--points", o.points, "points of the grid (default 200)");
}

const bool registered_bode = register_lti_command(
    "bode", "magnitude and continuous phase (and G itself) at given frequencies",
    "model (SS or TF JSON, .mat)", run_bode, [](CLI::App& app, Options& o) {
      add_frequency_options(app, o);
      app.add_option("--out", o.out,
                     "also write a CSV: w, then magnitude, magnitude_db, "
                     "phase_deg, real, imag of each channel output/input");
    });
const bool registered_nyquist = register_lti_command(
    "nyquist", "the Nyquist curve G(jw), w >= 0, at given frequencies",
    "model (SS or TF JSON, .mat)", run_nyquist, [](CLI::App& app, Options& o) {
      add_frequency_options(app, o);
      app.add_option("--out", o.out, "also write a CSV: w, then real, imag of each channel");
    });
const bool registered_step = register_lti_command(
    "step", "unit step response of each input channel", "model (SS or TF JSON, .mat)", run_step,
    [](CLI::App& app, Options& o) {
      app.add_option("--t-final", o.t_final, "end of the response [s]")->required();
      app.add_option("--samples", o.samples, "samples on [0, t-final] (default 201)");
      app.add_option("--out", o.out, "also write a CSV: t, then one column output/input each");
    });
const bool registered_gram =
    register_lti_command("gram", "controllability and observability Gramians of a stable model",
                         "stable model (SS or TF JSON)", run_gram, nullptr);
const bool registered_norm = register_lti_command(
    "norm", "H-infinity, L-infinity and H2 norms (infinite ones: null, with why)",
    "model (SS or TF JSON)", run_norm, nullptr);

}  // namespace
