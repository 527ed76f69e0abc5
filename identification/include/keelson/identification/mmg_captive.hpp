// keelson/identification/mmg_captive.hpp: the MMG parameters from static captive tests in which
// the rudder's own force and the propeller thrust are measured beside the total force (the HMRI
// KVLCC2 drift and rudder-angle tests: X', Y', N' with R_X', R_Y' and T_X').
//
// The rudder normal force F_N follows from the rudder's own force (R_X, R_Y) = (-F_N sin delta,
// -F_N cos delta) (Yasukawa & Yoshimura 2015, eq. 17, the paper's delta sign), projected on the
// rudder's normal: F_N = -(R_X sin delta + R_Y cos delta). With F_N and the thrust T measured,
// eq. (4), (9) and (17) make the total force of a static test (r = 0) linear in the unknowns:
//   X = X_H(v') + (1 - t_R) (-F_N sin delta) + (1 - t_P) T
//   Y = Y_H(v') + (1 + a_H) (-F_N cos delta)
//   N = N_H(v') + (x_R + a_H x'_H L) (-F_N cos delta)
// so one linear regression per equation (solve_linear_regression, its standard errors and
// identifiability) gives the hull derivatives in v' with t_R, a_H and a_H x'_H; x'_H is their
// ratio (its standard error by first-order propagation, a_H and a_H x'_H taken as independent:
// they come from different equations). The Y equation is solved first, and its a_H is used in N.
// The rudder's normal-force slope f_alpha is the regression of the measured F_N on eq. (18),
// F_N = f_alpha 1/2 rho A_R U_R^2 sin(alpha_R), with the model's inflow u_R, v_R (epsilon, kappa,
// l'_R, gamma_R held at their file values: they enter non-linearly; fit them by output error).
//
//   MmgCaptiveFit fit = fit_mmg_captive(model, samples, {.free = {"mmg.Y_v", "mmg.a_H", ...}});
//
// WARNING: only the parameters listed in kMmgCaptiveParameters can be fitted here; the r'
// derivatives need yaw-rate data (static tests have r = 0). Forces in SI, the vehicle's axes and
// delta sign (a port-positive rudder column takes `scale: -1`).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "keelson/identification/captive.hpp"

namespace keelson::identification {

struct MmgCaptiveSample {
  CaptiveSample total;  // state, inputs and the total X Y N [N, N m]
  double R_X = std::numeric_limits<double>::quiet_NaN();  // the rudder's own force [N]
  double R_Y = std::numeric_limits<double>::quiet_NaN();
  double thrust = std::numeric_limits<double>::quiet_NaN();  // T [N]; NaN: the model's
};

// The names fit_mmg_captive accepts (hull v'-derivatives, t_R, a_H, x_H_prime, f_alpha).
extern const std::vector<std::string> kMmgCaptiveParameters;

struct MmgCaptiveOptions {
  std::vector<std::string> free;  // mmg.<name>, from kMmgCaptiveParameters
  IdentifiabilityOptions identifiability;
};

struct MmgCaptiveFit {
  Estimate estimate;                  // block diagonal over the equations (and f_alpha)
  modeling::Vehicle vehicle;          // the model's vehicle with the fitted values and covariance
  std::vector<std::string> channels;  // X, Y, N, F_N as fitted
  std::vector<double> rmse, r2;       // per channel [N or N m]
};

// InputError: a vehicle without `mmg`, an unknown or unsupported name, a sample without the
// rudder force where a rudder parameter is free, or no samples.
MmgCaptiveFit fit_mmg_captive(const modeling::Model& model,
                              const std::vector<MmgCaptiveSample>& samples,
                              const MmgCaptiveOptions& options);

}  // namespace keelson::identification
