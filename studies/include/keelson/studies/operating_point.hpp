// keelson/studies/operating_point.hpp: the "operating_point" of a designed controller file
// (export/operating_point.hpp), so that its exported code works in the vehicle's own signals.
//
//   record["operating_point"] = operating_point_json(vehicle_trim(model, trim), record, path);
//
// Each signal of the controller is named by SNAME: a state (u v w p q r x y z phi theta psi, SI
// units m/s, rad/s, m, rad; trim x*), a vehicle input (its unit from the vehicle file, e.g.
// rpm; trim u*), X_ref (the reference of state X: X's unit and trim) or e_X (an error X_ref - X:
// X's unit, trim 0). The command limits are the vehicle's absolute limits.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "keelson/linearize/trim.hpp"
#include "keelson/modeling/model.hpp"

namespace keelson::studies {

// A vehicle at its trim, as the operating point needs it.
struct VehicleTrim {
  std::string description;  // "remus100 at 1.5 m/s through the water, depth 10 m, current .."
  nlohmann::json where;     // {vehicle, speed, depth, current}
  std::vector<std::string> states, inputs, input_units;
  Eigen::VectorXd x, u, u_min, u_max;  // trim and absolute input limits
};
VehicleTrim vehicle_trim(const modeling::Model& model, const linearize::TrimResult& trim);

// Whether `record` is a controller file keelson export reads (not, e.g., an NMPC record).
bool exportable(const nlohmann::json& record);

// The operating point of the controller file `record` (`context` names it in errors): every
// signal's unit and trim as above. NumericalError for a signal name none of the rules covers
// (a new kind's convention must be added here).
nlohmann::json operating_point_json(const VehicleTrim& vehicle, const nlohmann::json& record,
                                    const std::string& context);

// The same for a loop on virtual inputs, `allocation` its T (vehicle inputs x the record's
// outputs, design-specs.md "Virtual inputs"): each command has trim 0 (v is a deviation), the
// record's limits (v's interval) and the unit of the actuators its column moves ("1" if they
// differ), and "allocation" lists those actuators (unit, trim, absolute limits) with T's rows
// for them (export/operating_point.hpp).
nlohmann::json operating_point_json(const VehicleTrim& vehicle, const nlohmann::json& record,
                                    const std::string& context, const Eigen::MatrixXd& allocation);

// The same for a loop on FORCE virtual inputs, `allocation` the study's
// ForceAllocation::operating_point_allocation(): each command has trim 0, the record's limits
// and its force's unit (N for X Y Z, N m for K M N).
nlohmann::json force_operating_point_json(const VehicleTrim& vehicle, const nlohmann::json& record,
                                          const std::string& context,
                                          const nlohmann::json& allocation);

}  // namespace keelson::studies
