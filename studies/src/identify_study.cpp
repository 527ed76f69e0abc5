#include "keelson/studies/identify_study.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/common/path_name.hpp"
#include "keelson/identification/captive.hpp"
#include "keelson/identification/data.hpp"
#include "keelson/identification/mmg_captive.hpp"
#include "keelson/identification/nomoto.hpp"
#include "keelson/identification/output_error.hpp"
#include "keelson/identification/preprocess.hpp"
#include "keelson/modeling/parameters.hpp"
#include "keelson/modeling/simulation.hpp"
#include "keelson/modeling/units.hpp"
#include "keelson/modeling/vehicle.hpp"
#include "keelson/modeling/yaml_input.hpp"
#include "keelson/modeling/yaml_reader.hpp"
#include "progress_meter.hpp"

namespace keelson::studies {

namespace {

using namespace keelson::identification;
namespace fs = std::filesystem;
using modeling::Model;
using modeling::Range;
using nlohmann::json;

using Reader = modeling::YamlReader;

// The names listed under map[key] (none when absent or empty).
std::vector<std::string> listed_names(const Reader& r, const YAML::Node& map,
                                      const std::string& key) {
  const YAML::Node n = map[key];
  if (!n || (n.IsSequence() && n.size() == 0)) return {};
  return r.names(n, key);
}

// The fits check their free names too, but only here are the file and line known.
void check_free_coefficients(const Reader& r, const YAML::Node& free,
                             const modeling::Vehicle& vehicle) {
  for (const auto& item : free)
    if (modeling::fit_parameter_index(vehicle, item.Scalar()) < 0)
      r.fail(item, "free",
             "'" + echo(item.Scalar()) + "' is not a coefficient of vehicle " + vehicle.name +
                 (vehicle.mmg ? " (nor an mmg parameter: mmg.Y_v, mmg.N_r, mmg.t_R, mmg.a_H, "
                                "mmg.x_H_prime, mmg.f_alpha, ...; modeling/parameters.hpp)"
                              : ""));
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
  d.delimiter = r.text(e, "delimiter", field, ",");
  d.skip_lines = r.integer(e, "skip_lines", field, 0, 0, 1'000'000'000);
  d.header = r.flag(e, "header", field, true);
  d.time = r.text(e, "time", field, "");
  d.max_gap_factor = r.number(e, "max_gap_factor", field, 3.0, Range::at_least(1.0));
  // 0: not given (primed columns then name the missing one); given, it must be physical.
  d.rho = r.number(e, "rho", field, 0.0, Range::positive());
  d.reference_length = r.number(e, "reference_length", field, 0.0, Range::positive());
  d.speed_signal = r.text(e, "speed_signal", field, "U");
  if (const YAML::Node s = e["select"]) {
    r.check_keys(s, field + ".select", {"column", "value"});
    d.select_column = r.text(s, "column", field + ".select");
    d.select_value = r.text(s, "value", field + ".select");
  }
  const YAML::Node cols = e["columns"];
  if (!cols || !cols.IsMap()) r.fail(e, field + ".columns", "required mapping of signals");
  for (const auto& kv : cols) {
    const std::string signal = r.key(kv.first, field + ".columns");
    const std::string cf = field + ".columns." + signal;
    r.check_keys(kv.second, cf, {"column", "index", "unit", "scale", "offset", "normalisation"});
    ColumnDescription c;
    c.signal = signal;
    c.column = r.text(kv.second, "column", cf, "");
    c.index = r.integer(kv.second, "index", cf, 0, 1, 1'000'000);
    if (c.column.empty() && c.index <= 0)
      r.fail(kv.second, cf, "give column (header name) or index");
    c.unit = r.text(kv.second, "unit", cf, "");
    check_column_unit(r, kv.second, cf, c, vehicle);
    c.scale = r.number(kv.second, "scale", cf, 1.0);
    c.offset = r.number(kv.second, "offset", cf, 0.0);
    if (kv.second["normalisation"])
      c.normalisation = normalisation(r, kv.second["normalisation"], cf + ".normalisation");
    d.columns.push_back(c);
  }
  Table t = read_table(resolve(dir, r.text(e, "file", field)), d);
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
  // An mmg parameter's standard error is the square root of its variance in the covariance.
  const modeling::Uncertainty& u = v.uncertainty;
  for (size_t i = 0; i < u.names.size(); ++i) {
    const std::string& name = u.names[i];
    const double var = u.covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
    if (name.rfind(modeling::kMmgParameterPrefix, 0) == 0 && var > 0.0 && std::isfinite(var) &&
        std::find(free.begin(), free.end(), name) != free.end())
      out[name] = {*modeling::parameter_value(v, name), scale * std::sqrt(var)};
  }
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

// The study's pieces shared by the three methods.
// One `predict` override: the entry and the file its errors name.
struct PredictEntry {
  std::string origin;  // the entry file, or the spec for a data file
  YAML::Node entry;
  std::string field;       // "--predict FILE"
  std::string trial_name;  // FILE for a data file; "": the entry's own
};

struct Context {
  const YAML::Node& root;
  const Reader& r;
  const fs::path& dir;
  const Model& model;
  const std::vector<std::string>& free;
  bool fix;
  const IdentifiabilityOptions& id;
  IdentifyStudyResult& out;
  std::ostringstream& text;
  const std::vector<PredictEntry>& extra_predict;  // --predict
};

CaptiveOptions captive_options(const Context& c) {
  CaptiveOptions opt;
  opt.free = c.free;
  opt.identifiability = c.id;
  const std::string loss = c.r.text(c.root, "loss", "", "none");
  if (loss == "huber")
    opt.loss = Loss::kHuber;
  else if (loss == "cauchy")
    opt.loss = Loss::kCauchy;
  else if (loss != "none")
    c.r.fail(c.root["loss"], "loss", "expected none, huber or cauchy");
  opt.loss_scale = c.r.number(c.root, "loss_scale", "", 1.0, Range::positive());
  return opt;
}

// As the output-error fit does: fix the last implicated coefficient and refit, until the rest is
// identifiable.
CaptiveFit fit_captive_fixing(const Model& model, const std::vector<CaptiveSample>& samples,
                              CaptiveOptions opt, bool fix, std::vector<std::string>& fixed) {
  CaptiveFit fit = fit_captive(model, samples, opt);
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
  return fit;
}

// The result of a static (captive) fit into the study's output: the estimate, the fitted
// vehicle and one channel per fitted equation.
void report_static_fit(const Context& c, const Estimate& estimate, const modeling::Vehicle& v,
                       size_t samples, const std::vector<ChannelMetrics>& fitted) {
  require_usable(estimate);
  c.out.identified = v;
  c.out.estimate = estimate;
  c.out.json.update(estimate.to_json());
  c.out.json["fixed"] = c.out.fixed;
  c.out.channels = fitted;
  c.text << estimate_text(estimate) << "fit (" << samples << " samples):\n"
         << channels_text(fitted);
  c.out.json["fit"] = {{"channels", channels_json(fitted)}};
}

// The MMG captive fit (mmg_captive.hpp): the samples with the rudder's own force R_X, R_Y and
// the thrust T where the data give them.
void run_mmg_captive(const Context& c) {
  const YAML::Node data = c.root["data"];
  std::vector<MmgCaptiveSample> samples;
  for (size_t k = 0; k < data.size(); ++k) {
    const Table t =
        load_data(c.r, data[k], c.dir, "data[" + std::to_string(k) + "]", c.model.vehicle());
    const std::vector<CaptiveSample> total = captive_samples(c.model, t);
    const auto col = [&](const char* name) {
      return t.has(name)
                 ? t.signal(name)
                 : Eigen::VectorXd::Constant(t.rows(), std::numeric_limits<double>::quiet_NaN());
    };
    const Eigen::VectorXd RX = col("R_X"), RY = col("R_Y"), T = col("T");
    for (size_t i = 0; i < total.size(); ++i) {
      const auto j = static_cast<Eigen::Index>(i);
      samples.push_back({total[i], RX[j], RY[j], T[j]});
    }
  }
  MmgCaptiveOptions opt;
  opt.free = c.free;
  opt.identifiability = c.id;
  const MmgCaptiveFit fit = fit_mmg_captive(c.model, samples, opt);
  std::vector<ChannelMetrics> fitted;
  for (size_t k = 0; k < fit.channels.size(); ++k)
    fitted.push_back({fit.channels[k], fit.rmse[k], fit.r2[k]});
  report_static_fit(c, fit.estimate, fit.vehicle, samples.size(), fitted);
}

void run_captive(const Context& c) {
  if (std::any_of(c.free.begin(), c.free.end(), [](const std::string& n) {
        return n.rfind(modeling::kMmgParameterPrefix, 0) == 0;
      }))
    return run_mmg_captive(c);
  const YAML::Node data = c.root["data"];
  std::vector<CaptiveSample> samples;
  for (size_t k = 0; k < data.size(); ++k) {
    const Table t =
        load_data(c.r, data[k], c.dir, "data[" + std::to_string(k) + "]", c.model.vehicle());
    const std::vector<CaptiveSample> more = captive_samples(c.model, t);
    samples.insert(samples.end(), more.begin(), more.end());
  }
  const CaptiveFit fit =
      fit_captive_fixing(c.model, samples, captive_options(c), c.fix, c.out.fixed);
  std::vector<ChannelMetrics> fitted;
  for (size_t k = 0; k < fit.dofs.size(); ++k)
    fitted.push_back({modeling::kForceNames[fit.dofs[k]], fit.rmse[k], fit.r2[k]});
  report_static_fit(c, fit.estimate, fit.vehicle, samples.size(), fitted);
}

// A mapping of coefficient names to numbers (sigma, start).
std::map<std::string, double> map_of_numbers(const Context& c, const char* key,
                                             const Range& range) {
  std::map<std::string, double> m;
  if (const YAML::Node n = c.root[key])
    for (const auto& kv : c.r.mapping(n, key)) {
      const std::string name = c.r.key(kv.first, key);
      m[name] = c.r.number(kv.second, std::string(key) + "." + name, range);
    }
  return m;
}

void read_bounds(const Context& c, OutputErrorOptions& opt) {
  if (const YAML::Node n = c.root["bounds"])
    for (const auto& kv : c.r.mapping(n, "bounds")) {
      const std::string name = c.r.key(kv.first, "bounds");
      const std::string f = "bounds." + name;
      if (!kv.second.IsSequence() || kv.second.size() != 2)
        c.r.fail(kv.second, f, "expected [lower, upper]");
      opt.bounds[name] = {c.r.number(kv.second[0], f + "[0]"), c.r.number(kv.second[1], f + "[1]")};
      if (!(opt.bounds[name].first < opt.bounds[name].second))
        c.r.fail(kv.second, f, "the lower bound must be below the upper");
    }
}

void read_priors(const Context& c, OutputErrorOptions& opt) {
  const YAML::Node& root = c.root;
  if (const YAML::Node n = root["priors_from"]) {
    // Bayesian / regularised output error: every free coefficient that carries a standard
    // error in an earlier fit (a captive fit's vehicle file) is drawn towards that value.
    const std::string path = resolve(c.dir, c.r.text(root, "priors_from", "", ""));
    const double scale = c.r.number(root, "prior_scale", "", 1.0);
    if (!(scale > 0.0)) c.r.fail(root["prior_scale"], "prior_scale", "must be positive");
    opt.priors = priors_from_vehicle(modeling::load_vehicle(path), c.free, scale);
    if (opt.priors.empty())
      c.r.fail(n, "priors_from",
               "no free coefficient has a standard error in '" + path + "' (nothing to draw on)");
  } else if (root["prior_scale"]) {
    c.r.fail(root["prior_scale"], "prior_scale", "only meaningful with priors_from");
  }
  if (const YAML::Node n = root["priors"])
    for (const auto& kv : c.r.mapping(n, "priors")) {
      const std::string name = c.r.key(kv.first, "priors");
      const std::string f = "priors." + name;
      c.r.check_keys(kv.second, f, {"mean", "standard_deviation"});
      opt.priors[name] = {c.r.number(kv.second["mean"], f + ".mean"),
                          c.r.number(kv.second["standard_deviation"], f + ".standard_deviation",
                                     Range::positive())};
    }
}

OutputErrorOptions output_error_options(const Context& c) {
  OutputErrorOptions opt;
  opt.free = c.free;
  opt.identifiability = c.id;
  opt.fix_unidentifiable = c.fix;
  opt.measured = listed_names(c.r, c.root, "measured");
  // Upper bounds: the work a fit may ask for (docs/identification.md, "Column units and limits").
  opt.segment_samples = c.r.integer(c.root, "segment_samples", "", 20, 2, 1'000'000);
  opt.substeps = c.r.integer(c.root, "substeps", "", 1, 1, 1000);
  opt.max_iterations = c.r.integer(c.root, "max_iterations", "", 100, 1, 100'000);
  opt.continuity_weight =
      c.r.number(c.root, "continuity_weight", "", opt.continuity_weight, Range::positive());
  opt.sigma = map_of_numbers(c, "sigma", Range::positive());  // a standard deviation
  opt.start = map_of_numbers(c, "start", Range::any());
  read_bounds(c, opt);
  read_priors(c, opt);
  return opt;
}

// A trial with what its outputs need: the data's first time, the states the data record and the
// name of its trajectory file.
struct StudyTrial {
  Trial trial;
  Eigen::VectorXd time;               // the data's time at every sample [s]
  std::vector<std::string> recorded;  // states the data give
  std::string file_name;              // one path component (path_name.hpp), distinct per folder
};

// The trajectory file name of a run: its label (the entry's name: or its file's stem) with every
// character a file name may not hold made '_'. The label stays free text; a name that is still
// refused (a Windows device name such as "con", or empty) gets the prefix "run_".
std::string clean_file_name(const std::string& label) {
  std::string s = label.substr(0, kMaxPathComponent - 12);  // room for "run_" and "_2"...
  for (char& ch : s)
    if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
          ch == '_' || ch == '-' || ch == '.' || ch == '+'))
      ch = '_';
  if (!s.empty() && (s[0] == '.' || s[0] == '-')) s[0] = '_';
  if (!path_component_problem(s).empty()) s = "run_" + s;
  return s;
}

// Runs of one output folder (fit/ or predict/) that clean to one file name: the second gets
// "_2", the third "_3", ... (every name is then distinct, so no run's trajectory is lost).
void make_file_names_distinct(std::vector<StudyTrial>& trials) {
  std::set<std::string> taken;
  for (StudyTrial& st : trials) {
    std::string name = st.file_name;
    for (int k = 2; taken.count(name) > 0; ++k) name = st.file_name + "_" + std::to_string(k);
    st.file_name = name;
    taken.insert(name);
  }
}

// `trial_name` (not empty) names the run in the report instead of the entry's name or file.
StudyTrial study_trial(const Context& c, const Reader& r, const YAML::Node& entry,
                       const fs::path& dir, const std::string& f,
                       const std::vector<std::string>& measured,
                       const std::string& trial_name = "") {
  const Table t = load_data(r, entry, dir, f, c.model.vehicle());
  const std::string time = r.text(entry, "time", f, "");
  if (time.empty()) r.fail(entry, f + ".time", "output-error data need a time signal");
  const std::string file = r.text(entry, "file", f);
  StudyTrial st;
  st.trial = make_trial(c.model, t, time, measured,
                        trial_name.empty() ? r.text(entry, "name", f, file) : trial_name);
  st.time = t.signal(time);
  st.trial.t0 = st.time[0];
  for (const std::string& s : c.model.state_names())
    if (t.has(s)) st.recorded.push_back(s);
  st.file_name = clean_file_name(entry["name"] ? st.trial.name : fs::path(file).stem().string());
  return st;
}

std::vector<StudyTrial> trials_of(const Context& c, const YAML::Node& list,
                                  const std::string& field,
                                  const std::vector<std::string>& measured) {
  std::vector<StudyTrial> trials;
  if (list)
    for (size_t k = 0; k < list.size(); ++k)
      trials.push_back(
          study_trial(c, c.r, list[k], c.dir, field + "[" + std::to_string(k) + "]", measured));
  make_file_names_distinct(trials);
  return trials;
}

// The position (track) error of a predicted trial, sqrt(mean(dx^2 + dy^2)) [m], where the data
// record x and y (NaN otherwise: a trial without positions).
double track_rmse(const Model& model, const Trial& trial, const Eigen::MatrixXd& predicted) {
  const int x = model.state_index("x"), y = model.state_index("y");
  if (x < 0 || y < 0 || trial.states.col(x).isZero() || trial.states.col(y).isZero())
    return std::numeric_limits<double>::quiet_NaN();
  const Eigen::ArrayXd d2 = (predicted.col(x) - trial.states.col(x)).array().square() +
                            (predicted.col(y) - trial.states.col(y)).array().square();
  return std::sqrt(d2.mean());
}

// The trajectory file of a run: the simulated states and the recorded inputs at the data's own
// times, the recorded states beside them (measured_<name>).
std::string trajectory_csv(const Model& model, const StudyTrial& st,
                           const Eigen::MatrixXd& predicted) {
  modeling::Trajectory tr;
  tr.state_names = model.state_names();
  tr.input_names = model.input_names();
  for (Eigen::Index k = 0; k < predicted.rows(); ++k) {
    tr.t.push_back(st.time[k]);
    tr.x.push_back(predicted.row(k).transpose());
    tr.u.push_back(st.trial.inputs.row(k).transpose());
  }
  std::vector<modeling::Trajectory::Column> measured;
  for (const std::string& s : st.recorded) {
    const Eigen::VectorXd col = st.trial.states.col(model.state_index(s));
    measured.push_back({"measured_" + s, std::vector<double>(col.data(), col.data() + col.size())});
  }
  return tr.to_csv(measured);
}

// Runs simulated open loop with the identified model from their first sample and scored; their
// trajectories go into the result's files under `folder`. A run whose open-loop simulation
// diverges (what multiple shooting fits through) is reported as such, without a trajectory.
json open_loop_runs(const Context& c, const Model& fitted, const std::vector<StudyTrial>& trials,
                    const std::string& folder, const OutputErrorOptions& opt) {
  json runs = json::array();
  for (const StudyTrial& st : trials) {
    c.text << (folder == "fit" ? "open loop " : "prediction ") << st.trial.name << ":";
    Eigen::MatrixXd predicted;
    try {
      predicted = simulate_trial(fitted, st.trial, opt.substeps);
    } catch (const NumericalError& e) {
      c.text << " " << e.what() << "\n";
      runs.push_back(json::object({{"trial", st.trial.name}, {"diverged", e.what()}}));
      continue;
    }
    const auto metrics = channel_metrics(fitted, st.trial, predicted, opt.measured);
    const std::string file = folder + "/" + st.file_name + ".csv";
    c.out.files[file] = trajectory_csv(fitted, st, predicted);
    json p = {{"trial", st.trial.name}, {"channels", channels_json(metrics)}, {"file", file}};
    c.text << "\n" << channels_text(metrics);
    if (const double track = track_rmse(fitted, st.trial, predicted); std::isfinite(track)) {
      p["track_rmse"] = track;
      c.text << "  track: RMSE " << fmt(track) << " m\n";
    }
    if (folder == "predict") c.out.predictions.push_back({st.trial.name, metrics});
    runs.push_back(p);
  }
  return runs;
}

// The `predict:` runs of the spec and of the --predict overrides.
std::vector<StudyTrial> predict_trials(const Context& c, const std::vector<std::string>& measured) {
  std::vector<StudyTrial> trials = trials_of(c, c.root["predict"], "predict", measured);
  for (const auto& e : c.extra_predict) {
    const Reader r{e.origin};
    trials.push_back(study_trial(c, r, e.entry, fs::path(e.origin).parent_path(), e.field, measured,
                                 e.trial_name));
  }
  make_file_names_distinct(trials);
  return trials;
}

void run_output_error(const Context& c) {
  const OutputErrorOptions opt = output_error_options(c);
  const std::vector<StudyTrial> runs = trials_of(c, c.root["data"], "data", opt.measured);
  const std::vector<StudyTrial> held_out = predict_trials(c, opt.measured);
  std::vector<Trial> trials;
  for (const StudyTrial& st : runs) trials.push_back(st.trial);
  const OutputErrorFit fit = fit_output_error(c.model, trials, opt);
  require_usable(fit.estimate);
  c.out.identified = fit.vehicle;
  c.out.estimate = fit.estimate;
  c.out.fixed = fit.fixed;
  c.out.channels = fit.channels;
  c.out.json.update(fit.estimate.to_json());
  c.out.json["fixed"] = fit.fixed;
  c.out.json["fit"] = {{"channels", channels_json(fit.channels)},
                       {"max_continuity_defect", fit.max_continuity_defect},
                       {"iterations", fit.iterations},
                       {"solver", fit.solver_report}};
  json priors = json::array();
  for (const auto& [name, prior] : opt.priors) {
    priors.push_back(
        {{"name", name}, {"mean", prior.mean}, {"standard_deviation", prior.standard_deviation}});
    c.text << "prior " << name << ": " << fmt(prior.mean) << " +- " << fmt(prior.standard_deviation)
           << "\n";
  }
  c.out.json["priors"] = priors;
  c.text << estimate_text(fit.estimate) << "fit (" << trials.size()
         << " trials, multiple shooting):\n"
         << channels_text(fit.channels);
  const Model fitted(fit.vehicle);
  c.out.json["fitted_runs"] = open_loop_runs(c, fitted, runs, "fit", opt);
  if (c.root["predict"] || !c.extra_predict.empty())
    c.out.json["predictions"] = open_loop_runs(c, fitted, held_out, "predict", opt);
}

SteeringRun steering_run(const Context& c, const YAML::Node& entry, const std::string& f) {
  Table t = load_data(c.r, entry, c.dir, f, c.model.vehicle());
  const std::string time = c.r.text(entry, "time", f, "");
  if (time.empty()) c.r.fail(entry, f + ".time", "Nomoto data need a time signal");
  const Eigen::VectorXd tt = t.signal(time);
  SteeringRun run;
  run.dt = (tt[tt.size() - 1] - tt[0]) / static_cast<double>(tt.size() - 1);
  run.delta = t.signal("delta_r");
  run.r = t.has("r")
              ? t.signal("r")
              : savitzky_golay(unwrap_angle(t.signal("psi")), run.dt,
                               std::max(2, static_cast<int>(std::lround(1.0 / run.dt))), 3, 1);
  return run;
}

void run_nomoto(const Context& c) {
  const YAML::Node data = c.root["data"];
  std::vector<SteeringRun> runs;
  for (size_t k = 0; k < data.size(); ++k)
    runs.push_back(steering_run(c, data[k], "data[" + std::to_string(k) + "]"));
  std::vector<double> start;
  if (const YAML::Node s = c.root["start"]) {
    if (!s.IsSequence()) c.r.fail(s, "start", "expected [K, T] or [K, T1, T2, T3]");
    for (const auto& v : s) start.push_back(c.r.number(v, "start"));
  } else {
    start = {1.0, 10.0};
  }
  const Estimate e = fit_nomoto(runs, start);
  require_usable(e);
  c.out.estimate = e;
  c.out.channels.push_back({"r", e.residual_rms, std::numeric_limits<double>::quiet_NaN()});
  c.out.json.update(e.to_json());
  c.out.json["fit"] = {{"channels", json::array({{{"name", "r"}, {"rmse", e.residual_rms}}})}};
  c.text << estimate_text(e) << "fit: yaw-rate RMSE " << fmt(e.residual_rms) << " rad/s\n";
}

IdentifiabilityOptions identifiability_options(const YAML::Node& root, const Reader& r) {
  IdentifiabilityOptions id;
  if (const YAML::Node n = root["identifiability"]) {
    r.check_keys(n, "identifiability", {"max_condition", "max_correlation"});
    id.max_condition =
        r.number(n, "max_condition", "identifiability", id.max_condition, Range::at_least(1.0));
    id.max_correlation = r.number(n, "max_correlation", "identifiability", id.max_correlation,
                                  {0.0, 1.0, true, false});
  }
  return id;
}

// A data entry's keys other than file and name, as text: what --predict FILE reuses.
std::string entry_mapping(const YAML::Node& entry) {
  YAML::Node copy = YAML::Clone(entry);
  if (copy.IsMap()) {
    copy.remove("file");
    copy.remove("name");
  }
  return YAML::Dump(copy);
}

// The entry of one --predict FILE (SpecOverrides::predict).
PredictEntry predict_entry(const std::string& spec_path, const YAML::Node& root,
                           const std::string& file) {
  const std::string field = "--predict " + echo(file);
  const std::string ext = fs::path(file).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    const YAML::Node entry = modeling::load_yaml_file(file);
    if (!entry.IsMap())
      throw InputError(file + ": " + field +
                       ": expected a mapping (the keys of a data: entry: file, columns, ...)");
    return {file, entry, field, ""};
  }
  const Reader r{spec_path};
  const YAML::Node data = root["data"];
  if (!data || !data.IsSequence() || data.size() == 0)
    r.fail(root, "data",
           "required list of data files (" + field + " reads FILE as they read theirs)");
  for (size_t k = 1; k < data.size(); ++k)
    if (entry_mapping(data[k]) != entry_mapping(data[0]))
      r.fail(data[k], "data[" + std::to_string(k) + "]",
             field + " is ambiguous: data[0] and data[" + std::to_string(k) +
                 "] read their files differently (keys other than file and name); give the run "
                 "as a YAML entry file (--predict ENTRY.yaml with the keys of a data: entry)");
  YAML::Node entry = YAML::Clone(data[0]);
  entry.remove("name");
  entry["file"] = fs::absolute(file).string();
  return {spec_path, entry, field, file};
}

}  // namespace

IdentifyStudy::IdentifyStudy(const std::string& spec_path, const SpecOverrides& overrides)
    : spec_path_(spec_path) {
  root_ = modeling::load_yaml_file(spec_path);
  const Reader r{spec_path};
  r.check_keys(root_, "", kSpecKeys);
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string&>{"output", overrides.output},
        {"vehicle", overrides.vehicle},
        {"priors_from", overrides.priors_from}})
    if (!value.empty()) root_[key] = fs::absolute(value).string();
  predict_ = overrides.predict;
}

IdentifyStudyResult IdentifyStudy::run(const Progress& progress) const {
  const YAML::Node& root = root_;
  const Reader r{spec_path_};
  const fs::path dir = fs::path(spec_path_).parent_path();
  const std::string vehicle_name = r.text(root, "vehicle", "");
  const bool is_path = vehicle_name.find('/') != std::string::npos ||
                       vehicle_name.find(".yaml") != std::string::npos;
  const Model model(modeling::load_vehicle(is_path ? resolve(dir, vehicle_name) : vehicle_name));
  const std::string method = r.text(root, "method", "");
  const std::vector<std::string> free = listed_names(r, root, "free");
  check_free_coefficients(r, root["free"], model.vehicle());
  const bool fix = r.flag(root, "fix_unidentifiable", "", false);
  const IdentifiabilityOptions id = identifiability_options(root, r);
  const YAML::Node data = root["data"];
  if (!data || !data.IsSequence() || data.size() == 0)
    r.fail(root, "data", "required list of data files");
  if (method != "captive" && method != "output-error" && method != "nomoto")
    r.fail(root["method"], "method",
           "expected captive, output-error or nomoto, got '" + echo(method) + "'");
  if (method != "output-error" && (root["predict"] || !predict_.empty()))
    r.fail(root["predict"] ? root["predict"] : root["method"],
           root["predict"] ? "predict" : "method",
           std::string("only an output-error fit predicts runs (") +
               (root["predict"] ? "predict:" : "--predict") + " given with method " + method + ")");
  IdentifyStudyResult out;
  out.method = method;
  out.vehicle = model.vehicle().name;
  out.json["method"] = method;
  out.json["vehicle"] = model.vehicle().name;
  std::ostringstream text;
  text << "keelson identify: " << method << " fit of " << model.vehicle().name << "\n";
  // One unit of work, the fit: its fraction is 0 at the start.
  detail::ProgressMeter(progress, 1.0).stage(method + " fit of " + out.vehicle, 0.0);
  std::vector<PredictEntry> extra_predict;  // after the method check: its message comes first
  for (const std::string& file : predict_)
    extra_predict.push_back(predict_entry(spec_path_, root, file));
  const Context c{root, r, dir, model, free, fix, id, out, text, extra_predict};
  if (method == "captive")
    run_captive(c);
  else if (method == "output-error")
    run_output_error(c);
  else
    run_nomoto(c);  // a Nomoto model is not a vehicle file: no output
  if (out.identified) out.output_path = output_path();
  out.text = text.str();
  out.files["report.txt"] = out.text;
  out.files["report.json"] = out.json.dump(2) + "\n";
  return out;
}

std::string IdentifyStudy::output_path() const {
  const std::string output = Reader{spec_path_}.text(root_, "output", "", "");
  return output.empty() ? "" : resolve(fs::path(spec_path_).parent_path(), output);
}

std::string write_identified_vehicle(const IdentifyStudyResult& r) {
  if (r.output_path.empty() || !r.identified) return "";
  write_file_atomically(r.output_path, modeling::vehicle_to_yaml(*r.identified));
  return r.output_path;
}

}  // namespace keelson::studies
