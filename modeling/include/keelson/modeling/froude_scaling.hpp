// keelson/modeling/froude_scaling.hpp: a vehicle, or a track of its signals, carried between model
// and full scale by Froude similarity (`keelson scale`).
//
// Equal Froude number U / sqrt(g L) at both scales, g unchanged: with the length ratio k (target
// length / source length, lambda to full scale, 1/lambda back) and the density ratio
// rho_r = rho_target / rho_source (salt 1025 against fresh 1000 kg/m^3, say), every quantity
// scales by its dimension:
//
//   length k, area k^2, time k^(1/2), velocity k^(1/2), angular rate (and shaft speed) k^(-1/2),
//   angle 1, mass and force k^3 rho_r, moment k^4 rho_r, inertia k^5 rho_r,
//
// and a dimensional coefficient by the dimension of its equation over that of its term (Yuv,
// the force per u v: k^3 rho_r / k = k^2 rho_r). Primed (non-dimensional) values are unchanged,
// except over the factor of the inputs their term reads (inputs enter primed terms raw: a primed
// `n*n` with n in rps, n^2 x 1/k, scales by k).
//
//   const Vehicle ship = froude_scale(load_vehicle("kvlcc2-mmg"), {45.7, 1025.0});
//
// WARNING: Froude similarity alone. The frictional resistance is Reynolds-dependent: a model's
// frictional resistance coefficient is larger than the ship's (ITTC 1978: C_F = 0.075 /
// (log10 Re - 2)^2, form factor 1 + k, roughness allowance). No Reynolds correction is made:
// a scaled surge resistance carries the model's friction (docs/identification.md, "Froude
// scaling"). froude_assumptions() says so in the output.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "keelson/modeling/units.hpp"
#include "keelson/modeling/vehicle.hpp"

namespace keelson::modeling {

struct FroudeScale {
  double length_ratio = 1.0;  // k = target length / source length, > 0
  double rho = 0.0;           // water density of the target [kg/m^3]; 0: the source's
};

// The factor of a value of quantity `q` (units.hpp): InputError for voltage and current, which
// Froude similarity does not scale. `rho_ratio` is rho_target / rho_source; InputError for a
// length or density ratio that is not a positive number (here and in froude_scale_columns).
double froude_factor(Quantity q, double length_ratio, double rho_ratio);

// The vehicle at the other scale (validated as a vehicle file is), named NAME-scaled (once).
// InputError, naming the field, for a non-positive ratio or density, for a part without a Froude
// scale (motors: electrical constants; any input in V or A), and for a dimensional coefficient
// whose term is not a product of powers of the model's variables (its dimension unknown).
Vehicle froude_scale(const Vehicle& vehicle, const FroudeScale& scale);

// A table of signals at the other scale: column j of `values` (samples x columns) multiplied by
// the factor of units[j]'s quantity. InputError naming the column for a voltage or current.
Eigen::MatrixXd froude_scale_columns(const Eigen::MatrixXd& values,
                                     const std::vector<std::string>& names,
                                     const std::vector<const Unit*>& units, double length_ratio,
                                     double rho_ratio);

// The assumptions of a scaling, as lines of text, for the output's header (`# ` prefixed by the
// caller where a comment is needed); densities <= 0: not known, the ratio 1.
std::vector<std::string> froude_assumptions(double length_ratio, double rho_source,
                                            double rho_target);

}  // namespace keelson::modeling
