// Reading controller files, dispatching by kind, the report and the output folder (export.hpp).
#include "keelson/export/export.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "codegen.hpp"
#include "keelson/common/atomic_file.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/json_file.hpp"
#include "keelson/linearize/lti_json.hpp"

namespace keelson::exporting {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

// Per-output limits from the file (a number or null per output) and the options (by name).
VectorXd limits(const json& j, const char* field, const std::vector<std::string>& outputs,
                const std::map<std::string, double>& overrides, double unbounded,
                const std::string& context) {
  const int p = static_cast<int>(outputs.size());
  VectorXd v = VectorXd::Constant(p, unbounded);
  if (j.contains(field)) {
    const json& list = j[field];
    if (!list.is_array() || static_cast<int>(list.size()) != p)
      throw InputError(context + ": " + field + " must be a list of " + std::to_string(p) +
                       " numbers or nulls (one per output)");
    for (int i = 0; i < p; ++i) {
      if (list[i].is_null()) continue;
      if (!list[i].is_number() || !std::isfinite(list[i].get<double>()))
        throw InputError(context + ": " + field + " entry " + std::to_string(i + 1) +
                         " must be a finite number or null");
      v[i] = list[i].get<double>();
    }
  }
  for (const auto& [name, value] : overrides) {
    const auto it = std::find(outputs.begin(), outputs.end(), name);
    if (it == outputs.end())
      throw InputError(context + ": " + field + " names '" + name +
                       "', which is not a controller output");
    v[it - outputs.begin()] = value;
  }
  return v;
}

MatrixXd optional_matrix(const json& j, const char* field, const std::string& context) {
  if (!j.contains(field) || j[field].is_null()) return {};
  const json& rows = j[field];
  const std::string where = context + ": " + field;
  if (!rows.is_array() || rows.empty() || !rows[0].is_array())
    throw InputError(where + " must be a list of rows");
  MatrixXd M(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows[0].size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    if (!rows[i].is_array() || rows[i].size() != rows[0].size())
      throw InputError(where + " row " + std::to_string(i + 1) + " must have " +
                       std::to_string(rows[0].size()) + " numbers");
    for (size_t k = 0; k < rows[i].size(); ++k) {
      if (!rows[i][k].is_number() || !std::isfinite(rows[i][k].get<double>()))
        throw InputError(where + " row " + std::to_string(i + 1) + " entry " +
                         std::to_string(k + 1) + " is not a finite number");
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = rows[i][k].get<double>();
    }
  }
  return M;
}

std::string kind_of(const json& j, const std::string& context) {
  if (!j.is_object())
    throw InputError(context +
                     ": a controller file is a JSON object (state-space JSON, or "
                     "\"type\":\"mpc\"/\"pid\")");
  if (!j.contains("type")) return "state_space";
  if (!j["type"].is_string()) throw InputError(context + ": type must be a string");
  const std::string type = j["type"].get<std::string>();
  if (type == "state_space" || type == "ss") return "state_space";
  if (type == "pid") return type;
  if (type == "mpc")
    throw InputError(context +
                     ": type 'mpc' controllers cannot be exported yet (state_space "
                     "and pid only)");
  throw InputError(context + ": unknown type '" + type + "' (known: state_space, pid)");
}

json file_names(const ExportOptions& options) {
  return {options.name_space + ".hpp", options.name_space + "_selftest.cpp",
          options.name_space + "_export.json"};
}

json report_of(const synthesis::PidControllerConfig& cfg, const ExportOptions& options) {
  json loops = json::array();
  for (const auto& l : cfg.loops) loops.push_back(l.name);
  return {{"kind", "pid"},
          {"namespace", options.name_space},
          {"scalar", options.scalar},
          {"files", file_names(options)},
          {"Ts", cfg.Ts},
          {"loops", loops},
          {"actuators", cfg.actuators},
          {"decoupler", cfg.decoupler.size() > 0},
          {"discretisation",
           {{"method",
             cfg.discretisation == synthesis::Discretisation::tustin ? "tustin" : "backward_euler"},
            {"was_continuous", false}}},
          {"selftest_samples", options.selftest_samples}};
}

json report_of(const DiscreteController& c, const ExportOptions& options) {
  auto bounds = [](const VectorXd& v) {
    json out = json::array();
    for (double x : v) out.push_back(std::isfinite(x) ? json(x) : json(nullptr));
    return out;
  };
  return {{"kind", "state_space"},
          {"namespace", options.name_space},
          {"scalar", options.scalar},
          {"files", file_names(options)},
          {"Ts", c.sys.Ts},
          {"states", c.sys.num_states()},
          {"inputs", c.sys.inputs},
          {"outputs", c.sys.outputs},
          {"u_min", bounds(c.u_min)},
          {"u_max", bounds(c.u_max)},
          {"discretisation",
           {{"was_continuous", c.discretisation.was_continuous},
            {"method", c.discretisation.method},
            {"prewarp_rad_s", c.discretisation.prewarp_rad_s}}},
          {"anti_windup", to_string(c.anti_windup_kind)},
          {"selftest_samples", options.selftest_samples}};
}

}  // namespace

DiscreteController read_state_space_controller(const json& j, const std::string& context,
                                               const ExportOptions& options) {
  const StateSpace sys = lti::lti_from_json(j, context);
  double crossover = 0.0;
  if (j.contains("crossover_rad_s")) {
    if (!j["crossover_rad_s"].is_number() || !(j["crossover_rad_s"].get<double>() > 0.0))
      throw InputError(context + ": crossover_rad_s must be a positive number");
    crossover = j["crossover_rad_s"].get<double>();
  }
  const double inf = std::numeric_limits<double>::infinity();
  const VectorXd u_min = limits(j, "u_min", sys.outputs, options.u_min, -inf, context);
  const VectorXd u_max = limits(j, "u_max", sys.outputs, options.u_max, inf, context);
  return prepare(sys, u_min, u_max, options.anti_windup,
                 optional_matrix(j, "anti_windup_gain", context), options.discretisation, crossover,
                 context);
}

ExportResult export_controller(const json& j, const std::string& context,
                               const ExportOptions& options) {
  detail::check_namespace(options.name_space);
  if (options.scalar != "double" && options.scalar != "float")
    throw InputError("--scalar must be float or double, got '" + options.scalar + "'");
  if (options.selftest_samples < 10) throw InputError("the self-test needs at least 10 samples");
  ExportResult r;
  const json names = file_names(options);
  if (kind_of(j, context) == "pid") {
    const auto cfg = synthesis::pid_controller_config_from_json(j, context);
    synthesis::PidController validated(cfg);  // InputError for what the JSON check leaves
    r.files.push_back({names[0], pid_header(cfg, options)});
    r.files.push_back({names[1], pid_selftest(cfg, options)});
    r.report = report_of(cfg, options);
  } else {
    const DiscreteController c = read_state_space_controller(j, context, options);
    r.files.push_back({names[0], state_space_header(c, options)});
    r.files.push_back({names[1], state_space_selftest(c, options)});
    r.report = report_of(c, options);
  }
  r.files.push_back({names[2], r.report.dump(2) + "\n"});
  return r;
}

ExportResult export_controller_file(const std::string& path, const ExportOptions& options) {
  return export_controller(read_json_file(path), path, options);
}

void write_export(const ExportResult& result, const std::filesystem::path& dir) {
  for (const auto& f : result.files) write_file_atomically(dir / f.name, f.content);
}

}  // namespace keelson::exporting
