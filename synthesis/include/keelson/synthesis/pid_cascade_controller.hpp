// keelson/synthesis/pid_cascade_controller.hpp: the runtime PID cascade (two one-loop
// PidControllers, pid_controller.hpp) and its controller JSON, the one `keelson tune-pid` and the
// cascaded `pid` kind of `keelson design` write, the nonlinear check closes around the vehicle
// (verification/pid_feedback.hpp) and `keelson export` turns into C++.
//
//   PidCascadeConfig cfg = pid_cascade_config_from_json(j, "depth.json");
//   PidCascadeController k(cfg);               // validates; InputError names the field
//   double u = k.step(r, y_outer, y_inner);    // one sample -> the actuator command
//
// ## Controller JSON
//   {"type": "pid_cascade", "outer": PID controller JSON, "inner": PID controller JSON}
// Each part is one loop without a decoupler (pid_controller.hpp); the outer loop's output and
// only actuator are the inner loop's reference (e.g. "theta_ref"), both have the same Ts, and the
// two loops measure different signals.
//
// ## One sample, step(r, y_outer, y_inner) (Fossen 2011, Handbook of Marine Craft Hydrodynamics
// and Motion Control, sec. 12.2: psi -> r -> delta_r, z -> theta -> delta_s)
//   r_inner = outer.step(r, y_outer)        limited to the outer loop's [u_min, u_max]; the
//                                           outer anti-windup acts on that limit
//   u       = inner.step(r_inner, y_inner)  limited to the actuator's [u_min, u_max], the inner
//                                           anti-windup on it
// reset() resets both loops. transfer(r, y_outer, y_inner, u) is bumpless transfer of the whole
// cascade: the outer loop is set to hand the inner one its own measurement as setpoint (clipped
// to the outer limits: no setpoint jump), the inner loop to return u (PidController::transfer).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "keelson/synthesis/pid_controller.hpp"

namespace keelson::synthesis {

struct PidCascadeConfig {
  PidControllerConfig outer, inner;
};

// InputError naming the field (prefixed by `context`) for anything the JSON section above does
// not allow.
PidCascadeConfig pid_cascade_config_from_json(const nlohmann::json& j, const std::string& context);
nlohmann::json to_json(const PidCascadeConfig& config);

class PidCascadeController {
 public:
  explicit PidCascadeController(PidCascadeConfig config);  // validates (InputError)

  // One sample: the outer reference and both measurements -> the actuator command (saturated).
  double step(double reference, double outer_measurement, double inner_measurement);
  void reset();
  // Bumpless transfer: afterwards step(reference, outer_measurement, inner_measurement) returns
  // `actuator_output` (clipped to the actuator limits) with the inner setpoint at the inner
  // measurement (clipped to the outer limits).
  void transfer(double reference, double outer_measurement, double inner_measurement,
                double actuator_output);

  PidCascadeConfig config() const { return {outer_.config(), inner_.config()}; }
  const PidController& outer() const { return outer_; }
  const PidController& inner() const { return inner_; }
  double inner_reference() const { return inner_reference_; }  // r_inner of the last step

 private:
  PidController outer_, inner_;
  double inner_reference_ = 0.0;
};

}  // namespace keelson::synthesis
