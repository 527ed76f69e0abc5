// Reading and writing vehicle files (see vehicle.hpp for the format's conventions).
#include "keelson/modeling/vehicle.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "keelson/common/error.hpp"
#include "keelson/common/format.hpp"
#include "keelson/common/input_text.hpp"
#include "keelson/modeling/expression.hpp"
#include "keelson/modeling/mmg.hpp"
#include "keelson/modeling/parameters.hpp"
#include "keelson/modeling/rigid_body.hpp"
#include "keelson/modeling/units.hpp"
#include "keelson/modeling/yaml_input.hpp"
#include "keelson/modeling/yaml_reader.hpp"
#include "mmg_fields.hpp"
#include "vehicle_symbols.hpp"

namespace keelson::modeling {

namespace detail {
const std::map<std::string, std::string>& builtin_vehicle_files();  // generated at build time
}

int Coefficient::equation() const {
  static const std::string letters = "XYZKMN";
  const size_t i = name.empty() ? std::string::npos : letters.find(name[0]);
  return i == std::string::npos ? -1 : static_cast<int>(i);
}

bool Vehicle::models(int dof) const {
  return std::find(dofs.begin(), dofs.end(), dof) != dofs.end();
}

const Input* Vehicle::find_input(const std::string& input_name) const {
  for (const Input& in : inputs)
    if (in.name == input_name) return &in;
  return nullptr;
}

int Vehicle::find_propeller(const std::string& propeller_name) const {
  for (size_t k = 0; k < propellers.size(); ++k)
    if (propellers[k].name == propeller_name) return static_cast<int>(k);
  return -1;
}

namespace {

using Reader = YamlReader;

// The 3-vector map[key] ([x, y, z]), zero when absent.
Eigen::Vector3d vector3(const Reader& r, const YAML::Node& map, const std::string& key,
                        const std::string& parent) {
  const YAML::Node node = map[key];
  if (!node) return Eigen::Vector3d::Zero();
  const std::string field = Reader::join(parent, key);
  if (!node.IsSequence() || node.size() != 3)
    r.fail(node, field, "expected a list of 3 numbers [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i)
    v[i] = r.number(node[i], Reader::index(field, static_cast<std::size_t>(i)));
  return v;
}

int dof_from_name(const Reader& r, const YAML::Node& node, const std::string& field) {
  const std::string name = node.Scalar();
  for (int i = 0; i < 6; ++i)
    if (name == kDofNames[static_cast<size_t>(i)]) return i;
  r.fail(node, field,
         "unknown degree of freedom '" + echo(name) +
             "' (known: surge, sway, heave, roll, pitch, yaw)");
}

// Added-mass derivative name, e.g. "Zqdot" -> (row 2, column 4).
std::optional<std::pair<int, int>> added_mass_index(const std::string& name) {
  static const std::string forces = "XYZKMN";
  if (name.size() != 5 || name.substr(2) != "dot") return std::nullopt;
  const size_t row = forces.find(name[0]);
  size_t col = std::string::npos;
  for (size_t j = 0; j < 6; ++j)
    if (name[1] == kVelocityNames[j][0]) col = j;
  if (row == std::string::npos || col == std::string::npos) return std::nullopt;
  return std::make_pair(static_cast<int>(row), static_cast<int>(col));
}

void read_header(const Reader& r, const YAML::Node& root, Vehicle& v) {
  v.name = r.text(root, "name", "");
  v.description = r.text(root, "description", "", std::string());
  v.source = r.text(root, "source", "", std::string());
  if (const YAML::Node notes = root["notes"]) {
    if (!notes.IsSequence()) r.fail(notes, "notes", "expected a list of text lines");
    for (const auto& n : notes) {
      // "- Speed: 2 m/s" is a mapping in YAML, not the text it looks like.
      if (!n.IsScalar())
        r.fail(n, "notes", "each note must be one line of text; quote a note that holds ': '");
      v.notes.push_back(n.Scalar());
    }
  }
  if (const YAML::Node dofs = root["dofs"]) {
    if (!dofs.IsSequence() || dofs.size() == 0)
      r.fail(dofs, "dofs", "expected a list such as [surge, sway, yaw]");
    v.dofs.clear();
    for (size_t i = 0; i < dofs.size(); ++i) {
      const int d = dof_from_name(r, dofs[i], "dofs[" + std::to_string(i) + "]");
      if (v.models(d)) r.fail(dofs[i], "dofs", std::string("'") + kDofNames[d] + "' listed twice");
      v.dofs.push_back(d);
    }
    std::sort(v.dofs.begin(), v.dofs.end());
  }
  const std::string kin = r.text(root, "kinematics", "", std::string("euler"));
  if (kin == "euler") {
    v.kinematics = Kinematics::kEuler;
  } else if (kin == "quaternion") {
    v.kinematics = Kinematics::kQuaternion;
    if (v.dofs.size() != 6)
      r.fail(root["kinematics"], "kinematics",
             "quaternion kinematics needs all six degrees of freedom");
  } else {
    r.fail(root["kinematics"], "kinematics",
           "expected 'euler' or 'quaternion', got '" + echo(kin) + "'");
  }
  if (const YAML::Node c = root["constants"]) {
    r.check_keys(c, "constants", {"rho", "g"});
    v.rho = r.number(c, "rho", "constants", 1025.0, Range::positive());
    v.g = r.number(c, "g", "constants", 9.81, Range::positive());
  }
  if (const YAML::Node ref = root["reference"]) {
    r.check_keys(ref, "reference", {"L", "U"});
    v.L = r.number(ref, "L", "reference");
    if (v.L <= 0.0) r.fail(ref["L"], "reference.L", "must be positive");
    const YAML::Node U = ref["U"];
    if (!U || U.Scalar() == "total") {
      v.U_ref.reset();
    } else {
      v.U_ref = r.number(U, "reference.U");
      if (*v.U_ref <= 0.0) r.fail(U, "reference.U", "must be positive or 'total'");
    }
  }
}

void read_mass(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node mass = root["mass"];
  if (!mass) r.fail(root, "mass", "required section is missing");
  r.check_keys(mass, "mass", {"m", "inertia", "r_G", "r_B", "W", "B"});
  v.m = r.number(mass, "m", "mass", std::nullopt, Range::positive());
  const YAML::Node I = mass["inertia"];
  if (!I) r.fail(mass, "mass.inertia", "required field is missing");
  r.check_keys(I, "mass.inertia", {"Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"});
  const double Ixx = r.number(I, "Ixx", "mass.inertia"), Iyy = r.number(I, "Iyy", "mass.inertia"),
               Izz = r.number(I, "Izz", "mass.inertia"),
               Ixy = r.number(I, "Ixy", "mass.inertia", 0.0),
               Ixz = r.number(I, "Ixz", "mass.inertia", 0.0),
               Iyz = r.number(I, "Iyz", "mass.inertia", 0.0);
  // Fossen (2011) eq. 3.34: I_b = [Ix -Ixy -Ixz; -Iyx Iy -Iyz; -Izx -Izy Iz].
  v.inertia << Ixx, -Ixy, -Ixz, -Ixy, Iyy, -Iyz, -Ixz, -Iyz, Izz;
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(v.inertia).eigenvalues().minCoeff() <= 0.0)
    r.fail(I, "mass.inertia", "the inertia tensor is not positive definite");
  v.r_G = vector3(r, mass, "r_G", "mass");
  v.r_B = vector3(r, mass, "r_B", "mass");
  v.W = r.number(mass, "W", "mass", v.m * v.g, Range::positive());
  v.B = r.number(mass, "B", "mass", v.W, Range::non_negative());
}

double primed_added_mass_scale(const Vehicle& v, int row, int col) {
  // SNAME (1950): linear-linear derivatives scale by 1/2 rho L^3, mixed by L^4, angular by L^5.
  const int k = 3 + (row >= 3 ? 1 : 0) + (col >= 3 ? 1 : 0);
  return 0.5 * v.rho * std::pow(v.L, k);
}

// Fossen: M_A = -[X_udot X_vdot ...; ...]: the derivative is the negated added mass.
void store_added_mass(Vehicle& v, std::pair<int, int> index, double value) {
  const double scale =
      v.added_mass_primed ? primed_added_mass_scale(v, index.first, index.second) : 1.0;
  v.M_A(index.first, index.second) = -value * scale;
}

void read_added_mass(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node am = root["added_mass"];
  if (!am) return;
  r.check_keys(am, "added_mass", {"form", "coriolis", "derivatives"});
  const std::string form = r.text(am, "form", "added_mass", std::string("dimensional"));
  if (form != "dimensional" && form != "primed")
    r.fail(am["form"], "added_mass.form", "expected 'dimensional' or 'primed'");
  v.added_mass_primed = form == "primed";
  if (v.added_mass_primed && v.L <= 0.0)
    r.fail(am["form"], "added_mass.form", "primed derivatives need reference.L");
  const std::string cor = r.text(am, "coriolis", "added_mass", std::string("computed"));
  if (cor == "computed") {
    v.added_mass_coriolis = AddedMassCoriolis::kComputed;
  } else if (cor == "terms") {
    v.added_mass_coriolis = AddedMassCoriolis::kTerms;
  } else {
    r.fail(am["coriolis"], "added_mass.coriolis",
           "expected 'computed' (Fossen C_A from M_A) or 'terms' (given as coefficients)");
  }
  const YAML::Node d = am["derivatives"];
  if (!d) return;
  if (!d.IsMap()) r.fail(d, "added_mass.derivatives", "expected a mapping such as {Xudot: -0.93}");
  for (const auto& kv : d) {
    const std::string name = r.key(kv.first, "added_mass.derivatives");
    const auto index = added_mass_index(name);
    if (!index)
      r.fail(kv.first, "added_mass.derivatives." + name,
             "not an added-mass derivative name (expected e.g. Xudot, Yrdot, Nvdot)");
    const double value = r.number(kv.second, "added_mass.derivatives." + name);
    v.added_mass_derivatives.emplace_back(name, value);
    store_added_mass(v, *index, value);
  }
}

void read_coefficients(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node hd = root["hydrodynamics"];
  if (!hd) return;
  r.check_keys(hd, "hydrodynamics", {"form", "coefficients"});
  const std::string form = r.text(hd, "form", "hydrodynamics", std::string("dimensional"));
  if (form != "dimensional" && form != "primed")
    r.fail(hd["form"], "hydrodynamics.form", "expected 'dimensional' or 'primed'");
  v.primed = form == "primed";
  if (v.primed && v.L <= 0.0)
    r.fail(hd["form"], "hydrodynamics.form",
           "primed coefficients need reference.L (and reference.U)");
  const YAML::Node cs = hd["coefficients"];
  if (!cs) return;
  if (!cs.IsMap()) r.fail(cs, "hydrodynamics.coefficients", "expected a mapping of coefficients");
  for (const auto& kv : cs) {
    Coefficient c;
    c.name = r.key(kv.first, "hydrodynamics.coefficients");
    const std::string field = "hydrodynamics.coefficients." + c.name;
    if (c.equation() < 0)
      r.fail(
          kv.first, field,
          "a coefficient name must start with X, Y, Z, K, M or N (the force or moment it adds to)");
    r.check_keys(kv.second, field, {"value", "term", "standard_error"});
    c.value = r.number(kv.second, "value", field);
    c.term = r.text(kv.second, "term", field);
    if (kv.second["standard_error"])
      c.standard_error =
          r.number(kv.second, "standard_error", field, std::nullopt, Range::non_negative());
    v.coefficients.push_back(c);
  }
}

// The input's `unit` (default rad) from the closed list of units.hpp. A shaft speed stays in
// its declared rps or rpm (the thrust coefficients are per rps^2 or rpm^2); any other unit is
// converted to SI, with the limits: `unit: deg, max: 25` is stored as max 25 pi / 180 rad.
// Returns the factor applied (for the rate limit, in the same unit per second).
double read_input_unit(const Reader& r, const YAML::Node& node, const std::string& field,
                       Input& in) {
  const std::string name = r.text(node, "unit", field, std::string("rad"));
  const YAML::Node at = node["unit"] ? node["unit"] : node;
  const Unit* unit = find_unit(name);
  if (!unit) r.fail(at, field + ".unit", unknown_unit_message(name));
  if (name == "rps" || name == "rpm") {
    in.unit = name;
    return 1.0;
  }
  const Unit& si = si_unit(unit->quantity);
  const double factor = conversion_factor(*unit, si, field);
  in.min *= factor;
  in.max *= factor;
  in.unit = si.name;
  return factor;
}

void read_inputs(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node ins = root["inputs"];
  if (!ins) return;
  if (!ins.IsMap()) r.fail(ins, "inputs", "expected a mapping of input names");
  for (const auto& kv : ins) {
    Input in;
    in.name = r.key(kv.first, "inputs");
    const std::string field = "inputs." + in.name;
    r.check_keys(kv.second, field, {"min", "max", "unit", "actuator"});
    in.min = r.number(kv.second, "min", field);
    in.max = r.number(kv.second, "max", field);
    if (!(in.min < in.max)) r.fail(kv.second, field, "min must be below max");
    const double factor = read_input_unit(r, kv.second, field, in);
    if (const YAML::Node a = kv.second["actuator"]) {
      r.check_keys(a, field + ".actuator", {"time_constant", "rate_limit"});
      Actuator act;
      act.time_constant =
          r.number(a, "time_constant", field + ".actuator", std::nullopt, Range::positive());
      act.rate_limit =
          factor * r.number(a, "rate_limit", field + ".actuator",
                            std::numeric_limits<double>::infinity(), Range::positive());
      in.actuator = act;
    }
    v.inputs.push_back(in);
  }
}

// A sign factor (roll_sign, deflection_sign): exactly 1 or -1.
double sign(const Reader& r, const YAML::Node& map, const std::string& key,
            const std::string& parent, double fallback) {
  const double s = r.number(map, key, parent, fallback);
  if (s != 1.0 && s != -1.0)
    r.fail(map[key], Reader::join(parent, key), "must be 1 or -1 (got " + format_double(s) + ")");
  return s;
}

void read_propellers(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node props = root["propellers"];
  if (!props) return;
  if (!props.IsSequence()) r.fail(props, "propellers", "expected a list");
  for (size_t i = 0; i < props.size(); ++i) {
    const YAML::Node p = props[i];
    const std::string field = "propellers[" + std::to_string(i) + "]";
    r.check_keys(
        p, field,
        {"name", "input", "model", "T_nn", "T_nn_astern", "T_nVa", "Q_nn", "Q_nVa", "diameter", "J",
         "KT", "KQ", "wake_fraction", "thrust_deduction", "roll_sign", "position"});
    Propeller pr;
    pr.name = r.text(p, "name", field, "propeller" + std::to_string(i + 1));
    pr.input = r.text(p, "input", field);
    const std::string model = r.text(p, "model", field, std::string("bilinear"));
    if (model == "bilinear") {
      pr.model = Propeller::Model::kBilinear;
      pr.T_nn = r.number(p, "T_nn", field);
      if (p["T_nn_astern"]) pr.T_nn_astern = r.number(p, "T_nn_astern", field);
      pr.T_nVa = r.number(p, "T_nVa", field, 0.0);
      pr.Q_nn = r.number(p, "Q_nn", field, 0.0);
      pr.Q_nVa = r.number(p, "Q_nVa", field, 0.0);
    } else if (model == "kt_table") {
      pr.model = Propeller::Model::kKtTable;
      if (p["T_nn_astern"])
        r.fail(p["T_nn_astern"], field + ".T_nn_astern", "applies to model: bilinear only");
      pr.diameter = r.number(p, "diameter", field, std::nullopt, Range::positive());
      pr.J = r.numbers(p, "J", field);
      pr.KT = r.numbers(p, "KT", field);
      pr.KQ = r.numbers(p, "KQ", field);
      if (pr.J.size() < 2 || pr.KT.size() != pr.J.size() || pr.KQ.size() != pr.J.size())
        r.fail(p, field, "J, KT and KQ must be lists of the same length (at least 2)");
      for (size_t k = 1; k < pr.J.size(); ++k)
        if (!(pr.J[k] > pr.J[k - 1])) r.fail(p["J"], field + ".J", "must be strictly increasing");
    } else {
      r.fail(p["model"], field + ".model", "expected 'bilinear' or 'kt_table'");
    }
    pr.wake_fraction = r.number(p, "wake_fraction", field, 0.0, Range::from_below(0.0, 1.0));
    pr.thrust_deduction = r.number(p, "thrust_deduction", field, 0.0, Range::from_below(0.0, 1.0));
    pr.roll_sign = sign(r, p, "roll_sign", field, -1.0);
    pr.position = vector3(r, p, "position", field);
    v.propellers.push_back(pr);
  }
}

void read_fins(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node fins = root["fins"];
  if (!fins) return;
  if (!fins.IsSequence()) r.fail(fins, "fins", "expected a list");
  for (size_t i = 0; i < fins.size(); ++i) {
    const YAML::Node f = fins[i];
    const std::string field = "fins[" + std::to_string(i) + "]";
    r.check_keys(
        f, field,
        {"name", "input", "axis", "area", "CL_alpha", "count", "deflection_sign", "position"});
    Fin fin;
    fin.name = r.text(f, "name", field, "fin" + std::to_string(i + 1));
    fin.input = r.text(f, "input", field);
    const std::string axis = r.text(f, "axis", field);
    if (axis == "horizontal") {
      fin.axis = Fin::Axis::kHorizontal;
    } else if (axis == "vertical") {
      fin.axis = Fin::Axis::kVertical;
    } else {
      r.fail(f["axis"], field + ".axis",
             "expected 'horizontal' (stern planes, lift along z) or 'vertical' (rudder, along y)");
    }
    fin.area = r.number(f, "area", field, std::nullopt, Range::positive());
    fin.CL_alpha = r.number(f, "CL_alpha", field, std::nullopt, Range::positive());
    fin.count = r.number(f, "count", field, 1.0, Range::at_least(1.0));
    if (fin.count != std::floor(fin.count))
      r.fail(f["count"], field + ".count", "must be a whole number of fins");
    fin.deflection_sign = sign(r, f, "deflection_sign", field, 1.0);
    fin.position = vector3(r, f, "position", field);
    v.fins.push_back(fin);
  }
}

void read_cross_flow(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node cf = root["cross_flow"];
  if (!cf) return;
  r.check_keys(cf, "cross_flow", {"Cd", "x", "b"});
  CrossFlow c;
  c.Cd = r.number(cf, "Cd", "cross_flow", std::nullopt, Range::non_negative());
  c.x = r.numbers(cf, "x", "cross_flow");
  c.b = r.numbers(cf, "b", "cross_flow");
  if (c.x.size() < 2 || c.x.size() != c.b.size())
    r.fail(cf, "cross_flow", "x and b must be lists of the same length (at least 2 stations)");
  for (size_t k = 1; k < c.x.size(); ++k)
    if (!(c.x[k] > c.x[k - 1])) r.fail(cf["x"], "cross_flow.x", "must be strictly increasing");
  for (size_t k = 0; k < c.b.size(); ++k)
    if (c.b[k] < 0.0)
      r.fail(cf["b"][k], "cross_flow.b[" + std::to_string(k) + "]",
             "a breadth must be >= 0 [m] (got " + format_double(c.b[k]) + ")");
  v.cross_flow = c;
}

// `rudders` or `trim_tabs`: lists of Fujii normal-force surfaces (vehicle.hpp).
std::vector<NormalForceSurface> read_surfaces(const Reader& r, const YAML::Node& root,
                                              const Vehicle& v, const std::string& section) {
  std::vector<NormalForceSurface> out;
  const YAML::Node list = root[section];
  if (!list) return out;
  if (!list.IsSequence()) r.fail(list, section, "expected a list");
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    const std::string field = section + "[" + std::to_string(i) + "]";
    r.check_keys(n, field,
                 {"name", "input", "area", "aspect_ratio", "wake_fraction", "flow_straightening",
                  "hull_interaction", "propeller", "slipstream_factor", "position"});
    NormalForceSurface f;
    f.name = r.text(n, "name", field, section + std::to_string(i + 1));
    f.input = r.text(n, "input", field);
    if (!v.find_input(f.input))
      r.fail(n["input"], field + ".input", "'" + echo(f.input) + "' is not one of the inputs");
    f.area = r.number(n, "area", field, std::nullopt, Range::positive());
    f.aspect_ratio = r.number(n, "aspect_ratio", field, std::nullopt, Range::positive());
    f.wake_fraction = r.number(n, "wake_fraction", field, 0.0, Range::from_below(0.0, 1.0));
    f.flow_straightening = r.number(n, "flow_straightening", field, 1.0, Range::non_negative());
    f.hull_interaction = r.number(n, "hull_interaction", field, 0.0, Range::non_negative());
    f.propeller = r.text(n, "propeller", field, std::string());
    f.slipstream_factor = r.number(n, "slipstream_factor", field, 0.0, Range::non_negative());
    if (!f.propeller.empty()) {
      const int k = v.find_propeller(f.propeller);
      if (k < 0)
        r.fail(n["propeller"], field + ".propeller",
               "'" + echo(f.propeller) + "' is not the name of one of the propellers");
      if (v.propellers[static_cast<size_t>(k)].diameter <= 0.0)
        r.fail(n["propeller"], field + ".propeller",
               "the slipstream needs the propeller diameter: give propeller '" + f.propeller +
                   "' as model: kt_table with its diameter");
    } else if (f.slipstream_factor != 0.0) {
      r.fail(n["slipstream_factor"], field + ".slipstream_factor",
             "a slipstream needs a propeller: name it in " + field + ".propeller");
    }
    f.position = vector3(r, n, "position", field);
    out.push_back(f);
  }
  return out;
}

void read_wind(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node w = root["wind"];
  if (!w) return;
  r.check_keys(w, "wind", {"rho_air", "A_front", "A_lateral", "L", "H", "CX", "CY", "CK", "CN"});
  Wind wind;
  const Wind defaults;
  wind.rho_air = r.number(w, "rho_air", "wind", defaults.rho_air, Range::positive());
  wind.A_front = r.number(w, "A_front", "wind", std::nullopt, Range::positive());
  wind.A_lateral = r.number(w, "A_lateral", "wind", std::nullopt, Range::positive());
  wind.L = r.number(w, "L", "wind", std::nullopt, Range::positive());
  wind.H = r.number(w, "H", "wind");
  wind.CX = r.number(w, "CX", "wind", defaults.CX);
  wind.CY = r.number(w, "CY", "wind", defaults.CY);
  wind.CK = r.number(w, "CK", "wind", defaults.CK);
  wind.CN = r.number(w, "CN", "wind", defaults.CN);
  v.wind = wind;
}

// `wave_loads: {draft, x, b, hull_offsets}`: the wall-sided hull of wave_loads.hpp.
void read_wave_loads(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node w = root["wave_loads"];
  if (!w) return;
  r.check_keys(w, "wave_loads", {"draft", "x", "b", "hull_offsets"});
  waves::WallSidedHull hull;
  hull.rho = v.rho;
  hull.draft = r.number(w, "draft", "wave_loads", std::nullopt, Range::positive());
  hull.x = r.numbers(w, "x", "wave_loads");
  hull.b = r.numbers(w, "b", "wave_loads");
  if (w["hull_offsets"]) hull.hull_offsets = r.numbers(w, "hull_offsets", "wave_loads");
  const std::string problem = waves::wall_sided_hull_problem(hull);
  if (!problem.empty()) r.fail(w, "wave_loads", problem);
  v.wave_loads = hull;
}

void read_motors(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node motors = root["motors"];
  if (!motors) return;
  if (!motors.IsSequence()) r.fail(motors, "motors", "expected a list");
  for (size_t i = 0; i < motors.size(); ++i) {
    const YAML::Node mo = motors[i];
    const std::string field = "motors[" + std::to_string(i) + "]";
    r.check_keys(mo, field, {"name", "input", "speed", "current", "La", "Ra", "KM", "Jm"});
    Motor m;
    m.name = r.text(mo, "name", field, "motor" + std::to_string(i + 1));
    m.input = r.text(mo, "input", field);
    m.speed = r.text(mo, "speed", field);
    m.current = r.text(mo, "current", field, "i_a");
    m.La = r.number(mo, "La", field, std::nullopt, Range::positive());
    m.Ra = r.number(mo, "Ra", field, std::nullopt, Range::non_negative());
    m.KM = r.number(mo, "KM", field, std::nullopt, Range::positive());
    m.Jm = r.number(mo, "Jm", field, std::nullopt, Range::positive());
    if (!v.find_input(m.input))
      r.fail(mo["input"], field + ".input", "'" + echo(m.input) + "' is not one of the inputs");
    v.motors.push_back(m);
  }
}

// The keys of a table (for check_keys), and the table's numbers read into `out`.
template <typename S, size_t N>
std::vector<std::string> keys_of(const mmg_fields::Table<S, N>& table) {
  std::vector<std::string> keys;
  for (const auto& [key, member] : table) keys.emplace_back(key);
  return keys;
}

template <typename S, size_t N>
void read_table(const Reader& r, const YAML::Node& map, const std::string& field,
                const mmg_fields::Table<S, N>& table, const Range& range,
                std::optional<double> fallback, S& out) {
  for (const auto& [key, member] : table) out.*member = r.number(map, key, field, fallback, range);
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// mmg.propeller: t_P, w_P0 and K_T(J) as `k: [k_0, k_1, k_2]` or the table `J`, `KT`.
void read_mmg_propeller(const Reader& r, const YAML::Node& node, Mmg& m) {
  const std::string field = "mmg.propeller";
  r.check_keys(node, field, joined(keys_of(mmg_fields::kPropellerFractions), {"k", "J", "KT"}));
  read_table(r, node, field, mmg_fields::kPropellerFractions, Range::from_below(0.0, 1.0),
             std::nullopt, m);
  const bool table = node["J"] || node["KT"];
  if (node["k"] && table)
    r.fail(node, field, "give K_T(J) as k: [k_0, k_1, k_2] or as the table J, KT, not both");
  if (node["k"]) {
    m.k = r.numbers(node, "k", field);
    if (m.k.size() != 3) r.fail(node["k"], field + ".k", "expected [k_0, k_1, k_2]");
    return;
  }
  if (!table) r.fail(node, field, "K_T(J) is missing: give k: [k_0, k_1, k_2] or J and KT");
  m.J = r.numbers(node, "J", field);
  m.KT = r.numbers(node, "KT", field);
  if (m.J.size() < 2 || m.KT.size() != m.J.size())
    r.fail(node, field, "J and KT must be lists of the same length (at least 2)");
  for (size_t k = 1; k < m.J.size(); ++k)
    if (!(m.J[k] > m.J[k - 1])) r.fail(node["J"], field + ".J", "must be strictly increasing");
  m.open_water.model = Propeller::Model::kKtTable;
  m.open_water.diameter = m.D_P;
  m.open_water.J = m.J;
  m.open_water.KT = m.KT;
  m.open_water.KQ.assign(m.J.size(), 0.0);
}

void read_mmg_rudder(const Reader& r, const YAML::Node& node, Mmg& m) {
  const std::string field = "mmg.rudder";
  r.check_keys(node, field,
               joined(joined(joined(keys_of(mmg_fields::kRudderFractions),
                                    keys_of(mmg_fields::kRudderFactors)),
                             keys_of(mmg_fields::kRudderNonNegative)),
                      keys_of(mmg_fields::kRudderSigned)));
  read_table(r, node, field, mmg_fields::kRudderFractions, Range::from_below(0.0, 1.0),
             std::nullopt, m);
  read_table(r, node, field, mmg_fields::kRudderFactors, Range::positive(), std::nullopt, m);
  read_table(r, node, field, mmg_fields::kRudderNonNegative, Range::non_negative(), std::nullopt,
             m);
  read_table(r, node, field, mmg_fields::kRudderSigned, Range::any(), std::nullopt, m);
}

// The inputs the section names: a rudder angle and a shaft speed in a rate unit.
void check_mmg_inputs(const Reader& r, const YAML::Node& node, const Vehicle& v, const Mmg& m) {
  if (!v.find_input(m.rudder_input))
    r.fail(node["rudder_input"], "mmg.rudder_input",
           "'" + echo(m.rudder_input) + "' is not one of the inputs");
  const Input* n = v.find_input(m.propeller_input);
  if (!n)
    r.fail(node["propeller_input"], "mmg.propeller_input",
           "'" + echo(m.propeller_input) + "' is not one of the inputs");
  const Unit* unit = find_unit(n->unit);
  if (!unit || unit->quantity != Quantity::kAngularRate)
    r.fail(node["propeller_input"], "mmg.propeller_input",
           "the shaft speed '" + m.propeller_input + "' needs unit rps, rpm or rad/s (it has '" +
               n->unit + "')");
  for (int d : {kSurge, kSway, kYaw})
    if (!v.models(d))
      r.fail(node, "mmg", std::string("the MMG model needs ") + kDofNames[d] + " in `dofs`");
}

// `mmg`: the MMG standard method (vehicle.hpp, struct Mmg). Its added masses are the vehicle's
// M_A, with the paper's added-mass terms in the module (mmg.hpp), so no `added_mass` section.
void read_mmg(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node node = root["mmg"];
  if (!node) return;
  r.check_keys(
      node, "mmg",
      {"rudder_input", "propeller_input", "ship", "added_mass", "hull", "propeller", "rudder"});
  if (root["added_mass"])
    r.fail(root["added_mass"], "added_mass",
           "a vehicle with an `mmg` section gives its added masses there (mmg.added_mass: m_x, "
           "m_y, J_z, primed as the paper)");
  Mmg m;
  m.rudder_input = r.text(node, "rudder_input", "mmg");
  m.propeller_input = r.text(node, "propeller_input", "mmg");
  check_mmg_inputs(r, node, v, m);
  for (const char* part : {"ship", "added_mass", "hull", "propeller", "rudder"})
    if (!node[part]) r.fail(node, std::string("mmg.") + part, "required section is missing");
  const YAML::Node ship = node["ship"];
  r.check_keys(ship, "mmg.ship",
               joined(keys_of(mmg_fields::kShipSizes), keys_of(mmg_fields::kShipPositions)));
  read_table(r, ship, "mmg.ship", mmg_fields::kShipSizes, Range::positive(), std::nullopt, m);
  read_table(r, ship, "mmg.ship", mmg_fields::kShipPositions, Range::any(), std::nullopt, m);
  r.check_keys(node["added_mass"], "mmg.added_mass", keys_of(mmg_fields::kAddedMass));
  read_table(r, node["added_mass"], "mmg.added_mass", mmg_fields::kAddedMass, Range::non_negative(),
             std::nullopt, m);
  r.check_keys(node["hull"], "mmg.hull", keys_of(mmg_fields::kHull));
  read_table(r, node["hull"], "mmg.hull", mmg_fields::kHull, Range::any(), 0.0, m.hull);
  read_mmg_propeller(r, node["propeller"], m);
  read_mmg_rudder(r, node["rudder"], m);
  const double q_m = 0.5 * v.rho * m.L * m.L * m.d;
  v.M_A(kSurge, kSurge) = m.m_x * q_m;
  v.M_A(kSway, kSway) = m.m_y * q_m;
  v.M_A(kYaw, kYaw) = m.J_z * q_m * m.L * m.L;
  v.added_mass_coriolis = AddedMassCoriolis::kTerms;
  v.mmg = m;
}

// Checks that every name a module refers to exists and every term parses.
void check_references(const Reader& r, const YAML::Node& root, const Vehicle& v) {
  const std::vector<std::string> symbols = term_symbols(v);
  auto is_signal = [&](const std::string& s) {
    return std::find(symbols.begin(), symbols.end(), s) != symbols.end();
  };
  for (size_t i = 0; i < v.propellers.size(); ++i)
    if (!is_signal(v.propellers[i].input))
      r.fail(root["propellers"][i]["input"], "propellers[" + std::to_string(i) + "].input",
             "'" + echo(v.propellers[i].input) + "' is neither an input nor a motor speed state");
  for (size_t i = 0; i < v.fins.size(); ++i)
    if (!v.find_input(v.fins[i].input))
      r.fail(root["fins"][i]["input"], "fins[" + std::to_string(i) + "].input",
             "'" + echo(v.fins[i].input) + "' is not one of the inputs");
  // The coefficients are in the order of the file's mapping (read_coefficients), so its entries
  // are walked alongside: looking each name up in the YAML mapping is a linear search, N^2 for N
  // coefficients (20 000: 11 s). (A file without a hydrodynamics section has no coefficients;
  // indexing its absent node would throw yaml-cpp's InvalidNode.)
  if (!v.coefficients.empty()) {
    size_t k = 0;
    for (const auto& kv : root["hydrodynamics"]["coefficients"]) {
      const Coefficient& c = v.coefficients[k++];
      const std::string context = r.origin() + ":" +
                                  std::to_string(kv.second["term"].Mark().line + 1) +
                                  ": hydrodynamics.coefficients." + c.name + ".term";
      Expression(c.term, symbols, context);  // throws on a bad term
    }
  }
  // The generalised mass must be invertible on the modelled degrees of freedom.
  if (generalised_mass_min_eigenvalue(v) <= 0.0)
    r.fail(root["added_mass"], "added_mass",
           "M_RB + M_A is not positive definite: check the signs of the added-mass derivatives "
           "(they are negative, e.g. Xudot < 0)");
}

// A parameter name under `field` that the vehicle has.
std::string parameter_name(const Reader& r, const YAML::Node& node, const std::string& field,
                           const Vehicle& v) {
  const std::string name = r.key(node, field);
  if (!parameter_value(v, name))
    r.fail(node, field,
           "'" + echo(name) +
               "' is neither a hydrodynamic coefficient nor an added-mass derivative of this "
               "vehicle (nor an mmg parameter of its mmg section: mmg.Y_v, mmg.t_R, ...)");
  return name;
}

void read_covariance(const Reader& r, const YAML::Node& c, Vehicle& v) {
  const std::string field = "uncertainty.covariance";
  r.check_keys(c, field, {"names", "matrix"});
  if (!c["names"]) r.fail(c, field + ".names", "required field is missing");
  const YAML::Node names = c["names"];
  if (!names.IsSequence() || names.size() == 0)
    r.fail(names, field + ".names", "expected a list of parameter names, e.g. [Yv, Nv]");
  Uncertainty& u = v.uncertainty;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string name = parameter_name(r, names[i], Reader::index(field + ".names", i), v);
    if (std::find(u.names.begin(), u.names.end(), name) != u.names.end())
      r.fail(names[i], field + ".names", "'" + name + "' listed twice");
    u.names.push_back(name);
  }
  const auto n = static_cast<Eigen::Index>(u.names.size());
  const YAML::Node m = c["matrix"];
  if (!m) r.fail(c, field + ".matrix", "required field is missing");
  if (!m.IsSequence() || m.size() != u.names.size())
    r.fail(m, field + ".matrix", "expected " + std::to_string(n) + " rows, one per name");
  u.covariance.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string row_field = Reader::index(field + ".matrix", static_cast<size_t>(i));
    const std::vector<double> row = r.numbers(m[i], row_field);
    if (static_cast<Eigen::Index>(row.size()) != n)
      r.fail(m[i], row_field, "expected " + std::to_string(n) + " numbers, one per name");
    for (Eigen::Index j = 0; j < n; ++j) u.covariance(i, j) = row[static_cast<size_t>(j)];
  }
  if (const std::string defect = covariance_defect(u.covariance); !defect.empty())
    r.fail(m, field + ".matrix", defect);
  // A fitted file carries both: an edit of one without the other is refused.
  for (Eigen::Index i = 0; i < n; ++i)
    for (const Coefficient& k : v.coefficients)
      if (k.name == u.names[static_cast<size_t>(i)] && std::isfinite(k.standard_error) &&
          std::fabs(std::sqrt(u.covariance(i, i)) - k.standard_error) > 1e-9 * k.standard_error)
        r.fail(m[i], Reader::index(field + ".matrix", static_cast<size_t>(i)),
               "the variance of " + k.name + " (" + format_double(u.covariance(i, i)) +
                   ") is not the square of its standard_error (" + format_double(k.standard_error) +
                   ")");
}

void read_bounds(const Reader& r, const YAML::Node& b, Vehicle& v) {
  for (const auto& kv : r.mapping(b, "uncertainty.bounds")) {
    ParameterBound bound;
    bound.name = parameter_name(r, kv.first, "uncertainty.bounds", v);
    const std::string field = "uncertainty.bounds." + bound.name;
    r.check_keys(kv.second, field, {"min", "max"});
    if (!kv.second["min"] && !kv.second["max"]) r.fail(kv.second, field, "give min, max or both");
    bound.min = r.number(kv.second, "min", field, bound.min);
    bound.max = r.number(kv.second, "max", field, bound.max);
    if (!(bound.min < bound.max)) r.fail(kv.second, field, "min must be below max");
    const double value = *parameter_value(v, bound.name);
    if (value < bound.min || value > bound.max)
      r.fail(kv.second, field,
             "the vehicle's own value " + format_double(value) + " is outside the bounds");
    v.uncertainty.bounds.push_back(bound);
  }
}

void read_uncertainty(const Reader& r, const YAML::Node& root, Vehicle& v) {
  const YAML::Node u = root["uncertainty"];
  if (!u) return;
  r.check_keys(u, "uncertainty", {"covariance", "standard_deviation", "bounds"});
  if (const YAML::Node c = u["covariance"]) read_covariance(r, c, v);
  if (const YAML::Node sd = u["standard_deviation"]) {
    for (const auto& kv : r.mapping(sd, "uncertainty.standard_deviation")) {
      const std::string name = parameter_name(r, kv.first, "uncertainty.standard_deviation", v);
      const std::string field = "uncertainty.standard_deviation." + name;
      const auto& names = v.uncertainty.names;
      if (std::find(names.begin(), names.end(), name) != names.end())
        r.fail(kv.first, field,
               "'" + name + "' is in uncertainty.covariance already (its variance is there)");
      v.uncertainty.standard_deviations.emplace_back(
          name, r.number(kv.second, field, Range::non_negative()));
    }
  }
  if (const YAML::Node b = u["bounds"]) read_bounds(r, b, v);
}

}  // namespace

namespace {
// The index of an `mmg.<name>` parameter of a vehicle with an `mmg` section, or -1.
int mmg_index(const Vehicle& v, const std::string& name) {
  const std::string prefix = kMmgParameterPrefix;
  if (!v.mmg || name.compare(0, prefix.size(), prefix) != 0) return -1;
  return mmg_parameter_index(name.substr(prefix.size()));
}
}  // namespace

std::optional<double> parameter_value(const Vehicle& v, const std::string& name) {
  for (const Coefficient& c : v.coefficients)
    if (c.name == name) return c.value;
  if (const int i = mmg_index(v, name); i >= 0) return mmg_parameter_values(*v.mmg)[i];
  for (const auto& [derivative, value] : v.added_mass_derivatives)
    if (derivative == name) return value;
  return std::nullopt;
}

bool set_parameter(Vehicle& v, const std::string& name, double value) {
  for (Coefficient& c : v.coefficients)
    if (c.name == name) {
      c.value = value;
      return true;
    }
  if (const int i = mmg_index(v, name); i >= 0) return set_mmg_parameter(*v.mmg, i, value);
  for (auto& [derivative, stored] : v.added_mass_derivatives)
    if (derivative == name) {
      stored = value;
      store_added_mass(v, *added_mass_index(name), value);
      return true;
    }
  return false;
}

double generalised_mass_min_eigenvalue(const Vehicle& v) {
  const Matrix6d M = rigid_body_mass(v.m, v.inertia, v.r_G) + v.M_A;
  const Eigen::MatrixXd Mr = M(v.dofs, v.dofs);
  const Eigen::MatrixXd Ms = 0.5 * (Mr + Mr.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Ms).eigenvalues().minCoeff();
}

std::string covariance_defect(const Eigen::MatrixXd& S) {
  if (S.rows() != S.cols()) return "a covariance matrix must be square";
  if (!S.allFinite()) return "every entry must be finite";
  for (Eigen::Index i = 0; i < S.rows(); ++i) {
    if (S(i, i) < 0.0)
      return "the variance on the diagonal, row " + std::to_string(i) + ", is negative (" +
             format_double(S(i, i)) + ")";
    for (Eigen::Index j = 0; j < i; ++j)
      if (std::fabs(S(i, j) - S(j, i)) > 1e-9 * std::sqrt(S(i, i) * S(j, j)))
        return "not symmetric: entry [" + std::to_string(i) + "][" + std::to_string(j) +
               "] = " + format_double(S(i, j)) + " but [" + std::to_string(j) + "][" +
               std::to_string(i) + "] = " + format_double(S(j, i));
  }
  if (S.size() == 0) return "";
  const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                     0.5 * (S + S.transpose()), Eigen::EigenvaluesOnly)
                                     .eigenvalues();
  if (lambda.minCoeff() < -1e-9 * std::max(lambda.maxCoeff(), 0.0))
    return "not positive semi-definite: smallest eigenvalue " + format_double(lambda.minCoeff()) +
           " (largest " + format_double(lambda.maxCoeff()) +
           "); a covariance has no negative variance in any direction";
  return "";
}

Vehicle parse_vehicle(const std::string& yaml_text, const std::string& source_name) {
  const YAML::Node root = load_yaml(yaml_text, source_name);
  Reader r(source_name);
  if (!root.IsMap()) throw InputError(source_name + ": a vehicle file is a YAML mapping");
  r.check_keys(root, "", {"name",          "description", "source",     "notes", "dofs",
                          "kinematics",    "constants",   "reference",  "mass",  "added_mass",
                          "hydrodynamics", "inputs",      "propellers", "fins",  "cross_flow",
                          "motors",        "rudders",     "trim_tabs",  "wind",  "mmg",
                          "uncertainty",   "wave_loads"});
  Vehicle v;
  read_header(r, root, v);
  read_mass(r, root, v);
  read_added_mass(r, root, v);
  read_coefficients(r, root, v);
  read_inputs(r, root, v);
  read_motors(r, root, v);
  read_propellers(r, root, v);
  read_fins(r, root, v);
  read_cross_flow(r, root, v);
  v.rudders = read_surfaces(r, root, v, "rudders");
  v.trim_tabs = read_surfaces(r, root, v, "trim_tabs");
  read_wind(r, root, v);
  read_wave_loads(r, root, v);
  read_mmg(r, root, v);
  read_uncertainty(r, root, v);
  check_references(r, root, v);
  return v;
}

std::vector<std::string> builtin_vehicle_names() {
  std::vector<std::string> names;
  for (const auto& [name, text] : detail::builtin_vehicle_files()) names.push_back(name);
  return names;
}

const std::string& builtin_vehicle_text(const std::string& name) {
  const auto& files = detail::builtin_vehicle_files();
  const auto it = files.find(name);
  if (it == files.end()) {
    std::string list;
    for (const auto& [n, text] : files) list += (list.empty() ? "" : ", ") + n;
    throw InputError("'" + name + "' is neither a built-in vehicle (" + list +
                     ") nor a readable file");
  }
  return it->second;
}

Vehicle load_vehicle(const std::string& name_or_path) {
  const auto& files = detail::builtin_vehicle_files();
  if (files.count(name_or_path))
    return parse_vehicle(files.at(name_or_path), name_or_path + " (built-in)");
  if (!std::ifstream(name_or_path, std::ios::binary))
    builtin_vehicle_text(name_or_path);  // throws the message listing the built-ins
  return parse_vehicle(read_input_file(name_or_path), name_or_path);
}

}  // namespace keelson::modeling
