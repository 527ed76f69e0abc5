# KVLCC2 hull sway/yaw derivatives from the HMRI static drift tests (SIMMAN 2008 data, see
# ../shared/data/kvlcc2/README.md; the data are not part of this repository).
#   keelson identify identification/specs/kvlcc2-captive.yaml
# Forces in the file are primed by 1/2 rho L^2 U^2 (moments by L^3): times d/L = 0.46/7 they
# compare with MMG's 1/2 rho L d U^2 derivatives (Y'v = -0.315 -> -0.0207 here).
vehicle: ../templates/kvlcc2-3dof.yaml
method: captive
free: [Xuu, Xvv, Yv, Yvvv, Y0, Nv, Nvvv, N0]
output: kvlcc2-captive-fitted.yaml
data:
  - file: ../../../shared/data/kvlcc2/hmri_captive/captive.csv
    select: {column: "test type", value: "drift angle"}
    reference_length: 7.0
    rho: 1000
    speed_signal: U
    columns:
      U: {column: "Speed(m/s)"}
      beta: {column: "beta(deg)", unit: deg}
      delta_r: {column: "delta(deg)", unit: deg}
      n: {column: "rps", unit: rps}
      X: {column: "X'", normalisation: force_primed}
      Y: {column: "Y'", normalisation: force_primed}
      N: {column: "N'", normalisation: moment_primed}
