// keelson/modeling/parameters.hpp: the parameters identification can fit, as one named vector.
//
// A vehicle's fit parameters are its hydrodynamic coefficients (by their file names, e.g. Yv),
// then, for a vehicle with an `mmg` section, the MMG numbers of mmg.hpp (MmgParameter) named
// `mmg.<name>` as in Yasukawa & Yoshimura (2015): mmg.Y_v, mmg.N_r, mmg.t_R, mmg.a_H,
// mmg.x_H_prime, mmg.f_alpha, ... Model::derivative_with_coefficients reads this vector, in this
// order, so a fit differentiates the one model with respect to any of them.
//
//   const std::vector<std::string> names = fit_parameter_names(vehicle);
//   std::vector<double> theta = fit_parameter_values(vehicle);
//   theta[fit_parameter_index(vehicle, "mmg.N_r")] = -0.06;
//
// The same names read and write single values through parameter_value / set_parameter
// (vehicle.hpp), which the `uncertainty` section and the samplers use.
#pragma once

#include <string>
#include <vector>

#include "keelson/modeling/vehicle.hpp"

namespace keelson::modeling {

inline constexpr const char* kMmgParameterPrefix = "mmg.";

std::vector<std::string> fit_parameter_names(const Vehicle& vehicle);
std::vector<double> fit_parameter_values(const Vehicle& vehicle);
// Index of `name` in fit_parameter_names(vehicle), or -1.
int fit_parameter_index(const Vehicle& vehicle, const std::string& name);
// Why `name` is no fit parameter of the vehicle (the known names listed), for InputError messages.
std::string unknown_parameter_message(const Vehicle& vehicle, const std::string& name,
                                      const std::string& what);

}  // namespace keelson::modeling
