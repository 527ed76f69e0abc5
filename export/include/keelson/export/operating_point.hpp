// keelson/export/operating_point.hpp: the trim a controller was designed at, carried by its
// controller file, so that the exported code works in the vehicle's own signals (issue 21, 4).
//
// Every controller keelson designs works in DEVIATIONS from a trim (x*, u*): it is fed y - y*
// and r - r*, and its command is u - u*. A controller file records that trim as
//
//   "operating_point": {
//     "description": "remus100 at 1.5 m/s through the water, depth 10 m, current [0, 0, 0] m/s",
//     "vehicle": "remus100", "speed": 1.5, "depth": 10, "current": [0, 0, 0],   // optional
//     "measurements": [{"name": "u", "unit": "m/s", "trim": 1.5}],
//     "references": [{"name": "u_ref", "unit": "m/s", "trim": 1.5}],
//     "outputs": [{"name": "n", "unit": "rpm", "trim": 1460.98, "min": -2500, "max": 2500}]
//   }
//
// with one entry per signal of the controller, in its order (controller_signals() below), each
// with its unit (modeling/units.hpp: SI, or the vehicle's unit such as rpm) and trim value, and
// the command limits in ABSOLUTE terms (null: none), which must be the file's deviation limits
// plus the trim. `keelson design` and `keelson hinf/mpc/tune-pid --out` on a vehicle plant write
// it; the generated code's step() then takes absolute signals (docs/export.md, "Signals:
// absolute by default"). A file without it (hand-written, or designed on an SS/TF plant) is in
// deviations and exported as before.
//
// WARNING: an error signal (H-infinity's e_z = z_ref - z) has trim 0, as in deviations.
//
// A loop on VIRTUAL inputs (`keelson design`'s virtual_inputs:, e.g. n_diff of twin propellers)
// commands v, a deviation by definition: each output has trim 0 and its limits are v's interval.
// The operating point then also has
//
//   "allocation": {
//     "actuators": [{"name": "n1", "unit": "rps", "trim": 11.53, "min": -16.19, "max": 16.54},
//                   {"name": "n2", ...}],
//     "columns": [[0.5, -0.5]]          // one per output: T's column, one entry per actuator
//   }
//
// and the vehicle gets u = u_trim + sum over the loops of T v, clamped to the actuators' absolute
// limits (loops that share actuators superpose: the trim is added once, by the allocation header
// of export_allocation(), export.hpp; docs/export.md, "Virtual inputs").
//
// A loop on generalised FORCES (`keelson design`'s {force: X} virtual inputs and allocation:)
// commands a force deviation dtau (trim 0, unit N or N m); its "allocation" carries what the
// allocation of the demand tau* + sum dtau needs instead of "columns":
//
//   "allocation": {
//     "method": "qp", "sample_time": 0.1,           // qp | pseudo_inverse; Ts of the rate limits
//     "forces": [{"name": "X", "force": "X", "priority": 1}, {"name": "N", ...}],
//     "actuators": [{"name": "n1", "unit": "rps", "trim": 11.53, "min": -16.19, "max": 16.54,
//                    "weight": 1, "rate_limit": null,           // allocated unit per s; null: none
//                    "thrust": {"model": "bilinear", "T_nn": 0.437, "T_nn_astern": 0.254,
//                               "T_nVa": 0, "advance_speed": 1.5}},  // null: allocated in its unit
//                   ...],                     // (a K_T table: "model": "kt_table", T_* null)
//     "effectiveness": [[1, 1], [-0.395, 0.395]]     // B: one row per force, per allocated unit
//   }
//
// Every key is required (null where it means none), so that no hand edit falls into a default
// (docs/export.md, "Force virtual inputs"; the study writes it from studies::ForceAllocation).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

namespace keelson::exporting {

struct TrimmedSignal {
  std::string name, unit;
  double trim = 0.0;  // the signal's value at the operating point [unit]
  // Commands only: absolute limits [unit] (infinite: none).
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

// The thrust law of a propeller's input at the trim's advance speed V_a [m/s]: the bilinear
// T = T_nn |n| n + T_nVa |n| V_a (astern coefficient T_nn_astern for n < 0; 0: none), or a K_T
// table (kt_table: its coefficients stay 0; the loops export, the allocation header refuses it).
struct ThrustLaw {
  bool kt_table = false;
  double T_nn = 0.0, T_nn_astern = 0.0, T_nVa = 0.0, advance_speed = 0.0;
};

// The allocation of force demands (above): per force its name, component (0..5 = X Y Z K M N)
// and priority Q; per actuator its weight W, rate limit (infinite: none) and thrust law (none:
// allocated in its own unit); B per allocated unit.
struct ForceAllocation {
  bool qp = true;  // else pseudo_inverse
  double sample_time = 0.0;
  std::vector<std::string> forces;
  std::vector<int> components;
  Eigen::VectorXd priorities, weights, rate_limits;
  std::vector<std::optional<ThrustLaw>> thrust;
  Eigen::MatrixXd B;  // forces x actuators
};

// u = u_trim + T v for the actuators a loop's virtual commands move, or (`force`) the allocation
// of its force commands.
struct Allocation {
  std::vector<TrimmedSignal> actuators;  // vehicle inputs: unit, trim, absolute limits
  Eigen::MatrixXd T;                     // actuators x the controller's outputs (linear only)
  std::optional<ForceAllocation> force;
};

struct OperatingPoint {
  std::string description;
  std::vector<TrimmedSignal> measurements, references, outputs;
  nlohmann::json where;                  // vehicle, speed, depth, current as given (may be empty)
  std::optional<Allocation> allocation;  // the outputs are virtual commands (above)
};

// The signal names of a controller file by role, and its command limits as deviations
// (+-infinity: none). Measurements: state-space inputs (an error e_X too), PID and cascade
// measurements, an MPC's states; references: the X_ref of integral action, PID references (a
// cascade's: outer, then the inner setpoint), an MPC's "<output>_ref"; outputs: the commands.
struct ControllerSignals {
  std::vector<std::string> measurements, references, outputs;
  Eigen::VectorXd u_min, u_max;
};
ControllerSignals controller_signals(const nlohmann::json& file, const std::string& context);

// The file's "operating_point", checked against `signals` (names in order, units known, finite
// numbers, limits equal to the deviation limits plus the trim; with an allocation: outputs of
// trim 0, actuators with plain names, known units, min <= trim <= max, one column of finite
// numbers, not all 0, per output; a force allocation: a known method, Ts > 0, forces with plain
// names, one of X Y Z K M N each at most once, priorities and weights > 0, rate limits > 0 or
// null, finite actuator limits, bilinear thrust laws with T_nn > 0 or kt_table laws with null
// coefficients (the header refuses those), B of finite numbers, every
// output one of the forces, in N or N m); InputError naming the file and field (an unknown key
// by name). Empty optional without the field.
std::optional<OperatingPoint> read_operating_point(const nlohmann::json& file,
                                                   const ControllerSignals& signals,
                                                   const std::string& context);
nlohmann::json to_json(const OperatingPoint& op);

// The file without "operating_point", for the readers of each kind (which refuse unknown fields).
nlohmann::json without_operating_point(const nlohmann::json& file);

}  // namespace keelson::exporting
