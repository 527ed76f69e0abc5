#include "keelson/modeling/model.hpp"

#include <algorithm>

#include "keelson/common/error.hpp"
#include "keelson/common/names.hpp"
#include "keelson/modeling/model_impl.hpp"
#include "keelson/modeling/rigid_body.hpp"
#include "keelson/modeling/units.hpp"
#include "vehicle_symbols.hpp"

namespace keelson::modeling {

Model::Model(Vehicle vehicle) : vehicle_(std::move(vehicle)) {
  index_states();
  compile_terms();
  index_force_modules();
  const Vehicle& v = vehicle_;
  M_RB_ = rigid_body_mass(v.m, v.inertia, v.r_G);
  M_A_ = v.M_A;
  M_ = M_RB_ + M_A_;
  const int k = static_cast<int>(v.dofs.size());
  Eigen::MatrixXd Mr(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) Mr(i, j) = M_(v.dofs[i], v.dofs[j]);
  Minv_ = Mr.inverse();
}

// The state vector: the modelled velocities, the position, the attitude (Euler angles of the
// modelled rotations, or the quaternion), the actuator states, then each motor's current and
// speed.
void Model::index_states() {
  const Vehicle& v = vehicle_;
  nu_index_.fill(-1);
  auto add_state = [this](const std::string& name) {
    state_names_.push_back(name);
    return static_cast<int>(state_names_.size()) - 1;
  };
  for (int d : v.dofs) nu_index_[d] = add_state(kVelocityNames[d]);
  x_index_ = add_state("x");
  y_index_ = add_state("y");
  if (v.models(kHeave)) z_index_ = add_state("z");
  if (v.kinematics == Kinematics::kQuaternion) {
    quaternion_index_ = add_state("e0");
    add_state("e1");
    add_state("e2");
    add_state("e3");
  } else {
    static const char* angles[3] = {"phi", "theta", "psi"};
    for (int a = 0; a < 3; ++a)
      if (v.models(kRoll + a)) euler_index_[a] = add_state(angles[a]);
  }
  for (const Input& in : v.inputs) {
    input_names_.push_back(in.name);
    actuator_index_.push_back(in.actuator ? add_state(in.name) : -1);
  }
  for (const Motor& m : v.motors) {
    motor_current_index_.push_back(add_state(m.current));
    motor_speed_index_.push_back(add_state(m.speed));
  }
}

// The coefficient terms compiled over the model's symbols, and each propeller's symbol and the
// conversion of its input to rev/s.
void Model::compile_terms() {
  const Vehicle& v = vehicle_;
  const std::vector<std::string> symbols = term_symbols(v);
  num_symbols_ = static_cast<int>(symbols.size());
  if (num_symbols_ > kMaxModelSymbols)
    throw InputError(v.name + ": too many inputs and motors (at most " +
                     std::to_string(kMaxModelSymbols - kFirstInputSymbol) + ")");
  for (const Coefficient& c : v.coefficients)
    coefficients_.push_back(
        {c.value, c.equation(), Expression(c.term, symbols, v.name + ": " + c.name)});
  for (const Propeller& p : v.propellers) {
    const auto it = std::find(symbols.begin(), symbols.end(), p.input);
    propeller_symbol_.push_back(static_cast<int>(it - symbols.begin()));
    const Input* in = v.find_input(p.input);
    // K_T tables take n in rev/s; an input given in rpm (or rad/s) is converted (units.hpp).
    const Unit* unit = in ? find_unit(in->unit) : nullptr;
    const bool rate = unit && unit->quantity == Quantity::kAngularRate;
    propeller_speed_scale_.push_back(
        p.model == Propeller::Model::kKtTable && rate
            ? conversion_factor(*unit, *find_unit("rps"), v.name + ": " + p.name)
            : 1.0);
  }
}

// Which input, propeller or motor each force module reads.
void Model::index_force_modules() {
  const Vehicle& v = vehicle_;
  for (const Motor& m : v.motors) {
    int driven = -1;
    for (size_t k = 0; k < v.propellers.size(); ++k)
      if (v.propellers[k].input == m.speed) driven = static_cast<int>(k);
    motor_propeller_.push_back(driven);
  }
  for (const NormalForceSurface& r : v.rudders) {
    rudder_propeller_.push_back(v.find_propeller(r.propeller));
    rudder_input_.push_back(input_index(r.input));
  }
  for (const NormalForceSurface& t : v.trim_tabs) {
    trim_tab_propeller_.push_back(v.find_propeller(t.propeller));
    trim_tab_input_.push_back(input_index(t.input));
  }
  for (const Fin& fin : v.fins) fin_input_.push_back(input_index(fin.input));
  for (const Motor& m : v.motors) motor_input_.push_back(input_index(m.input));
  if (v.mmg) {
    mmg_rudder_input_ = input_index(v.mmg->rudder_input);
    mmg_propeller_input_ = input_index(v.mmg->propeller_input);
    const Unit* unit = find_unit(v.find_input(v.mmg->propeller_input)->unit);
    if (unit->quantity == Quantity::kAngularRate)
      mmg_speed_scale_ = conversion_factor(*unit, *find_unit("rps"), v.name + ": mmg");
  }
}

int Model::state_index(const std::string& name) const {
  const auto it = std::find(state_names_.begin(), state_names_.end(), name);
  return it == state_names_.end() ? -1 : static_cast<int>(it - state_names_.begin());
}

int Model::input_index(const std::string& name) const {
  const auto it = std::find(input_names_.begin(), input_names_.end(), name);
  return it == input_names_.end() ? -1 : static_cast<int>(it - input_names_.begin());
}

Eigen::VectorXd Model::input_lower() const {
  Eigen::VectorXd lo(num_inputs());
  for (int j = 0; j < num_inputs(); ++j) lo[j] = vehicle_.inputs[j].min;
  return lo;
}

Eigen::VectorXd Model::input_upper() const {
  Eigen::VectorXd hi(num_inputs());
  for (int j = 0; j < num_inputs(); ++j) hi[j] = vehicle_.inputs[j].max;
  return hi;
}

Eigen::VectorXd Model::rest_state() const {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(num_states());
  if (quaternion_index_ >= 0) x[quaternion_index_] = 1.0;
  return x;
}

Eigen::VectorXd Model::state_vector(const std::map<std::string, double>& values) const {
  Eigen::VectorXd x = rest_state();
  Eigen::Vector3d euler = Eigen::Vector3d::Zero();
  bool euler_given = false;
  static const std::vector<std::string> angles = {"phi", "theta", "psi"};
  for (const auto& [name, value] : values) {
    const auto angle = std::find(angles.begin(), angles.end(), name);
    if (quaternion_index_ >= 0 && angle != angles.end()) {
      euler[angle - angles.begin()] = value;
      euler_given = true;
      continue;
    }
    const int i = state_index(name);
    if (i < 0)
      throw InputError("'" + name + "' is not a state of " + vehicle_.name +
                       " (states: " + join(state_names_, " ") + ")");
    x[i] = value;
  }
  if (euler_given)
    x.segment<4>(quaternion_index_) = quaternion_from_euler(euler[0], euler[1], euler[2]);
  return x;
}

Eigen::VectorXd Model::input_vector(const std::map<std::string, double>& values) const {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(num_inputs());
  for (const auto& [name, value] : values) {
    const int j = input_index(name);
    if (j < 0)
      throw InputError("'" + name + "' is not an input of " + vehicle_.name +
                       " (inputs: " + join(input_names_, " ") + ")");
    u[j] = value;
  }
  return u;
}

Eigen::VectorXd Model::derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                  const Environment& env) const {
  if (x.size() != num_states() || u.size() != num_inputs())
    throw InputError("derivative: expected " + std::to_string(num_states()) + " states and " +
                     std::to_string(num_inputs()) + " inputs, got " + std::to_string(x.size()) +
                     " and " + std::to_string(u.size()));
  Eigen::VectorXd xdot(num_states());
  derivative<double>(x.data(), u.data(), env, xdot.data());
  return xdot;
}

std::map<std::string, Vector6d> Model::force_breakdown(const Eigen::VectorXd& x,
                                                       const Eigen::VectorXd& u,
                                                       const Environment& env) const {
  std::map<std::string, Vector6d> out;
  total_force<double>(x.data(), u.data(), nullptr, env, attitude(x.data()), &out);
  return out;
}

Model load_model(const std::string& name_or_path) {
  Vehicle v = load_vehicle(name_or_path);  // its errors name the file, line and field
  try {
    return Model(std::move(v));
  } catch (const InputError& e) {  // e.g. too many inputs: name the file too
    throw InputError(name_or_path + ": " + e.what());
  }
}

template void Model::derivative<double>(const double*, const double*, const Environment&,
                                        double*) const;
template void Model::derivative<std::complex<double>>(const std::complex<double>*,
                                                      const std::complex<double>*,
                                                      const Environment&,
                                                      std::complex<double>*) const;

}  // namespace keelson::modeling
