#include "keelson/modeling/froude_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "keelson/common/error.hpp"
#include "keelson/modeling/expression.hpp"
#include "keelson/modeling/parameters.hpp"
#include "vehicle_symbols.hpp"

namespace keelson::modeling {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// The factors one scaling applies, by dimension.
struct Factors {
  double k, rho_ratio;
  double length() const { return k; }
  double area() const { return k * k; }
  double time() const { return std::sqrt(k); }
  double velocity() const { return std::sqrt(k); }
  double rate() const { return 1.0 / std::sqrt(k); }
  double force() const { return k * k * k * rho_ratio; }  // also mass
  double moment() const { return force() * k; }
  double inertia() const { return force() * k * k; }
  double of(Quantity q, const std::string& what) const {
    try {
      return froude_factor(q, k, rho_ratio);
    } catch (const InputError& e) {
      throw InputError(what + ": " + e.what());
    }
  }
};

// The factor of each term symbol (term_symbols order); NaN where it has none (a voltage input).
std::vector<double> symbol_factors(const Vehicle& v, const Factors& f) {
  const double s = f.velocity(), w = f.rate();
  std::vector<double> out = {s, s, s, w, w, w, s, 1.0, 1.0, 1.0, f.length()};
  for (const Input& in : v.inputs) {
    const Unit* u = find_unit(in.unit);
    const bool scalable =
        u && u->quantity != Quantity::kVoltage && u->quantity != Quantity::kCurrent;
    out.push_back(scalable ? f.of(u->quantity, "") : std::nan(""));
  }
  return out;  // no motor shaft speeds: froude_scale refuses motors
}

// Not inlined: inlined here, GCC 12 cannot see that a compiled term's stack is written before it
// is read (-Wmaybe-uninitialized); the model's own calls are not inlined either.
[[gnu::noinline]] double evaluate_term(const Expression& e, const std::vector<double>& values) {
  return e.evaluate(values.data());
}

// term(scaled symbols) / term(symbols), the same at two points: the term is a product of powers
// of the symbols (homogeneous) and this is its dimension's factor. InputError otherwise.
double term_factor(const Vehicle& v, const Coefficient& c, const std::vector<double>& factors) {
  const std::vector<std::string> symbols = term_symbols(v);
  const std::string what = "hydrodynamics.coefficients." + c.name;
  const Expression e(c.term, symbols, v.name + ": " + what);
  for (int i : e.used_symbols())
    if (std::isnan(factors[static_cast<size_t>(i)]))
      throw InputError(v.name + ": " + what + ": its term reads '" + symbols[i] +
                       "', an input without a Froude scale (unit " +
                       v.inputs[static_cast<size_t>(i - kFirstInputSymbol)].unit + ")");
  double ratio[2] = {0.0, 0.0};
  for (int p = 0; p < 2; ++p) {
    std::vector<double> base(symbols.size()), scaled(symbols.size());
    for (size_t i = 0; i < symbols.size(); ++i) {
      base[i] = (p == 0 ? 0.5 : 1.7) + (p == 0 ? 0.13 : 0.29) * static_cast<double>(i);
      scaled[i] = base[i] * (std::isnan(factors[i]) ? 1.0 : factors[i]);
    }
    try {
      ratio[p] = evaluate_term(e, scaled) / evaluate_term(e, base);
    } catch (const NumericalError&) {
      ratio[p] = std::nan("");
    }
  }
  if (!std::isfinite(ratio[0]) || ratio[0] == 0.0 ||
      std::fabs(ratio[0] - ratio[1]) > 1e-9 * std::fabs(ratio[0]))
    throw InputError(v.name + ": " + what + ": the dimension of its term '" + c.term +
                     "' is unknown (not a product of powers of u v w p q r U z and the inputs); "
                     "scale it by hand or write it in primed form");
  return ratio[0];
}

// The factor of a named parameter (a coefficient, an added-mass derivative, an mmg parameter).
double parameter_factor(const Vehicle& v, const std::string& name,
                        const std::map<std::string, double>& coefficient_factor, const Factors& f) {
  if (const auto it = coefficient_factor.find(name); it != coefficient_factor.end())
    return it->second;
  if (name.rfind(kMmgParameterPrefix, 0) == 0) return 1.0;  // all primed or ratios
  static const std::string forces = "XYZKMN", velocities = "uvwpqr";
  if (name.size() == 5 && name.substr(2) == "dot" && forces.find(name[0]) != std::string::npos &&
      velocities.find(name[1]) != std::string::npos) {
    if (v.added_mass_primed) return 1.0;
    return f.force() * (forces.find(name[0]) >= 3 ? f.k : 1.0) *
           (velocities.find(name[1]) >= 3 ? f.k : 1.0);
  }
  throw InputError(v.name + ": uncertainty: '" + name + "' has no known dimension");
}

void scale_inputs(Vehicle& v, const Factors& f) {
  for (Input& in : v.inputs) {
    const Unit* u = find_unit(in.unit);
    if (!u) throw InputError(v.name + ": inputs." + in.name + ": unknown unit '" + in.unit + "'");
    const double g = f.of(u->quantity, v.name + ": inputs." + in.name);
    in.min *= g;
    in.max *= g;
    if (in.actuator) {
      in.actuator->time_constant *= f.time();
      in.actuator->rate_limit *= g / f.time();
    }
  }
}

void scale_coefficients(Vehicle& v, const Factors& f, std::map<std::string, double>& factor) {
  std::vector<double> symbols = symbol_factors(v, f);
  // Primed terms read u..r, U and z made dimensionless and the inputs as they are
  // (model_impl.hpp): a primed value keeps its force only where its term reads no scaled input.
  if (v.primed) std::fill(symbols.begin(), symbols.begin() + kFirstInputSymbol, 1.0);
  for (Coefficient& c : v.coefficients) {
    const double g = (v.primed           ? 1.0
                      : c.equation() < 3 ? f.force()
                                         : f.moment()) /
                     term_factor(v, c, symbols);
    c.value *= g;
    c.standard_error *= g;
    factor[c.name] = g;
  }
  // M_A is rebuilt from these when the scaled vehicle is read back (froude_scale).
  for (auto& [name, value] : v.added_mass_derivatives) value *= parameter_factor(v, name, {}, f);
}

void scale_propellers(Vehicle& v, const Factors& f) {
  // T = T_nn |n| n + T_nVa |n| V_a, Q likewise with a moment: force / rate^2, force / (rate
  // velocity), moment / rate^2, moment / (rate velocity).
  const double nn = f.rate() * f.rate(), nVa = f.rate() * f.velocity();
  for (Propeller& p : v.propellers) {
    p.T_nn *= f.force() / nn;
    if (p.T_nn_astern) *p.T_nn_astern *= f.force() / nn;
    p.T_nVa *= f.force() / nVa;
    p.Q_nn *= f.moment() / nn;
    p.Q_nVa *= f.moment() / nVa;
    p.diameter *= f.length();
    p.position *= f.length();
  }
}

void scale_surfaces(Vehicle& v, const Factors& f) {
  for (Fin& fin : v.fins) {
    fin.area *= f.area();
    fin.position *= f.length();
  }
  for (auto* list : {&v.rudders, &v.trim_tabs})
    for (NormalForceSurface& s : *list) {
      s.area *= f.area();
      s.position *= f.length();
    }
  if (v.cross_flow)
    for (auto* list : {&v.cross_flow->x, &v.cross_flow->b})
      for (double& x : *list) x *= f.length();
  if (v.wind) {
    v.wind->A_front *= f.area();
    v.wind->A_lateral *= f.area();
    v.wind->L *= f.length();
    v.wind->H *= f.length();
  }
  if (v.wave_loads) {
    v.wave_loads->draft *= f.length();
    for (auto* list : {&v.wave_loads->x, &v.wave_loads->b, &v.wave_loads->hull_offsets})
      for (double& x : *list) x *= f.length();
  }
  if (v.mmg) {  // ship data; the rest is primed or a ratio
    for (double* x : {&v.mmg->L, &v.mmg->d, &v.mmg->D_P, &v.mmg->H_R, &v.mmg->x_P, &v.mmg->x_R})
      *x *= f.length();
    v.mmg->A_R *= f.area();
  }
}

void scale_uncertainty(Vehicle& v, const Factors& f, const std::map<std::string, double>& factor) {
  Uncertainty& u = v.uncertainty;
  Eigen::VectorXd g(static_cast<Eigen::Index>(u.names.size()));
  for (size_t i = 0; i < u.names.size(); ++i)
    g[static_cast<Eigen::Index>(i)] = parameter_factor(v, u.names[i], factor, f);
  if (g.size() > 0) u.covariance = g.asDiagonal() * u.covariance * g.asDiagonal();
  for (auto& [name, sd] : u.standard_deviations) sd *= parameter_factor(v, name, factor, f);
  for (ParameterBound& b : u.bounds) {
    const double s = parameter_factor(v, b.name, factor, f);
    b.min *= s;
    b.max *= s;
  }
}

// A negative or NaN ratio would flip or poison every value silently.
void check_ratios(double k, double rho_ratio) {
  if (!(k > 0.0) || !std::isfinite(k))
    throw InputError("froude scaling: the length ratio must be a positive number (got " + num(k) +
                     ")");
  if (!(rho_ratio > 0.0) || !std::isfinite(rho_ratio))
    throw InputError("froude scaling: the density ratio must be a positive number (got " +
                     num(rho_ratio) + ")");
}

}  // namespace

double froude_factor(Quantity q, double k, double rho_ratio) {
  check_ratios(k, rho_ratio);
  const Factors f{k, rho_ratio};
  switch (q) {
    case Quantity::kDimensionless:
    case Quantity::kAngle:
      return 1.0;
    case Quantity::kLength:
      return f.length();
    case Quantity::kTime:
      return f.time();
    case Quantity::kVelocity:
      return f.velocity();
    case Quantity::kAngularRate:
      return f.rate();
    case Quantity::kForce:
      return f.force();
    case Quantity::kMoment:
      return f.moment();
    case Quantity::kVoltage:
    case Quantity::kCurrent:
      break;
  }
  throw InputError(std::string("a ") + quantity_name(q) +
                   " has no Froude scale (electrical quantities are not similar)");
}

Vehicle froude_scale(const Vehicle& vehicle, const FroudeScale& scale) {
  if (!(scale.length_ratio > 0.0) || !std::isfinite(scale.length_ratio))
    throw InputError("froude scaling: the length ratio must be a positive number (got " +
                     num(scale.length_ratio) + ")");
  if (!(scale.rho >= 0.0) || !std::isfinite(scale.rho))
    throw InputError(
        "froude scaling: the water density must be positive, or 0 for the source's (got " +
        num(scale.rho) + ")");
  if (!vehicle.motors.empty())
    throw InputError(vehicle.name + ": motors." + vehicle.motors[0].name +
                     ": a DC motor's electrical constants have no Froude scale; remove the "
                     "motors section (drive the propeller by its shaft speed) and scale that");
  Vehicle v = vehicle;
  // The file says it is not the source (a ship file reporting itself as the model misleads).
  if (v.name.size() < 7 || v.name.compare(v.name.size() - 7, 7, "-scaled") != 0)
    v.name += "-scaled";
  const double rho = scale.rho > 0.0 ? scale.rho : vehicle.rho;
  const Factors f{scale.length_ratio, rho / vehicle.rho};
  v.rho = rho;
  if (v.wave_loads) v.wave_loads->rho = rho;
  v.m *= f.force();
  v.inertia *= f.inertia();
  v.r_G *= f.length();
  v.r_B *= f.length();
  v.W *= f.force();
  v.B *= f.force();
  v.L *= f.length();
  if (v.U_ref) *v.U_ref *= f.velocity();
  std::map<std::string, double> factor;
  scale_coefficients(v, f, factor);
  scale_inputs(v, f);
  scale_propellers(v, f);
  scale_surfaces(v, f);
  scale_uncertainty(v, f, factor);
  for (const std::string& line : froude_assumptions(f.k, vehicle.rho, rho)) v.notes.push_back(line);
  // Through the reader: the scaled vehicle is checked as any file is, its derived parts rebuilt.
  return parse_vehicle(vehicle_to_yaml(v), vehicle.name + " (Froude-scaled)");
}

Eigen::MatrixXd froude_scale_columns(const Eigen::MatrixXd& values,
                                     const std::vector<std::string>& names,
                                     const std::vector<const Unit*>& units, double k,
                                     double rho_ratio) {
  check_ratios(k, rho_ratio);
  Eigen::MatrixXd out = values;
  for (Eigen::Index j = 0; j < values.cols(); ++j) {
    const auto c = static_cast<size_t>(j);
    out.col(j) *= Factors{k, rho_ratio}.of(units[c]->quantity,
                                           "column '" + names[c] + "' (" + units[c]->name + ")");
  }
  return out;
}

std::vector<std::string> froude_assumptions(double k, double rho_source, double rho_target) {
  const std::string water = rho_source > 0.0 && rho_target > 0.0
                                ? "water " + num(rho_source) + " -> " + num(rho_target) +
                                      " kg/m^3 (masses and forces x " +
                                      num(rho_target / rho_source) + " beyond k^3)"
                                : "water density unchanged";
  return {
      "Froude-scaled by keelson scale: length ratio k = " + num(k) + " (target / source), " + water,
      "Froude similarity (equal U / sqrt(g L), g unchanged): lengths x k, areas x k^2, times "
      "and velocities x k^0.5, rates and shaft speeds x k^-0.5, masses and forces x k^3, moments "
      "x k^4, inertias x k^5, dimensional coefficients by their dimension, primed values "
      "unchanged unless their term reads a scaled input (then over that input's factor)",
      "no Reynolds correction: frictional resistance keeps the source scale's coefficient "
      "(ITTC 1978 would lower the ship's C_F = 0.075 / (log10 Re - 2)^2 and add a roughness "
      "allowance; not done)"};
}

}  // namespace keelson::modeling
