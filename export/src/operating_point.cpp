// Reading and checking a controller file's "operating_point" (operating_point.hpp).
#include "keelson/export/operating_point.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "identifiers.hpp"
#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/modeling/units.hpp"

namespace keelson::exporting {

namespace {

using nlohmann::json;

void check_keys(const json& j, const std::set<std::string>& known, const std::string& where) {
  if (!j.is_object()) throw InputError(where + " must be an object");
  for (const auto& [key, value] : j.items()) {
    if (known.count(key)) continue;
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw InputError(where + ": unknown field '" + key + "' (known: " + list + ")");
  }
}

double finite(const json& j, const std::string& where) {
  if (!j.is_number() || !std::isfinite(j.get<double>()))
    throw InputError(where + " must be a finite number");
  return j.get<double>();
}

std::string text(const json& j, const std::string& where) {
  if (!j.is_string()) throw InputError(where + " must be a string");
  const std::string s = j.get<std::string>();
  detail::code_text(where, s);  // it reaches the header's comment
  return s;
}

// The description, a line of the header's comment (identifiers.hpp: the one rule for text that
// reaches generated code), up to 200 characters.
std::string description(const json& j, const std::string& where) {
  if (!j.is_string()) throw InputError(where + " must be a string");
  return detail::comment_text(where + " must be safe in a comment:", j.get<std::string>(), 200);
}

// An absolute limit: null (none) when the deviation limit is infinite, else trim + deviation
// (to rounding: 1e-9 of the largest magnitude involved).
double limit(const json& entry, const char* key, double trim, double deviation,
             const std::string& where) {
  const std::string field = where + "." + key;
  const bool given = entry.contains(key) && !entry[key].is_null();
  if (!std::isfinite(deviation)) {
    if (given)
      throw InputError(field + " must be null: the controller's command is not limited there");
    return deviation;
  }
  if (!given)
    throw InputError(field + " missing: the absolute limit " + format_double(trim + deviation) +
                     " (the controller's limit " + format_double(deviation) + " + trim)");
  const double value = finite(entry[key], field);
  const double scale = std::max({1.0, std::abs(trim), std::abs(value)});
  if (std::abs(value - (trim + deviation)) > 1e-9 * scale)
    throw InputError(field + " = " + format_double(value) + " is not the controller's limit " +
                     format_double(deviation) + " + trim " + format_double(trim) + " = " +
                     format_double(trim + deviation));
  return value;
}

std::vector<TrimmedSignal> signals(const json& op, const char* role,
                                   const std::vector<std::string>& names,
                                   const ControllerSignals* commands, const std::string& where) {
  const std::string field = where + "." + role;
  const json& list = op.contains(role) ? op[role] : json::array();
  if (!list.is_array() || list.size() != names.size()) {
    std::string expected;
    for (const auto& n : names) expected += (expected.empty() ? "" : ", ") + n;
    throw InputError(field + " must list the controller's " + std::to_string(names.size()) + " " +
                     role + " in order (" + (expected.empty() ? "none" : expected) + ")");
  }
  std::vector<TrimmedSignal> out;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string at = field + "[" + std::to_string(i) + "]";
    const json& e = list[i];
    check_keys(e,
               commands ? std::set<std::string>{"name", "unit", "trim", "min", "max"}
                        : std::set<std::string>{"name", "unit", "trim"},
               at);
    for (const char* key : {"name", "unit", "trim"})
      if (!e.contains(key)) throw InputError(at + "." + key + " missing");
    TrimmedSignal s;
    s.name = text(e["name"], at + ".name");
    if (s.name != names[i])
      throw InputError(at + ".name '" + s.name + "' is not the controller's " + role + " '" +
                       names[i] + "'");
    s.unit = text(e["unit"], at + ".unit");
    if (!modeling::find_unit(s.unit))
      throw InputError(at + ".unit: " + modeling::unknown_unit_message(s.unit));
    s.trim = finite(e["trim"], at + ".trim");
    if (commands) {
      s.min = limit(e, "min", s.trim, commands->u_min[static_cast<Eigen::Index>(i)], at);
      s.max = limit(e, "max", s.trim, commands->u_max[static_cast<Eigen::Index>(i)], at);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// The optional facts of where: vehicle (text), speed and depth (finite), current (3 finite).
json where_of(const json& op, const std::string& where) {
  json out = json::object();
  if (op.contains("vehicle")) out["vehicle"] = text(op["vehicle"], where + ".vehicle");
  for (const char* key : {"speed", "depth"})
    if (op.contains(key)) out[key] = finite(op[key], where + "." + key);
  for (const char* key : {"current", "wind"}) {  // water and air velocity
    if (!op.contains(key)) continue;
    const json& c = op[key];
    const std::string at = where + "." + key;
    if (!c.is_array() || c.size() != 3) throw InputError(at + " must be 3 numbers (NED, m/s)");
    for (size_t i = 0; i < 3; ++i) finite(c[i], at + "[" + std::to_string(i) + "]");
    out[key] = c;
  }
  return out;
}

// One actuator of an allocation: a plain name, a known unit, a finite trim within finite or null
// absolute limits (finite for a force allocation, whose actuator may also have a weight, a rate
// limit and a thrust law: force_actuator()).
TrimmedSignal actuator(const json& e, const std::string& at, bool force) {
  check_keys(e,
             force ? std::set<std::string>{"name", "unit", "trim", "min", "max", "weight",
                                           "rate_limit", "thrust"}
                   : std::set<std::string>{"name", "unit", "trim", "min", "max"},
             at);
  for (const char* key : {"name", "unit", "trim", "min", "max"})
    if (!e.contains(key)) throw InputError(at + "." + key + " missing");
  if (force)
    for (const char* key : {"min", "max"})
      if (e[key].is_null())
        throw InputError(at + "." + key +
                         " must be a finite number: the allocation works "
                         "within the actuator's limits");
  TrimmedSignal a;
  a.name = text(e["name"], at + ".name");
  if (detail::code_identifiers(at + ".name", "kActuator_", {a.name})[0] != a.name)
    throw InputError(at + ".name '" + a.name + "' must be a plain name (letters, digits, _)");
  a.unit = text(e["unit"], at + ".unit");
  if (!modeling::find_unit(a.unit))
    throw InputError(at + ".unit: " + modeling::unknown_unit_message(a.unit));
  a.trim = finite(e["trim"], at + ".trim");
  if (!e["min"].is_null()) a.min = finite(e["min"], at + ".min");
  if (!e["max"].is_null()) a.max = finite(e["max"], at + ".max");
  if (!(a.min <= a.trim && a.trim <= a.max))
    throw InputError(at + ": the trim " + format_double(a.trim) + " is not within the limits [" +
                     format_double(a.min) + ", " + format_double(a.max) + "]");
  return a;
}

// The actuators of an allocation, each once.
std::vector<TrimmedSignal> actuators_of(const json& list, const std::string& where, bool force) {
  std::vector<TrimmedSignal> out;
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + ".actuators[" + std::to_string(i) + "]";
    out.push_back(actuator(list[i], at, force));
    if (!names.insert(out.back().name).second)
      throw InputError(at + ".name '" + out.back().name + "' is listed twice");
  }
  return out;
}

void check_virtual_trims(const std::vector<TrimmedSignal>& outputs, const std::string& where) {
  for (const TrimmedSignal& o : outputs)
    if (o.trim != 0.0)
      throw InputError(where + ": the virtual command " + o.name + " has trim " +
                       format_double(o.trim) +
                       "; it is a deviation about the trim, so its trim is 0");
}

constexpr std::array<const char*, 6> kForceComponents = {"X", "Y", "Z", "K", "M", "N"};

double positive(const json& j, const std::string& where) {
  const double v = finite(j, where);
  if (!(v > 0.0)) throw InputError(where + " = " + format_double(v) + " must be > 0");
  return v;
}

// An actuator's "thrust" (required: null for none): the bilinear law, or a K_T table's
// advance speed alone (its coefficients null: the table is the vehicle's; the loops export, the
// allocation header refuses it, codegen_force_allocation.cpp). Every key is required, so that a
// hand-edited file cannot drop one into a default.
std::optional<ThrustLaw> thrust_law(const json& e, const std::string& at) {
  if (!e.contains("thrust")) throw InputError(at + " missing (null: allocated in its own unit)");
  if (e["thrust"].is_null()) return std::nullopt;
  const json& t = e["thrust"];
  check_keys(t, {"model", "T_nn", "T_nn_astern", "T_nVa", "advance_speed"}, at);
  for (const char* key : {"model", "T_nn", "T_nn_astern", "T_nVa", "advance_speed"})
    if (!t.contains(key)) throw InputError(at + "." + key + " missing");
  const std::string model = text(t["model"], at + ".model");
  if (model != "bilinear" && model != "kt_table")
    throw InputError(at + ".model '" + model + "' is not bilinear or kt_table");
  ThrustLaw law;
  law.advance_speed = finite(t["advance_speed"], at + ".advance_speed");
  law.kt_table = model == "kt_table";
  if (law.kt_table) {
    for (const char* key : {"T_nn", "T_nn_astern", "T_nVa"})
      if (!t[key].is_null())
        throw InputError(at + "." + key + " must be null: a kt_table law has no coefficients");
    return law;
  }
  law.T_nn = positive(t["T_nn"], at + ".T_nn");
  if (!t["T_nn_astern"].is_null())
    law.T_nn_astern = positive(t["T_nn_astern"], at + ".T_nn_astern");
  law.T_nVa = finite(t["T_nVa"], at + ".T_nVa");
  return law;
}

// The forces of a force allocation: plain names, each component once, priorities > 0.
void forces_of(const json& list, ForceAllocation& f, const std::string& where) {
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string at = where + ".forces[" + std::to_string(i) + "]";
    const json& e = list[i];
    check_keys(e, {"name", "force", "priority"}, at);
    for (const char* key : {"name", "force", "priority"})
      if (!e.contains(key)) throw InputError(at + "." + key + " missing");
    const std::string name = text(e["name"], at + ".name");
    if (detail::code_identifiers(at + ".name", "kCommand_", {name})[0] != name)
      throw InputError(at + ".name '" + name + "' must be a plain name (letters, digits, _)");
    const std::string c = text(e["force"], at + ".force");
    const auto it = std::find(kForceComponents.begin(), kForceComponents.end(), c);
    if (it == kForceComponents.end())
      throw InputError(at + ".force '" + c + "' is not one of X Y Z K M N");
    const int component = static_cast<int>(it - kForceComponents.begin());
    for (size_t k = 0; k < f.forces.size(); ++k)
      if (f.forces[k] == name || f.components[k] == component)
        throw InputError(at + ": the force " + name + " (" + c + ") is listed twice");
    f.forces.push_back(name);
    f.components.push_back(component);
    f.priorities.conservativeResize(f.priorities.size() + 1);
    f.priorities[f.priorities.size() - 1] = positive(e["priority"], at + ".priority");
  }
}

// "allocation" of a loop on forces (operating_point.hpp): every output is one of the forces, in
// its unit, with trim 0.
Allocation force_allocation_of(const json& j, const std::vector<TrimmedSignal>& outputs,
                               const std::string& where) {
  check_keys(j, {"method", "sample_time", "forces", "actuators", "effectiveness"}, where);
  for (const char* key : {"forces", "actuators", "effectiveness"})
    if (!j.contains(key) || !j[key].is_array() || j[key].empty())
      throw InputError(where + "." + key + " must be a non-empty array");
  Allocation a;
  ForceAllocation& f = a.force.emplace();
  const std::string method = text(j["method"], where + ".method");
  if (method != "qp" && method != "pseudo_inverse")
    throw InputError(where + ".method '" + method + "' is not qp or pseudo_inverse");
  f.qp = method == "qp";
  if (!j.contains("sample_time")) throw InputError(where + ".sample_time missing");
  f.sample_time = positive(j["sample_time"], where + ".sample_time");
  forces_of(j["forces"], f, where);
  a.actuators = actuators_of(j["actuators"], where, true);
  const auto na = static_cast<Eigen::Index>(a.actuators.size());
  f.weights.resize(na);
  f.rate_limits.resize(na);
  for (Eigen::Index i = 0; i < na; ++i) {
    const std::string at = where + ".actuators[" + std::to_string(i) + "]";
    const json& e = j["actuators"][static_cast<size_t>(i)];
    for (const char* key : {"weight", "rate_limit"})  // required: no silent default
      if (!e.contains(key))
        throw InputError(at + "." + key + " missing" + (key[0] == 'r' ? " (null: none)" : ""));
    f.weights[i] = positive(e["weight"], at + ".weight");
    f.rate_limits[i] = e["rate_limit"].is_null() ? std::numeric_limits<double>::infinity()
                                                 : positive(e["rate_limit"], at + ".rate_limit");
    f.thrust.push_back(thrust_law(e, at + ".thrust"));
  }
  const json& rows = j["effectiveness"];
  if (rows.size() != f.forces.size())
    throw InputError(where + ".effectiveness must have one row per force (" +
                     std::to_string(f.forces.size()) + ")");
  f.B.resize(static_cast<Eigen::Index>(f.forces.size()), na);
  for (size_t r = 0; r < rows.size(); ++r) {
    const std::string at = where + ".effectiveness[" + std::to_string(r) + "]";
    if (!rows[r].is_array() || rows[r].size() != a.actuators.size())
      throw InputError(at + " must have one number per actuator (" +
                       std::to_string(a.actuators.size()) + ")");
    for (size_t i = 0; i < a.actuators.size(); ++i)
      f.B(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(i)) =
          finite(rows[r][i], at + "[" + std::to_string(i) + "]");
  }
  for (const TrimmedSignal& o : outputs) {
    const auto it = std::find(f.forces.begin(), f.forces.end(), o.name);
    if (it == f.forces.end())
      throw InputError(where + ": the command " + o.name + " is not one of the forces");
    const bool moment = f.components[static_cast<size_t>(it - f.forces.begin())] >= 3;
    if (o.unit != (moment ? "N m" : "N"))
      throw InputError(where + ": the command " + o.name + " is in [" + o.unit +
                       "], the force's unit is " + (moment ? "N m" : "N"));
  }
  check_virtual_trims(outputs, where);
  return a;
}

// "allocation": the actuators the outputs move and one column of T per output; the outputs
// (virtual commands, deviations by definition) must have trim 0.
Allocation allocation_of(const json& j, const std::vector<TrimmedSignal>& outputs,
                         const std::string& where) {
  if (j.is_object() && j.contains("method")) return force_allocation_of(j, outputs, where);
  check_keys(j, {"actuators", "columns"}, where);
  for (const char* key : {"actuators", "columns"})
    if (!j.contains(key) || !j[key].is_array() || j[key].empty())
      throw InputError(where + "." + key + " must be a non-empty array");
  Allocation a;
  a.actuators = actuators_of(j["actuators"], where, false);
  const json& columns = j["columns"];
  if (columns.size() != outputs.size())
    throw InputError(where + ".columns must have one column per output (" +
                     std::to_string(outputs.size()) + "), got " + std::to_string(columns.size()));
  a.T = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(a.actuators.size()),
                              static_cast<Eigen::Index>(outputs.size()));
  for (size_t k = 0; k < columns.size(); ++k) {
    const std::string at = where + ".columns[" + std::to_string(k) + "]";
    if (!columns[k].is_array() || columns[k].size() != a.actuators.size())
      throw InputError(at + " must have one number per actuator (" +
                       std::to_string(a.actuators.size()) + ")");
    for (size_t i = 0; i < a.actuators.size(); ++i)
      a.T(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) =
          finite(columns[k][i], at + "[" + std::to_string(i) + "]");
    if (a.T.col(static_cast<Eigen::Index>(k)).cwiseAbs().maxCoeff() == 0.0)
      throw InputError(at + " is all zeros: the command " + outputs[k].name + " moves nothing");
  }
  check_virtual_trims(outputs, where);
  return a;
}

json signal_json(const TrimmedSignal& s, bool command) {
  json j = {{"name", s.name}, {"unit", s.unit}, {"trim", s.trim}};
  if (command) {
    j["min"] = std::isfinite(s.min) ? json(s.min) : json(nullptr);
    j["max"] = std::isfinite(s.max) ? json(s.max) : json(nullptr);
  }
  return j;
}

json force_allocation_json(const Allocation& a) {
  const ForceAllocation& f = *a.force;
  json forces = json::array(), actuators = json::array(), rows = json::array();
  for (size_t k = 0; k < f.forces.size(); ++k)
    forces.push_back({{"name", f.forces[k]},
                      {"force", kForceComponents[static_cast<size_t>(f.components[k])]},
                      {"priority", f.priorities[static_cast<Eigen::Index>(k)]}});
  for (size_t i = 0; i < a.actuators.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    json e = signal_json(a.actuators[i], true);
    e["weight"] = f.weights[k];
    e["rate_limit"] = std::isfinite(f.rate_limits[k]) ? json(f.rate_limits[k]) : json(nullptr);
    e["thrust"] = nullptr;
    if (const auto& t = f.thrust[i])
      e["thrust"] = {{"model", t->kt_table ? "kt_table" : "bilinear"},
                     {"T_nn", t->kt_table ? json(nullptr) : json(t->T_nn)},
                     {"T_nn_astern", t->T_nn_astern > 0.0 ? json(t->T_nn_astern) : json(nullptr)},
                     {"T_nVa", t->kt_table ? json(nullptr) : json(t->T_nVa)},
                     {"advance_speed", t->advance_speed}};
    actuators.push_back(e);
  }
  for (Eigen::Index r = 0; r < f.B.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index i = 0; i < f.B.cols(); ++i) row.push_back(f.B(r, i));
    rows.push_back(row);
  }
  return {{"method", f.qp ? "qp" : "pseudo_inverse"},
          {"sample_time", f.sample_time},
          {"forces", forces},
          {"actuators", actuators},
          {"effectiveness", rows}};
}

json allocation_json(const Allocation& a) {
  if (a.force) return force_allocation_json(a);
  json actuators = json::array(), columns = json::array();
  for (const TrimmedSignal& s : a.actuators) actuators.push_back(signal_json(s, true));
  for (Eigen::Index k = 0; k < a.T.cols(); ++k)
    columns.push_back(std::vector<double>(a.T.col(k).data(), a.T.col(k).data() + a.T.rows()));
  return {{"actuators", actuators}, {"columns", columns}};
}

}  // namespace

std::optional<OperatingPoint> read_operating_point(const json& file,
                                                   const ControllerSignals& signals_of,
                                                   const std::string& context) {
  if (!file.is_object() || !file.contains("operating_point")) return std::nullopt;
  const std::string where = context + ": operating_point";
  const json& op = file["operating_point"];
  check_keys(op,
             {"description", "vehicle", "speed", "depth", "current", "wind", "measurements",
              "references", "outputs", "allocation"},
             where);
  if (!op.contains("description")) throw InputError(where + ".description missing");
  OperatingPoint out;
  out.description = description(op["description"], where + ".description");
  out.where = where_of(op, where);
  out.measurements = signals(op, "measurements", signals_of.measurements, nullptr, where);
  out.references = signals(op, "references", signals_of.references, nullptr, where);
  out.outputs = signals(op, "outputs", signals_of.outputs, &signals_of, where);
  if (op.contains("allocation"))
    out.allocation = allocation_of(op["allocation"], out.outputs, where + ".allocation");
  return out;
}

json to_json(const OperatingPoint& op) {
  json j = op.where.is_object() ? op.where : json::object();
  j["description"] = op.description;
  for (const auto& [role, list] :
       {std::pair{"measurements", &op.measurements}, std::pair{"references", &op.references}}) {
    json& a = j[role] = json::array();
    for (const auto& s : *list) a.push_back(signal_json(s, false));
  }
  json& a = j["outputs"] = json::array();
  for (const auto& s : op.outputs) a.push_back(signal_json(s, true));
  if (op.allocation) j["allocation"] = allocation_json(*op.allocation);
  return j;
}

json without_operating_point(const json& file) {
  if (!file.is_object() || !file.contains("operating_point")) return file;
  json copy = file;
  copy.erase("operating_point");
  return copy;
}

}  // namespace keelson::exporting
