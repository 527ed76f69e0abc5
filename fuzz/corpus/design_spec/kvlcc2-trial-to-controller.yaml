# keelson design: a heading autopilot (and speed control) for the KVLCC2 model whose manoeuvring
# coefficients run.sh identifies from the HSVA zig-zag trials. `vehicle:` is replaced by the
# identified file on the command line (keelson design spec.yaml --vehicle FITTED.yaml).
# Weights by Bryson's rule: v 0.1 m/s, r 0.02 rad/s, psi 0.05 rad, rudder 35 deg; u 0.05 m/s,
# propeller 20 rps.
vehicle: ../../identification/templates/kvlcc2-3dof.yaml
operating_point: {speed: 1.1}
sample_time: 0.1
dt: 0.02
controllers: [lqr, mpc]
loops:
  - name: heading
    subsystem: steering
    track: psi
    lqr: {Q: [100, 2500, 400], R: [2.7], integral: 40}
    mpc: {horizon: 50, output_weight: 400, input_weight: 2.7, input_rate_weight: 10}
  - name: speed
    subsystem: speed
    track: u
    lqr: {Q: [400], R: [0.0025], integral: 100}
    mpc: {horizon: 30, output_weight: 400, input_weight: 0.0025, input_rate_weight: 0.01}
scenarios: [heading-changes.yaml]
