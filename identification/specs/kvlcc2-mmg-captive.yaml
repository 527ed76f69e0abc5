# The MMG parameters of KVLCC2 from the HMRI static captive tests (SIMMAN 2008 data, see
# ../shared/data/kvlcc2/README.md; not part of this repository): drift, rudder-angle (at six
# speeds) and drift + rudder runs with the total force X', Y', N', the rudder's own force RX', RY'
# and the thrust TX' (identification/mmg_captive.hpp: the hull v'-derivatives, t_R, a_H, x'_H
# and f_alpha, each by a linear regression; docs/identification.md).
#   keelson identify identification/specs/kvlcc2-mmg-captive.yaml
# Primed by 1/2 rho L^2 U^2 (moments L^3); the rudder column is positive to port, the MMG delta
# positive to starboard: scale -1. t_R stays at the published 0.387: these X' increments give
# t_R = 1.42 +- 0.24, outside the model's [0, 1) (the rudder's X force is a small difference of
# large ones here), which the fit refuses by name.
vehicle: ../templates/kvlcc2-mmg-hsva.yaml
method: captive
free: [mmg.X_vv, mmg.X_vvvv, mmg.Y_v, mmg.Y_vvv, mmg.N_v, mmg.N_vvv, mmg.a_H,
       mmg.x_H_prime, mmg.f_alpha]
output: kvlcc2-mmg-captive-fitted.yaml
data:
  - file: ../../../shared/data/kvlcc2/hmri_captive/captive.csv
    reference_length: 7.0
    rho: 1000
    speed_signal: U
    columns:
      U: {column: "Speed(m/s)"}
      beta: {column: "beta(deg)", unit: deg}
      delta: {column: "delta(deg)", unit: deg, scale: -1}
      n: {column: "rps", unit: rps}
      X: {column: "X'", normalisation: force_primed}
      Y: {column: "Y'", normalisation: force_primed}
      N: {column: "N'", normalisation: moment_primed}
      R_X: {column: "RX'", normalisation: force_primed}
      R_Y: {column: "RY'", normalisation: force_primed}
      T: {column: "TX'", normalisation: force_primed}
