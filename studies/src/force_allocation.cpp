// Virtual generalised forces through a thrust/control allocation (force_allocation.hpp).
#include "keelson/studies/force_allocation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>

#include "keelson/common/error.hpp"
#include "keelson/linearize/linearization.hpp"
#include "keelson/modeling/kinematics.hpp"
#include "keelson/modeling/propeller.hpp"
#include "keelson/modeling/units.hpp"
#include "virtual_inputs.hpp"

namespace keelson::studies {

namespace {

constexpr std::array<const char*, 6> kForces = {"X", "Y", "Z", "K", "M", "N"};
constexpr std::array<const char*, 6> kDofs = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

// {n1: 1, n2: 2} over `names` (the actuators or the forces): one positive number each, 1 where
// not given.
Eigen::VectorXd per_name(const SpecFile& spec, const YAML::Node& node, const std::string& field,
                         const std::vector<std::string>& names, const char* what) {
  Eigen::VectorXd out = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(names.size()));
  if (!node) return out;
  if (!node.IsMap())
    throw spec.error(node, field, std::string("expected a mapping of ") + what + " to numbers");
  for (const auto& entry : node) {
    const std::string name = entry.first.Scalar();
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : " ") + n;
      throw spec.error(entry.first, field + "." + name,
                       "'" + name + "' is not one of the " + what + " (" + known + ")");
    }
    out[it - names.begin()] =
        spec.number(entry.second, field + "." + name, modeling::Range::positive());
  }
  return out;
}

int force_index(const SpecFile& spec, const YAML::Node& node, const std::string& field,
                const modeling::Model& model) {
  if (!node.IsMap() || node.size() != 1 || !node["force"])
    throw spec.error(node, field,
                     "a force virtual input is written {force: X} (X Y Z K M N); a spec with "
                     "force virtual inputs cannot also have linear combinations of the inputs");
  const std::string f = spec.text(node["force"], field + ".force");
  const auto it =
      std::find_if(kForces.begin(), kForces.end(), [&](const char* k) { return f == k; });
  if (it == kForces.end())
    throw spec.error(
        node["force"], field + ".force",
        "'" + f + "' is not a generalised force: X Y Z [N] or K M N [N m] (body axes)");
  const int dof = static_cast<int>(it - kForces.begin());
  if (model.velocity_index(dof) < 0)
    throw spec.error(node["force"], field + ".force",
                     "the vehicle does not model " + std::string(kDofs[static_cast<size_t>(dof)]) +
                         ", so it has no force " + f);
  return dof;
}

// R_b^n at the trim, for the current's surge component in the body.
Eigen::Matrix3d trim_attitude(const modeling::Model& model, const Eigen::VectorXd& x) {
  if (model.uses_quaternion()) {
    const int e0 = model.state_index("e0");
    return modeling::rotation_from_quaternion<double>(Eigen::Vector4d(x.segment<4>(e0)));
  }
  std::array<double, 3> angle{};
  const std::array<const char*, 3> names = {"phi", "theta", "psi"};
  for (size_t i = 0; i < 3; ++i)
    if (const int k = model.state_index(names[i]); k >= 0) angle[i] = x[k];
  return modeling::rotation_from_euler<double>(angle[0], angle[1], angle[2]);
}

// d tau / d (actuator) at the trim, forces x actuators: tau = M nu_dot on the modelled DOFs (the
// force modules' sum; the inputs enter nothing else), its derivative exact (automatic
// differentiation) along the actuator's state where it has one (its steady state is the
// command), else along the input.
Eigen::MatrixXd force_columns(const modeling::Model& model, const linearize::TrimResult& trim,
                              const std::vector<int>& actuators, const std::vector<int>& forces) {
  const auto J = linearize::jacobians(model, trim.x, trim.u, trim.point.environment);
  std::vector<int> dofs;
  for (int d = 0; d < 6; ++d)
    if (model.velocity_index(d) >= 0) dofs.push_back(d);
  const auto nd = static_cast<Eigen::Index>(dofs.size());
  Eigen::MatrixXd M(nd, nd), nu_dot(nd, static_cast<Eigen::Index>(actuators.size()));
  for (Eigen::Index i = 0; i < nd; ++i) {
    for (Eigen::Index j = 0; j < nd; ++j) M(i, j) = model.mass_matrix()(dofs[i], dofs[j]);
    const int v = model.velocity_index(dofs[i]);
    for (size_t j = 0; j < actuators.size(); ++j) {
      const int k = actuators[j];
      const int s = model.state_index(model.input_names()[static_cast<size_t>(k)]);
      nu_dot(i, static_cast<Eigen::Index>(j)) = s >= 0 ? J.A(v, s) : J.B(v, k);
    }
  }
  const Eigen::MatrixXd tau = M * nu_dot;
  Eigen::MatrixXd out(static_cast<Eigen::Index>(forces.size()), tau.cols());
  for (size_t f = 0; f < forces.size(); ++f)
    out.row(static_cast<Eigen::Index>(f)) =
        tau.row(std::find(dofs.begin(), dofs.end(), forces[f]) - dofs.begin());
  return out;
}

}  // namespace

bool has_force_inputs(const YAML::Node& virtual_inputs) {
  if (!virtual_inputs || !virtual_inputs.IsMap()) return false;
  for (const auto& entry : virtual_inputs)
    if (entry.second.IsMap() && entry.second["force"]) return true;
  return false;
}

ForceAllocationSpec read_force_allocation(const SpecFile& spec, const YAML::Node& virtual_inputs,
                                          const YAML::Node& allocation,
                                          const modeling::Model& model) {
  ForceAllocationSpec fa;
  for (const auto& entry : virtual_inputs) {
    const std::string name = entry.first.Scalar(), field = "virtual_inputs." + name;
    check_virtual_input_name(spec, entry.first, model);
    const int dof = force_index(spec, entry.second, field, model);
    const auto twice = std::find(fa.forces.begin(), fa.forces.end(), dof);
    if (twice != fa.forces.end())
      throw spec.error(entry.second["force"], field + ".force",
                       std::string("the force ") + kForces[static_cast<size_t>(dof)] +
                           " is already the virtual input '" +
                           fa.names[static_cast<size_t>(twice - fa.forces.begin())] + "'");
    fa.names.push_back(name);
    fa.forces.push_back(dof);
  }
  if (!allocation)
    throw spec.error(virtual_inputs, "allocation",
                     "missing: force virtual inputs need an allocation: block (method: qp or "
                     "pseudo_inverse, actuators: [...]) that maps them to the actuators");
  spec.check_keys(allocation, {"method", "actuators", "weights", "priorities", "rate_limits"},
                  "allocation");
  for (const char* key : {"method", "actuators"})
    if (!allocation[key]) throw spec.error(allocation, std::string("allocation.") + key, "missing");
  const std::string method = spec.text(allocation["method"], "allocation.method");
  if (method != "qp" && method != "pseudo_inverse")
    throw spec.error(allocation["method"], "allocation.method",
                     "'" + method + "' is not an allocation method: qp or pseudo_inverse");
  fa.qp = method == "qp";
  const std::vector<std::string> actuators =
      spec.names(allocation["actuators"], "allocation.actuators");
  for (const std::string& a : actuators) {
    const int k = model.input_index(a);
    if (k < 0 || std::count(actuators.begin(), actuators.end(), a) > 1)
      throw spec.error(
          allocation["actuators"], "allocation.actuators",
          "'" + a + (k < 0 ? "' is not one of the vehicle's inputs" : "' is given twice"));
    fa.actuators.push_back(k);
  }
  fa.weights = per_name(spec, allocation["weights"], "allocation.weights", actuators, "actuators");
  fa.priorities =
      per_name(spec, allocation["priorities"], "allocation.priorities", fa.names, "forces");
  if (allocation["rate_limits"]) {
    fa.rate_limits =
        per_name(spec, allocation["rate_limits"], "allocation.rate_limits", actuators, "actuators");
    for (Eigen::Index i = 0; i < fa.rate_limits.size(); ++i)  // not given: no rate limit
      if (!allocation["rate_limits"][actuators[static_cast<size_t>(i)]])
        fa.rate_limits[i] = std::numeric_limits<double>::infinity();
  }
  fa.node = allocation;
  return fa;
}

double ForceAllocation::thrust(int actuator, double n) const {
  const auto& p = model_->vehicle().propellers[static_cast<size_t>(propeller_[actuator])];
  return modeling::propeller_thrust_torque<double>(p, model_->vehicle().rho,
                                                   n * speed_scale_[actuator], V_a_[actuator])
      .first;
}

ForceAllocation::ForceAllocation(const SpecFile& spec, const ForceAllocationSpec& fa,
                                 const modeling::Model& model, const linearize::TrimResult& trim,
                                 double Ts)
    : model_(&model),
      names_(fa.names),
      forces_(fa.forces),
      Ts_(Ts),
      actuators_(fa.actuators),
      u_trim_(trim.u) {
  const auto na = static_cast<Eigen::Index>(actuators_.size());
  const Eigen::MatrixXd tau = force_columns(model, trim, actuators_, fa.forces);
  const double u_r = trim.x[model.velocity_index(0)] - (trim_attitude(model, trim.x).transpose() *
                                                        trim.point.environment.current_n)[0];
  alloc_.u_min.resize(na);
  alloc_.u_max.resize(na);
  a_trim_ = trim.u(actuators_);
  Eigen::VectorXd slope = Eigen::VectorXd::Ones(na);  // d a / d u: dT/dn of a propeller
  const auto& props = model.vehicle().propellers;
  for (Eigen::Index j = 0; j < na; ++j) {
    const int k = actuators_[static_cast<size_t>(j)];
    const std::string& name = model.input_names()[static_cast<size_t>(k)];
    const auto p =
        std::find_if(props.begin(), props.end(), [&](const auto& q) { return q.input == name; });
    propeller_.push_back(p == props.end() ? -1 : static_cast<int>(p - props.begin()));
    speed_scale_.push_back(1.0);
    V_a_.push_back(p == props.end() ? 0.0 : (1.0 - p->wake_fraction) * u_r);
    alloc_.u_min[j] = model.input_lower()[k];
    alloc_.u_max[j] = model.input_upper()[k];
    if (p == props.end()) continue;
    const modeling::Input* in = model.vehicle().find_input(name);
    const modeling::Unit* unit = in ? modeling::find_unit(in->unit) : nullptr;
    if (p->model == modeling::Propeller::Model::kKtTable && unit &&
        unit->quantity == modeling::Quantity::kAngularRate)  // K_T tables take rev/s (model.cpp)
      speed_scale_.back() = modeling::conversion_factor(*unit, *modeling::find_unit("rps"), name);
    // dT/dn by the complex step of the model's own thrust equation (exact to rounding).
    const double h = 1e-30, c = speed_scale_.back();
    slope[j] = modeling::propeller_thrust_torque<std::complex<double>>(
                   *p, model.vehicle().rho, {trim.u[k] * c, h * c}, {V_a_.back(), 0.0})
                   .first.imag() /
               h;
    if (!(std::fabs(slope[j]) > 0.0))
      throw spec.error(fa.node["actuators"], "allocation.actuators",
                       "the propeller " + name + " stands still at the trim (" + name + " = " +
                           std::to_string(trim.u[k]) +
                           "): its thrust n|n| has no slope there, so the thrust allocation "
                           "cannot be linearised; trim at a speed where it turns");
    const int a = static_cast<int>(j);
    const double T_lo = thrust(a, alloc_.u_min[j]), T_hi = thrust(a, alloc_.u_max[j]);
    alloc_.u_min[j] = std::min(T_lo, T_hi);
    alloc_.u_max[j] = std::max(T_lo, T_hi);
    a_trim_[j] = thrust(a, trim.u[k]);
  }
  alloc_.B = tau * slope.cwiseInverse().asDiagonal();
  linear_map_ = linear_map(spec, fa, model.num_inputs(), slope);
  alloc_.actuator_weight = fa.weights;
  alloc_.tau_weight = fa.priorities;
  alloc_.u_pref = a_trim_;
  if (fa.rate_limits.size()) {
    alloc_.rate_limit = fa.rate_limits;
    alloc_.Ts = Ts;
  }
  tau_trim_ = alloc_.B * a_trim_;
  if (fa.qp) qp_.emplace(alloc_);
}

// d u / d tau = diag(d u / d a) W^-1/2 (B W^-1/2)^+ on the actuators' rows.
Eigen::MatrixXd ForceAllocation::linear_map(const SpecFile& spec, const ForceAllocationSpec& fa,
                                            int num_inputs, const Eigen::VectorXd& slope) const {
  const Eigen::VectorXd w_isqrt = fa.weights.cwiseSqrt().cwiseInverse();
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(alloc_.B *
                                                                    w_isqrt.asDiagonal());
  if (cod.rank() < alloc_.B.rows())
    throw spec.error(fa.node["actuators"], "allocation.actuators",
                     "these actuators cannot produce the " + std::to_string(alloc_.B.rows()) +
                         " forces independently at the trim (the effectiveness d tau / d u has "
                         "rank " +
                         std::to_string(cod.rank()) + "): add actuators or drop a force");
  const Eigen::MatrixXd P = w_isqrt.asDiagonal() * cod.pseudoInverse();
  Eigen::MatrixXd map = Eigen::MatrixXd::Zero(num_inputs, alloc_.B.rows());
  for (Eigen::Index j = 0; j < P.rows(); ++j)
    map.row(actuators_[static_cast<size_t>(j)]) = P.row(j) / slope[j];
  return map;
}

Eigen::VectorXd ForceAllocation::allocate(const Eigen::VectorXd& dtau,
                                          const Eigen::VectorXd& u_prev, bool& attained) {
  const auto na = static_cast<Eigen::Index>(actuators_.size());
  Eigen::VectorXd a_prev;
  if (alloc_.rate_limit.size()) {
    a_prev.resize(na);
    for (Eigen::Index j = 0; j < na; ++j) {
      const double u = u_prev[actuators_[static_cast<size_t>(j)]];
      a_prev[j] = std::clamp(propeller_[j] >= 0 ? thrust(static_cast<int>(j), u) : u,
                             alloc_.u_min[j], alloc_.u_max[j]);
    }
  }
  const Eigen::VectorXd tau = tau_trim_ + dtau;
  const synthesis::AllocationResult r =
      qp_ ? qp_->allocate(tau, a_prev) : synthesis::allocate_pseudo_inverse(alloc_, tau, a_prev);
  attained = r.status == synthesis::AllocationStatus::Attained;
  Eigen::VectorXd u = u_trim_;
  for (Eigen::Index j = 0; j < na; ++j) {
    const int k = actuators_[static_cast<size_t>(j)];
    if (propeller_[j] < 0) {
      u[k] = r.u[j];
      continue;
    }
    const auto& p = model_->vehicle().propellers[static_cast<size_t>(propeller_[j])];
    const double s = speed_scale_[j];
    u[k] = synthesis::thrust_inverse(p, model_->vehicle().rho, r.u[j], V_a_[j],
                                     model_->input_lower()[k] * s, model_->input_upper()[k] * s)
               .n /
           s;
  }
  return u;
}

nlohmann::json ForceAllocation::operating_point_allocation() const {
  using nlohmann::json;
  json forces = json::array(), actuators = json::array(), rows = json::array();
  for (size_t f = 0; f < names_.size(); ++f)
    forces.push_back({{"name", names_[f]},
                      {"force", kForces[static_cast<size_t>(forces_[f])]},
                      {"priority", alloc_.tau_weight[static_cast<Eigen::Index>(f)]}});
  const auto& inputs = model_->vehicle().inputs;
  for (size_t j = 0; j < actuators_.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const int k = actuators_[j];
    const bool rate = alloc_.rate_limit.size() && std::isfinite(alloc_.rate_limit[i]);
    json a = {{"name", model_->input_names()[static_cast<size_t>(k)]},
              {"unit", inputs[static_cast<size_t>(k)].unit},
              {"trim", u_trim_[k]},
              {"min", model_->input_lower()[k]},
              {"max", model_->input_upper()[k]},
              {"weight", alloc_.actuator_weight[i]},
              {"rate_limit", rate ? json(alloc_.rate_limit[i]) : json(nullptr)},
              {"thrust", nullptr}};
    if (propeller_[j] >= 0) {
      const auto& p = model_->vehicle().propellers[static_cast<size_t>(propeller_[j])];
      // A K_T table's law is the vehicle's table (in rev/s), not coefficients: null, so that no
      // reader takes the bilinear fields' zeros for a law (the header refuses kt_table).
      const bool bilinear = p.model == modeling::Propeller::Model::kBilinear;
      a["thrust"] = {
          {"model", bilinear ? "bilinear" : "kt_table"},
          {"T_nn", bilinear ? json(p.T_nn) : json(nullptr)},
          {"T_nn_astern", bilinear && p.T_nn_astern ? json(*p.T_nn_astern) : json(nullptr)},
          {"T_nVa", bilinear ? json(p.T_nVa) : json(nullptr)},
          {"advance_speed", V_a_[j]}};
    }
    actuators.push_back(a);
  }
  for (Eigen::Index r = 0; r < alloc_.B.rows(); ++r)
    rows.push_back(std::vector<double>(alloc_.B.cols()));
  for (Eigen::Index r = 0; r < alloc_.B.rows(); ++r)
    for (Eigen::Index c = 0; c < alloc_.B.cols(); ++c)
      rows[static_cast<size_t>(r)][static_cast<size_t>(c)] = alloc_.B(r, c);
  return {{"method", qp_ ? "qp" : "pseudo_inverse"},
          {"sample_time", Ts_},
          {"forces", forces},
          {"actuators", actuators},
          {"effectiveness", rows}};
}

}  // namespace keelson::studies
