// The unit table (units.hpp).
#include "keelson/modeling/units.hpp"

#include <cmath>
#include <map>

#include "keelson/common/error.hpp"
#include "keelson/common/input_text.hpp"

namespace keelson::modeling {

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::kDimensionless:
      return "dimensionless";
    case Quantity::kLength:
      return "length";
    case Quantity::kTime:
      return "time";
    case Quantity::kVelocity:
      return "velocity";
    case Quantity::kAngle:
      return "angle";
    case Quantity::kAngularRate:
      return "angular rate";
    case Quantity::kForce:
      return "force";
    case Quantity::kMoment:
      return "moment";
    case Quantity::kVoltage:
      return "voltage";
    case Quantity::kCurrent:
      return "current";
  }
  return "?";
}

const std::vector<Unit>& known_units() {
  using Q = Quantity;
  // 1 knot = 1 international nautical mile (1852 m) per hour; 1 rev = 2 pi rad.
  static const std::vector<Unit> units = {
      {"1", Q::kDimensionless, 1, 1, 0},
      {"-", Q::kDimensionless, 1, 1, 0},
      {"m", Q::kLength, 1, 1, 0},
      {"mm", Q::kLength, 1, 1000, 0},
      {"cm", Q::kLength, 1, 100, 0},
      {"km", Q::kLength, 1000, 1, 0},
      {"nmi", Q::kLength, 1852, 1, 0},
      {"s", Q::kTime, 1, 1, 0},
      {"ms", Q::kTime, 1, 1000, 0},
      {"min", Q::kTime, 60, 1, 0},
      {"h", Q::kTime, 3600, 1, 0},
      {"m/s", Q::kVelocity, 1, 1, 0},
      {"knots", Q::kVelocity, 1852, 3600, 0},
      {"kn", Q::kVelocity, 1852, 3600, 0},
      {"km/h", Q::kVelocity, 1000, 3600, 0},
      {"rad", Q::kAngle, 1, 1, 0},
      {"deg", Q::kAngle, 1, 180, 1},
      {"rad/s", Q::kAngularRate, 1, 1, 0},
      {"deg/s", Q::kAngularRate, 1, 180, 1},
      {"rps", Q::kAngularRate, 2, 1, 1},
      {"rpm", Q::kAngularRate, 2, 60, 1},
      {"N", Q::kForce, 1, 1, 0},
      {"kN", Q::kForce, 1000, 1, 0},
      {"N m", Q::kMoment, 1, 1, 0},
      {"kN m", Q::kMoment, 1000, 1, 0},
      {"V", Q::kVoltage, 1, 1, 0},
      {"A", Q::kCurrent, 1, 1, 0},
  };
  return units;
}

const Unit* find_unit(const std::string& name) {
  for (const Unit& u : known_units())
    if (name == u.name) return &u;
  return nullptr;
}

std::string unknown_unit_message(const std::string& name) {
  std::string list;
  for (const Unit& u : known_units()) list += (list.empty() ? "" : ", ") + std::string(u.name);
  return "unknown unit '" + echo(name) + "' (known: " + list + ")";
}

const Unit& unit_named(const std::string& name, const std::string& context) {
  if (const Unit* u = find_unit(name)) return *u;
  throw InputError(context + ": " + unknown_unit_message(name));
}

const Unit& si_unit(Quantity q) {
  for (const Unit& u : known_units())
    if (u.quantity == q) return u;               // the table lists each quantity's SI unit first
  throw InputError("no unit of this quantity");  // unreachable: every quantity is in the table
}

double conversion_factor(const Unit& from, const Unit& to, const std::string& context) {
  if (from.quantity != to.quantity)
    throw InputError(context + ": unit '" + from.name + "' is " + quantity_name(from.quantity) +
                     ", but this value is " + quantity_name(to.quantity) + " (e.g. " +
                     si_unit(to.quantity).name + ")");
  // One rounding for the rational part (exact when both are integers below 2^53 and the
  // result is representable), one for pi.
  const double rational = (from.num * to.den) / (from.den * to.num);
  const int pi_power = from.pi_power - to.pi_power;
  return pi_power == 0 ? rational : rational * std::pow(M_PI, pi_power);
}

const Quantity* signal_quantity(const std::string& signal) {
  static const std::map<std::string, Quantity> quantities = {
      {"u", Quantity::kVelocity},    {"v", Quantity::kVelocity},    {"w", Quantity::kVelocity},
      {"U", Quantity::kVelocity},    {"p", Quantity::kAngularRate}, {"q", Quantity::kAngularRate},
      {"r", Quantity::kAngularRate}, {"phi", Quantity::kAngle},     {"theta", Quantity::kAngle},
      {"psi", Quantity::kAngle},     {"beta", Quantity::kAngle},    {"x", Quantity::kLength},
      {"y", Quantity::kLength},      {"z", Quantity::kLength},      {"X", Quantity::kForce},
      {"Y", Quantity::kForce},       {"Z", Quantity::kForce},       {"K", Quantity::kMoment},
      {"M", Quantity::kMoment},      {"N", Quantity::kMoment},      {"t", Quantity::kTime},
  };
  const auto it = quantities.find(signal);
  return it == quantities.end() ? nullptr : &it->second;
}

}  // namespace keelson::modeling
