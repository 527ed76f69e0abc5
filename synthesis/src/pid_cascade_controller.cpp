// The runtime PID cascade and its JSON (pid_cascade_controller.hpp documents both).
#include "keelson/synthesis/pid_cascade_controller.hpp"

#include <algorithm>
#include <utility>

#include "keelson/common/error.hpp"

namespace keelson::synthesis {

namespace {

const PidLoop& only_loop(const PidControllerConfig& c, const std::string& field) {
  if (c.loops.size() != 1 || c.decoupler.size() != 0 || c.dynamic_decoupler)
    throw InputError(field + ": a cascade stage is one PID loop without a decoupler");
  return c.loops.front();
}

// What the JSON section of the header requires beyond each part being a valid PID controller.
void validate(const PidCascadeConfig& c, const std::string& context) {
  const PidLoop& o = only_loop(c.outer, context + ": outer");
  const PidLoop& i = only_loop(c.inner, context + ": inner");
  if (o.output != i.reference)
    throw InputError(context + ": outer.loops[0].output is '" + o.output +
                     "', it must be the inner loop's reference '" + i.reference + "'");
  if (c.outer.actuators != std::vector<std::string>{i.reference})
    throw InputError(context + ": outer.actuators must be [\"" + i.reference +
                     "\"] (the inner loop's reference)");
  if (c.outer.Ts != c.inner.Ts)
    throw InputError(context + ": outer.Ts and inner.Ts differ (one sample time for the cascade)");
  if (o.measurement == i.measurement)
    throw InputError(context +
                     ": outer.loops[0].measurement and inner.loops[0].measurement are "
                     "both '" +
                     o.measurement + "' (a cascade measures two signals)");
}

Eigen::VectorXd one(double v) {
  return Eigen::VectorXd::Constant(1, v);
}

}  // namespace

nlohmann::json to_json(const PidCascadeConfig& c) {
  return {{"type", "pid_cascade"}, {"outer", to_json(c.outer)}, {"inner", to_json(c.inner)}};
}

PidCascadeConfig pid_cascade_config_from_json(const nlohmann::json& j, const std::string& context) {
  if (!j.is_object()) throw InputError(context + ": a PID cascade is a JSON object");
  for (const auto& [key, value] : j.items())
    if (key != "type" && key != "outer" && key != "inner")
      throw InputError(context + ": " + key +
                       ": unknown key (expected one of: inner, outer, type)");
  for (const char* key : {"type", "outer", "inner"})
    if (!j.contains(key)) throw InputError(context + ": " + key + ": missing");
  if (j["type"] != "pid_cascade")
    throw InputError(context + ": type: must be \"pid_cascade\", got " + j["type"].dump());
  PidCascadeConfig c{pid_controller_config_from_json(j["outer"], context + ": outer"),
                     pid_controller_config_from_json(j["inner"], context + ": inner")};
  validate(c, context);
  return c;
}

// The cascade's own rules are checked before either loop is built (each PidController checks its
// loop).
PidCascadeController::PidCascadeController(PidCascadeConfig config)
    : outer_((validate(config, "PID cascade"), std::move(config.outer))),
      inner_(std::move(config.inner)) {}

double PidCascadeController::step(double r, double y_outer, double y_inner) {
  inner_reference_ = outer_.step(one(r), one(y_outer))[0];
  return inner_.step(one(inner_reference_), one(y_inner))[0];
}

void PidCascadeController::reset() {
  outer_.reset();
  inner_.reset();
  inner_reference_ = 0.0;
}

void PidCascadeController::transfer(double r, double y_outer, double y_inner, double u) {
  const PidLoop& o = outer_.config().loops[0];
  const double setpoint = std::clamp(y_inner, o.u_min, o.u_max);
  outer_.transfer(one(r), one(y_outer), one(setpoint));
  inner_.transfer(one(setpoint), one(y_inner), one(u));
}

}  // namespace keelson::synthesis
