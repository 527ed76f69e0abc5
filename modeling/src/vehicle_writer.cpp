// Canonical YAML form of a vehicle: fixed key order, numbers in their shortest round-trip form,
// so that show(parse(show(v))) == show(v).
#include <yaml-cpp/yaml.h>

#include "keelson/common/format.hpp"
#include "keelson/modeling/vehicle.hpp"
#include "mmg_fields.hpp"

namespace keelson::modeling {

namespace {

YAML::Emitter& num(YAML::Emitter& e, double value) {
  return e << format_double(value);
}

void vec3(YAML::Emitter& e, const char* key, const Eigen::Vector3d& v) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < 3; ++i) num(e, v[i]);
  e << YAML::EndSeq;
}

void list(YAML::Emitter& e, const char* key, const std::vector<double>& values) {
  e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (double x : values) num(e, x);
  e << YAML::EndSeq;
}

void key_num(YAML::Emitter& e, const char* key, double value) {
  e << YAML::Key << key << YAML::Value;
  num(e, value);
}

void write_header(YAML::Emitter& e, const Vehicle& v) {
  e << YAML::Key << "name" << YAML::Value << v.name;
  if (!v.description.empty()) e << YAML::Key << "description" << YAML::Value << v.description;
  if (!v.source.empty()) e << YAML::Key << "source" << YAML::Value << v.source;
  if (!v.notes.empty()) {
    e << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
    for (const auto& n : v.notes) e << n;
    e << YAML::EndSeq;
  }
  e << YAML::Key << "dofs" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int d : v.dofs) e << kDofNames[static_cast<size_t>(d)];
  e << YAML::EndSeq;
  e << YAML::Key << "kinematics" << YAML::Value
    << (v.kinematics == Kinematics::kEuler ? "euler" : "quaternion");
  e << YAML::Key << "constants" << YAML::Value << YAML::Flow << YAML::BeginMap;
  key_num(e, "rho", v.rho);
  key_num(e, "g", v.g);
  e << YAML::EndMap;
  if (v.L > 0.0) {
    e << YAML::Key << "reference" << YAML::Value << YAML::Flow << YAML::BeginMap;
    key_num(e, "L", v.L);
    e << YAML::Key << "U" << YAML::Value;
    if (v.U_ref)
      num(e, *v.U_ref);
    else
      e << "total";
    e << YAML::EndMap;
  }
}

void write_mass(YAML::Emitter& e, const Vehicle& v) {
  e << YAML::Key << "mass" << YAML::Value << YAML::BeginMap;
  key_num(e, "m", v.m);
  e << YAML::Key << "inertia" << YAML::Value << YAML::Flow << YAML::BeginMap;
  key_num(e, "Ixx", v.inertia(0, 0));
  key_num(e, "Iyy", v.inertia(1, 1));
  key_num(e, "Izz", v.inertia(2, 2));
  key_num(e, "Ixy", -v.inertia(0, 1));
  key_num(e, "Ixz", -v.inertia(0, 2));
  key_num(e, "Iyz", -v.inertia(1, 2));
  e << YAML::EndMap;
  vec3(e, "r_G", v.r_G);
  vec3(e, "r_B", v.r_B);
  key_num(e, "W", v.W);
  key_num(e, "B", v.B);
  e << YAML::EndMap;
}

void write_added_mass(YAML::Emitter& e, const Vehicle& v) {
  if (v.mmg) return;  // the `mmg` section holds them
  if (v.added_mass_derivatives.empty() && v.added_mass_coriolis == AddedMassCoriolis::kComputed)
    return;
  e << YAML::Key << "added_mass" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "form" << YAML::Value << (v.added_mass_primed ? "primed" : "dimensional");
  e << YAML::Key << "coriolis" << YAML::Value
    << (v.added_mass_coriolis == AddedMassCoriolis::kComputed ? "computed" : "terms");
  e << YAML::Key << "derivatives" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, value] : v.added_mass_derivatives) key_num(e, name.c_str(), value);
  e << YAML::EndMap << YAML::EndMap;
}

void write_coefficients(YAML::Emitter& e, const Vehicle& v) {
  e << YAML::Key << "hydrodynamics" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "form" << YAML::Value << (v.primed ? "primed" : "dimensional");
  e << YAML::Key << "coefficients" << YAML::Value << YAML::BeginMap;
  for (const Coefficient& c : v.coefficients) {
    e << YAML::Key << c.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    key_num(e, "value", c.value);
    e << YAML::Key << "term" << YAML::Value << YAML::DoubleQuoted << c.term;
    if (std::isfinite(c.standard_error)) key_num(e, "standard_error", c.standard_error);
    e << YAML::EndMap;
  }
  e << YAML::EndMap << YAML::EndMap;
}

void write_inputs(YAML::Emitter& e, const Vehicle& v) {
  if (v.inputs.empty()) return;
  e << YAML::Key << "inputs" << YAML::Value << YAML::BeginMap;
  for (const Input& in : v.inputs) {
    e << YAML::Key << in.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    key_num(e, "min", in.min);
    key_num(e, "max", in.max);
    e << YAML::Key << "unit" << YAML::Value << in.unit;
    if (in.actuator) {
      e << YAML::Key << "actuator" << YAML::Value << YAML::BeginMap;
      key_num(e, "time_constant", in.actuator->time_constant);
      if (std::isfinite(in.actuator->rate_limit)) key_num(e, "rate_limit", in.actuator->rate_limit);
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
}

void write_motors(YAML::Emitter& e, const Vehicle& v) {
  if (v.motors.empty()) return;
  e << YAML::Key << "motors" << YAML::Value << YAML::BeginSeq;
  for (const Motor& m : v.motors) {
    e << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << m.name << YAML::Key << "input" << YAML::Value
      << m.input << YAML::Key << "speed" << YAML::Value << m.speed << YAML::Key << "current"
      << YAML::Value << m.current;
    key_num(e, "La", m.La);
    key_num(e, "Ra", m.Ra);
    key_num(e, "KM", m.KM);
    key_num(e, "Jm", m.Jm);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

void write_propellers(YAML::Emitter& e, const Vehicle& v) {
  if (v.propellers.empty()) return;
  e << YAML::Key << "propellers" << YAML::Value << YAML::BeginSeq;
  for (const Propeller& p : v.propellers) {
    e << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << p.name << YAML::Key << "input" << YAML::Value
      << p.input;
    if (p.model == Propeller::Model::kBilinear) {
      e << YAML::Key << "model" << YAML::Value << "bilinear";
      key_num(e, "T_nn", p.T_nn);
      if (p.T_nn_astern) key_num(e, "T_nn_astern", *p.T_nn_astern);
      key_num(e, "T_nVa", p.T_nVa);
      key_num(e, "Q_nn", p.Q_nn);
      key_num(e, "Q_nVa", p.Q_nVa);
    } else {
      e << YAML::Key << "model" << YAML::Value << "kt_table";
      key_num(e, "diameter", p.diameter);
      list(e, "J", p.J);
      list(e, "KT", p.KT);
      list(e, "KQ", p.KQ);
    }
    key_num(e, "wake_fraction", p.wake_fraction);
    key_num(e, "thrust_deduction", p.thrust_deduction);
    key_num(e, "roll_sign", p.roll_sign);
    vec3(e, "position", p.position);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

void write_fins(YAML::Emitter& e, const Vehicle& v) {
  if (v.fins.empty()) return;
  e << YAML::Key << "fins" << YAML::Value << YAML::BeginSeq;
  for (const Fin& f : v.fins) {
    e << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << f.name << YAML::Key << "input" << YAML::Value
      << f.input << YAML::Key << "axis" << YAML::Value
      << (f.axis == Fin::Axis::kHorizontal ? "horizontal" : "vertical");
    key_num(e, "area", f.area);
    key_num(e, "CL_alpha", f.CL_alpha);
    key_num(e, "count", f.count);
    key_num(e, "deflection_sign", f.deflection_sign);
    vec3(e, "position", f.position);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

void write_cross_flow(YAML::Emitter& e, const Vehicle& v) {
  if (!v.cross_flow) return;
  e << YAML::Key << "cross_flow" << YAML::Value << YAML::BeginMap;
  key_num(e, "Cd", v.cross_flow->Cd);
  list(e, "x", v.cross_flow->x);
  list(e, "b", v.cross_flow->b);
  e << YAML::EndMap;
}

void write_wave_loads(YAML::Emitter& e, const Vehicle& v) {
  if (!v.wave_loads) return;
  e << YAML::Key << "wave_loads" << YAML::Value << YAML::BeginMap;
  key_num(e, "draft", v.wave_loads->draft);
  list(e, "x", v.wave_loads->x);
  list(e, "b", v.wave_loads->b);
  list(e, "hull_offsets", v.wave_loads->hull_offsets);
  e << YAML::EndMap;
}

void write_surfaces(YAML::Emitter& e, const char* section,
                    const std::vector<NormalForceSurface>& list) {
  if (list.empty()) return;
  e << YAML::Key << section << YAML::Value << YAML::BeginSeq;
  for (const NormalForceSurface& f : list) {
    e << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << f.name << YAML::Key << "input" << YAML::Value
      << f.input;
    key_num(e, "area", f.area);
    key_num(e, "aspect_ratio", f.aspect_ratio);
    key_num(e, "wake_fraction", f.wake_fraction);
    key_num(e, "flow_straightening", f.flow_straightening);
    key_num(e, "hull_interaction", f.hull_interaction);
    if (!f.propeller.empty()) {
      e << YAML::Key << "propeller" << YAML::Value << f.propeller;
      key_num(e, "slipstream_factor", f.slipstream_factor);
    }
    vec3(e, "position", f.position);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
}

void write_wind(YAML::Emitter& e, const Vehicle& v) {
  if (!v.wind) return;
  const Wind& w = *v.wind;
  e << YAML::Key << "wind" << YAML::Value << YAML::Flow << YAML::BeginMap;
  key_num(e, "rho_air", w.rho_air);
  key_num(e, "A_front", w.A_front);
  key_num(e, "A_lateral", w.A_lateral);
  key_num(e, "L", w.L);
  key_num(e, "H", w.H);
  key_num(e, "CX", w.CX);
  key_num(e, "CY", w.CY);
  key_num(e, "CK", w.CK);
  key_num(e, "CN", w.CN);
  e << YAML::EndMap;
}

template <typename S, size_t N>
void write_table(YAML::Emitter& e, const mmg_fields::Table<S, N>& table, const S& values) {
  for (const auto& [key, member] : table) key_num(e, key, values.*member);
}

void write_mmg(YAML::Emitter& e, const Vehicle& v) {
  if (!v.mmg) return;
  const Mmg& m = *v.mmg;
  e << YAML::Key << "mmg" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "rudder_input" << YAML::Value << m.rudder_input;
  e << YAML::Key << "propeller_input" << YAML::Value << m.propeller_input;
  e << YAML::Key << "ship" << YAML::Value << YAML::Flow << YAML::BeginMap;
  write_table(e, mmg_fields::kShipSizes, m);
  write_table(e, mmg_fields::kShipPositions, m);
  e << YAML::EndMap << YAML::Key << "added_mass" << YAML::Value << YAML::Flow << YAML::BeginMap;
  write_table(e, mmg_fields::kAddedMass, m);
  e << YAML::EndMap << YAML::Key << "hull" << YAML::Value << YAML::BeginMap;
  write_table(e, mmg_fields::kHull, m.hull);
  e << YAML::EndMap << YAML::Key << "propeller" << YAML::Value << YAML::BeginMap;
  write_table(e, mmg_fields::kPropellerFractions, m);
  if (!m.k.empty()) {
    list(e, "k", m.k);
  } else {
    list(e, "J", m.J);
    list(e, "KT", m.KT);
  }
  e << YAML::EndMap << YAML::Key << "rudder" << YAML::Value << YAML::BeginMap;
  write_table(e, mmg_fields::kRudderFractions, m);
  write_table(e, mmg_fields::kRudderFactors, m);
  write_table(e, mmg_fields::kRudderNonNegative, m);
  write_table(e, mmg_fields::kRudderSigned, m);
  e << YAML::EndMap << YAML::EndMap;
}

void write_uncertainty(YAML::Emitter& e, const Vehicle& v) {
  const Uncertainty& u = v.uncertainty;
  if (u.empty()) return;
  e << YAML::Key << "uncertainty" << YAML::Value << YAML::BeginMap;
  if (!u.names.empty()) {
    e << YAML::Key << "covariance" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "names" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const std::string& name : u.names) e << name;
    e << YAML::EndSeq;
    e << YAML::Key << "matrix" << YAML::Value << YAML::BeginSeq;
    for (Eigen::Index i = 0; i < u.covariance.rows(); ++i) {
      e << YAML::Flow << YAML::BeginSeq;
      for (Eigen::Index j = 0; j < u.covariance.cols(); ++j) num(e, u.covariance(i, j));
      e << YAML::EndSeq;
    }
    e << YAML::EndSeq << YAML::EndMap;
  }
  if (!u.standard_deviations.empty()) {
    e << YAML::Key << "standard_deviation" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, sd] : u.standard_deviations) key_num(e, name.c_str(), sd);
    e << YAML::EndMap;
  }
  if (!u.bounds.empty()) {
    e << YAML::Key << "bounds" << YAML::Value << YAML::BeginMap;
    for (const ParameterBound& b : u.bounds) {
      e << YAML::Key << b.name << YAML::Value << YAML::Flow << YAML::BeginMap;
      if (std::isfinite(b.min)) key_num(e, "min", b.min);
      if (std::isfinite(b.max)) key_num(e, "max", b.max);
      e << YAML::EndMap;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap;
}

}  // namespace

std::string vehicle_to_yaml(const Vehicle& v) {
  YAML::Emitter e;
  e.SetIndent(2);
  e << YAML::BeginMap;
  write_header(e, v);
  write_mass(e, v);
  write_added_mass(e, v);
  write_coefficients(e, v);
  write_inputs(e, v);
  write_motors(e, v);
  write_propellers(e, v);
  write_fins(e, v);
  write_cross_flow(e, v);
  write_surfaces(e, "rudders", v.rudders);
  write_surfaces(e, "trim_tabs", v.trim_tabs);
  write_wind(e, v);
  write_wave_loads(e, v);
  write_mmg(e, v);
  write_uncertainty(e, v);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace keelson::modeling
