// keelson/studies/force_allocation.hpp: virtual generalised forces of a design study.
//
// A loop may drive a body-axis generalised force (X Y Z [N], K M N [N m], SNAME) instead of an
// actuator; a thrust/control allocation turns the loops' demands into actuator commands:
//   virtual_inputs:
//     X: {force: X}                 # the surge force
//     N: {force: N}                 # the yaw moment
//   allocation:
//     method: qp                    # qp (synthesis::QpAllocator) or pseudo_inverse
//     actuators: [n1, n2]           # the vehicle inputs it moves; the others stay at the trim
//     weights: {n1: 1, n2: 1}       # W, > 0 (optional, default 1)
//     priorities: {X: 1, N: 100}    # Q, > 0: which force wins when not all can be met
//     rate_limits: {n1: 200}        # per actuator, in the allocated unit per s (optional)
// The allocated unit of an actuator that is a propeller's input is its THRUST T [N] (mapped to
// the shaft speed by synthesis::thrust_inverse, the model's thrust equation inverted exactly);
// every other actuator is allocated in its own unit. The effectiveness B (forces x actuators)
// is d tau / d a at the trim from the model itself: tau = M nu_dot on the modelled DOFs, its
// Jacobian by automatic differentiation (linearize::jacobians) along the actuator's state where
// it has one (its steady state is the command) or along the input, divided by dT/dn for a
// propeller. The trim's allocated values a* give the trim's forces tau* = B a*; a demand is
// tau* + dtau, allocated with a* as the preferred value, so an unsaturated demand gives
// a = a* + P dtau, P = W^-1/2 (B W^-1/2)^+ (B of full row rank).
//
//   const auto fa = read_force_allocation(spec, root["virtual_inputs"], root["allocation"], model);
//   ForceAllocation alloc(spec, fa, model, trim, Ts);      // B, d u / d tau at the trim
//   bool attained;
//   Eigen::VectorXd u = alloc.allocate(dtau, u_prev, attained);   // absolute model inputs
//
// The design study does this (docs/design-specs.md, "Force virtual inputs").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "keelson/linearize/trim.hpp"
#include "keelson/modeling/model.hpp"
#include "keelson/studies/spec_file.hpp"
#include "keelson/synthesis/allocation.hpp"

namespace keelson::studies {

// The spec's force virtual inputs and allocation block, as read (before the trim).
struct ForceAllocationSpec {
  std::vector<std::string> names;  // the virtual inputs, in the spec's order
  std::vector<int> forces;         // per name: its component of tau, 0..5 = X Y Z K M N
  bool qp = true;                  // method: qp, else pseudo_inverse
  std::vector<int> actuators;      // model input indices
  Eigen::VectorXd weights, priorities, rate_limits;  // per actuator, per force, per actuator
  YAML::Node node;                                   // `allocation:`, for errors at the trim
};

// True if `virtual_inputs` has an entry written {force: ...} (then every entry must be one).
bool has_force_inputs(const YAML::Node& virtual_inputs);

// The spec's force virtual inputs and its `allocation:`. InputError (file, line, field) for a
// name that is not a plain identifier or is a vehicle input or state, a force that is not one of
// X Y Z K M N or of a DOF the vehicle does not model, a force given twice, an entry that is not
// {force: ...}, a missing or unknown allocation key, an unknown method, an actuator that is not a
// vehicle input or is given twice, a weight, priority or rate limit that is not a positive
// number or names no actuator or force.
ForceAllocationSpec read_force_allocation(const SpecFile& spec, const YAML::Node& virtual_inputs,
                                          const YAML::Node& allocation,
                                          const modeling::Model& model);

// The allocation at a trim: effectiveness, linear map and the nonlinear allocator of the loop.
class ForceAllocation {
 public:
  // Ts: the controller's sample time (of the rate limits). InputError (at allocation.actuators)
  // when the actuators cannot produce the forces independently at the trim (B not of full row
  // rank) or a propeller stands still at the trim (its thrust n|n| has no slope there).
  ForceAllocation(const SpecFile& spec, const ForceAllocationSpec& fa, const modeling::Model& model,
                  const linearize::TrimResult& trim, double Ts);

  // d tau / d a at the trim (forces x actuators; a: thrust for propellers).
  const Eigen::MatrixXd& effectiveness() const { return alloc_.B; }
  // d u / d tau at the trim, unsaturated (model inputs x forces): the loops' column T, so the
  // loop's linear plant is the linearisation's B T.
  const Eigen::MatrixXd& linear_map() const { return linear_map_; }
  // The absolute model inputs for the demand tau* + dtau (one entry per force), allocated with
  // saturation (and rate limits about u_prev, the previous absolute inputs), propeller thrusts
  // inverted to shaft speeds. `attained`: the allocation met the demand.
  Eigen::VectorXd allocate(const Eigen::VectorXd& dtau, const Eigen::VectorXd& u_prev,
                           bool& attained);
  // The controller file's operating_point.allocation of a loop on these forces
  // (export/operating_point.hpp): the method, Ts, the forces and priorities, the actuators with
  // their trims, absolute limits, weights, rate limits and thrust laws, B; what the generated
  // allocation header is built from.
  nlohmann::json operating_point_allocation() const;

 private:
  double thrust(int actuator, double n) const;  // the model's T(n, V_a*), n in the input's unit
  Eigen::MatrixXd linear_map(const SpecFile& spec, const ForceAllocationSpec& fa, int num_inputs,
                             const Eigen::VectorXd& slope) const;
  const modeling::Model* model_;
  std::vector<std::string> names_;  // the forces' virtual inputs
  std::vector<int> forces_;         // their components, 0..5 = X Y Z K M N
  double Ts_;
  std::vector<int> actuators_, propeller_;  // per actuator: its propeller index or -1
  std::vector<double> speed_scale_;         // input unit -> the propeller equation's unit
  std::vector<double> V_a_;                 // the trim's advance speed per propeller actuator
  Eigen::VectorXd u_trim_, a_trim_, tau_trim_;
  synthesis::AllocationSpec alloc_;
  std::optional<synthesis::QpAllocator> qp_;  // method qp; else the pseudo-inverse
  Eigen::MatrixXd linear_map_;
};

}  // namespace keelson::studies
