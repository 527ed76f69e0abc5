// The operating point of a designed controller (keelson/studies/operating_point.hpp).
#include "keelson/studies/operating_point.hpp"

#include <algorithm>
#include <cmath>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/export/operating_point.hpp"
#include "keelson/modeling/units.hpp"

namespace keelson::studies {

namespace {

using nlohmann::json;

int position(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// {name, unit, trim} of one signal by the rules of the header.
json signal(const VehicleTrim& v, const std::string& name, const std::string& context) {
  auto state = [&](const std::string& x, bool error) -> json {
    const int i = position(v.states, x);
    const modeling::Quantity* q = modeling::signal_quantity(x);
    if (i < 0 || !q) return nullptr;
    return {{"name", name}, {"unit", modeling::si_unit(*q).name}, {"trim", error ? 0.0 : v.x[i]}};
  };
  if (json s = state(name, false); !s.is_null()) return s;
  if (const int j = position(v.inputs, name); j >= 0)
    return {{"name", name}, {"unit", v.input_units[static_cast<size_t>(j)]}, {"trim", v.u[j]}};
  const size_t n = name.size();
  if (n > 4 && name.compare(n - 4, 4, "_ref") == 0)
    if (json s = state(name.substr(0, n - 4), false); !s.is_null()) return s;
  if (n > 2 && name.rfind("e_", 0) == 0)
    if (json s = state(name.substr(2), true); !s.is_null()) return s;
  throw NumericalError(context + ": no trim for the controller signal '" + name +
                       "' (a state, an input, X_ref or e_X of a state)");
}

// The absolute limit of command `name`: the vehicle's where the controller's limit is its
// limit minus the trim, else trim + the controller's (a design's own limit), null if none.
json bound(const VehicleTrim& v, const std::string& name, double deviation, bool upper) {
  if (!std::isfinite(deviation)) return nullptr;
  const int j = position(v.inputs, name);
  if (j < 0) throw NumericalError("the controller command '" + name + "' is not a vehicle input");
  const double absolute = v.u[j] + deviation, vehicle = upper ? v.u_max[j] : v.u_min[j];
  const double scale = std::max({1.0, std::abs(v.u[j]), std::abs(absolute)});
  return std::abs(vehicle - absolute) <= 1e-9 * scale ? vehicle : absolute;
}

// A limit for the operating point's JSON: the number, or null if infinite.
json limit_json(double value) {
  return std::isfinite(value) ? json(value) : json(nullptr);
}

// The unit of a virtual command: that of the actuators its column moves, "1" if they differ.
std::string virtual_unit(const VehicleTrim& v, const Eigen::VectorXd& column) {
  std::string unit;
  for (Eigen::Index i = 0; i < column.size(); ++i) {
    if (column[i] == 0.0) continue;
    const std::string& u = v.input_units[static_cast<size_t>(i)];
    if (!unit.empty() && unit != u) return "1";
    unit = u;
  }
  return unit;
}

// "allocation": the vehicle inputs some column of T moves, and T's rows for them per column.
json allocation_json(const VehicleTrim& v, const Eigen::MatrixXd& T) {
  json actuators = json::array(), columns = json::array();
  std::vector<Eigen::Index> rows;
  for (Eigen::Index i = 0; i < T.rows(); ++i) {
    if (T.row(i).cwiseAbs().maxCoeff() == 0.0) continue;
    rows.push_back(i);
    actuators.push_back({{"name", v.inputs[static_cast<size_t>(i)]},
                         {"unit", v.input_units[static_cast<size_t>(i)]},
                         {"trim", v.u[i]},
                         {"min", limit_json(v.u_min[i])},
                         {"max", limit_json(v.u_max[i])}});
  }
  for (Eigen::Index k = 0; k < T.cols(); ++k) {
    json column = json::array();
    for (const Eigen::Index i : rows) column.push_back(T(i, k));
    columns.push_back(column);
  }
  return {{"actuators", actuators}, {"columns", columns}};
}

// The operating point without its outputs: where, the description, the measurements and the
// references with their units and trims.
json where_and_inputs(const VehicleTrim& vehicle, const exporting::ControllerSignals& s,
                      const std::string& context) {
  json op = vehicle.where;
  op["description"] = vehicle.description;
  for (const auto& [role, names] :
       {std::pair{"measurements", &s.measurements}, std::pair{"references", &s.references}}) {
    json& list = op[role] = json::array();
    for (const auto& name : *names) list.push_back(signal(vehicle, name, context));
  }
  return op;
}

}  // namespace

bool exportable(const json& record) {
  if (!record.is_object() || !record.contains("type")) return record.is_object();
  const json& t = record["type"];
  return t == "state_space" || t == "ss" || t == "pid" || t == "pid_cascade" || t == "mpc";
}

VehicleTrim vehicle_trim(const modeling::Model& model, const linearize::TrimResult& trim) {
  VehicleTrim v;
  v.states = model.state_names();
  v.inputs = model.input_names();
  for (const auto& input : model.vehicle().inputs) v.input_units.push_back(input.unit);
  v.x = trim.x;
  v.u = trim.u;
  v.u_min = model.input_lower();
  v.u_max = model.input_upper();
  const Eigen::Vector3d& c = trim.point.environment.current_n;
  const int iz = position(v.states, "z");
  const double depth = trim.point.depth ? *trim.point.depth : iz >= 0 ? trim.x[iz] : 0.0;
  v.where = {{"vehicle", model.vehicle().name},
             {"speed", trim.point.speed},
             {"depth", depth},
             {"current", {c[0], c[1], c[2]}}};
  v.description = model.vehicle().name + " at " + format_double(trim.point.speed) +
                  " m/s through the water, depth " + format_double(depth) + " m, current [" +
                  format_double(c[0]) + ", " + format_double(c[1]) + ", " + format_double(c[2]) +
                  "] m/s NED";
  // Wind only where there is one: a calm-air operating point reads as before.
  const Eigen::Vector3d& w = trim.point.environment.wind_n;
  if (w.squaredNorm() > 0.0) {
    v.where["wind"] = {w[0], w[1], w[2]};
    v.description += ", wind (air velocity) [" + format_double(w[0]) + ", " + format_double(w[1]) +
                     ", " + format_double(w[2]) + "] m/s NED";
  }
  return v;
}

json operating_point_json(const VehicleTrim& vehicle, const json& record,
                          const std::string& context) {
  const exporting::ControllerSignals s = exporting::controller_signals(record, context);
  json op = where_and_inputs(vehicle, s, context);
  json& outputs = op["outputs"] = json::array();
  for (size_t i = 0; i < s.outputs.size(); ++i) {
    json o = signal(vehicle, s.outputs[i], context);
    const auto k = static_cast<Eigen::Index>(i);
    o["min"] = bound(vehicle, s.outputs[i], s.u_min[k], false);
    o["max"] = bound(vehicle, s.outputs[i], s.u_max[k], true);
    outputs.push_back(o);
  }
  return op;
}

json operating_point_json(const VehicleTrim& vehicle, const json& record,
                          const std::string& context, const Eigen::MatrixXd& allocation) {
  const exporting::ControllerSignals s = exporting::controller_signals(record, context);
  if (allocation.rows() != static_cast<Eigen::Index>(vehicle.inputs.size()) ||
      allocation.cols() != static_cast<Eigen::Index>(s.outputs.size()))
    throw NumericalError(context + ": the allocation is " + std::to_string(allocation.rows()) +
                         " x " + std::to_string(allocation.cols()) +
                         ", expected vehicle inputs x the controller's outputs");
  json op = where_and_inputs(vehicle, s, context);
  json& outputs = op["outputs"] = json::array();
  for (size_t k = 0; k < s.outputs.size(); ++k) {
    const auto j = static_cast<Eigen::Index>(k);
    outputs.push_back({{"name", s.outputs[k]},
                       {"unit", virtual_unit(vehicle, allocation.col(j))},
                       {"trim", 0.0},
                       {"min", limit_json(s.u_min[j])},
                       {"max", limit_json(s.u_max[j])}});
  }
  op["allocation"] = allocation_json(vehicle, allocation);
  return op;
}

json force_operating_point_json(const VehicleTrim& vehicle, const json& record,
                                const std::string& context, const json& allocation) {
  const exporting::ControllerSignals s = exporting::controller_signals(record, context);
  json op = where_and_inputs(vehicle, s, context);
  json& outputs = op["outputs"] = json::array();
  for (size_t k = 0; k < s.outputs.size(); ++k) {
    std::string unit;
    for (const json& f : allocation["forces"])
      if (f["name"] == s.outputs[k]) {
        const std::string c = f["force"].get<std::string>();
        unit = c == "K" || c == "M" || c == "N" ? "N m" : "N";
      }
    if (unit.empty())
      throw NumericalError(context + ": the command " + s.outputs[k] + " is not a force");
    const auto j = static_cast<Eigen::Index>(k);
    outputs.push_back({{"name", s.outputs[k]},
                       {"unit", unit},
                       {"trim", 0.0},
                       {"min", limit_json(s.u_min[j])},
                       {"max", limit_json(s.u_max[j])}});
  }
  op["allocation"] = allocation;
  return op;
}

}  // namespace keelson::studies
