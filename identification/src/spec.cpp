#include "keelson/identification/spec.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/identification/captive.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/identification/nomoto.hpp"
#include "keelson/identification/output_error.hpp"
#include "keelson/identification/preprocess.hpp"
#include "keelson/modeling/units.hpp"
#include "keelson/modeling/vehicle.hpp"
#include "keelson/modeling/yaml_input.hpp"

namespace keelson::identification {

namespace {

namespace fs = std::filesystem;
using modeling::Model;
using modeling::Range;
using nlohmann::json;

// Spec-file access with messages that name the file, line and key.
struct Reader {
  std::string file;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field,
                         const std::string& message) const {
    const int line = node.IsDefined() ? node.Mark().line + 1 : 0;
    std::string where = file;  // appended: ":" + ... trips GCC 12's -Wrestrict false positive
    if (line > 0) where.append(":").append(std::to_string(line));
    throw InputError(where + ": " + echo(field) + ": " + message);
  }
  // A mapping key under `field`: YAML allows a list or a mapping as a key ("? [a]"), no spec
  // field does.
  std::string key(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) {
      const char* kind = node.IsNull() ? "null" : node.IsSequence() ? "a list" : "a mapping";
      fail(node, field.empty() ? "(top level)" : field,
           std::string("a key must be a plain name, not ") + kind);
    }
    return node.Scalar();
  }
  // The entries of a mapping of names (sigma, start, bounds, priors).
  const YAML::Node& mapping(const YAML::Node& node, const std::string& field) const {
    if (!node.IsMap()) fail(node, field, "expected a mapping of names");
    return node;
  }
  void check_keys(const YAML::Node& node, const std::string& field,
                  const std::vector<std::string>& allowed) const {
    if (!node.IsMap()) fail(node, field, "expected a mapping");
    for (const auto& kv : node) {
      const std::string key = this->key(kv.first, field);
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, field.empty() ? key : field + "." + key,
             "unknown key (allowed: " + list + ")");
      }
    }
  }
  // The number at `node`, which must lie in `range` (yaml_input.hpp).
  double number(const YAML::Node& node, const std::string& field,
                const Range& range = Range::any()) const {
    if (!node.IsDefined()) fail(node, field, "required number is missing");
    const std::optional<double> v = modeling::scalar_number(node);
    double parsed = 0.0;  // YAML's .nan and .inf are numbers, but not finite ones
    if (!v && node.IsScalar() && YAML::convert<double>::decode(node, parsed))
      fail(node, field, "must be finite (got '" + echo(node.Scalar()) + "')");
    if (!v)
      fail(node, field,
           "expected a finite number" +
               (node.IsScalar() ? " (got '" + echo(node.Scalar()) + "')" : std::string()));
    if (const auto bad = modeling::range_violation(*v, range)) fail(node, field, *bad);
    return *v;
  }
  double number(const YAML::Node& parent, const std::string& key, const std::string& field,
                double fallback, const Range& range = Range::any()) const {
    const YAML::Node n = parent[key];
    return n ? number(n, field + key, range) : fallback;
  }
  // A whole number in [lo, hi] (hi bounds the work it asks for, e.g. iterations).
  int count(const YAML::Node& parent, const std::string& key, const std::string& field,
            int fallback, int lo, int hi) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    const double v = number(n, field + key, Range::between(lo, hi));
    if (v != std::floor(v)) fail(n, field + key, "must be a whole number");
    return static_cast<int>(v);
  }
  std::string text(const YAML::Node& parent, const std::string& key, const std::string& field,
                   const std::string& fallback) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    if (!n.IsScalar()) fail(n, field + key, "expected text");
    return n.as<std::string>();
  }
  bool flag(const YAML::Node& parent, const std::string& key, const std::string& field,
            bool fallback) const {
    const YAML::Node n = parent[key];
    if (!n) return fallback;
    bool value = fallback;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value))
      fail(n, field + key, "expected true or false");
    return value;
  }
  std::string required_text(const YAML::Node& parent, const std::string& key,
                            const std::string& field) const {
    if (!parent[key]) fail(parent, field + key, "required key is missing");
    return text(parent, key, field, "");
  }
  std::vector<std::string> names(const YAML::Node& parent, const std::string& key,
                                 const std::string& field) const {
    std::vector<std::string> out;
    const YAML::Node n = parent[key];
    if (!n) return out;
    if (!n.IsSequence()) fail(n, field + key, "expected a list of names");
    for (const auto& item : n) {
      if (!item.IsScalar()) fail(item, field + key, "expected a list of names");
      out.push_back(item.Scalar());
    }
    return out;
  }
};

// The fits check their free names too, but only here are the file and line known.
void check_free_coefficients(const Reader& r, const YAML::Node& free,
                             const modeling::Vehicle& vehicle) {
  for (const auto& item : free) {
    const auto& coefficients = vehicle.coefficients;
    if (std::none_of(coefficients.begin(), coefficients.end(),
                     [&](const auto& c) { return c.name == item.Scalar(); }))
      r.fail(item, "free",
             "'" + echo(item.Scalar()) + "' is not a coefficient of vehicle " + vehicle.name);
  }
}

std::string resolve(const fs::path& dir, const std::string& path) {
  const fs::path p(path);
  return p.is_absolute() ? p.string() : (dir / p).lexically_normal().string();
}

Normalisation normalisation(const Reader& r, const YAML::Node& n, const std::string& field) {
  const std::string s = n.IsScalar() ? n.Scalar() : std::string();
  if (s == "none") return Normalisation::kNone;
  if (s == "force_primed") return Normalisation::kForcePrimed;
  if (s == "moment_primed") return Normalisation::kMomentPrimed;
  if (s == "velocity_primed") return Normalisation::kVelocityPrimed;
  if (s == "rate_primed") return Normalisation::kRatePrimed;
  r.fail(n, field, "expected none, force_primed, moment_primed, velocity_primed or rate_primed");
}

const std::vector<std::string> kDataKeys = {
    "file",           "delimiter", "skip_lines", "header",     "time",
    "max_gap_factor", "select",    "columns",    "rho",        "reference_length",
    "speed_signal",   "resample",  "velocities", "trim_start", "name"};

const std::vector<std::string> kSpecKeys = {"vehicle",
                                            "method",
                                            "free",
                                            "output",
                                            "loss",
                                            "loss_scale",
                                            "fix_unidentifiable",
                                            "identifiability",
                                            "data",
                                            "predict",
                                            "measured",
                                            "segment_samples",
                                            "substeps",
                                            "sigma",
                                            "start",
                                            "bounds",
                                            "priors",
                                            "priors_from",
                                            "prior_scale",
                                            "max_iterations",
                                            "continuity_weight"};

// Reads one data entry and applies its preprocessing.
// The unit of a data column: known (units.hpp), of the signal's quantity, and converted to what
// the model reads, the vehicle's declared unit for an input (rpm or rps for a shaft speed), SI
// otherwise. Checked here, where the spec line is known.
void check_column_unit(const Reader& r, const YAML::Node& node, const std::string& field,
                       ColumnDescription& c, const modeling::Vehicle& vehicle) {
  if (const modeling::Input* in = vehicle.find_input(c.signal)) c.target_unit = in->unit;
  if (c.unit.empty()) return;
  try {
    unit_factor(c, field);
  } catch (const InputError& e) {
    r.fail(node["unit"], field + ".unit", e.what());
  }
}

Table load_data(const Reader& r, const YAML::Node& e, const fs::path& dir, const std::string& field,
                const modeling::Vehicle& vehicle) {
  r.check_keys(e, field, kDataKeys);
  DataDescription d;
  d.delimiter = r.text(e, "delimiter", field + ".", ",");
  d.skip_lines = r.count(e, "skip_lines", field + ".", 0, 0, 1'000'000'000);
  d.header = r.flag(e, "header", field + ".", true);
  d.time = r.text(e, "time", field + ".", "");
  d.max_gap_factor = r.number(e, "max_gap_factor", field + ".", 3.0, Range::at_least(1.0));
  // 0: not given (primed columns then name the missing one); given, it must be physical.
  d.rho = r.number(e, "rho", field + ".", 0.0, Range::positive());
  d.reference_length = r.number(e, "reference_length", field + ".", 0.0, Range::positive());
  d.speed_signal = r.text(e, "speed_signal", field + ".", "U");
  if (const YAML::Node s = e["select"]) {
    r.check_keys(s, field + ".select", {"column", "value"});
    d.select_column = r.required_text(s, "column", field + ".select.");
    d.select_value = r.required_text(s, "value", field + ".select.");
  }
  const YAML::Node cols = e["columns"];
  if (!cols || !cols.IsMap()) r.fail(e, field + ".columns", "required mapping of signals");
  for (const auto& kv : cols) {
    const std::string signal = r.key(kv.first, field + ".columns");
    const std::string cf = field + ".columns." + signal;
    r.check_keys(kv.second, cf, {"column", "index", "unit", "scale", "offset", "normalisation"});
    ColumnDescription c;
    c.signal = signal;
    c.column = r.text(kv.second, "column", cf + ".", "");
    c.index = r.count(kv.second, "index", cf + ".", 0, 1, 1'000'000);
    if (c.column.empty() && c.index <= 0)
      r.fail(kv.second, cf, "give column (header name) or index");
    c.unit = r.text(kv.second, "unit", cf + ".", "");
    check_column_unit(r, kv.second, cf, c, vehicle);
    c.scale = r.number(kv.second, "scale", cf + ".", 1.0);
    c.offset = r.number(kv.second, "offset", cf + ".", 0.0);
    if (kv.second["normalisation"])
      c.normalisation = normalisation(r, kv.second["normalisation"], cf + ".normalisation");
    d.columns.push_back(c);
  }
  Table t = read_table(resolve(dir, r.required_text(e, "file", field + ".")), d);
  if (e["resample"] || e["velocities"] || e["trim_start"])
    if (d.time.empty()) r.fail(e, field + ".time", "preprocessing needs the time signal");
  if (e["resample"])
    t = resample(t, d.time, r.number(e["resample"], field + ".resample", Range::positive()));
  if (const YAML::Node v = e["velocities"]) {
    r.check_keys(v, field + ".velocities", {"window", "reference_point"});
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
    if (const YAML::Node p = v["reference_point"]) {
      const std::string f = field + ".velocities.reference_point";
      if (!p.IsSequence() || p.size() != 2) r.fail(p, f, "expected [x, y] in body axes [m]");
      point = {r.number(p[0], f), r.number(p[1], f)};
    }
    add_body_velocities(
        t, d.time, r.number(v, "window", field + ".velocities.", 2.0, Range::positive()), point);
  }
  if (e["trim_start"])
    t = trim_start(t, d.time,
                   r.number(e["trim_start"], field + ".trim_start", Range::non_negative()));
  return t;
}

// One sample per table row. The columns are looked up once, not per row and signal: Table::signal
// copies its column, and a copy per row made reading N rows cost N^2 (1e5 rows: 7 s).
std::vector<CaptiveSample> captive_samples(const Model& model, const Table& t) {
  const auto column = [&](const std::string& name) {
    const auto it = std::find(t.names.begin(), t.names.end(), name);
    return it == t.names.end() ? Eigen::Index{-1} : it - t.names.begin();
  };
  const auto columns = [&](const auto& names) {
    std::vector<Eigen::Index> out;
    for (const auto& name : names) out.push_back(column(name));
    return out;
  };
  const std::vector<Eigen::Index> state = columns(model.state_names());
  const std::vector<Eigen::Index> input = columns(model.input_names());
  const std::vector<Eigen::Index> force = columns(modeling::kForceNames);
  const Eigen::Index U = column("U"), beta = column("beta");
  const bool by_drift = column("u") < 0 && U >= 0 && beta >= 0;
  std::vector<CaptiveSample> out;
  out.reserve(static_cast<size_t>(t.rows()));
  for (Eigen::Index i = 0; i < t.values.rows(); ++i) {
    CaptiveSample s;
    s.x = model.rest_state();
    s.u = Eigen::VectorXd::Zero(model.num_inputs());
    for (size_t k = 0; k < state.size(); ++k)
      if (state[k] >= 0) s.x[static_cast<Eigen::Index>(k)] = t.values(i, state[k]);
    if (by_drift) {  // SNAME / MMG drift angle beta = atan(-v/u)
      s.x[model.state_index("u")] = t.values(i, U) * std::cos(t.values(i, beta));
      if (model.state_index("v") >= 0)
        s.x[model.state_index("v")] = -t.values(i, U) * std::sin(t.values(i, beta));
    }
    for (size_t k = 0; k < input.size(); ++k)
      if (input[k] >= 0) s.u[static_cast<Eigen::Index>(k)] = t.values(i, input[k]);
    for (size_t d = 0; d < 6; ++d)
      if (force[d] >= 0) s.force[static_cast<Eigen::Index>(d)] = t.values(i, force[d]);
    out.push_back(s);
  }
  return out;
}

Trial make_trial(const Model& model, const Table& t, const std::string& time,
                 const std::vector<std::string>& measured, const std::string& name) {
  Trial trial;
  trial.name = name;
  const Eigen::VectorXd tt = t.signal(time);
  trial.dt = (tt[tt.size() - 1] - tt[0]) / static_cast<double>(tt.size() - 1);
  trial.states = Eigen::MatrixXd::Zero(t.rows(), model.num_states());
  trial.inputs.resize(t.rows(), model.num_inputs());
  for (int k = 0; k < model.num_states(); ++k) {
    const std::string& s = model.state_names()[k];
    if (t.has(s)) {
      trial.states.col(k) = t.signal(s);
    } else if (std::find(measured.begin(), measured.end(), s) != measured.end()) {
      t.signal(s);  // throws, naming the missing signal
    }
  }
  for (int k = 0; k < model.num_inputs(); ++k)
    trial.inputs.col(k) = t.signal(model.input_names()[k]);
  return trial;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

std::string estimate_text(const Estimate& e) {
  std::ostringstream s;
  s << "coefficient        value          standard error\n";
  for (size_t j = 0; j < e.names.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    s << "  " << std::left << std::setw(16) << e.names[j] << std::setw(15) << fmt(e.values[i])
      << (std::isfinite(e.standard_errors[i]) ? fmt(e.standard_errors[i]) : "not identifiable")
      << "\n";
  }
  s << "condition number " << fmt(e.condition_number) << "\n";
  for (const auto& w : e.warnings) s << "warning: " << w << "\n";
  return s.str();
}

json channels_json(const std::vector<ChannelMetrics>& channels) {
  json out = json::array();
  for (const auto& c : channels) out.push_back({{"name", c.name}, {"rmse", c.rmse}, {"r2", c.r2}});
  return out;
}

std::string channels_text(const std::vector<ChannelMetrics>& channels) {
  std::string s;
  for (const auto& c : channels)
    s += "  " + c.name + ": RMSE " + fmt(c.rmse) + ", R^2 " + fmt(c.r2) + "\n";
  return s;
}

// Priors (mean = value, standard deviation = scale x standard error) for the free coefficients
// of `v` that have a finite standard error.
std::map<std::string, Prior> priors_from_vehicle(const modeling::Vehicle& v,
                                                 const std::vector<std::string>& free,
                                                 double scale) {
  std::map<std::string, Prior> out;
  for (const auto& c : v.coefficients)
    if (std::isfinite(c.standard_error) && c.standard_error > 0.0 &&
        std::find(free.begin(), free.end(), c.name) != free.end())
      out[c.name] = {c.value, scale * c.standard_error};
  return out;
}

void require_identifiable(const Estimate& e) {
  if (e.identifiable()) return;
  std::string names;
  for (const auto& n : e.unidentifiable) names += (names.empty() ? "" : ", ") + n;
  std::string why;
  for (const auto& w : e.warnings) why += "\n  " + w;
  throw NumericalError("unidentifiable coefficients: " + names + why +
                       "\nfix them in the spec (remove them from free) or set "
                       "fix_unidentifiable: true; no vehicle file was written");
}

// A value or standard error that overflowed (data near the double range: 1.7e308, or 1e160
// whose square is the normal-equation scale) is a numerical failure, never a fitted vehicle.
void require_finite(const Estimate& e) {
  for (Eigen::Index k = 0; k < e.values.size(); ++k) {
    const double se = k < e.standard_errors.size() ? e.standard_errors[k] : 0.0;
    if (std::isfinite(e.values[k]) && std::isfinite(se)) continue;
    throw NumericalError("the fit of " + e.names[static_cast<size_t>(k)] +
                         " is not finite (value " + fmt(e.values[k]) + ", standard error " +
                         fmt(se) +
                         "): the data overflow double precision; rescale the data (units) or "
                         "remove the outlying samples; no vehicle file was written");
  }
  if (!std::isfinite(e.residual_rms))
    throw NumericalError("the fit residual is not finite (RMS " + fmt(e.residual_rms) +
                         "): the data overflow double precision; no vehicle file was written");
}

// Identifiable and finite: what may be written into a vehicle file.
void require_usable(const Estimate& e) {
  require_identifiable(e);
  require_finite(e);
}

}  // namespace

IdentifyResult run_identify_spec(const std::string& spec_path, const SpecOverrides& overrides) {
  YAML::Node root = modeling::load_yaml_file(spec_path);
  const Reader r{spec_path};
  r.check_keys(root, "", kSpecKeys);
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string&>{"output", overrides.output},
        {"vehicle", overrides.vehicle},
        {"priors_from", overrides.priors_from}})
    if (!value.empty()) root[key] = fs::absolute(value).string();
  const fs::path dir = fs::path(spec_path).parent_path();
  const std::string vehicle_name = r.required_text(root, "vehicle", "");
  const bool is_path = vehicle_name.find('/') != std::string::npos ||
                       vehicle_name.find(".yaml") != std::string::npos;
  const Model model(modeling::load_vehicle(is_path ? resolve(dir, vehicle_name) : vehicle_name));
  const std::string method = r.required_text(root, "method", "");
  const std::vector<std::string> free = r.names(root, "free", "");
  check_free_coefficients(r, root["free"], model.vehicle());
  const bool fix = r.flag(root, "fix_unidentifiable", "", false);
  IdentifiabilityOptions id;
  if (const YAML::Node n = root["identifiability"]) {
    r.check_keys(n, "identifiability", {"max_condition", "max_correlation"});
    id.max_condition =
        r.number(n, "max_condition", "identifiability.", id.max_condition, Range::at_least(1.0));
    id.max_correlation = r.number(n, "max_correlation", "identifiability.", id.max_correlation,
                                  {0.0, 1.0, true, false});
  }
  const YAML::Node data = root["data"];
  if (!data || !data.IsSequence() || data.size() == 0)
    r.fail(root, "data", "required list of data files");

  json out;
  out["method"] = method;
  out["vehicle"] = model.vehicle().name;
  std::ostringstream text;
  text << "keelson identify: " << method << " fit of " << model.vehicle().name << "\n";
  modeling::Vehicle identified = model.vehicle();

  if (method == "captive") {
    CaptiveOptions opt;
    opt.free = free;
    opt.identifiability = id;
    const std::string loss = r.text(root, "loss", "", "none");
    if (loss == "huber")
      opt.loss = Loss::kHuber;
    else if (loss == "cauchy")
      opt.loss = Loss::kCauchy;
    else if (loss != "none")
      r.fail(root["loss"], "loss", "expected none, huber or cauchy");
    opt.loss_scale = r.number(root, "loss_scale", "", 1.0, Range::positive());
    std::vector<CaptiveSample> samples;
    for (size_t k = 0; k < data.size(); ++k) {
      const Table t =
          load_data(r, data[k], dir, "data[" + std::to_string(k) + "]", model.vehicle());
      const std::vector<CaptiveSample> more = captive_samples(model, t);
      samples.insert(samples.end(), more.begin(), more.end());
    }
    CaptiveFit fit = fit_captive(model, samples, opt);
    // As the output-error fit does: fix the last implicated coefficient and refit, until the
    // rest is identifiable.
    std::vector<std::string> fixed;
    const std::vector<std::string> first_warnings = fit.estimate.warnings;
    while (!fit.estimate.identifiable() && fix && opt.free.size() > 1) {
      const auto& bad = fit.estimate.unidentifiable;
      auto last = std::find_if(opt.free.rbegin(), opt.free.rend(), [&](const std::string& n) {
        return std::find(bad.begin(), bad.end(), n) != bad.end();
      });
      fixed.push_back(*last);
      opt.free.erase(std::next(last).base());
      fit = fit_captive(model, samples, opt);
    }
    if (!fixed.empty()) {
      fit.estimate.warnings.insert(fit.estimate.warnings.begin(), first_warnings.begin(),
                                   first_warnings.end());
      for (const auto& n : fixed) fit.estimate.warnings.push_back(n + " fixed at its file value");
    }
    require_usable(fit.estimate);
    identified = fit.vehicle;
    out.update(fit.estimate.to_json());
    out["fixed"] = fixed;
    json channels = json::array();
    text << estimate_text(fit.estimate) << "fit (" << samples.size() << " samples):\n";
    for (size_t k = 0; k < fit.dofs.size(); ++k) {
      const std::string name = modeling::kForceNames[fit.dofs[k]];
      channels.push_back({{"name", name}, {"rmse", fit.rmse[k]}, {"r2", fit.r2[k]}});
      text << "  " << name << ": RMSE " << fmt(fit.rmse[k]) << ", R^2 " << fmt(fit.r2[k]) << "\n";
    }
    out["fit"] = {{"channels", channels}};
  } else if (method == "output-error") {
    OutputErrorOptions opt;
    opt.free = free;
    opt.identifiability = id;
    opt.fix_unidentifiable = fix;
    opt.measured = r.names(root, "measured", "");
    // Upper bounds: the work a fit may ask for (docs/identification.md, "Column units and limits").
    opt.segment_samples = r.count(root, "segment_samples", "", 20, 2, 1'000'000);
    opt.substeps = r.count(root, "substeps", "", 1, 1, 1000);
    opt.max_iterations = r.count(root, "max_iterations", "", 100, 1, 100'000);
    opt.continuity_weight =
        r.number(root, "continuity_weight", "", opt.continuity_weight, Range::positive());
    auto map_of_numbers = [&](const char* key, const Range& range) {
      std::map<std::string, double> m;
      if (const YAML::Node n = root[key])
        for (const auto& kv : r.mapping(n, key)) {
          const std::string name = r.key(kv.first, key);
          m[name] = r.number(kv.second, std::string(key) + "." + name, range);
        }
      return m;
    };
    opt.sigma = map_of_numbers("sigma", Range::positive());  // a standard deviation
    opt.start = map_of_numbers("start", Range::any());
    if (const YAML::Node n = root["bounds"])
      for (const auto& kv : r.mapping(n, "bounds")) {
        const std::string name = r.key(kv.first, "bounds");
        const std::string f = "bounds." + name;
        if (!kv.second.IsSequence() || kv.second.size() != 2)
          r.fail(kv.second, f, "expected [lower, upper]");
        opt.bounds[name] = {r.number(kv.second[0], f + "[0]"), r.number(kv.second[1], f + "[1]")};
        if (!(opt.bounds[name].first < opt.bounds[name].second))
          r.fail(kv.second, f, "the lower bound must be below the upper");
      }
    if (const YAML::Node n = root["priors_from"]) {
      // Bayesian / regularised output error: every free coefficient that carries a standard
      // error in an earlier fit (a captive fit's vehicle file) is drawn towards that value.
      const std::string path = resolve(dir, r.text(root, "priors_from", "", ""));
      const double scale = r.number(root, "prior_scale", "", 1.0);
      if (!(scale > 0.0)) r.fail(root["prior_scale"], "prior_scale", "must be positive");
      opt.priors = priors_from_vehicle(modeling::load_vehicle(path), free, scale);
      if (opt.priors.empty())
        r.fail(n, "priors_from",
               "no free coefficient has a standard error in '" + path + "' (nothing to draw on)");
    } else if (root["prior_scale"]) {
      r.fail(root["prior_scale"], "prior_scale", "only meaningful with priors_from");
    }
    if (const YAML::Node n = root["priors"])
      for (const auto& kv : r.mapping(n, "priors")) {
        const std::string name = r.key(kv.first, "priors");
        const std::string f = "priors." + name;
        r.check_keys(kv.second, f, {"mean", "standard_deviation"});
        opt.priors[name] = {r.number(kv.second["mean"], f + ".mean"),
                            r.number(kv.second["standard_deviation"], f + ".standard_deviation",
                                     Range::positive())};
      }
    auto trials_of = [&](const YAML::Node& list, const std::string& field) {
      std::vector<Trial> trials;
      for (size_t k = 0; k < list.size(); ++k) {
        const std::string f = field + "[" + std::to_string(k) + "]";
        const Table t = load_data(r, list[k], dir, f, model.vehicle());
        const std::string time = r.text(list[k], "time", f + ".", "");
        if (time.empty()) r.fail(list[k], f + ".time", "output-error data need a time signal");
        trials.push_back(
            make_trial(model, t, time, opt.measured,
                       r.text(list[k], "name", f + ".", list[k]["file"].as<std::string>())));
      }
      return trials;
    };
    const std::vector<Trial> trials = trials_of(data, "data");
    const OutputErrorFit fit = fit_output_error(model, trials, opt);
    require_usable(fit.estimate);
    identified = fit.vehicle;
    out.update(fit.estimate.to_json());
    out["fixed"] = fit.fixed;
    out["fit"] = {{"channels", channels_json(fit.channels)},
                  {"max_continuity_defect", fit.max_continuity_defect},
                  {"iterations", fit.iterations},
                  {"solver", fit.solver_report}};
    json priors = json::array();
    for (const auto& [name, prior] : opt.priors) {
      priors.push_back(
          {{"name", name}, {"mean", prior.mean}, {"standard_deviation", prior.standard_deviation}});
      text << "prior " << name << ": " << fmt(prior.mean) << " +- " << fmt(prior.standard_deviation)
           << "\n";
    }
    out["priors"] = priors;
    text << estimate_text(fit.estimate) << "fit (" << trials.size()
         << " trials, multiple shooting):\n"
         << channels_text(fit.channels);
    if (const YAML::Node predict = root["predict"]) {
      const Model fitted(identified);
      json predictions = json::array();
      for (const Trial& trial : trials_of(predict, "predict")) {
        const auto metrics = channel_metrics(
            fitted, trial, simulate_trial(fitted, trial, opt.substeps), opt.measured);
        predictions.push_back({{"trial", trial.name}, {"channels", channels_json(metrics)}});
        text << "prediction " << trial.name << ":\n" << channels_text(metrics);
      }
      out["predictions"] = predictions;
    }
  } else if (method == "nomoto") {
    std::vector<SteeringRun> runs;
    for (size_t k = 0; k < data.size(); ++k) {
      const std::string f = "data[" + std::to_string(k) + "]";
      Table t = load_data(r, data[k], dir, f, model.vehicle());
      const std::string time = r.text(data[k], "time", f + ".", "");
      if (time.empty()) r.fail(data[k], f + ".time", "Nomoto data need a time signal");
      const Eigen::VectorXd tt = t.signal(time);
      SteeringRun run;
      run.dt = (tt[tt.size() - 1] - tt[0]) / static_cast<double>(tt.size() - 1);
      run.delta = t.signal("delta_r");
      run.r = t.has("r")
                  ? t.signal("r")
                  : savitzky_golay(unwrap_angle(t.signal("psi")), run.dt,
                                   std::max(2, static_cast<int>(std::lround(1.0 / run.dt))), 3, 1);
      runs.push_back(run);
    }
    std::vector<double> start;
    if (const YAML::Node s = root["start"]) {
      if (!s.IsSequence()) r.fail(s, "start", "expected [K, T] or [K, T1, T2, T3]");
      for (const auto& v : s) start.push_back(r.number(v, "start"));
    } else {
      start = {1.0, 10.0};
    }
    const Estimate e = fit_nomoto(runs, start);
    require_usable(e);
    out.update(e.to_json());
    out["fit"] = {{"channels", json::array({{{"name", "r"}, {"rmse", e.residual_rms}}})}};
    text << estimate_text(e) << "fit: yaw-rate RMSE " << fmt(e.residual_rms) << " rad/s\n";
    return {out, text.str()};  // a Nomoto model is not a vehicle file
  } else {
    r.fail(root["method"], "method",
           "expected captive, output-error or nomoto, got '" + echo(method) + "'");
  }

  const std::string output = r.text(root, "output", "", "");
  if (!output.empty()) {
    const std::string path = resolve(dir, output);
    write_file_atomically(path, modeling::vehicle_to_yaml(identified));
    out["output"] = path;
    text << "wrote " << path << "\n";
  }
  return {out, text.str()};
}

}  // namespace keelson::identification
