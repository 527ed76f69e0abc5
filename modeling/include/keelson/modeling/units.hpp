// keelson/modeling/units.hpp: the closed list of units a keelson file may name, and exact
// conversions between them.
//
// A `unit:` field (vehicle inputs, identification data columns) names one of these; anything
// else is refused, and so is a unit of another quantity than the field's (rpm for a rudder
// angle). Values are converted on read: to SI, or, for a shaft speed, to the unit the vehicle
// declares (its thrust coefficients are given per rpm^2 or per rps^2).
//
//   const Unit& u = unit_named("knots", "data.csv: column U");   // InputError if unknown
//   convert(10.0, u, unit_named("m/s", ""));   // 10 * 1852 / 3600 exactly as the ratio 463/90
//
// Each unit is (num / den) * pi^pi_power of its quantity's SI unit, so that a conversion
// within one quantity is one rational factor (and one pi factor when only one side has pi):
// rpm -> rps is exactly 1/60, knots -> m/s is 1852/3600, deg -> rad is pi/180.
#pragma once

#include <string>
#include <vector>

namespace keelson::modeling {

enum class Quantity {
  kDimensionless,
  kLength,
  kTime,
  kVelocity,
  kAngle,
  kAngularRate,  // rad/s, also shaft speeds (rps, rpm)
  kForce,
  kMoment,
  kVoltage,
  kCurrent,
};

struct Unit {
  const char* name;
  Quantity quantity;
  double num, den;  // factor to SI = num / den * pi^pi_power
  int pi_power;
};

// "angle", "velocity", ...: for messages.
const char* quantity_name(Quantity q);

// Every known unit, in the order of the table (the SI unit of each quantity first).
const std::vector<Unit>& known_units();

// The unit named `name` (exact spelling), or nullptr.
const Unit* find_unit(const std::string& name);
// "unknown unit '<name>' (known: 1, -, m, ...)".
std::string unknown_unit_message(const std::string& name);

// The unit named `name` (exact spelling, e.g. "deg", "rad/s", "knots"); InputError
// "<context>: unknown unit '<name>' (known: ...)" otherwise.
const Unit& unit_named(const std::string& name, const std::string& context);

// The SI unit of a quantity (rad for an angle, rad/s for a rate, N m for a moment).
const Unit& si_unit(Quantity q);

// Factor that converts a value in `from` to `to` (value_to = factor * value_from); InputError
// naming `context` if the two are not of the same quantity.
double conversion_factor(const Unit& from, const Unit& to, const std::string& context);

// The quantity of a vehicle signal by its SNAME name (u v w U: velocity; p q r: angular rate;
// phi theta psi beta: angle; x y z: length; X Y Z: force; K M N: moment; t: time), or nullptr
// for a name with no fixed quantity.
const Quantity* signal_quantity(const std::string& signal);

}  // namespace keelson::modeling
